// A module graph built from a schedule: instances, channels, rate groups, the fixed call order,
// boundary input streams and output sinks. Graph::Build validates the schedule against the module
// registry and rejects, naming file, line and key: unknown module or port, type mismatch, an input
// with zero or two producers, a consumer that runs before its producer without `delay: 1`, and an
// undeclared cycle.
//
// Logical execution time (DESIGN.md §3 rule 8): an instance or a group declared `execution: let`
// is a job. When it comes up in the call order its inputs are latched (copied) and it is released
// to the LET executor; its module(s) write private copies of their outputs, which the graph
// publishes to the rest of the graph at the start of tick release + deadline, before any group
// runs. Within a group job the members read each other directly, in call order. So what a LET
// job computes and when others see it are defined in ticks, whichever thread ran it and however
// long it took; the executor's thread count changes wall time only.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runtime/io_facility.h"
#include "runtime/let_executor.h"
#include "runtime/module.h"
#include "runtime/plugin.h"
#include "runtime/rate_group.h"
#include "runtime/schedule.h"

namespace roost {

// Observes group execution (the real-time executor times each group with it).
class GroupProbe {
 public:
  virtual ~GroupProbe() = default;
  virtual void BeginGroup(int group) = 0;
  virtual void EndGroup(int group) = 0;
  // Whether to time each member of `group` too (BeginMember/EndMember around its Step or its
  // LET job's release; `member` indexes Group::members).
  virtual bool TimesMembers(int /*group*/) const { return false; }
  virtual void BeginMember(int /*group*/, int /*member*/) {}
  virtual void EndMember(int /*group*/, int /*member*/) {}
};

struct GraphSnapshot {
  int64_t next_tick = 0;
  std::vector<std::string> module_states;  // per instance, schedule order
  std::vector<std::string> channel_values;  // per channel, wire-encoded
  std::vector<int64_t> channel_seqs;
  std::vector<int64_t> channel_last_write_ticks;
  // LET jobs in flight (per job, tick order): release and publish ticks (-1: none pending), and
  // per job output the private channel's seq at its last publication (flattened, job order).
  std::vector<int64_t> let_release_ticks;
  std::vector<int64_t> let_publish_ticks;
  std::vector<int64_t> let_deferred;        // 1: late at its deadline, published by a later event
  std::vector<int64_t> let_published_seqs;
};

// What a LET job that is late at its deadline does (the executor's policy, never the job's).
enum class LetLateness {
  kWait,   // the tick thread waits for it at its deadline (lockstep simulation, replay)
  kDefer,  // real time: published at the first tick after it finished (recorded as an event);
           // the tick thread waits only if the job is still running at its next release
};

// A LET job published at another tick than release + deadline (real time), or replayed so.
// Recorded by the log as a runtime input: replay applies it before the tick's groups run.
struct LetEvent {
  int32_t job = 0;            // index in Graph::let_jobs()
  int64_t release_tick = 0;
  int64_t tick = 0;           // tick of the event
  bool published = false;     // false: due at `tick` and not published; true: published at `tick`
  static constexpr std::string_view kTypeName = "roost.runtime.LetEvent";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "job", s.job);
    v(2, "release_tick", s.release_tick, {.unit = "tick"});
    v(3, "tick", s.tick, {.unit = "tick"});
    v(4, "published", s.published);
  }
};

struct LetStats {
  int64_t releases = 0;
  int64_t deadline_waits = 0;   // deadlines at which the tick thread waited (kWait)
  int64_t late = 0;             // jobs published after their deadline (kDefer)
  int64_t late_ticks = 0;       // sum of their lateness, ticks
  int64_t release_stalls = 0;   // kDefer: a job still running at its next release (waited)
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
    // Same order: -1 runs inline; a LET job's index at its first member (released there); -2
    // for the other members of a group job.
    std::vector<int> member_job;
  };

  // `io`: the I/O facility the drivers post their jobs to (it must outlive the graph); nullptr:
  // the graph's own inline one (jobs run when posted, results taken up at their deadlines).
  // `let`: the executor of the LET jobs (it must outlive the graph); nullptr: the graph's own
  // inline one (jobs run on the tick thread when released: the reference).
  static std::unique_ptr<Graph> Build(const Schedule& schedule, const ModuleRegistry& registry,
                                      uint64_t run_seed = 0, IoFacility* io = nullptr,
                                      LetExecutor* let = nullptr);
  ~Graph();

  // One tick: BeginTick, (boundary writes), Step. Step runs the firing groups in order, then
  // latches delayed channels so that their consumers read this tick's values next tick.
  void BeginTick(int64_t tick) {
    written_.clear();  // capacity reserved at build: no allocation
    let_events_.clear();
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

  // ---- LET jobs ----
  struct LetJob {
    std::string name;             // the instance, or "group <rate> Hz"
    std::vector<Module*> modules;  // members, call order
    int group = 0;
    int32_t deadline_ticks = 0;
    std::vector<std::pair<const Channel*, Channel*>> inputs;  // source → latched copy
    std::vector<std::pair<Channel*, Channel*>> outputs;       // private → public
    std::vector<int64_t> published_seq;                       // per output
    TickContext ctx{};
    int64_t release_tick = -1;
    int64_t publish_tick = -1;  // due tick of the pending publication; -1: none pending
    bool deferred = false;      // late at its deadline: published by a later event
    int exec_id = -1;
  };
  const std::vector<std::unique_ptr<LetJob>>& let_jobs() const { return let_jobs_; }
  void set_let_lateness(LetLateness l) { let_lateness_ = l; }
  // This tick's LET events (kDefer), for the log; cleared by BeginTick.
  const std::vector<LetEvent>& let_events() const { return let_events_; }
  // Replay: applies a recorded event before Step(tick) (false: it names no job in flight).
  bool ApplyLetEvent(const LetEvent& e);
  const LetStats& let_stats() const { return let_stats_; }
  // Waits until no LET job is running (their results stay pending until their ticks).
  void WaitLetJobs() const;
  // Whether a LET job is running now (released, not finished); lock-free, for the executor.
  bool LetBusy() const {
    for (const auto& j : let_jobs_) {
      if (j->publish_tick >= 0 && !let_->Done(j->exec_id)) return true;
    }
    return false;
  }

  const Schedule& schedule() const { return schedule_; }
  // The plugins the schedule loaded, in its order (runtime/plugin.h).
  const std::vector<LoadedPlugin>& plugins() const { return plugins_; }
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
  std::unique_ptr<LetExecutor> own_let_;
  LetExecutor* let_ = nullptr;
  static void RunLetJob(void* job);
  void PublishDue(int64_t tick);
  void Publish(LetJob& j, int64_t tick);
  void ReleaseJob(LetJob& j, const TickContext& ctx);
  static void OnWrite(void* self, Channel* ch) {
    static_cast<Graph*>(self)->written_.push_back(ch);
  }
  Channel* AddChannel(std::unique_ptr<Channel> ch, std::string name);

  Schedule schedule_;
  std::vector<LoadedPlugin> plugins_;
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
  std::vector<std::unique_ptr<LetJob>> let_jobs_;  // tick order; stable addresses (executor args)
  LetLateness let_lateness_ = LetLateness::kWait;
  std::vector<LetEvent> let_events_;               // capacity reserved at build
  LetStats let_stats_;
};

}  // namespace roost
