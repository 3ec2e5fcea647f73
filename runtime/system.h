// The input boundary, output sinks and the per-tick order of a running system (DESIGN.md §1, §3).
//
// Everything that enters the stack graph — sensor samples, frames, charger status, commands —
// enters through InputBoundary::Deliver, tagged with its tick, where observers (the log recorder)
// see it before the graph does. Everything that leaves goes through OutputSinks. An InputSource
// produces the boundary values for a tick: the simulated world (lockstep or paced by the wall
// clock), a log (replay), or hardware drivers.
//
// One tick k of System::Step:
//   1. stack.BeginTick(k)
//   2. source.Produce(k)         world steps with the actuator values the stack emitted at k-1,
//                                and delivers its sensor outputs through the boundary; then
//                                the vehicle's drivers step and deliver theirs (DriverBinding)
//   3. stack.Step(k)             rate groups in order
//   4. sinks.OnOutput(k, ...)    every output channel written at k, in schedule order
//   5. observers.OnTickEnd(k)    digests
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace roost {

class InputObserver {
 public:
  virtual ~InputObserver() = default;
  virtual void OnInput(int64_t tick, int stream, const Channel& value) = 0;
  // A value with a non-finite field crossed the boundary (it is still delivered: the stack's
  // modules own the decision to reject it; this makes it visible, never silent).
  virtual void OnInvalidInput(int64_t /*tick*/, int /*stream*/, const std::string& /*field*/) {}
};

// Non-finite samples seen on one boundary stream.
struct InvalidInputStats {
  int64_t count = 0;
  int64_t first_tick = -1;
  std::string first_field;  // "accel_scale=nan"
};

class OutputSink {
 public:
  virtual ~OutputSink() = default;
  virtual void OnOutput(int64_t tick, int sink, const Channel& value) = 0;
};

class TickObserver {
 public:
  virtual ~TickObserver() = default;
  virtual void OnTickEnd(int64_t tick, const Graph& stack) = 0;
};

class InputBoundary {
 public:
  explicit InputBoundary(Graph* stack)
      : stack_(stack), invalid_(stack->input_names().size()) {}
  void AddObserver(InputObserver* o) { observers_.push_back(o); }

  // The only way a value enters the stack graph. Every value is checked for non-finite fields
  // (a NaN sensor sample is counted, reported to the observers with its tick and field, and
  // delivered as it came).
  void Deliver(int64_t tick, int stream, const void* value) {
    stack_->WriteInput(stream, value, tick);
    const Channel& ch = stack_->input_channel(stream);
    if (!ch.type().all_finite(ch.data())) {
      InvalidInputStats& s = invalid_[stream];
      const std::string field = ch.type().first_non_finite(ch.data());
      if (s.count++ == 0) {
        s.first_tick = tick;
        s.first_field = field;
      }
      for (InputObserver* o : observers_) o->OnInvalidInput(tick, stream, field);
    }
    for (InputObserver* o : observers_) o->OnInput(tick, stream, ch);
  }
  const Graph& stack() const { return *stack_; }
  const std::vector<InvalidInputStats>& invalid() const { return invalid_; }
  // "input 'imu': 3 non-finite samples, first at tick 46000 (accel_scale=nan)" per stream, or "".
  std::string InvalidSummary() const {
    std::string out;
    for (size_t i = 0; i < invalid_.size(); ++i) {
      if (invalid_[i].count == 0) continue;
      out += "input '" + stack_->input_names()[i] + "': " + std::to_string(invalid_[i].count) +
             " non-finite sample(s), first at tick " + std::to_string(invalid_[i].first_tick) +
             " (" + invalid_[i].first_field + ")\n";
    }
    return out;
  }

 private:
  Graph* stack_;
  std::vector<InputObserver*> observers_;
  std::vector<InvalidInputStats> invalid_;
};

class InputSource {
 public:
  virtual ~InputSource() = default;
  virtual void Produce(int64_t tick, InputBoundary& boundary) = 0;
};

class System {
 public:
  System(Graph* stack, InputSource* source) : stack_(stack), source_(source), boundary_(stack) {}
  void AddSink(OutputSink* s) { sinks_.push_back(s); }
  void AddTickObserver(TickObserver* o) { tick_observers_.push_back(o); }
  InputBoundary& boundary() { return boundary_; }
  Graph& stack() { return *stack_; }

  void Step(int64_t tick, GroupProbe* probe = nullptr) {
    stack_->BeginTick(tick);
    source_->Produce(tick, boundary_);
    stack_->Step(tick, probe);
    const auto& names = stack_->output_names();
    for (size_t i = 0; i < names.size(); ++i) {
      const Channel& ch = stack_->output_channel(static_cast<int>(i));
      if (ch.last_write_tick() != tick) continue;
      for (OutputSink* s : sinks_) s->OnOutput(tick, static_cast<int>(i), ch);
    }
    for (TickObserver* o : tick_observers_) o->OnTickEnd(tick, *stack_);
  }

 private:
  Graph* stack_;
  InputSource* source_;
  InputBoundary boundary_;
  std::vector<OutputSink*> sinks_;
  std::vector<TickObserver*> tick_observers_;
};

// The vehicle-side driver graph (a stack schedule's `drivers:`, e.g. the home store and the
// payload link) bound to the stack: each driver input takes the stack output of its name, or,
// when no stack output has it, a value from the world (its outputs of that name in one process,
// or what a HIL link receives); each stack input that a driver output of its name feeds is
// delivered from it. The drivers step after the world's tick and before the stack's, so they
// see the world's values of the tick and the stack's of the tick before, as a world module
// would. Bind errors are ConfigErrors naming both schedules.
class DriverBinding {
 public:
  // `world`: the world graph in this process, whose outputs feed the world-fed driver inputs,
  // or nullptr when something else writes them (world_fed()).
  DriverBinding(Graph* drivers, const Graph* world, const Graph& stack);
  Graph& drivers() { return *drivers_; }
  // Driver inputs no stack output feeds, in schedule order: the world's values.
  const std::vector<int>& world_fed() const { return world_fed_; }
  // Whether stack input `j` comes from a driver output.
  bool Feeds(int j) const { return stack_in_from_[static_cast<size_t>(j)] >= 0; }
  // Before the drivers' step: their BeginTick, then the world's outputs written at `tick`
  // (when bound to a world graph).
  void Begin(int64_t tick);
  // The drivers' step, then their outputs written at `tick` into the stack's boundary.
  void StepAndDeliver(int64_t tick, InputBoundary& boundary);
  void OnStackOutput(int64_t tick, int sink, const Channel& value);
  // A driver output for a stack input another source already delivered at that tick (a ground
  // station's kill switch over a HIL link, beside the base station's command) waits one slot
  // deep for the next tick free of it: `deferred`; a second one while it waits is `lost`.
  int64_t deferred() const { return deferred_; }
  int64_t lost() const { return lost_; }

 private:
  Graph* drivers_;
  const Graph* world_;
  std::vector<int> world_fed_;
  std::vector<std::pair<int, int>> world_out_to_driver_in_;  // world output → driver input
  std::vector<int> stack_out_to_driver_in_;                  // per stack output, or -1
  std::vector<int> stack_in_from_;  // per stack input: the driver output feeding it, or -1
  // The stack inputs the drivers feed, in stack input order, each with its waiting slot.
  struct Fed {
    int stack_input;
    int driver_output;
    std::unique_ptr<Channel> pending;
    bool has_pending = false;
  };
  std::vector<Fed> fed_;
  int64_t deferred_ = 0, lost_ = 0;
};

// The simulated world as the stack's input source and the sink for its actuator outputs, with
// the vehicle's driver graph beside it when the stack has one. World outputs bind to stack
// inputs, and stack outputs to world inputs, by name and type; Bind throws ConfigError naming
// both schedules when a stream has no partner, or two.
class WorldSource final : public InputSource, public OutputSink {
 public:
  WorldSource(Graph* world, Graph* drivers, const Graph& stack);
  void Produce(int64_t tick, InputBoundary& boundary) override;
  void OnOutput(int64_t tick, int sink, const Channel& value) override;
  Graph& world() { return *world_; }

 private:
  Graph* world_;
  std::unique_ptr<DriverBinding> drivers_;
  std::vector<std::pair<int, int>> world_out_to_stack_in_;  // world output → stack input
  std::vector<int> stack_out_to_world_in_;                  // per stack output, or -1
};

// The vehicle's driver graph in front of another source of the world's values (a HIL link,
// which writes the world-fed driver inputs itself): the upstream source delivers, then the
// drivers step and deliver. Add it as a sink beside the upstream one.
class DriverSource final : public InputSource, public OutputSink {
 public:
  DriverSource(DriverBinding* drivers, InputSource* upstream)
      : drivers_(drivers), upstream_(upstream) {}
  void Produce(int64_t tick, InputBoundary& boundary) override {
    drivers_->Begin(tick);
    upstream_->Produce(tick, boundary);
    drivers_->StepAndDeliver(tick, boundary);
  }
  void OnOutput(int64_t tick, int sink, const Channel& value) override {
    drivers_->OnStackOutput(tick, sink, value);
  }

 private:
  DriverBinding* drivers_;
  InputSource* upstream_;
};

// Runs ticks [first, first + count) as fast as possible (simulation, replay).
void RunLockstep(System& system, int64_t first_tick, int64_t count);

}  // namespace roost
