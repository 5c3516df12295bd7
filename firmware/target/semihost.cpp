// Semihosting on M-profile: r0 = operation, r1 = pointer to the argument
// block, then BKPT 0xAB; the result comes back in r0. Operation numbers are
// those of the ARM semihosting specification.
#include "semihost.h"

namespace semihost {
namespace {

const uint32_t kSysOpen = 0x01;
const uint32_t kSysClose = 0x02;
const uint32_t kSysWrite = 0x05;
const uint32_t kSysExitExtended = 0x20;
// Mode 4 is "w" in the specification's fopen-mode table.
const uint32_t kModeWrite = 4;
// Reason code for a normal application exit; the extended exit carries the
// status as its sub-code, so QEMU's own exit status equals ours.
const uint32_t kAdpStoppedApplicationExit = 0x20026;

int32_t call(uint32_t op, const void* args) {
  register uint32_t r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = args;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return static_cast<int32_t>(r0);
}

uint32_t length(const char* s) {
  uint32_t n = 0;
  while (s[n] != '\0') ++n;
  return n;
}

}  // namespace

int32_t open_write(const char* path) {
  const uint32_t args[3] = {reinterpret_cast<uint32_t>(path), kModeWrite, length(path)};
  return call(kSysOpen, args);
}

bool write(int32_t handle, const void* data, uint32_t len) {
  const uint32_t args[3] = {static_cast<uint32_t>(handle), reinterpret_cast<uint32_t>(data), len};
  // The call returns how many bytes were NOT written.
  return call(kSysWrite, args) == 0;
}

void close(int32_t handle) {
  const uint32_t args[1] = {static_cast<uint32_t>(handle)};
  call(kSysClose, args);
}

void exit(int status) {
  const uint32_t args[2] = {kAdpStoppedApplicationExit, static_cast<uint32_t>(status)};
  call(kSysExitExtended, args);
  for (;;) {
  }
}

}  // namespace semihost
