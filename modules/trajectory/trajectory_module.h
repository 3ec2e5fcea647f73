// trajectory.generator: plans requested trajectories (core/trajectory) and samples them at
// 20 Hz for the position controller (see README.md).
#pragma once

#include "runtime/module.h"

namespace roost::trajectory {

void RegisterModules(ModuleRegistry* registry);

}  // namespace roost::trajectory
