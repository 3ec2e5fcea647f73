#include "runtime/graph.h"

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "runtime/config_error.h"
#include "runtime/plugin.h"

namespace roost {
namespace {

struct PortRef {
  int instance = -1;  // -1 for a boundary input stream
  int port = -1;      // index into the instance's ports, or the input stream index
};

std::string PortList(const Graph::Instance& inst, PortDecl::Dir dir) {
  std::string s;
  for (const auto& p : inst.ports) {
    if (p.dir != dir) continue;
    s += (s.empty() ? "" : ", ") + p.name + " (" + std::string(p.type->name) + ")";
  }
  return s.empty() ? "none" : s;
}

}  // namespace

Channel* Graph::AddChannel(std::unique_ptr<Channel> ch, std::string name) {
  ch->index = static_cast<int32_t>(channels_.size());
  ch->set_on_write(&Graph::OnWrite, this);
  channels_.push_back(std::move(ch));
  channel_names_.push_back(std::move(name));
  return channels_.back().get();
}

std::unique_ptr<Graph> Graph::Build(const Schedule& s, const ModuleRegistry& builtin,
                                    uint64_t run_seed, IoFacility* io, LetExecutor* let) {
  std::unique_ptr<Graph> g(new Graph());
  g->schedule_ = s;

  // The schedule's plugins add their module types to a copy of the built-in registry.
  ModuleRegistry with_plugins;
  if (!s.plugins.empty()) with_plugins = builtin;
  for (const SchedulePlugin& p : s.plugins) {
    try {
      g->plugins_.push_back(LoadPlugin(p.path, &with_plugins));
    } catch (const ConfigError& e) {
      throw ConfigError(s.At(p.line) + "plugins: " + e.what());
    }
  }
  const ModuleRegistry& registry = s.plugins.empty() ? builtin : with_plugins;

  for (const auto& sg : s.groups) {
    g->groups_.push_back({RateGroupClock(sg.rate_hz, sg.phase), sg.budget_ns, {}, {}, {}});
  }
  auto group_of = [&](int32_t rate) {
    for (size_t i = 0; i < s.groups.size(); ++i) {
      if (s.groups[i].rate_hz == rate) return static_cast<int>(i);
    }
    return -1;
  };

  if (!io) {
    g->own_io_ = std::make_unique<IoFacility>(IoFacility::Mode::kInline);
    io = g->own_io_.get();
  }
  if (!let) {
    g->own_let_ = std::make_unique<LetExecutor>(0);
    let = g->own_let_.get();
  }
  g->let_ = let;
  // 1. Instantiate modules; each declares its ports and loads its parameters.
  for (const auto& si : s.instances) {
    const ModuleSpec* spec = registry.Find(si.module);
    if (!spec) {
      std::string known;
      for (const auto& m : registry.all()) known += (known.empty() ? "" : ", ") + m.type;
      throw ConfigError(s.At(si.line) + "instance '" + si.name + "': unknown module '" +
                        si.module + "' (known: " + known + ")");
    }
    ModuleInit init(si.name, si.module, si.params, {s.file, si.name + ".params"}, run_seed);
    init.set_io(io);
    Instance inst{si.name, si.module, si.rate_hz, group_of(si.rate_hz), nullptr, {}, {}};
    try {
      inst.module = spec->factory(init);
    } catch (const ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      throw ConfigError(s.At(si.line) + "instance '" + si.name + "' (" + si.module +
                        "): " + e.what());
    }
    inst.ports = std::move(init.ports());
    inst.params_yaml = init.effective_params_yaml();
    g->instances_.push_back(std::move(inst));
  }

  std::map<std::string, int> inst_index;
  for (size_t i = 0; i < g->instances_.size(); ++i) inst_index[g->instances_[i].name] = i;
  std::map<std::string, int> input_index;
  for (size_t i = 0; i < s.inputs.size(); ++i) input_index[s.inputs[i].name] = i;

  // Position in the tick order: group order first, then call order. Boundary streams are
  // written before any group runs.
  std::vector<int> position(g->instances_.size());
  {
    int pos = 0;
    for (size_t gi = 0; gi < g->groups_.size(); ++gi) {
      for (size_t i = 0; i < g->instances_.size(); ++i) {
        if (g->instances_[i].group == static_cast<int>(gi)) {
          position[i] = pos++;
          g->groups_[gi].members.push_back(g->instances_[i].module.get());
          g->groups_[gi].member_instances.push_back(static_cast<int>(i));
        }
      }
    }
  }

  // LET jobs, in tick order: a LET group is one job of all its members; a LET instance one of
  // its own. job_of[i]: the job instance i belongs to, or -1.
  std::vector<int> job_of(g->instances_.size(), -1);
  for (size_t gi = 0; gi < g->groups_.size(); ++gi) {
    Group& grp = g->groups_[gi];
    const ScheduleGroup& sg = s.groups[gi];
    grp.member_job.assign(grp.members.size(), -1);
    for (size_t k = 0; k < grp.members.size(); ++k) {
      const int i = grp.member_instances[k];
      const ScheduleInstance& si = s.instances[i];
      if (sg.let && si.let) {
        throw ConfigError(s.At(si.line) + "instance '" + si.name + "': execution: let inside the " +
                          std::to_string(sg.rate_hz) + " Hz group, which is one LET job already " +
                          "(line " + std::to_string(sg.line) + ")");
      }
      if (!sg.let && !si.let) continue;
      if (sg.let && k > 0) {
        job_of[i] = grp.member_job[0];
        grp.member_job[k] = -2;
        g->let_jobs_[grp.member_job[0]]->modules.push_back(grp.members[k]);
        continue;
      }
      auto job = std::make_unique<LetJob>();
      job->name = sg.let ? "group " + std::to_string(sg.rate_hz) + " Hz" : si.name;
      job->modules.push_back(grp.members[k]);
      job->group = static_cast<int>(gi);
      job->deadline_ticks = sg.let ? sg.deadline_ticks : si.deadline_ticks;
      job_of[i] = static_cast<int>(g->let_jobs_.size());
      grp.member_job[k] = job_of[i];
      g->let_jobs_.push_back(std::move(job));
    }
  }
  auto same_job = [&](int a, int b) { return a >= 0 && b >= 0 && job_of[a] >= 0 && job_of[a] == job_of[b]; };
  // An edge from a LET job to anything outside it carries the value published at release +
  // deadline (≥ 1 tick later): it imposes no order within a tick and breaks every cycle.
  auto let_edge = [&](int from, int to) { return from >= 0 && job_of[from] >= 0 && !same_job(from, to); };

  auto resolve = [&](const ScheduleEndpoint& e, PortDecl::Dir want, int line,
                     const std::string& what) -> PortRef {
    if (e.instance == kInputInstance) {
      auto it = input_index.find(e.port);
      if (it == input_index.end()) {
        throw ConfigError(s.At(line) + what + ": unknown input stream '" + e.port +
                          "' (declare it under inputs:)");
      }
      if (want == PortDecl::Dir::kInput) {
        throw ConfigError(s.At(line) + what + ": boundary stream 'input." + e.port +
                          "' is a producer and cannot be a connection's 'to'");
      }
      return {-1, it->second};
    }
    auto it = inst_index.find(e.instance);
    if (it == inst_index.end()) {
      throw ConfigError(s.At(line) + what + ": unknown instance '" + e.instance + "'");
    }
    const Instance& inst = g->instances_[it->second];
    for (size_t p = 0; p < inst.ports.size(); ++p) {
      if (inst.ports[p].name != e.port) continue;
      if (inst.ports[p].dir != want) {
        throw ConfigError(s.At(line) + what + ": '" + e.instance + "." + e.port + "' is an " +
                          (want == PortDecl::Dir::kInput ? "output" : "input") +
                          " port; connections run from an output to an input");
      }
      return {it->second, static_cast<int>(p)};
    }
    throw ConfigError(s.At(line) + what + ": module '" + inst.module_type + "' (instance '" +
                      e.instance + "') has no " +
                      (want == PortDecl::Dir::kInput ? "input" : "output") + " port '" + e.port +
                      "' (its " + (want == PortDecl::Dir::kInput ? "inputs" : "outputs") +
                      ": " + PortList(inst, want) + ")");
  };

  // 2. Channels for every output port, in schedule order.
  // A LET member writes a private channel, published to the public one at the job's deadline.
  std::vector<std::vector<Channel*>> out_channel(g->instances_.size());
  std::vector<std::vector<Channel*>> private_channel(g->instances_.size());
  for (size_t i = 0; i < g->instances_.size(); ++i) {
    auto& inst = g->instances_[i];
    out_channel[i].resize(inst.ports.size(), nullptr);
    private_channel[i].resize(inst.ports.size(), nullptr);
    for (size_t p = 0; p < inst.ports.size(); ++p) {
      PortDecl& d = inst.ports[p];
      if (d.dir != PortDecl::Dir::kOutput) continue;
      Channel* ch = g->AddChannel(d.type->make_channel(), inst.name + "." + d.name);
      out_channel[i][p] = ch;
      if (job_of[i] < 0) {
        d.bind(d.port, ch);
        continue;
      }
      Channel* priv = g->AddChannel(d.type->make_channel(), inst.name + "." + d.name + "@let");
      priv->set_on_write(nullptr, nullptr);  // written on a worker: published by the tick thread
      d.bind(d.port, priv);
      private_channel[i][p] = priv;
      LetJob& job = *g->let_jobs_[job_of[i]];
      job.outputs.push_back({priv, ch});
      job.published_seq.push_back(0);
    }
  }

  // 3. Resolve connections: types, producers per input.
  struct Edge {
    PortRef from, to;
    int delay;
    int line;
  };
  std::vector<Edge> edges;
  std::map<std::pair<int, int>, int> producer_line;  // consumer port → connection line
  std::vector<const MessageType*> input_type(s.inputs.size(), nullptr);
  for (const auto& c : s.connections) {
    const std::string what = "connection '" + c.from.instance + "." + c.from.port + " -> " +
                             c.to.instance + "." + c.to.port + "'";
    const PortRef from = resolve(c.from, PortDecl::Dir::kOutput, c.line, what);
    const PortRef to = resolve(c.to, PortDecl::Dir::kInput, c.line, what);
    const PortDecl& to_decl = g->instances_[to.instance].ports[to.port];
    const MessageType* from_type =
        from.instance < 0 ? input_type[from.port]
                          : g->instances_[from.instance].ports[from.port].type;
    if (from.instance < 0) {
      const ScheduleInput& in = s.inputs[from.port];
      if (in.type != to_decl.type->name) {
        throw ConfigError(s.At(c.line) + what + ": type mismatch: input stream '" + in.name +
                          "' is declared " + in.type + " but '" + c.to.instance + "." +
                          c.to.port + "' takes " + std::string(to_decl.type->name));
      }
      input_type[from.port] = to_decl.type;
    } else if (from_type != to_decl.type) {
      throw ConfigError(s.At(c.line) + what + ": type mismatch: '" + c.from.instance + "." +
                        c.from.port + "' produces " + std::string(from_type->name) + " but '" +
                        c.to.instance + "." + c.to.port + "' takes " +
                        std::string(to_decl.type->name));
    }
    const auto key = std::make_pair(to.instance, to.port);
    if (auto it = producer_line.find(key); it != producer_line.end()) {
      throw ConfigError(s.At(c.line) + what + ": input '" + c.to.instance + "." + c.to.port +
                        "' has two producers (the other is connected at line " +
                        std::to_string(it->second) + ")");
    }
    producer_line[key] = c.line;
    edges.push_back({from, to, c.delay, c.line});
  }

  // 4. Every input port needs exactly one producer, unless the schedule leaves it unconnected
  // by name; every boundary stream a consumer.
  std::set<std::pair<int, int>> unconnected;
  for (const ScheduleUnconnected& u : s.unconnected) {
    int inst = -1, port = -1;
    for (size_t i = 0; i < g->instances_.size() && inst < 0; ++i) {
      if (g->instances_[i].name != u.port.instance) continue;
      inst = static_cast<int>(i);
      for (size_t p = 0; p < g->instances_[i].ports.size(); ++p) {
        const auto& d = g->instances_[i].ports[p];
        if (d.name == u.port.port && d.dir == PortDecl::Dir::kInput) port = static_cast<int>(p);
      }
    }
    const std::string name = u.port.instance + "." + u.port.port;
    if (inst < 0 || port < 0) throw ConfigError(s.At(u.line) + "unconnected: '" + name + "' is not an input port of an instance");
    if (producer_line.count({inst, port})) {
      throw ConfigError(s.At(u.line) + "unconnected: '" + name + "' has a producer (line " +
                        std::to_string(producer_line.at({inst, port})) + ")");
    }
    unconnected.insert({inst, port});
  }
  for (size_t i = 0; i < g->instances_.size(); ++i) {
    const auto& inst = g->instances_[i];
    for (size_t p = 0; p < inst.ports.size(); ++p) {
      if (inst.ports[p].dir != PortDecl::Dir::kInput) continue;
      if (unconnected.count({static_cast<int>(i), static_cast<int>(p)})) continue;
      if (!producer_line.count({static_cast<int>(i), static_cast<int>(p)})) {
        throw ConfigError(s.At(s.instances[i].line) + "instance '" + inst.name + "': input '" +
                          inst.ports[p].name + "' (" + std::string(inst.ports[p].type->name) +
                          ") has no producer; connect it under connections:");
      }
    }
  }
  for (size_t k = 0; k < s.inputs.size(); ++k) {
    if (!input_type[k]) {
      throw ConfigError(s.At(s.inputs[k].line) + "input stream '" + s.inputs[k].name +
                        "' is connected to no port");
    }
    Channel* ch = g->AddChannel(input_type[k]->make_channel(), "input." + s.inputs[k].name);
    g->input_names_.push_back(s.inputs[k].name);
    g->input_channels_.push_back(ch->index);
  }

  // 5. Order: a non-delayed edge must run producer before consumer. A backward edge is either
  // part of an undeclared cycle or simply misordered; say which.
  std::vector<std::vector<int>> fwd(g->instances_.size());
  for (const auto& e : edges) {
    if (e.from.instance >= 0 && e.delay == 0 && !let_edge(e.from.instance, e.to.instance)) {
      fwd[e.from.instance].push_back(e.to.instance);
    }
  }
  for (const auto& e : edges) {
    if (e.delay != 0 || e.from.instance < 0 || let_edge(e.from.instance, e.to.instance)) continue;
    const int p = e.from.instance, c = e.to.instance;
    if (position[p] < position[c]) continue;
    // Search c ⇒ p along non-delayed edges for a cycle through this edge.
    std::vector<int> parent(g->instances_.size(), -2);
    std::vector<int> stack{c};
    parent[c] = -1;
    while (!stack.empty() && parent[p] == -2) {
      const int n = stack.back();
      stack.pop_back();
      for (int m : fwd[n]) {
        if (parent[m] == -2) {
          parent[m] = n;
          stack.push_back(m);
        }
      }
    }
    const std::string& pn = g->instances_[p].name;
    const std::string& cn = g->instances_[c].name;
    if (p == c || parent[p] != -2) {
      std::vector<std::string> path;
      for (int n = p; n != -1 && p != c; n = parent[n]) path.push_back(g->instances_[n].name);
      std::reverse(path.begin(), path.end());
      std::string cycle = p == c ? pn : "";
      for (const auto& n : path) cycle += (cycle.empty() ? "" : " -> ") + n;
      cycle += " -> " + (p == c ? pn : path.front());
      throw ConfigError(s.At(e.line) + "undeclared cycle " + cycle +
                        "; declare one of its edges with 'delay: 1'");
    }
    throw ConfigError(s.At(e.line) + "consumer '" + cn + "' runs before producer '" + pn +
                      "' in the tick order (groups in groups: order, then instances: order); "
                      "reorder them or declare the edge with 'delay: 1'");
  }

  // 6. Bind inputs; delayed edges read a latched copy updated at the end of each tick. An input
  // left unconnected reads a channel of its own that nothing writes.
  for (const auto& [inst, port] : unconnected) {
    PortDecl& d = g->instances_[inst].ports[port];
    Channel* c = g->AddChannel(d.type->make_channel(), g->instances_[inst].name + "." + d.name + "@unconnected");
    c->set_on_write(nullptr, nullptr);
    d.bind(d.port, c);
  }
  std::map<const Channel*, Channel*> latch_of;
  std::map<std::pair<int, const Channel*>, Channel*> let_input_of;  // (job, source) → latched copy
  for (const auto& e : edges) {
    if (same_job(e.from.instance, e.to.instance)) {
      if (e.delay != 0) {
        throw ConfigError(s.At(e.line) + "'delay: 1' between two members of the LET job '" +
                          g->let_jobs_[job_of[e.to.instance]]->name +
                          "': within a job members read each other in call order; make the "
                          "producer a LET job of its own or drop the delay");
      }
      PortDecl& d = g->instances_[e.to.instance].ports[e.to.port];
      d.bind(d.port, private_channel[e.from.instance][e.from.port]);
      continue;
    }
    Channel* src = e.from.instance < 0 ? g->channels_[g->input_channels_[e.from.port]].get()
                                       : out_channel[e.from.instance][e.from.port];
    Channel* target = src;
    if (e.delay == 1) {
      auto it = latch_of.find(src);
      if (it == latch_of.end()) {
        Channel* copy = g->AddChannel(src->type().make_channel(),
                                      g->channel_names_[src->index] + "@delay1");
        copy->set_on_write(nullptr, nullptr);  // latching is not a write by a module
        g->latches_.push_back({src, copy});
        it = latch_of.emplace(src, copy).first;
      }
      target = it->second;
    }
    if (const int j = job_of[e.to.instance]; j >= 0) {
      // Latched at release: a worker reads a copy the tick thread does not touch until the
      // job's next release.
      auto it = let_input_of.find({j, target});
      if (it == let_input_of.end()) {
        Channel* copy = g->AddChannel(target->type().make_channel(),
                                      g->channel_names_[target->index] + "@" + g->let_jobs_[j]->name);
        copy->set_on_write(nullptr, nullptr);
        g->let_jobs_[j]->inputs.push_back({target, copy});
        it = let_input_of.emplace(std::make_pair(j, static_cast<const Channel*>(target)), copy).first;
      }
      target = it->second;
    }
    PortDecl& d = g->instances_[e.to.instance].ports[e.to.port];
    d.bind(d.port, target);
  }

  // 7. Output sinks.
  for (const auto& o : s.outputs) {
    const std::string what = "output '" + o.name + "'";
    const PortRef r = resolve(o.from, PortDecl::Dir::kOutput, o.line, what);
    if (r.instance < 0) {
      throw ConfigError(s.At(o.line) + what + ": a sink must read a module output, not an input");
    }
    g->output_names_.push_back(o.name);
    g->output_channels_.push_back(out_channel[r.instance][r.port]->index);
  }

  for (auto& j : g->let_jobs_) j->exec_id = let->Register(&Graph::RunLetJob, j.get());
  g->let_events_.reserve(2 * g->let_jobs_.size());
  g->written_.reserve(g->channels_.size());
  return g;
}

Graph::~Graph() { WaitLetJobs(); }

void Graph::RunLetJob(void* job) {
  LetJob& j = *static_cast<LetJob*>(job);
  for (Module* m : j.modules) m->Step(j.ctx);
}

void Graph::WaitLetJobs() const {
  for (const auto& j : let_jobs_) {
    if (j->exec_id >= 0) let_->Wait(j->exec_id);
  }
}

void Graph::ReleaseJob(LetJob& j, const TickContext& ctx) {
  for (auto& [src, copy] : j.inputs) {
    if (src->seq() != copy->seq()) copy->CopyFrom(*src);
  }
  j.ctx = ctx;
  j.ctx.parts = let_;  // a LET job's module may split its work (runtime/parts.h)
  j.release_tick = ctx.tick;
  j.publish_tick = ctx.tick + j.deadline_ticks;
  j.deferred = false;
  ++let_stats_.releases;
  let_->Release(j.exec_id);
}

void Graph::Publish(LetJob& j, int64_t tick) {
  for (size_t k = 0; k < j.outputs.size(); ++k) {
    Channel* priv = j.outputs[k].first;
    if (priv->seq() == j.published_seq[k]) continue;
    j.published_seq[k] = priv->seq();
    Channel* pub = j.outputs[k].second;
    pub->type().copy(priv->data(), pub->mutable_data());
    pub->MarkWritten(tick);
  }
  j.publish_tick = -1;
}

void Graph::PublishDue(int64_t tick) {
  for (size_t n = 0; n < let_jobs_.size(); ++n) {
    LetJob& j = *let_jobs_[n];
    if (j.publish_tick < 0 || tick < j.publish_tick) continue;
    // Released again this tick: the last release must be published first, whatever the policy.
    const bool releases_now = groups_[j.group].clock.FiresAt(tick);
    // Replay: the log's publish event decides when a job recorded as late is published.
    if (let_lateness_ == LetLateness::kWait && j.deferred && !releases_now) continue;
    if (!let_->Done(j.exec_id)) {
      if (let_lateness_ == LetLateness::kDefer && !releases_now) {
        if (!j.deferred) {
          j.deferred = true;
          let_events_.push_back({static_cast<int32_t>(n), j.release_tick, tick, false});
        }
        continue;
      }
      let_->Wait(j.exec_id);
      if (let_lateness_ == LetLateness::kDefer) ++let_stats_.release_stalls;
      else ++let_stats_.deadline_waits;
    }
    if (tick != j.publish_tick) {
      ++let_stats_.late;
      let_stats_.late_ticks += tick - j.publish_tick;
      let_events_.push_back({static_cast<int32_t>(n), j.release_tick, tick, true});
    }
    Publish(j, tick);
  }
}

bool Graph::ApplyLetEvent(const LetEvent& e) {
  if (e.job < 0 || static_cast<size_t>(e.job) >= let_jobs_.size()) return false;
  LetJob& j = *let_jobs_[e.job];
  if (j.publish_tick < 0 || j.release_tick != e.release_tick) return false;
  if (!e.published) {
    j.deferred = true;
    return true;
  }
  j.deferred = false;
  // Published at e.tick: PublishDue at that tick (the caller applies events before Step).
  return e.tick >= j.publish_tick;
}

void Graph::Step(int64_t tick, GroupProbe* probe) {
  tick_ = tick;
  if (!let_jobs_.empty()) PublishDue(tick);
  for (size_t gi = 0; gi < groups_.size(); ++gi) {
    Group& grp = groups_[gi];
    if (!grp.clock.Advance(tick)) continue;
    const TickContext ctx{tick, TickToNs(tick), grp.clock.last_dt_ns(), grp.clock.rate_hz()};
    const int g = static_cast<int>(gi);
    if (probe) probe->BeginGroup(g);
    GroupProbe* const member_probe = probe && probe->TimesMembers(g) ? probe : nullptr;
    for (size_t k = 0; k < grp.members.size(); ++k) {
      const int job = grp.member_job[k];
      if (job == -2) continue;
      if (member_probe) member_probe->BeginMember(g, static_cast<int>(k));
      if (job == -1) {
        grp.members[k]->Step(ctx);
      } else {
        ReleaseJob(*let_jobs_[job], ctx);
      }
      if (member_probe) member_probe->EndMember(g, static_cast<int>(k));
    }
    if (probe) probe->EndGroup(g);
  }
  for (auto& [src, copy] : latches_) {
    if (src->seq() != copy->seq()) copy->CopyFrom(*src);
  }
}

int Graph::InputIndex(const std::string& name) const {
  for (size_t i = 0; i < input_names_.size(); ++i) {
    if (input_names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

int Graph::ChannelIndex(const std::string& name) const {
  for (size_t i = 0; i < channel_names_.size(); ++i) {
    if (channel_names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

int Graph::OutputIndex(const std::string& name) const {
  for (size_t i = 0; i < output_names_.size(); ++i) {
    if (output_names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

void Graph::WriteInput(int i, const void* value, int64_t tick) {
  Channel& ch = *channels_[input_channels_[i]];
  ch.type().copy(value, ch.mutable_data());
  ch.MarkWritten(tick);
}

uint64_t Graph::TickDigest() const {
  Digester d;
  for (const Channel* ch : written_) {
    d.Add(ch->index);
    d.Add(ch->type().digest(ch->data()));
  }
  return d.Finish();
}

uint64_t Graph::StateDigest() const {
  WaitLetJobs();
  Digester d;
  for (const auto& inst : instances_) d.Add(inst.module->StateDigest());
  return d.Finish();
}

GraphSnapshot Graph::Snapshot(int64_t next_tick) const {
  WaitLetJobs();  // a job in flight has computed its results; they stay pending
  GraphSnapshot s;
  s.next_tick = next_tick;
  for (const auto& j : let_jobs_) {
    s.let_release_ticks.push_back(j->release_tick);
    s.let_publish_ticks.push_back(j->publish_tick);
    s.let_deferred.push_back(j->deferred ? 1 : 0);
    for (int64_t q : j->published_seq) s.let_published_seqs.push_back(q);
  }
  for (const auto& inst : instances_) s.module_states.push_back(inst.module->SaveState());
  for (const auto& ch : channels_) {
    std::string v;
    ch->type().encode(ch->data(), &v);
    s.channel_values.push_back(std::move(v));
    s.channel_seqs.push_back(ch->seq());
    s.channel_last_write_ticks.push_back(ch->last_write_tick());
  }
  return s;
}

bool Graph::Restore(const GraphSnapshot& s, std::string* error) {
  size_t let_outputs = 0;
  for (const auto& j : let_jobs_) let_outputs += j->published_seq.size();
  if (s.module_states.size() != instances_.size() || s.channel_values.size() != channels_.size() ||
      s.let_publish_ticks.size() != let_jobs_.size() || s.let_release_ticks.size() != let_jobs_.size() ||
      s.let_deferred.size() != let_jobs_.size() ||
      s.let_published_seqs.size() != let_outputs) {
    *error = "snapshot does not match this schedule's instances, channels and LET jobs";
    return false;
  }
  WaitLetJobs();
  for (size_t i = 0; i < instances_.size(); ++i) {
    if (!instances_[i].module->LoadState(s.module_states[i])) {
      *error = "instance '" + instances_[i].name + "': state bytes do not decode";
      return false;
    }
  }
  for (size_t i = 0; i < channels_.size(); ++i) {
    if (!channels_[i]->type().decode(s.channel_values[i], channels_[i]->mutable_data())) {
      *error = "channel '" + channel_names_[i] + "': value bytes do not decode";
      return false;
    }
    channels_[i]->RestoreSeq(s.channel_seqs[i], s.channel_last_write_ticks[i]);
  }
  size_t q = 0;
  for (size_t n = 0; n < let_jobs_.size(); ++n) {
    LetJob& j = *let_jobs_[n];
    j.release_tick = s.let_release_ticks[n];
    j.publish_tick = s.let_publish_ticks[n];
    j.deferred = s.let_deferred[n] != 0;
    for (int64_t& p : j.published_seq) p = s.let_published_seqs[q++];
  }
  for (auto& grp : groups_) grp.clock.ResetTo(s.next_tick);
  written_.clear();
  return true;
}

std::string Graph::EffectiveParamsYaml() const {
  std::string out;
  for (const auto& inst : instances_) {
    if (inst.params_yaml.empty()) continue;
    out += inst.name + ":\n";
    std::istringstream is(inst.params_yaml);
    for (std::string line; std::getline(is, line);) out += "  " + line + "\n";
  }
  return out;
}

}  // namespace roost
