// A module graph built from a schedule: instances, channels, rate groups, the fixed call order,
// boundary input streams and output sinks. Graph::Build validates the schedule against the module
// registry and rejects, naming file, line and key: unknown module or port, type mismatch, an input
// with zero or two producers, a consumer that runs before its producer without `delay: 1`, and an
// undeclared cycle.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runtime/io_facility.h"
#include "runtime/module.h"
#include "runtime/rate_group.h"
#include "runtime/schedule.h"

namespace roost {

// Observes group execution (the real-time executor times each group with it).
class GroupProbe {
 public:
  virtual ~GroupProbe() = default;
  virtual void BeginGroup(int group) = 0;
  virtual void EndGroup(int group) = 0;
};

struct GraphSnapshot {
  int64_t next_tick = 0;
  std::vector<std::string> module_states;  // per instance, schedule order
  std::vector<std::string> channel_values;  // per channel, wire-encoded
  std::vector<int64_t> channel_seqs;
  std::vector<int64_t> channel_last_write_ticks;
};

class Graph {
 public:
  struct Instance {
    std::string name;
    std::string module_type;
    int32_t rate_hz;
    int group;
    std::unique_ptr<Module> module;
    std::vector<PortDecl> ports;
    std::string params_yaml;
  };
  struct Group {
    RateGroupClock clock;
    int64_t budget_ns;
    std::vector<Module*> members;        // call order
    std::vector<int> member_instances;   // same order, indices into instances()
  };

  // `io`: the I/O facility the drivers post their jobs to (it must outlive the graph); nullptr:
  // the graph's own inline one (jobs run when posted, results taken up at their deadlines).
  static std::unique_ptr<Graph> Build(const Schedule& schedule, const ModuleRegistry& registry,
                                      uint64_t run_seed = 0, IoFacility* io = nullptr);

  // One tick: BeginTick, (boundary writes), Step. Step runs the firing groups in order, then
  // latches delayed channels so that their consumers read this tick's values next tick.
  void BeginTick(int64_t tick) {
    written_.clear();  // capacity reserved at build: no allocation
    tick_ = tick;
  }
  void Step(int64_t tick, GroupProbe* probe = nullptr);

  // Boundary input streams (declared in `inputs:`), in schedule order.
  int InputIndex(const std::string& name) const;
  const std::vector<std::string>& input_names() const { return input_names_; }
  Channel& input_channel(int i) { return *channels_[input_channels_[i]]; }
  const Channel& input_channel(int i) const { return *channels_[input_channels_[i]]; }
  const MessageType& input_channel_type(int i) const { return input_channel(i).type(); }
  void WriteInput(int i, const void* value, int64_t tick);

  // Output sinks (declared in `outputs:`), in schedule order.
  int OutputIndex(const std::string& name) const;
  const std::vector<std::string>& output_names() const { return output_names_; }
  const Channel& output_channel(int i) const { return *channels_[output_channels_[i]]; }

  // Channels written since BeginTick, in write order.
  const std::vector<Channel*>& written() const { return written_; }
  // Digest of every channel written this tick (index and value, field by field).
  uint64_t TickDigest() const;
  // Digest of every module's state (schedule order).
  uint64_t StateDigest() const;

  GraphSnapshot Snapshot(int64_t next_tick) const;
  // Sets every group's clock as if ticks 0..tick-1 had run: a graph that starts at a later tick
  // (a process resumed on a clock that kept running). Restore does the same.
  void StartAt(int64_t tick) {
    for (auto& grp : groups_) grp.clock.ResetTo(tick);
  }
  // Restores into a graph built from the same schedule; false on a mismatch or bad bytes.
  bool Restore(const GraphSnapshot& s, std::string* error);

  const Schedule& schedule() const { return schedule_; }
  const std::vector<Instance>& instances() const { return instances_; }
  const std::vector<Group>& groups() const { return groups_; }
  const std::vector<std::string>& channel_names() const { return channel_names_; }
  size_t channel_count() const { return channels_.size(); }
  const Channel& channel(size_t i) const { return *channels_[i]; }
  // Index of the channel named "instance.port" (or "input.<stream>"), or -1.
  int ChannelIndex(const std::string& name) const;
  // The current value of channel `name` if it exists and carries T, else nullptr. For observers
  // (reports, tests); modules read their declared inputs.
  template <Reflected T>
  const T* FindValue(const std::string& name) const {
    const int i = ChannelIndex(name);
    if (i < 0 || channel(static_cast<size_t>(i)).type().name != Reflection<T>::kTypeName) return nullptr;
    return static_cast<const T*>(channel(static_cast<size_t>(i)).data());
  }
  // The full effective parameter set, YAML, one document keyed by instance.
  std::string EffectiveParamsYaml() const;

 private:
  Graph() = default;
  std::unique_ptr<IoFacility> own_io_;  // first: destroyed after the modules that post to it
  static void OnWrite(void* self, Channel* ch) {
    static_cast<Graph*>(self)->written_.push_back(ch);
  }
  Channel* AddChannel(std::unique_ptr<Channel> ch, std::string name);

  Schedule schedule_;
  std::vector<Instance> instances_;
  std::vector<Group> groups_;
  std::vector<std::unique_ptr<Channel>> channels_;
  std::vector<std::string> channel_names_;
  std::vector<std::pair<const Channel*, Channel*>> latches_;  // delayed edges: source → copy
  std::vector<std::string> input_names_;
  std::vector<int> input_channels_;
  std::vector<std::string> output_names_;
  std::vector<int> output_channels_;
  std::vector<Channel*> written_;
  int64_t tick_ = 0;
};

}  // namespace roost
