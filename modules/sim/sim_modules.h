// The simulated world's module adapters: bind the sim cores to ports and parameters.
#pragma once

#include <string>

#include "modules/sim/core/camera.h"
#include "runtime/module.h"
#include "runtime/schedule.h"

namespace roost::sim {

// Adds sim.{vehicle, imu, baro, mag, gps, power}.
void RegisterModules(ModuleRegistry* registry);

// The world's true downward camera (its sim.camera instance's parameters: the nominal camera
// with the errors an airframe draw put there), for surveys rendered outside a flight. Throws
// ConfigError naming `where` when the world has no camera or its parameters do not load.
CameraModel TrueCameraOf(const Schedule& world, const std::string& where);

}  // namespace roost::sim
