// The simulated world's module adapters: bind the sim cores to ports and parameters.
#pragma once

#include "runtime/module.h"

namespace roost::sim {

// Adds sim.{vehicle, imu, baro, mag, gps, power}.
void RegisterModules(ModuleRegistry* registry);

}  // namespace roost::sim
