#include "modules/registry.h"

#include "modules/autonomy/autonomy_modules.h"
#include "modules/control/control_modules.h"
#include "modules/estimator/estimator_module.h"
#include "modules/hover1d/hover1d_modules.h"
#include "modules/io/home_store.h"
#include "modules/link/onboard_module.h"
#include "modules/sim/sim_modules.h"
#include "modules/trajectory/trajectory_module.h"
#include "modules/vision/vision_module.h"

namespace roost {

const ModuleRegistry& AllModules() {
  static const ModuleRegistry registry = [] {
    ModuleRegistry r;
    hover1d::RegisterModules(&r);
    sim::RegisterModules(&r);
    estimator::RegisterModules(&r);
    trajectory::RegisterModules(&r);
    control::RegisterModules(&r);
    autonomy::RegisterModules(&r);
    io::RegisterModules(&r);
    link::RegisterModules(&r);
    vision::RegisterModules(&r);
    return r;
  }();
  return registry;
}

}  // namespace roost
