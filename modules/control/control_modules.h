// control.position (200 Hz) and control.attitude (1 kHz: attitude, body rates, mixer, motor
// map, motor command sink): adapters of core/control (see README.md).
#pragma once

#include "runtime/module.h"

namespace roost::control {

void RegisterModules(ModuleRegistry* registry);

}  // namespace roost::control
