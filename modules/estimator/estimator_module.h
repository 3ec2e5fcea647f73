// Module adapter of the GPS-inertial EKF: binds core/eskf to the IMU, GPS, baro and
// magnetometer boundary channels and publishes the navigation state (see README.md).
#pragma once

#include "runtime/module.h"

namespace roost::estimator {

// Adds estimator.ekf.
void RegisterModules(ModuleRegistry* registry);

}  // namespace roost::estimator
