// Stack high-water mark below a point, on the Cortex-M3 image: paint() fills
// the free RAM between the end of .bss and (the current stack pointer - a
// margin) with a pattern; depth() reports how far below the painted top the
// stack has reached since. Called around a whole scenario, it bounds the
// stack the firmware needs (tick + service), plus the emulator's frames on
// top of the driver's (on the Due the TWI code sits there instead). Native
// builds report 0.
#ifndef MEESO_TARGET_STACK_PROBE_H
#define MEESO_TARGET_STACK_PROBE_H

#include <stdint.h>

namespace stack_probe {

void paint();
uint32_t depth();

}  // namespace stack_probe

#endif  // MEESO_TARGET_STACK_PROBE_H
