// The registry of every module type a schedule may name (explicit, like an F Prime topology).
#pragma once

#include "runtime/module.h"

namespace roost {

const ModuleRegistry& AllModules();

}  // namespace roost
