#include "modules/hover1d/hover1d_modules.h"

#include <cmath>

#include "modules/hover1d/msgs.h"
#include "modules/hover1d/reflection.h"

namespace roost::hover1d {
namespace {

// ---- world ----------------------------------------------------------------------------------

class PlantModule final : public StatefulModule<PlantState> {
 public:
  explicit PlantModule(ModuleInit& init) : params_(init.Params<PlantParams>()), seed_(init.seed()) {
    init.Declare("thrust", &thrust_);
    init.Declare("accel", &accel_);
    init.Declare("truth", &truth_);
  }
  void Step(const TickContext& ctx) override {
    const AccelReading r = StepPlant(params_, ctx.dt_s(), thrust_.Get().thrust_n, seed_, &state_);
    accel_.Write({ctx.t_ns, r.counts, r.scale_mps2}, ctx);
    truth_.Write({ctx.t_ns, state_.z_m, state_.vz_mps, state_.thrust_n, state_.on_ground}, ctx);
  }

 private:
  PlantParams params_;
  uint64_t seed_;
  Input<ThrustCmd> thrust_;
  Output<AccelSample> accel_;
  Output<Truth> truth_;
};

class AltimeterModule final : public StatefulModule<AltimeterState> {
 public:
  explicit AltimeterModule(ModuleInit& init)
      : params_(init.Params<AltimeterParams>()), seed_(init.seed()) {
    init.Declare("truth", &truth_);
    init.Declare("altimeter", &out_);
  }
  void Step(const TickContext& ctx) override {
    const int32_t mm = SampleAltimeter(params_, ctx.dt_s(), truth_.Get().z_m, seed_, &state_);
    out_.Write({ctx.t_ns, mm}, ctx);
  }

 private:
  AltimeterParams params_;
  uint64_t seed_;
  Input<Truth> truth_;
  Output<AltimeterSample> out_;
};

// ---- stack ----------------------------------------------------------------------------------

struct EstimatorModuleState {
  EstimatorState filter;
  int64_t altimeter_seq = 0;
  int64_t last_altimeter_t_ns = -1;
  static constexpr std::string_view kTypeName = "roost.hover1d.EstimatorModuleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "filter", s.filter);
    v(2, "altimeter_seq", s.altimeter_seq);
    v(3, "last_altimeter_t_ns", s.last_altimeter_t_ns, {.unit = "ns"});
  }
};

class EstimatorModule final : public StatefulModule<EstimatorModuleState> {
 public:
  explicit EstimatorModule(ModuleInit& init) : params_(init.Params<EstimatorParams>()) {
    init.Declare("accel", &accel_);
    init.Declare("altimeter", &altimeter_);
    init.Declare("estimate", &estimate_);
  }
  void Step(const TickContext& ctx) override {
    const AccelSample& a = accel_.Get();
    PropagateEstimator(params_, ctx.dt_s(), a.counts * a.scale_mps2, &state_.filter);
    if (altimeter_.seq() != state_.altimeter_seq) {
      state_.altimeter_seq = altimeter_.seq();
      const AltimeterSample& h = altimeter_.Get();
      if (UpdateAltimeter(params_, h.height_mm * 1e-3, &state_.filter)) {
        state_.last_altimeter_t_ns = h.t_ns;
      }
    }
    const EstimatorState& f = state_.filter;
    estimate_.Write({ctx.t_ns, f.x[0], f.x[1], f.x[2], std::sqrt(f.P[0]), f.initialised,
                     state_.last_altimeter_t_ns, f.rejected},
                    ctx);
  }

 private:
  EstimatorParams params_;
  Input<AccelSample> accel_;
  Input<AltimeterSample> altimeter_;
  Output<HeightEstimate> estimate_;
};

class ControllerModule final : public StatefulModule<ControllerState> {
 public:
  explicit ControllerModule(ModuleInit& init) : params_(init.Params<ControllerParams>()) {
    init.Declare("estimate", &estimate_);
    init.Declare("setpoint", &setpoint_);
    init.Declare("thrust", &thrust_);
  }
  void Step(const TickContext& ctx) override {
    const Setpoint& sp = setpoint_.Get();
    const HeightEstimate& e = estimate_.Get();
    double thrust = 0.0;
    if (sp.motors_on && e.initialised) {
      // The 20 Hz reference is extrapolated along its velocity, so the 200 Hz loop sees a
      // ramp, not a staircase.
      const double age_s = static_cast<double>(ctx.t_ns - sp.t_ns) * 1e-9;
      thrust = ControlThrust(params_, ctx.dt_s(), sp.z_m + sp.vz_mps * age_s, sp.vz_mps, e.z_m,
                             e.vz_mps, &state_);
    } else {
      state_.integral_mps2 = 0.0;
    }
    thrust_.Write({ctx.t_ns, thrust}, ctx);
  }

 private:
  ControllerParams params_;
  Input<HeightEstimate> estimate_;
  Input<Setpoint> setpoint_;
  Output<ThrustCmd> thrust_;
};

struct SupervisorParams {
  double altimeter_timeout_s = 0.5;
  static constexpr std::string_view kTypeName = "roost.hover1d.SupervisorParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "altimeter_timeout_s", s.altimeter_timeout_s, {.unit = "s", .min = 0.05, .max = 60});
  }
};

struct SupervisorState {
  bool failsafe = false;
  static constexpr std::string_view kTypeName = "roost.hover1d.SupervisorState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "failsafe", s.failsafe);
  }
};

class SupervisorModule final : public StatefulModule<SupervisorState> {
 public:
  explicit SupervisorModule(ModuleInit& init) : params_(init.Params<SupervisorParams>()) {
    init.Declare("estimate", &estimate_);
    init.Declare("setpoint", &setpoint_);
    init.Declare("health", &health_);
  }
  void Step(const TickContext& ctx) override {
    const HeightEstimate& e = estimate_.Get();
    const double age_s = e.last_altimeter_t_ns < 0
                             ? static_cast<double>(ctx.t_ns) * 1e-9
                             : static_cast<double>(ctx.t_ns - e.last_altimeter_t_ns) * 1e-9;
    // Latched until the vehicle is back on the ground with motors off.
    if (setpoint_.Get().motors_on && age_s > params_.altimeter_timeout_s) state_.failsafe = true;
    if (!setpoint_.Get().motors_on && age_s <= params_.altimeter_timeout_s) state_.failsafe = false;
    health_.Write({ctx.t_ns, state_.failsafe, age_s}, ctx);
  }

 private:
  SupervisorParams params_;
  Input<HeightEstimate> estimate_;
  Input<Setpoint> setpoint_;
  Output<Health> health_;
};

class SequencerModule final : public StatefulModule<SequencerState> {
 public:
  explicit SequencerModule(ModuleInit& init) : params_(init.Params<SequencerParams>()) {
    init.Declare("estimate", &estimate_);
    init.Declare("health", &health_);
    init.Declare("setpoint", &setpoint_);
  }
  void Step(const TickContext& ctx) override {
    const HeightEstimate& e = estimate_.Get();
    if (e.initialised) {
      StepSequencer(params_, ctx.dt_s(), e.z_m, e.vz_mps, health_.Get().failsafe, &state_);
    }
    setpoint_.Write({ctx.t_ns, state_.z_ref_m, state_.vz_ref_mps, state_.motors_on,
                     static_cast<int32_t>(state_.phase), state_.sortie},
                    ctx);
  }

 private:
  SequencerParams params_;
  Input<HeightEstimate> estimate_;
  Input<Health> health_;
  Output<Setpoint> setpoint_;
};

}  // namespace

void RegisterModules(ModuleRegistry* r) {
  r->Add({"hover1d.plant", "world: vertical rigid body, motor lag, ground, accelerometer",
          &Make<PlantModule>});
  r->Add({"hover1d.altimeter", "world: baro-class altimeter (white + Gauss-Markov drift)",
          &Make<AltimeterModule>});
  r->Add({"hover1d.estimator", "stack: Kalman filter over height, velocity, accel bias",
          &Make<EstimatorModule>});
  r->Add({"hover1d.controller", "stack: PID altitude controller with anti-windup",
          &Make<ControllerModule>});
  r->Add({"hover1d.supervisor", "stack: altimeter timeout failsafe", &Make<SupervisorModule>});
  r->Add({"hover1d.sequencer", "stack: sortie sequencer (ground, climb, hover, descend)",
          &Make<SequencerModule>});
}

}  // namespace roost::hover1d
