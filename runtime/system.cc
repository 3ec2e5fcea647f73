#include "runtime/system.h"

#include "runtime/config_error.h"

namespace roost {

WorldSource::WorldSource(Graph* world, const Graph& stack) : world_(world) {
  const Schedule& ws = world->schedule();
  const Schedule& ss = stack.schedule();
  for (size_t j = 0; j < stack.input_names().size(); ++j) {
    const std::string& name = stack.input_names()[j];
    const int i = world->OutputIndex(name);
    if (i < 0) {
      throw ConfigError(ss.At(ss.inputs[j].line) + "input '" + name + "': world schedule " +
                        ws.file + " has no output of that name");
    }
    const auto& want = stack.input_channel_type(static_cast<int>(j));
    const auto& have = world->output_channel(i).type();
    if (&want != &have) {
      throw ConfigError(ss.At(ss.inputs[j].line) + "input '" + name + "' is " +
                        std::string(want.name) + " but world output '" + name + "' in " +
                        ws.file + " is " + std::string(have.name));
    }
    world_out_to_stack_in_.push_back({i, static_cast<int>(j)});
  }
  stack_out_to_world_in_.assign(stack.output_names().size(), -1);
  for (size_t i = 0; i < world->input_names().size(); ++i) {
    const std::string& name = world->input_names()[i];
    const int o = stack.OutputIndex(name);
    if (o < 0) {
      throw ConfigError(ws.At(ws.inputs[i].line) + "world input '" + name + "': stack schedule " +
                        ss.file + " has no output of that name");
    }
    const auto& want = world->input_channel_type(static_cast<int>(i));
    const auto& have = stack.output_channel(o).type();
    if (&want != &have) {
      throw ConfigError(ws.At(ws.inputs[i].line) + "world input '" + name + "' is " +
                        std::string(want.name) + " but stack output '" + name + "' is " +
                        std::string(have.name));
    }
    stack_out_to_world_in_[o] = static_cast<int>(i);
  }
}

void WorldSource::Produce(int64_t tick, InputBoundary& boundary) {
  world_->BeginTick(tick);
  world_->Step(tick);
  for (const auto& [wo, si] : world_out_to_stack_in_) {
    const Channel& ch = world_->output_channel(wo);
    if (ch.last_write_tick() == tick) boundary.Deliver(tick, si, ch.data());
  }
}

void WorldSource::OnOutput(int64_t tick, int sink, const Channel& value) {
  const int wi = stack_out_to_world_in_[sink];
  if (wi >= 0) world_->WriteInput(wi, value.data(), tick);
}

void RunLockstep(System& system, int64_t first_tick, int64_t count) {
  for (int64_t t = first_tick; t < first_tick + count; ++t) system.Step(t);
}

}  // namespace roost
