// Identity reported by `id` and the boot banner.
#ifndef MEESO_CORE_VERSION_H
#define MEESO_CORE_VERSION_H

#include "contract_gen.h"  // kProtocolVersion: bump it in the contract on any incompatible wire change

namespace meeso {

static const char kFirmwareVersion[] = "0.1.0";

}  // namespace meeso

// The git hash of the source tree, injected by the build (CMake, the Makefile's
// arduino-cli line); a build without it says so rather than inventing one.
#ifndef MEESO_BUILD_ID
#define MEESO_BUILD_ID "unknown"
#endif

// Board name in `id` / the banner. A -D flag wins; otherwise the Arduino SAM
// build's own ARDUINO_SAM_DUE (defined for every translation unit, unlike a
// #define in the sketch) selects "due". Checking the macro needs no Arduino header.
#ifndef MEESO_BOARD_NAME
#if defined(ARDUINO_SAM_DUE)
#define MEESO_BOARD_NAME "due"
#else
#define MEESO_BOARD_NAME "native"
#endif
#endif

#endif  // MEESO_CORE_VERSION_H
