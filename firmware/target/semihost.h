// ARM semihosting calls (the debug-trap ABI QEMU implements with
// -semihosting-config enable=on,target=native): how the Cortex-M3 runs talk to
// the host's files and exit status without any UART model or newlib rdimon.
#ifndef MEESO_TARGET_SEMIHOST_H
#define MEESO_TARGET_SEMIHOST_H

#include <stdint.h>

namespace semihost {

// Opens a host file for writing (truncating); ":tt" is the host's stdout.
// Returns the host handle, or -1.
int32_t open_write(const char* path);
// Writes len bytes; returns true when every byte was written.
bool write(int32_t handle, const void* data, uint32_t len);
void close(int32_t handle);
// Ends the QEMU process with this exit status (never returns).
void exit(int status) __attribute__((noreturn));

}  // namespace semihost

#endif  // MEESO_TARGET_SEMIHOST_H
