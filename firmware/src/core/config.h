// The firmware's whole configuration as one plain struct (Config), generated
// with the parameter table from the contract (firmware/contract/contract.toml)
// into contract_gen.h: every member is a parameter, named in its comment, and
// that name is used unchanged by the protocol, the host, the simulator and the
// docs. The defaults are the table's (config_defaults(), params.cpp).
#ifndef MEESO_CORE_CONFIG_H
#define MEESO_CORE_CONFIG_H

#include <stdint.h>

#include "contract_gen.h"

namespace meeso {

// Every parameter at its table default (padding zeroed: configs are compared
// with memcmp in tests). The one source of default values in the firmware.
Config config_defaults();

}  // namespace meeso

#endif  // MEESO_CORE_CONFIG_H
