// The autonomy engine's modules (paper §II, §III-C): autonomy.health, autonomy.master and
// autonomy.pilots. See README.md for ports, parameters and the state diagram.
#pragma once

#include "runtime/module.h"

namespace roost::autonomy {

void RegisterModules(ModuleRegistry* registry);

}  // namespace roost::autonomy
