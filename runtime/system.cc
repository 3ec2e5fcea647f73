#include "runtime/system.h"

#include "runtime/config_error.h"

namespace roost {

namespace {

std::string TypeOf(const MessageType& t) { return std::string(t.name); }

}  // namespace

DriverBinding::DriverBinding(Graph* drivers, const Graph* world, const Graph& stack)
    : drivers_(drivers), world_(world) {
  const Schedule& ds = drivers->schedule();
  const Schedule& ss = stack.schedule();
  stack_out_to_driver_in_.assign(stack.output_names().size(), -1);
  for (size_t i = 0; i < drivers->input_names().size(); ++i) {
    const std::string& name = drivers->input_names()[i];
    const std::string at = ds.At(ds.inputs[i].line) + "driver input '" + name + "'";
    const MessageType& want = drivers->input_channel_type(static_cast<int>(i));
    const int o = stack.OutputIndex(name);
    const int wo = world ? world->OutputIndex(name) : -1;
    if (o >= 0 && wo >= 0) {
      throw ConfigError(at + ": both stack schedule " + ss.file + " and world schedule " +
                        world->schedule().file +
                        " have an output of that name (a driver input has one source)");
    }
    if (o >= 0) {
      if (&stack.output_channel(o).type() != &want) {
        throw ConfigError(at + " is " + TypeOf(want) + " but stack output '" + name + "' is " +
                          TypeOf(stack.output_channel(o).type()));
      }
      stack_out_to_driver_in_[static_cast<size_t>(o)] = static_cast<int>(i);
      continue;
    }
    if (want.name.rfind("roost.sim.", 0) == 0) {
      throw ConfigError(at + " has the simulator's type " + TypeOf(want) +
                        ": the vehicle's drivers may not see the world's truth");
    }
    world_fed_.push_back(static_cast<int>(i));
    if (world == nullptr) continue;  // written by whoever brings the world's values
    if (wo < 0) {
      throw ConfigError(at + ": neither stack schedule " + ss.file + " nor world schedule " +
                        world->schedule().file + " has an output of that name");
    }
    if (&world->output_channel(wo).type() != &want) {
      throw ConfigError(at + " is " + TypeOf(want) + " but world output '" + name + "' in " +
                        world->schedule().file + " is " + TypeOf(world->output_channel(wo).type()));
    }
    world_out_to_driver_in_.push_back({wo, static_cast<int>(i)});
  }
  stack_in_from_.assign(stack.input_names().size(), -1);
  for (size_t j = 0; j < stack.input_names().size(); ++j) {
    const std::string& name = stack.input_names()[j];
    const int o = drivers->OutputIndex(name);
    if (o < 0) continue;
    const MessageType& want = stack.input_channel_type(static_cast<int>(j));
    if (&drivers->output_channel(o).type() != &want) {
      throw ConfigError(ss.At(ss.inputs[j].line) + "input '" + name + "' is " + TypeOf(want) +
                        " but driver output '" + name + "' in " + ds.file + " is " +
                        TypeOf(drivers->output_channel(o).type()));
    }
    stack_in_from_[j] = o;
    fed_.push_back({static_cast<int>(j), o, want.make_channel()});
  }
}

void DriverBinding::Begin(int64_t tick) {
  drivers_->BeginTick(tick);
  if (world_ == nullptr) return;
  for (const auto& [wo, di] : world_out_to_driver_in_) {
    const Channel& ch = world_->output_channel(wo);
    if (ch.last_write_tick() == tick) drivers_->WriteInput(di, ch.data(), tick);
  }
}

void DriverBinding::StepAndDeliver(int64_t tick, InputBoundary& boundary) {
  drivers_->Step(tick);
  for (Fed& f : fed_) {
    bool taken = boundary.stack().input_channel(f.stack_input).last_write_tick() == tick;
    if (f.has_pending && !taken) {
      boundary.Deliver(tick, f.stack_input, f.pending->data());
      f.has_pending = false;
      taken = true;
    }
    const Channel& ch = drivers_->output_channel(f.driver_output);
    if (ch.last_write_tick() != tick) continue;
    if (!taken) {
      boundary.Deliver(tick, f.stack_input, ch.data());
    } else if (!f.has_pending) {
      ch.type().copy(ch.data(), f.pending->mutable_data());
      f.has_pending = true;
      ++deferred_;
    } else {
      ++lost_;
    }
  }
}

void DriverBinding::OnStackOutput(int64_t tick, int sink, const Channel& value) {
  const int di = stack_out_to_driver_in_[static_cast<size_t>(sink)];
  if (di >= 0) drivers_->WriteInput(di, value.data(), tick);
}

WorldSource::WorldSource(Graph* world, Graph* drivers, const Graph& stack) : world_(world) {
  if (drivers) drivers_ = std::make_unique<DriverBinding>(drivers, world, stack);
  const Schedule& ws = world->schedule();
  const Schedule& ss = stack.schedule();
  for (size_t j = 0; j < stack.input_names().size(); ++j) {
    const std::string& name = stack.input_names()[j];
    const int i = world->OutputIndex(name);
    if (drivers_ && drivers_->Feeds(static_cast<int>(j))) {
      if (i >= 0) {
        throw ConfigError(
            ss.At(ss.inputs[j].line) + "input '" + name + "': both world schedule " + ws.file +
            " and driver schedule " + drivers->schedule().file +
            " have an output of that name (the vehicle's drivers are not the world's)");
      }
      continue;
    }
    if (i < 0) {
      throw ConfigError(ss.At(ss.inputs[j].line) + "input '" + name + "': world schedule " +
                        ws.file + " has no output of that name" +
                        (drivers ? ", nor driver schedule " + drivers->schedule().file : ""));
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
  if (drivers_) drivers_->Begin(tick);
  for (const auto& [wo, si] : world_out_to_stack_in_) {
    const Channel& ch = world_->output_channel(wo);
    if (ch.last_write_tick() == tick) boundary.Deliver(tick, si, ch.data());
  }
  if (drivers_) drivers_->StepAndDeliver(tick, boundary);
}

void WorldSource::OnOutput(int64_t tick, int sink, const Channel& value) {
  const int wi = stack_out_to_world_in_[sink];
  if (wi >= 0) world_->WriteInput(wi, value.data(), tick);
  if (drivers_) drivers_->OnStackOutput(tick, sink, value);
}

void RunLockstep(System& system, int64_t first_tick, int64_t count) {
  for (int64_t t = first_tick; t < first_tick + count; ++t) system.Step(t);
}

}  // namespace roost
