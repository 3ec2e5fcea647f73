#include "modules/link/onboard_module.h"

#include <deque>
#include <list>
#include <memory>

#include "modules/autonomy/core/master.h"
#include "modules/autonomy/msgs.h"
#include "modules/io/msgs.h"
#include "modules/link/session.h"
#include "modules/link/stores.h"
#include "runtime/io_facility.h"
#include "runtime/wall_clock.h"

namespace roost::link {
namespace {

struct OnboardParams {
  std::string path;       // "" = no store (captures are not kept, nothing is downlinked)
  std::string key_file;   // "" = no link
  int32_t port = 0;       // base station on 127.0.0.1; 0 = no link
  int32_t vehicle_id = 100;
  double downlink_period_s = 30.0;
  int32_t timeout_ms = 2000;
  int32_t session_deadline_ms = 10000;
  static constexpr std::string_view kTypeName = "roost.link.OnboardParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "path", s.path, {.doc = "onboard payload store (SQLite); empty: none"});
    v(2, "key_file", s.key_file, {.doc = "pre-shared key file, mode 0600; empty: no link"});
    v(3, "port", s.port, {.min = 0, .max = 65535, .doc = "base station TCP port on 127.0.0.1; 0: no link"});
    v(4, "vehicle_id", s.vehicle_id, {.min = 2, .max = 1e9, .doc = "this vehicle's sender id (the base is 1)"});
    v(5, "downlink_period_s", s.downlink_period_s, {.unit = "s", .min = 1, .max = 86400,
                                                    .doc = "while landed, one downlink session this often"});
    v(6, "timeout_ms", s.timeout_ms, {.unit = "ms", .min = 100, .max = 60000,
                                      .doc = "silence that ends a downlink session"});
    v(7, "session_deadline_ms", s.session_deadline_ms, {.unit = "ms", .min = 100, .max = 600000,
                                                        .doc = "longest downlink session, however the peer trickles"});
  }
};

bool Landed(int32_t master_state) {
  using autonomy::MasterState;  // the stack's status sink carries it as its integer
  switch (static_cast<MasterState>(master_state)) {
    case MasterState::kCharging:
    case MasterState::kPaused:
    case MasterState::kAlert:
    case MasterState::kDone: return true;
    default: return false;
  }
}

// Store operations and downlink sessions run on the runtime's I/O facility: the tick posts them
// and takes their results up at the ticks the facility defines, so a stalled disk or a hostile
// base never holds the world's step (and with it the stack) in a real-time run.
class OnboardModule final : public Module {
 public:
  explicit OnboardModule(ModuleInit& init) : p_(init.Params<OnboardParams>()), io_(init.io()) {
    if (!p_.path.empty()) {
      store_ = std::make_shared<VehicleStore>(p_.path);
      queued_ = store_->ForwardedCommand();  // commands passed on before a restart are not passed again
    }
    if (store_ && !p_.key_file.empty() && p_.port > 0) {
      key_ = LoadKeyFile(p_.key_file);
      link_ = true;
    }
    init.Declare("trigger", &trigger_);
    init.Declare("image", &image_);
    init.Declare("status", &status_);
    init.Declare("scenario_command", &scenario_);
    init.Declare("command", &command_);
    init.Declare("driver_status", &driver_);
  }
  void Step(const TickContext& ctx) override {
    TakeUp(ctx);
    const int64_t step_ticks = ctx.rate_hz > 0 ? 1000 / ctx.rate_hz : 1;
    if (store_ && image_.seq() != image_seq_) {
      image_seq_ = image_.seq();
      const io::ThermalImage& img = image_.Get();
      const io::PayloadTrigger& t = trigger_.Get();
      auto r = std::make_shared<io::PayloadRecord>();
      r->vehicle_id = static_cast<uint32_t>(p_.vehicle_id);
      r->t_ns = img.t_ns;
      r->capture_id = img.capture_id;
      if (t.capture_id == img.capture_id) {
        r->sortie = t.sortie;
        r->waypoint = t.waypoint;
        r->p_WB_m = t.p_WB_m;
        r->q_WB = t.q_WB;
      }
      r->width = img.width;
      r->height = img.height;
      r->pixels = img.pixels;
      // A capture the store cannot take (disk full, a broken file) is lost: counted and named.
      Post(ctx, step_ticks, Op::kAdd, [store = store_, r](Result* out) { store->Add(std::move(*r)); (void)out; });
    }
    // The scenario's commands pass through under this driver's own counter.
    if (scenario_.seq() != scenario_seq_) {
      scenario_seq_ = scenario_.seq();
      if (scenario_.Get().counter != 0) Emit(scenario_.Get(), ctx);
    }
    if (link_ && !session_in_flight_ && status_.ever_written() && Landed(status_.Get().state) &&
        ctx.t_ns - last_downlink_ns_ >= static_cast<int64_t>(p_.downlink_period_s * 1e9)) {
      last_downlink_ns_ = ctx.t_ns;
      session_in_flight_ = true;
      // Taken up when the session's deadline has passed (plus one step for the store's reply).
      const int64_t deadline = static_cast<int64_t>(p_.session_deadline_ms) + step_ticks;
      Post(ctx, deadline, Op::kSession,
           [store = store_, key = key_, id = static_cast<uint32_t>(p_.vehicle_id), port = p_.port,
            timeout = p_.timeout_ms, session_deadline = p_.session_deadline_ms, after = queued_](Result* out) {
             out->counters = RunDownlink(store.get(), key, id, port, 8, timeout, session_deadline, &WallClockNs);
             out->commands = store->Commands(after);
           });
    }
    // One command per tick (the input carries one value per tick); the scenario's first.
    if (!emitted_this_tick_ && !queue_.empty()) {
      const Command cmd = std::move(queue_.front());
      queue_.pop_front();
      // Not remembered if the store fails: after a restart the command may pass again, which the
      // pilots and master tolerate (a mission end twice, a plan validated twice).
      Post(ctx, step_ticks, Op::kForwarded, [store = store_, id = cmd.id](Result*) { store->SetForwardedCommand(id); });
      io::Command out;
      out.kind = static_cast<int32_t>(cmd.type == FrameType::kMissionEnd ? io::CommandKind::kEndMission
                                                                         : io::CommandKind::kNewMission);
      out.authenticated = true;
      out.payload = cmd.payload;
      Emit(out, ctx);
    }
    emitted_this_tick_ = false;
  }

 private:
  enum class Op { kAdd, kSession, kForwarded };
  struct Result {
    bool ok = true;
    std::string error;
    LinkCounters counters;
    std::vector<Command> commands;
  };
  struct Pending {
    IoFacility::Ticket ticket;
    Op op;
    std::shared_ptr<Result> result;
  };
  // Posts a store operation; a failure is caught on the I/O thread and counted in the driver's
  // status when it is taken up, never thrown out of the tick.
  template <class F>
  void Post(const TickContext& ctx, int64_t deadline_ticks, Op op, F&& f) {
    auto result = std::make_shared<Result>();
    IoFacility::Ticket t = io_.Post(ctx.tick, deadline_ticks, [result, f = std::forward<F>(f)]() mutable {
      try {
        f(result.get());
      } catch (const std::exception& e) {
        result->ok = false;
        result->error = e.what();
      }
    });
    pending_.push_back({t, op, std::move(result)});
  }
  void TakeUp(const TickContext& ctx) {
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (!io_.Ready(&it->ticket, ctx.tick)) {
        ++it;
        continue;
      }
      const Result& r = *it->result;
      io::DriverStatus& st = driver_.Mutable();
      ++st.operations;
      st.t_ns = ctx.t_ns;
      if (!r.ok) {
        ++st.errors;
        st.last_error = r.error;
        if (it->op == Op::kAdd) ++st.lost;
      }
      if (it->op == Op::kAdd && r.ok) ++stored_;
      if (it->op == Op::kSession) {
        session_in_flight_ = false;
        ++sessions_;
        if (!r.ok || !r.counters.error.empty()) ++failed_sessions_;
        for (const Command& cmd : r.commands) {
          if (cmd.id <= queued_) continue;
          queued_ = cmd.id;
          queue_.push_back(cmd);
        }
      }
      driver_.Commit(ctx);
      it = pending_.erase(it);
    }
  }
  void Emit(io::Command c, const TickContext& ctx) {
    c.t_ns = ctx.t_ns;
    c.counter = ++counter_;
    command_.Write(c, ctx);
    emitted_this_tick_ = true;
  }
  OnboardParams p_;
  IoFacility& io_;
  std::shared_ptr<VehicleStore> store_;
  Key key_{};
  bool link_ = false;
  bool session_in_flight_ = false;
  int64_t image_seq_ = 0, scenario_seq_ = 0, last_downlink_ns_ = INT64_MIN / 2;
  uint64_t queued_ = 0, counter_ = 0;  // the newest command taken from the store, and ours
  std::deque<Command> queue_;
  std::list<Pending> pending_;
  bool emitted_this_tick_ = false;
  int64_t stored_ = 0, sessions_ = 0, failed_sessions_ = 0;
  Input<io::PayloadTrigger> trigger_;
  Input<io::ThermalImage> image_;
  Input<autonomy::AutonomyStatus> status_;
  Input<io::Command> scenario_;
  Output<io::Command> command_;
  Output<io::DriverStatus> driver_;
};

}  // namespace

void RegisterModules(ModuleRegistry* r) {
  r->Add({"link.onboard",
          "world/driver: the onboard payload store (SQLite) and the downlink to the base station while landed; "
          "the base's commands into the input boundary",
          &Make<OnboardModule>});
}

}  // namespace roost::link
