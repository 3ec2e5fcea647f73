#include "apps/roost/system_setup.h"

#include "modules/registry.h"
#include "runtime/config_error.h"

namespace roost::app {

SimSystem BuildSimSystem(const std::string& stack_schedule, const std::string& world_override,
                         uint64_t seed) {
  SimSystem s;
  const Schedule stack_sched = LoadScheduleFile(stack_schedule);
  const std::string world_file = world_override.empty() ? stack_sched.world : world_override;
  if (world_file.empty()) {
    throw ConfigError(stack_schedule +
                      ": no world to fly in: give --world or a 'world:' key in the schedule");
  }
  const Schedule world_sched = LoadScheduleFile(world_file);
  s.stack = Graph::Build(stack_sched, AllModules(), seed);
  s.world = Graph::Build(world_sched, AllModules(), seed);
  s.source = std::make_unique<WorldSource>(s.world.get(), *s.stack);
  s.system = std::make_unique<System>(s.stack.get(), s.source.get());
  s.system->AddSink(s.source.get());
  return s;
}

}  // namespace roost::app
