// vision.pad: the downward camera's frames → the pad's pose in the site frame (see README.md).
#pragma once

#include "runtime/module.h"

namespace roost::vision {

void RegisterModules(ModuleRegistry* registry);

}  // namespace roost::vision
