// hover1d module adapters: bind the pure core (core/hover1d.h) to ports and parameters.
#pragma once

#include "runtime/module.h"

namespace roost::hover1d {

// Adds hover1d.{plant, altimeter, estimator, controller, supervisor, sequencer}.
void RegisterModules(ModuleRegistry* registry);

}  // namespace roost::hover1d
