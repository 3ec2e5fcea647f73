// The autonomy engine's modules (paper §II, §III-C): autonomy.health, autonomy.failure,
// autonomy.master, autonomy.mission, autonomy.pilots, autonomy.estimator_control and
// autonomy.payload. See README.md for ports, parameters and the state diagram.
#pragma once

#include "runtime/module.h"

namespace roost::autonomy {

void RegisterModules(ModuleRegistry* registry);
// autonomy.mission, autonomy.pilots, autonomy.estimator_control, autonomy.payload (pilot_modules.cc);
// called by RegisterModules.
void RegisterPilotModules(ModuleRegistry* registry);

}  // namespace roost::autonomy
