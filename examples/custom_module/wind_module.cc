// example.wind: the wind estimator (core/wind_estimator.h) as a Roost module, and the plugin's
// entry point. 20 Hz; input `nav` (roost.estimator.NavState), output `wind` (WindEstimate).
#include "core/wind_estimator.h"
#include "modules/estimator/msgs.h"
#include "runtime/module.h"
#include "runtime/plugin.h"

namespace roost_example::wind {

// The plugin's own message type: reflected like Roost's, so it is logged, digested and replayed.
struct WindEstimate {
  int64_t t_ns = 0;
  bool valid = false;  // enough level-flight samples since start
  Eigen::Vector2d w_W_mps = Eigen::Vector2d::Zero();
  double speed_mps = 0.0;
  double samples = 0.0;
  static constexpr std::string_view kTypeName = "roost_example.wind.WindEstimate";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "valid", s.valid);
    v(3, "w_W_mps", s.w_W_mps,
      {.unit = "m/s", .doc = "horizontal wind, site ENU (blowing towards)"});
    v(4, "speed_mps", s.speed_mps, {.unit = "m/s"});
    v(5, "samples", s.samples, {.doc = "level-flight samples used"});
  }
};

struct WindStateReflected {
  WindState s;
  static constexpr std::string_view kTypeName = "roost_example.wind.WindState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "w_W_mps", s.s.w_W_mps, {.unit = "m/s"});
    v(2, "samples", s.s.samples);
    v(3, "last_t_ns", s.s.last_t_ns, {.unit = "ns"});
  }
};

struct WindModuleParams {
  WindParams p;
  double valid_after_samples = 100;  // 5 s of level flight at 20 Hz
  static constexpr std::string_view kTypeName = "roost_example.wind.WindModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "drag_per_s", s.p.drag_per_s,
      {.unit = "1/s",
       .min = 0.01,
       .max = 5,
       .doc = "horizontal drag acceleration per m/s of airspeed (fit it from a flight in known "
              "wind)"});
    v(2, "tau_s", s.p.tau_s,
      {.unit = "s", .min = 0.1, .max = 120, .doc = "low-pass time constant"});
    v(3, "min_cos_tilt", s.p.min_cos_tilt,
      {.min = 0.1, .max = 0.999, .doc = "samples tilted further (cos below this) are not used"});
    v(4, "min_height_m", s.p.min_height_m,
      {.unit = "m",
       .min = 0,
       .max = 100,
       .doc = "samples below this estimated height are not used"});
    v(5, "valid_after_samples", s.valid_after_samples, {.min = 1, .max = 100000});
  }
  std::string Validate() const { return CheckWindParams(p); }
};

class WindModule final : public roost::StatefulModule<WindStateReflected> {
 public:
  explicit WindModule(roost::ModuleInit& init) : p_(init.Params<WindModuleParams>()) {
    init.Declare("nav", &nav_);
    init.Declare("wind", &wind_);
  }
  void Step(const roost::TickContext& ctx) override {
    const roost::estimator::NavState& n = nav_.Get();
    WindInput in;
    in.t_ns = ctx.t_ns;
    in.nav_ok = n.status == 2;  // ok (degraded estimates would teach it the estimator's error)
    in.p_WB_m = n.p_WB_m;
    in.v_W_mps = n.v_W_mps;
    in.accel_W_mps2 = n.accel_W_mps2;
    in.q_WB = n.q_WB;
    StepWind(p_.p, in, &state_.s);
    WindEstimate& w = wind_.Mutable();
    w.t_ns = ctx.t_ns;
    w.samples = state_.s.samples;
    w.valid = state_.s.samples >= p_.valid_after_samples;
    w.w_W_mps = state_.s.w_W_mps;
    w.speed_mps = state_.s.w_W_mps.norm();
    wind_.Commit(ctx);
  }

 private:
  WindModuleParams p_;
  roost::Input<roost::estimator::NavState> nav_;
  roost::Output<WindEstimate> wind_;
};

void RegisterModules(roost::ModuleRegistry* r) {
  r->Add({"example.wind",
          "plugin example: wind estimate from the navigation state's unexplained force (20 Hz)",
          &roost::Make<WindModule>});
}

}  // namespace roost_example::wind

ROOST_PLUGIN("wind", "1.0.0", &roost_example::wind::RegisterModules)
