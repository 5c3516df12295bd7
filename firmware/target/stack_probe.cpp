#include "stack_probe.h"

#if defined(__arm__)

extern "C" uint32_t __bss_end;

namespace stack_probe {
namespace {

const uint32_t kPattern = 0xA5C3F00Du;
const uint32_t kMargin = 64;  // this function's own frame and the caller's spill
uint32_t* g_top = 0;

uint32_t* current_sp() {
  uint32_t* sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  return sp;
}

}  // namespace

void __attribute__((noinline)) paint() {
  g_top = current_sp() - kMargin / 4;
  for (uint32_t* p = &__bss_end; p < g_top; ++p) *p = kPattern;
}

uint32_t depth() {
  if (g_top == 0) return 0;
  uint32_t* p = &__bss_end;
  while (p < g_top && *p == kPattern) ++p;
  return static_cast<uint32_t>(g_top - p) * 4u;
}

}  // namespace stack_probe

#else

namespace stack_probe {
void paint() {}
uint32_t depth() { return 0; }
}  // namespace stack_probe

#endif
