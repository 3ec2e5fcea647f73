// mission.sortie: flies sorties on GPS alone — initialise the estimator on the pad, spin up,
// climb, fly the mission file's waypoints, return home, descend at constant speed, detect the
// touch-down and stop the motors (see README.md). The autonomy engine (issue 8) replaces it.
#pragma once

#include "runtime/module.h"

namespace roost::mission {

void RegisterModules(ModuleRegistry* registry);

}  // namespace roost::mission
