#include "modules/sim/sim_modules.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "modules/autonomy/msgs.h"
#include "modules/io/msgs.h"
#include "modules/math/core/rotation.h"
#include "modules/sim/core/camera.h"
#include "modules/sim/faults.h"
#include "modules/sim/msgs.h"
#include "modules/sim/reflection.h"
#include "runtime/config_error.h"
#include "runtime/parts.h"

namespace roost::sim {
namespace {

// ---- sim.vehicle ----------------------------------------------------------------------------

struct VehicleModuleParams {
  VehicleParams vehicle;
  Eigen::Vector3d initial_p_W_m{0, 0, 0};  // z 0: resting on its legs
  double initial_yaw_rad = 0.0;
  Eigen::Vector3d initial_omega_B_radps{0, 0, 0};
  Eigen::Vector3d initial_v_W_mps{0, 0, 0};
  Eigen::Vector3d wind_mean_W_mps{0, 0, 0};
  double gust_sigma_mps = 0.0;  // Gauss–Markov gusts per axis, steady-state σ
  double gust_tau_s = 2.0;
  double crash_impact_mps = 1.5;   // touch-down faster than this is a crash
  double crash_tilt_rad = 0.8;     // ground contact at more tilt than this is a tip-over
  double crash_body_height_m = 0.04;  // the centre of mass this close to the ground: the body hit it
  static constexpr std::string_view kTypeName = "roost.sim.VehicleModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "vehicle", s.vehicle);
    v(2, "initial_p_W_m", s.initial_p_W_m, {.unit = "m", .min = -1e4, .max = 1e4,
                                            .doc = "CoM start, site ENU; z 0 rests on the legs"});
    v(3, "initial_yaw_rad", s.initial_yaw_rad, {.unit = "rad", .min = -7, .max = 7});
    v(4, "wind_mean_W_mps", s.wind_mean_W_mps, {.unit = "m/s", .min = -30, .max = 30});
    v(5, "gust_sigma_mps", s.gust_sigma_mps, {.unit = "m/s", .min = 0, .max = 20});
    v(6, "gust_tau_s", s.gust_tau_s, {.unit = "s", .min = 0.05, .max = 600});
    v(7, "crash_impact_mps", s.crash_impact_mps, {.unit = "m/s", .min = 0.1, .max = 20});
    v(8, "crash_tilt_rad", s.crash_tilt_rad, {.unit = "rad", .min = 0.1, .max = 1.6});
    v(10, "crash_body_height_m", s.crash_body_height_m, {.unit = "m", .min = -1, .max = 0.1,
        .doc = "centre of mass below this height: the body hit the ground (resting on the legs: 0.12 m)"});
    v(9, "initial_omega_B_radps", s.initial_omega_B_radps, {.unit = "rad/s", .min = -50, .max = 50});
    v(11, "initial_v_W_mps", s.initial_v_W_mps, {.unit = "m/s", .min = -50, .max = 50});
  }
};

struct VehicleModuleState {
  VehicleState vehicle;
  Eigen::Vector3d gust_W_mps = Eigen::Vector3d::Zero();
  bool initialised = false;
  RngState rng;
  bool crashed = false;
  double crash_impact_mps = 0.0, crash_tilt_rad = 0.0;
  static constexpr std::string_view kTypeName = "roost.sim.VehicleModuleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "vehicle", s.vehicle);
    v(2, "gust_W_mps", s.gust_W_mps, {.unit = "m/s"});
    v(3, "initialised", s.initialised);
    v(4, "rng", s.rng);
    v(5, "crashed", s.crashed);
    v(6, "crash_impact_mps", s.crash_impact_mps, {.unit = "m/s"});
    v(7, "crash_tilt_rad", s.crash_tilt_rad, {.unit = "rad"});
  }
};

class VehicleModule final : public StatefulModule<VehicleModuleState> {
 public:
  explicit VehicleModule(ModuleInit& init)
      : p_(init.Params<VehicleModuleParams>()), seed_(init.seed()) {
    init.Declare("motors", &motors_);
    init.Declare("faults", &faults_);
    init.Declare("truth", &truth_);
    init.Declare("rotors", &rotors_);
  }
  void Step(const TickContext& ctx) override {
    Rng rng = ResumeRng(seed_, state_.initialised, state_.rng);
    if (!state_.initialised) {
      // Resting on the legs: the springs already carry the weight, so nothing bounces at t = 0.
      const VehicleParams& v = p_.vehicle;
      state_.vehicle.body.p_WB_m = p_.initial_p_W_m;
      state_.vehicle.body.p_WB_m.z() +=
          v.leg_height_m - v.mass_kg * v.gravity_mps2 / (4 * v.ground_stiffness_npm);
      state_.vehicle.body.q_WB = dmath::QuatYaw(p_.initial_yaw_rad);
      state_.vehicle.body.omega_B_radps = p_.initial_omega_B_radps;
      state_.vehicle.body.v_W_mps = p_.initial_v_W_mps;
      state_.initialised = true;
    }
    const double dt = ctx.dt_s();
    const double phi = dmath::Exp(-dt / p_.gust_tau_s);
    const double sd = p_.gust_sigma_mps * std::sqrt(1.0 - phi * phi);
    const double gx = rng.Normal(sd), gy = rng.Normal(sd), gz = rng.Normal(sd * 0.3);
    state_.gust_W_mps = phi * state_.gust_W_mps + Eigen::Vector3d(gx, gy, gz);
    state_.rng = rng.state();

    VehicleInputs in;
    for (int i = 0; i < 4; ++i) {
      in.rotor_cmd_radps[i] = motors_.Get().throttle[i] / 65535.0 * p_.vehicle.rotor_max_radps;
    }
    in.wind_W_mps = p_.wind_mean_W_mps + state_.gust_W_mps + faults_.Get().wind_gust_mps;
    in.rotor_efficiency = faults_.Get().motor_efficiency;
    const bool was_touching = std::any_of(state_.vehicle.leg_contact.begin(),
                                          state_.vehicle.leg_contact.end(), [](bool c) { return c; });
    const double vz_before = state_.vehicle.body.v_W_mps.z();
    StepVehicle(p_.vehicle, dt, in, &state_.vehicle);

    const VehicleState& s = state_.vehicle;
    // Crash: the legs hit the ground too fast, or the vehicle touches it too tilted, or the body
    // itself reaches the ground (upside down the legs never touch: a lost rotor's flip and fall
    // went unseen as a crash in a campaign).
    const bool touching = std::any_of(s.leg_contact.begin(), s.leg_contact.end(), [](bool c) { return c; });
    const double tilt = dmath::Acos(std::clamp((s.body.q_WB * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
    const bool body_down = s.body.p_WB_m.z() < p_.crash_body_height_m;
    if (!state_.crashed && (body_down || (touching && ((!was_touching && -vz_before > p_.crash_impact_mps) ||
                                                       tilt > p_.crash_tilt_rad)))) {
      state_.crashed = true;
      state_.crash_impact_mps = -vz_before;
      state_.crash_tilt_rad = tilt;
    }
    Truth& t = truth_.Mutable();
    t.t_ns = ctx.t_ns;
    t.p_WB_m = s.body.p_WB_m;
    t.v_W_mps = s.body.v_W_mps;
    t.q_WB = s.body.q_WB;
    t.omega_B_radps = s.body.omega_B_radps;
    t.specific_force_B_mps2 = s.specific_force_B_mps2;
    t.rotor_radps = s.rotor_radps;
    t.leg_contact = s.leg_contact;
    t.wind_W_mps = in.wind_W_mps;
    t.shaft_power_w = 0.0;
    for (double w : s.rotor_radps) t.shaft_power_w += p_.vehicle.k_moment * p_.vehicle.k_thrust * w * w * w;
    t.leg_half_span_m = p_.vehicle.leg_half_span_m;
    t.crashed = state_.crashed;
    t.crash_impact_mps = state_.crash_impact_mps;
    t.crash_tilt_rad = state_.crash_tilt_rad;
    truth_.Commit(ctx);
    if (ctx.tick % 5 == 0) {  // ESC telemetry at 200 Hz
      io::MotorFeedback f;
      f.t_ns = ctx.t_ns;
      for (int i = 0; i < 4; ++i) {
        f.rpm[i] = static_cast<int32_t>(std::nearbyint(s.rotor_radps[i] * 60.0 / (2 * M_PI)));
      }
      rotors_.Write(f, ctx);
    }
  }

 private:
  VehicleModuleParams p_;
  uint64_t seed_;
  Input<io::MotorCommand> motors_;
  Input<FaultState> faults_;
  Output<Truth> truth_;
  Output<io::MotorFeedback> rotors_;
};

// ---- sensors ---------------------------------------------------------------------------------

class ImuModule final : public StatefulModule<ImuState> {
 public:
  explicit ImuModule(ModuleInit& init) : p_(init.Params<ImuParams>()), seed_(init.seed()) {
    init.Declare("truth", &truth_);
    init.Declare("faults", &faults_);
    init.Declare("imu", &imu_);
  }
  void Step(const TickContext& ctx) override {
    const Truth& t = truth_.Get();
    const FaultState& f = faults_.Get();
    if (ctx.dt_s() != k_.dt_s) k_ = ImuConstantsFor(p_, ctx.dt_s());  // once at a fixed rate
    const ImuCounts c = SampleImu(p_, k_, t.specific_force_B_mps2 + f.imu_spike_mps2, t.omega_B_radps, seed_, &state_);
    io::ImuSample& o = imu_.Mutable();
    o.t_ns = ctx.t_ns;
    o.accel_counts = c.accel;
    o.gyro_counts = c.gyro;
    // An invalid sample as a broken driver would deliver it: the scale is not a number.
    o.accel_scale = f.imu_nan ? std::numeric_limits<double>::quiet_NaN() : c.accel_scale;
    o.gyro_scale = f.imu_nan ? std::numeric_limits<double>::quiet_NaN() : c.gyro_scale;
    o.temperature_cdeg = 2500;
    imu_.Commit(ctx);
  }

 private:
  ImuConstants k_;  // derived from p_ at the last interval (a function of both, not state)
  ImuParams p_;
  uint64_t seed_;
  Input<Truth> truth_;
  Input<FaultState> faults_;
  Output<io::ImuSample> imu_;
};

class BaroModule final : public StatefulModule<BaroState> {
 public:
  explicit BaroModule(ModuleInit& init) : p_(init.Params<BaroParams>()), seed_(init.seed()) {
    init.Declare("truth", &truth_);
    init.Declare("baro", &baro_);
  }
  void Step(const TickContext& ctx) override {
    const Truth& t = truth_.Get();
    const double port_z_m = t.p_WB_m.z() + (t.q_WB * p_.port_B_m).z();
    const int32_t counts = SampleBaro(p_, ctx.dt_s(), port_z_m, seed_, &state_);
    baro_.Write({ctx.t_ns, counts, p_.scale_pa, 2500}, ctx);
  }

 private:
  BaroParams p_;
  uint64_t seed_;
  Input<Truth> truth_;
  Output<io::BaroSample> baro_;
};

class MagModule final : public StatefulModule<MagState> {
 public:
  explicit MagModule(ModuleInit& init) : p_(init.Params<MagParams>()), seed_(init.seed()) {
    init.Declare("truth", &truth_);
    init.Declare("faults", &faults_);
    init.Declare("mag", &mag_);
  }
  void Step(const TickContext& ctx) override {
    const Truth& t = truth_.Get();
    MagParams p = p_;
    p.field_W_t += faults_.Get().mag_disturbance_t;
    mag_.Write({ctx.t_ns, SampleMag(p, t.q_WB, t.p_WB_m, seed_, &state_), p_.scale_t}, ctx);
  }

 private:
  MagParams p_;
  uint64_t seed_;
  Input<Truth> truth_;
  Input<FaultState> faults_;
  Output<io::MagSample> mag_;
};

struct GpsModuleParams {
  GpsParams gps;
  int32_t period_ticks = 50;  // 20 Hz
  static constexpr std::string_view kTypeName = "roost.sim.GpsModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "gps", s.gps);
    v(2, "period_ticks", s.period_ticks, {.unit = "tick", .min = 20, .max = 1000});
  }
};

// Runs at 1 kHz so the configured latency is honoured to the millisecond; measures every
// period_ticks and delivers each fix when it falls due.
class GpsModule final : public StatefulModule<GpsState> {
 public:
  explicit GpsModule(ModuleInit& init) : p_(init.Params<GpsModuleParams>()), seed_(init.seed()) {
    init.Declare("truth", &truth_);
    init.Declare("faults", &faults_);
    init.Declare("gps", &gps_);
  }
  void Step(const TickContext& ctx) override {
    if (ctx.tick % p_.period_ticks == 0) {
      const Truth& t = truth_.Get();
      const FaultState& f = faults_.Get();
      GpsParams g = p_.gps;
      g.white_sigma_h_m *= f.gps_sigma_scale;
      g.white_sigma_v_m *= f.gps_sigma_scale;
      // The antenna sits on a lever arm: it sees the rotation as extra velocity (ω × r).
      const Eigen::Vector3d p_ant_W = t.p_WB_m + t.q_WB * g.antenna_B_m;
      const Eigen::Vector3d v_ant_W = t.v_W_mps + t.q_WB * t.omega_B_radps.cross(g.antenna_B_m);
      MeasureGps(g, p_.period_ticks * 1e-3, ctx.t_ns, p_ant_W + f.gps_offset_m, v_ant_W,
                 f.gps_outage, seed_, &state_);
    }
    GpsFixOut f;
    while (DeliverGps(p_.gps, ctx.t_ns, &state_, &f)) {
      io::GpsFix& o = gps_.Mutable();
      o.t_ns = ctx.t_ns;
      o.fix_t_ns = f.fix_t_ns;
      o.lat_e7 = f.lat_e7;
      o.lon_e7 = f.lon_e7;
      o.alt_mm = f.alt_mm;
      o.vel_ned_mm_s = f.vel_ned_mm_s;
      o.h_acc_mm = f.h_acc_mm;
      o.v_acc_mm = f.v_acc_mm;
      o.s_acc_mm_s = f.s_acc_mm_s;
      o.fix_type = f.fix_type;
      o.satellites = f.satellites;
      gps_.Commit(ctx);
    }
  }

 private:
  GpsModuleParams p_;
  uint64_t seed_;
  Input<Truth> truth_;
  Input<FaultState> faults_;
  Output<io::GpsFix> gps_;
};

// ---- sim.power: battery, charger, pad contact -----------------------------------------------

struct PowerModuleParams {
  BatteryParams battery;
  ChargerParams charger;
  Eigen::Vector2d pad_center_W_m{0, 0};
  double pad_yaw_rad = 0.0;
  double pad_size_m = 0.9;
  double propulsion_efficiency = 0.7;  // electrical to shaft power
  double avionics_w = 15.0;
  double rotors_stopped_radps = 20.0;  // below this the pad may charge
  static constexpr std::string_view kTypeName = "roost.sim.PowerModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "battery", s.battery);
    v(2, "charger", s.charger);
    v(3, "pad_center_W_m", s.pad_center_W_m, {.unit = "m", .min = -1e4, .max = 1e4});
    v(4, "pad_size_m", s.pad_size_m, {.unit = "m", .min = 0.1, .max = 10});
    v(5, "propulsion_efficiency", s.propulsion_efficiency, {.min = 0.1, .max = 1});
    v(6, "avionics_w", s.avionics_w, {.unit = "W", .min = 0, .max = 500});
    v(7, "rotors_stopped_radps", s.rotors_stopped_radps, {.unit = "rad/s", .min = 0, .max = 200});
    v(8, "pad_yaw_rad", s.pad_yaw_rad, {.unit = "rad", .min = -7, .max = 7});
  }
};

struct PowerModuleState {
  BatteryState battery;
  ChargerState charger;
  bool initialised = false;
  static constexpr std::string_view kTypeName = "roost.sim.PowerModuleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "battery", s.battery);
    v(2, "charger", s.charger);
    v(3, "initialised", s.initialised);
  }
};

class PowerModule final : public StatefulModule<PowerModuleState> {
 public:
  explicit PowerModule(ModuleInit& init) : p_(init.Params<PowerModuleParams>()) {
    init.Declare("truth", &truth_);
    init.Declare("faults", &faults_);
    init.Declare("power", &power_);
    init.Declare("charger", &charger_);
    init.Declare("power_truth", &power_truth_);
  }
  void Step(const TickContext& ctx) override {
    if (!state_.initialised) {
      InitBattery(p_.battery, &state_.battery);
      state_.initialised = true;
    }
    const Truth& t = truth_.Get();
    // Load: the rotors' shaft power (drag torque k_M k_T ω² times ω, from the vehicle's own
    // constants) through the propulsion efficiency, plus the avionics.
    const double shaft_w = t.shaft_power_w;
    double rotor_sum = 0.0;
    for (double w : t.rotor_radps) rotor_sum += w;
    const bool legs_down = std::all_of(t.leg_contact.begin(), t.leg_contact.end(), [](bool c) { return c; });
    // Vehicle position in the pad's axes (the pad square is aligned with its heading).
    const Eigen::Vector2d d =
        dmath::Rot2(-p_.pad_yaw_rad) * (t.p_WB_m.head<2>() - p_.pad_center_W_m);
    const double half = p_.pad_size_m / 2 - t.leg_half_span_m;  // every leg on the pad
    const bool on_pad = legs_down && std::abs(d.x()) <= half && std::abs(d.y()) <= half &&
                        rotor_sum < 4 * p_.rotors_stopped_radps;
    const FaultState& f = faults_.Get();
    BatteryParams bp = p_.battery;
    bp.r0_ohm += f.battery_extra_r_ohm;
    if (f.cell_failure) bp.cells = std::max(1, bp.cells - 1);
    double v = 0.0;
    if (on_pad) {
      v = StepCharger(p_.charger, bp, ctx.dt_s(), true, f.charger_no_current, &state_.charger,
                      &state_.battery);
    } else {
      state_.charger.phase = ChargerPhase::kIdle;
      state_.charger.current_a = 0.0;
      const double v_now = std::max(state_.battery.voltage_v, 1.0);
      const double i = (shaft_w / p_.propulsion_efficiency + p_.avionics_w) / v_now;
      v = StepBattery(bp, ctx.dt_s(), i, &state_.battery);
    }
    if (ctx.tick % 50 == 0) {  // 20 Hz: power monitor, charger telemetry, truth
      power_.Write({ctx.t_ns, static_cast<int32_t>(std::nearbyint(v * 1e3)),
                    static_cast<int32_t>(std::nearbyint(state_.battery.current_a * 1e3))},
                   ctx);
      charger_.Write({ctx.t_ns, static_cast<int32_t>(state_.charger.phase), on_pad,
                      static_cast<int32_t>(std::nearbyint(v * 1e3)),
                      static_cast<int32_t>(std::nearbyint(state_.charger.current_a * 1e3))},
                     ctx);
      power_truth_.Write({ctx.t_ns, state_.battery.soc, v, state_.battery.current_a,
                          CapacityAh(p_.battery, state_.battery),
                          static_cast<int32_t>(state_.charger.phase), on_pad},
                         ctx);
    }
  }

 private:
  PowerModuleParams p_;
  Input<Truth> truth_;
  Input<FaultState> faults_;
  Output<io::PowerSample> power_;
  Output<io::ChargerStatus> charger_;
  Output<PowerTruth> power_truth_;
};

// ---- sim.camera: the downward camera -----------------------------------------------------------

struct CameraModuleParams {
  double noise_dn = 2.0;          // pixel noise σ
  double exposure_ns = 2'000'000; // nominal
  double gain_walk_sigma = 0.02;  // frame-to-frame exposure/gain variation (Gauss–Markov)
  double gain_tau_s = 5.0;
  double pad_x_m = 0.0, pad_y_m = 0.0, pad_yaw_rad = 0.0;  // landing point in the site frame
  // Motion blur: sub-exposures along the motion, one per blur_px_per_sample of the image's
  // largest displacement over the exposure, at most blur_samples (1: no blur).
  int32_t blur_samples = 16;
  double blur_px_per_sample = 0.5;
  bool stamp_errors = true;  // false: frames stamped at their exposure (time_offset, jitter ignored)
  // The lens's point spread (optics and sensor MTF), a Gaussian of this σ; 0: a perfect lens.
  // An M12 lens at f/2 on 6 µm pixels resolves MTF50 at 0.25-0.35 cycles/px: σ 0.55-0.75 px.
  double lens_psf_sigma_px = 0.7;
  // This airframe's camera against the nominal (CAD, data sheet) one the stack is given; all
  // zero: the nominal camera exactly. Drawn by the airframe (modules/sim/airframe.h).
  double focal_error = 0.0;                             // fx, fy = nominal × (1 + this)
  Eigen::Vector2d principal_offset_px{0, 0};            // cx, cy shift
  Eigen::Vector4d distortion_error{0, 0, 0, 0};         // added to k1, k2, p1, p2
  Eigen::Vector3d mount_rpy_rad{0, 0, 0};               // camera rotation error, in the body, z-y-x
  Eigen::Vector3d mount_offset_m{0, 0, 0};              // camera position error, in the body
  double time_offset_ns = 0.0;  // a frame stamped at t shows the scene at t − this (USB latency)
  double time_jitter_ns = 0.0;  // per-frame σ around it
  // The printed pad: each tag moved and turned by these σ, all scaled by one print error, drawn
  // from tag_draw_seed (0: the layout exactly).
  uint64_t tag_draw_seed = 0;
  double tag_position_sigma_m = 0.0;
  double tag_yaw_sigma_rad = 0.0;
  double tag_scale_sigma = 0.0;
  static constexpr std::string_view kTypeName = "roost.sim.CameraModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "noise_dn", s.noise_dn, {.unit = "DN", .min = 0, .max = 50});
    v(2, "exposure_ns", s.exposure_ns, {.unit = "ns", .min = 1e4, .max = 1e8});
    v(3, "gain_walk_sigma", s.gain_walk_sigma, {.min = 0, .max = 0.5});
    v(4, "gain_tau_s", s.gain_tau_s, {.unit = "s", .min = 0.1, .max = 1000});
    v(5, "pad_x_m", s.pad_x_m, {.unit = "m", .min = -1e4, .max = 1e4});
    v(6, "pad_y_m", s.pad_y_m, {.unit = "m", .min = -1e4, .max = 1e4});
    v(7, "pad_yaw_rad", s.pad_yaw_rad, {.unit = "rad", .min = -7, .max = 7});
    v(8, "blur_samples", s.blur_samples, {.min = 1, .max = 32,
                                          .doc = "most sub-exposures of the motion blur (each costs a render); 1: none"});
    v(20, "blur_px_per_sample", s.blur_px_per_sample, {.unit = "px", .min = 0.05, .max = 10,
                                                       .doc = "one sub-exposure per this much image motion"});
    v(21, "stamp_errors", s.stamp_errors, {.doc = "false: time_offset_ns and time_jitter_ns are not applied"});
    v(22, "lens_psf_sigma_px", s.lens_psf_sigma_px, {.unit = "px", .min = 0, .max = 5,
                                                     .doc = "the lens's blur, Gaussian σ; 0: a perfect lens"});
    v(9, "focal_error", s.focal_error, {.min = -0.2, .max = 0.2, .doc = "focal length error, fraction"});
    v(10, "principal_offset_px", s.principal_offset_px, {.unit = "px", .min = -100, .max = 100});
    v(11, "mount_rpy_rad", s.mount_rpy_rad, {.unit = "rad", .min = -0.3, .max = 0.3,
                                             .doc = "camera rotation error in the body, z-y-x"});
    v(12, "mount_offset_m", s.mount_offset_m, {.unit = "m", .min = -0.1, .max = 0.1});
    v(13, "time_offset_ns", s.time_offset_ns, {.unit = "ns", .min = -1e8, .max = 1e8,
                                               .doc = "exposure this long before the frame's stamp"});
    v(14, "time_jitter_ns", s.time_jitter_ns, {.unit = "ns", .min = 0, .max = 1e8});
    v(15, "tag_draw_seed", s.tag_draw_seed, {.doc = "0: the pad's layout exactly"});
    v(16, "tag_position_sigma_m", s.tag_position_sigma_m, {.unit = "m", .min = 0, .max = 0.05});
    v(17, "tag_yaw_sigma_rad", s.tag_yaw_sigma_rad, {.unit = "rad", .min = 0, .max = 0.2});
    v(18, "tag_scale_sigma", s.tag_scale_sigma, {.min = 0, .max = 0.05});
    v(19, "distortion_error", s.distortion_error, {.min = -0.1, .max = 0.1,
                                                   .doc = "this lens against the data sheet: added to k1, k2, p1, p2"});
  }
};

// The airframe's true camera: the nominal one with this camera's errors.
CameraModel TrueCamera(const CameraModuleParams& p) {
  CameraModel m;
  m.fx *= 1.0 + p.focal_error;
  m.fy *= 1.0 + p.focal_error;
  m.cx += p.principal_offset_px.x();
  m.cy += p.principal_offset_px.y();
  m.k1 += p.distortion_error(0);
  m.k2 += p.distortion_error(1);
  m.p1 += p.distortion_error(2);
  m.p2 += p.distortion_error(3);
  m.R_BC = RotationZYX(p.mount_rpy_rad) * m.R_BC;
  m.p_BC_m += p.mount_offset_m;
  return m;
}

// The smallest window the sensor reads out (MT9V034: a few rows and columns; kept at the size
// below which a tag bundle cannot be tracked anyway).
constexpr int32_t kMinWindowPx = 32;

struct CameraModuleState {
  double gain_offset = 0.0;
  int64_t frames = 0;
  bool initialised = false;
  RngState rng;
  static constexpr std::string_view kTypeName = "roost.sim.CameraModuleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "gain_offset", s.gain_offset);
    v(2, "frames", s.frames);
    v(3, "initialised", s.initialised);
    v(4, "rng", s.rng);
  }
};

PadScene SceneOf(const CameraModuleParams& p) {
  PadScene s;
  s.pad_origin_W_m = {p.pad_x_m, p.pad_y_m};
  s.pad_yaw_rad = p.pad_yaw_rad;
  if (p.tag_draw_seed != 0) {
    // A pad as printed and glued: one scale for the print, each tag placed by hand.
    Rng r(p.tag_draw_seed);
    const double scale = 1.0 + r.Normal(p.tag_scale_sigma);
    for (TagPlacement& t : s.tags) {
      t.size_m *= scale;
      t.x_m = t.x_m * scale + r.Normal(p.tag_position_sigma_m);
      t.y_m = t.y_m * scale + r.Normal(p.tag_position_sigma_m);
      t.yaw_rad += r.Normal(p.tag_yaw_sigma_rad);
    }
  }
  return s;
}

// Renders at its group rate (20 Hz) while the stack asks for frames; otherwise emits nothing.
// Reads out the window the stack last asked for (CameraWindow), the full frame by default.
class CameraModule final : public StatefulModule<CameraModuleState> {
 public:
  explicit CameraModule(ModuleInit& init)
      : p_(init.Params<CameraModuleParams>()), seed_(init.seed()),
        renderer_(TrueCamera(p_), SceneOf(p_), init.seed()) {
    if (p_.lens_psf_sigma_px > 0.0) {
      // A Gaussian to 3σ in integer taps summing to kPsfOne (the centre takes the rounding).
      const int32_t r = static_cast<int32_t>(std::ceil(3.0 * p_.lens_psf_sigma_px));
      std::vector<double> g(static_cast<size_t>(2 * r + 1));
      double sum = 0;
      for (int32_t k = -r; k <= r; ++k) {
        sum += g[static_cast<size_t>(k + r)] = dmath::Exp(-0.5 * k * k / (p_.lens_psf_sigma_px * p_.lens_psf_sigma_px));
      }
      psf_taps_.resize(g.size());
      int64_t total = 0;
      for (size_t i = 0; i < g.size(); ++i) total += psf_taps_[i] = static_cast<uint32_t>(std::llround(g[i] / sum * kPsfOne));
      psf_taps_[static_cast<size_t>(r)] += static_cast<uint32_t>(static_cast<int64_t>(kPsfOne) - total);
    }
    init.Declare("truth", &truth_);
    init.Declare("faults", &faults_);
    init.Declare("control", &control_);
    init.Declare("window", &window_);
    init.Declare("frame", &frame_);
  }
  void Step(const TickContext& ctx) override {
    Rng rng = ResumeRng(seed_, state_.initialised, state_.rng);
    state_.initialised = true;
    const double phi = dmath::Exp(-ctx.dt_s() / p_.gain_tau_s);
    state_.gain_offset = phi * state_.gain_offset + rng.Normal(p_.gain_walk_sigma * std::sqrt(1 - phi * phi));
    state_.rng = rng.state();
    if (!control_.Get().stream) return;
    Truth t = truth_.Get();
    if (p_.stamp_errors && (p_.time_offset_ns != 0.0 || p_.time_jitter_ns > 0.0)) {
      // The exposure was this long before the stamp: the scene of then, from the motion now
      // (constant velocity and body rate over a few milliseconds).
      Rng jitter(MixSeed(seed_ ^ 0x7a11e4ULL, static_cast<uint64_t>(state_.frames)));
      const double back_s = (p_.time_offset_ns + jitter.Normal(p_.time_jitter_ns)) * 1e-9;
      t.p_WB_m -= t.v_W_mps * back_s;
      const Eigen::Vector3d w = -t.omega_B_radps * back_s;
      if (w.norm() > 0) t.q_WB = t.q_WB * dmath::QuatRotationVector(w);
    }
    const CameraModel& m = renderer_.model();
    const Eigen::Matrix3d R_WB = t.q_WB.toRotationMatrix();
    io::CameraFrame& f = frame_.Mutable();
    const size_t full_px = static_cast<size_t>(m.width) * m.height;
    if (f.pixels.bytes.capacity() < full_px) f.pixels.bytes.reserve(full_px);  // once: windows fit
    if ((p_.blur_samples > 1 || !psf_taps_.empty()) && sub_.size() < full_px) {
      // Apart from the frame: a frame restored from a snapshot has its capacity already.
      sub_.assign(full_px, 0);
      acc_.assign(full_px, 0);
      rows_.assign(full_px, 0);
      col_.assign(static_cast<size_t>(m.width) * kMaxParts, 0);  // one row per part
    }
    const io::CameraWindow& req = window_.Get();
    const PixelWindow win = ClampWindow(m, {static_cast<int32_t>(std::min<uint32_t>(req.x0, m.width)),
                                            static_cast<int32_t>(std::min<uint32_t>(req.y0, m.height)),
                                            static_cast<int32_t>(std::min<uint32_t>(req.width, m.width)),
                                            static_cast<int32_t>(std::min<uint32_t>(req.height, m.height))},
                                        kMinWindowPx);
    const size_t npx = static_cast<size_t>(win.w) * win.h;
    f.x0 = static_cast<uint32_t>(win.x0);
    f.y0 = static_cast<uint32_t>(win.y0);
    f.width = static_cast<uint32_t>(win.w);
    f.height = static_cast<uint32_t>(win.h);
    f.pixels.bytes.resize(npx);
    const uint64_t frame = static_cast<uint64_t>(state_.frames++);
    uint8_t* px = reinterpret_cast<uint8_t*>(f.pixels.bytes.data());
    const double gain = 1.0 + state_.gain_offset;
    const double exposure_s = p_.exposure_ns * gain * 1e-9;
    const int32_t samples = BlurSamples(m, t, R_WB, exposure_s);
    const int32_t r = static_cast<int32_t>(psf_taps_.size() / 2);  // 0: a perfect lens
    Work& w = work_;
    w.win = win;
    w.px = px;
    w.gain = gain;
    w.frame = frame;
    w.occlusion = faults_.Get().tag_occlusion;
    w.samples = samples;
    w.r = r;
    if (samples <= 1 && r == 0) {
      w.p_WC_m[0] = t.p_WB_m + R_WB * m.p_BC_m;
      w.R_WC[0] = R_WB * m.R_BC;
      RunParts(ctx.parts, PartsFor(win.h), &CameraModule::RenderPart, this);
    } else {
      // The exposure over the window grown by the lens's blur radius: sub-exposures spread over
      // the exposure time along the current velocity and body rate, summed; then the lens's
      // point spread; then the sensor's noise, once, as the full frame's at each pixel (a
      // window's pixels stay the full frame's crop).
      w.e = {std::max(win.x0 - r, 0), std::max(win.y0 - r, 0),
             std::min(win.x0 + win.w + r, m.width) - std::max(win.x0 - r, 0),
             std::min(win.y0 + win.h + r, m.height) - std::max(win.y0 - r, 0)};
      for (int32_t k = 0; k < samples; ++k) {
        const double dt = samples > 1 ? exposure_s * ((k + 0.5) / samples - 0.5) : 0.0;
        const Eigen::Vector3d wv = t.omega_B_radps * dt;
        const Eigen::Matrix3d R = R_WB * (wv.norm() > 0 ? dmath::QuatRotationVector(wv).toRotationMatrix()
                                                        : Eigen::Matrix3d::Identity());
        w.p_WC_m[static_cast<size_t>(k)] = t.p_WB_m + t.v_W_mps * dt + R * m.p_BC_m;
        w.R_WC[static_cast<size_t>(k)] = R * m.R_BC;
      }
      // Stripes of rows: the grown window's (render, sum, the lens's row pass), then, since the
      // column pass reads rows of its neighbours, the window's (column pass, noise).
      RunParts(ctx.parts, PartsFor(w.e.h), &CameraModule::ExposePart, this);
      RunParts(ctx.parts, PartsFor(win.h), &CameraModule::FinishPart, this);
    }
    f.t_ns = ctx.t_ns;
    f.exposure_ns = static_cast<int64_t>(p_.exposure_ns * (1.0 + state_.gain_offset));
    frame_.Commit(ctx);
  }

  static constexpr int32_t kMaxSamples = 32;  // blur_samples' schema maximum
  // A frame's work, split into stripes of rows (runtime/parts.h): each part writes only its
  // own rows, and every pixel is computed as in one piece, so the frame is the same bits on
  // any number of threads.
  struct Work {
    PixelWindow win, e;  // the window read out; grown by the lens's radius
    uint8_t* px = nullptr;
    double gain = 1.0, occlusion = 0.0;
    uint64_t frame = 0;
    int32_t samples = 1, r = 0;
    std::array<Eigen::Vector3d, kMaxSamples> p_WC_m;  // per sub-exposure
    std::array<Eigen::Matrix3d, kMaxSamples> R_WC;
  };
  static constexpr int kMaxParts = 8;
  static int PartsFor(int32_t rows) { return std::clamp(rows / 32, 1, kMaxParts); }
  static std::pair<int32_t, int32_t> Stripe(int32_t rows, int part, int parts) {
    return {static_cast<int32_t>(static_cast<int64_t>(rows) * part / parts),
            static_cast<int32_t>(static_cast<int64_t>(rows) * (part + 1) / parts)};
  }

  // No blur at all: the renderer's own noise, straight into the frame.
  static void RenderPart(void* self, int part) {
    auto* c = static_cast<CameraModule*>(self);
    const Work& w = c->work_;
    const auto [ya, yb] = Stripe(w.win.h, part, PartsFor(w.win.h));
    if (yb <= ya) return;
    c->renderer_.Render(w.p_WC_m[0], w.R_WC[0], c->p_.noise_dn, w.gain, w.frame,
                        {w.win.x0, w.win.y0 + ya, w.win.w, yb - ya}, w.px + static_cast<size_t>(ya) * w.win.w,
                        w.occlusion);
  }

  // Rows [ya, yb) of the grown window: every sub-exposure rendered and summed, then the lens's
  // row pass over the window's columns (in integers: exact, so the sums' order is free; the
  // sensor's edge repeats its pixel; tap-major loops over whole rows, which vectorise).
  static void ExposePart(void* self, int part) {
    auto* c = static_cast<CameraModule*>(self);
    const Work& w = c->work_;
    const PixelWindow& e = w.e;
    const auto [ya, yb] = Stripe(e.h, part, PartsFor(e.h));
    if (yb <= ya) return;
    const size_t first = static_cast<size_t>(ya) * e.w, n = static_cast<size_t>(yb - ya) * e.w;
    uint32_t* acc = c->acc_.data() + first;
    uint8_t* sub = c->sub_.data() + first;
    std::fill(acc, acc + n, 0u);
    for (int32_t k = 0; k < w.samples; ++k) {
      c->renderer_.Render(w.p_WC_m[static_cast<size_t>(k)], w.R_WC[static_cast<size_t>(k)], 0.0, w.gain, w.frame,
                          {e.x0, e.y0 + ya, e.w, yb - ya}, sub, w.occlusion);
      for (size_t i = 0; i < n; ++i) acc[i] += sub[i];
    }
    const int32_t r = w.r;
    if (r == 0) return;
    const uint32_t* taps = c->psf_taps_.data();
    const int32_t ox = w.win.x0 - e.x0;
    const int32_t xa = ox, xb = ox + w.win.w;  // the columns the window needs
    const int32_t xs = std::clamp(r, xa, xb), xe = std::clamp(e.w - r, xs, xb);  // no clamp inside
    for (int32_t y = ya; y < yb; ++y) {
      const uint32_t* row = c->acc_.data() + static_cast<size_t>(y) * e.w;
      uint32_t* out = c->rows_.data() + static_cast<size_t>(y) * e.w;
      auto clamped = [&](int32_t x) {
        uint32_t sum = 0;
        for (int32_t k = -r; k <= r; ++k) sum += taps[k + r] * row[std::clamp(x + k, 0, e.w - 1)];
        out[x] = sum;
      };
      for (int32_t x = xa; x < xs; ++x) clamped(x);
      std::fill(out + xs, out + xe, 0u);
      for (int32_t k = -r; k <= r; ++k) {
        const uint32_t tap = taps[k + r];
        const uint32_t* src = row + k;
        for (int32_t x = xs; x < xe; ++x) out[x] += tap * src[x];
      }
      for (int32_t x = xe; x < xb; ++x) clamped(x);
    }
  }

  // Rows [ya, yb) of the window: the lens's column pass, the exposure's mean, the noise.
  static void FinishPart(void* self, int part) {
    auto* c = static_cast<CameraModule*>(self);
    const Work& w = c->work_;
    const PixelWindow& e = w.e;
    const PixelWindow& win = w.win;
    const auto [ya, yb] = Stripe(win.h, part, PartsFor(win.h));
    const CameraModel& m = c->renderer_.model();
    const GroundRenderer::NoiseStream noise = c->renderer_.NoiseOf(w.frame);
    const double noise_scale = c->p_.noise_dn / 32.0;
    const int32_t ox = win.x0 - e.x0, oy = win.y0 - e.y0;  // the window inside e
    const int32_t r = w.r;
    double norm = 1.0 / w.samples;
    if (r > 0) norm /= static_cast<double>(kPsfOne) * kPsfOne;
    uint64_t* col = c->col_.data() + static_cast<size_t>(part) * m.width;
    for (int32_t y = ya; y < yb; ++y) {
      if (r > 0) {
        std::fill(col, col + win.w, uint64_t{0});
        for (int32_t k = -r; k <= r; ++k) {
          const uint64_t tap = c->psf_taps_[static_cast<size_t>(k + r)];
          const uint32_t* src = c->rows_.data() + static_cast<size_t>(std::clamp(oy + y + k, 0, e.h - 1)) * e.w + ox;
          for (int32_t x = 0; x < win.w; ++x) col[x] += tap * src[x];
        }
      } else {
        const uint32_t* src = c->acc_.data() + static_cast<size_t>(oy + y) * e.w + ox;
        for (int32_t x = 0; x < win.w; ++x) col[x] = src[x];
      }
      const size_t full_row = static_cast<size_t>(win.y0 + y) * m.width + win.x0;
      uint8_t* dst = w.px + static_cast<size_t>(y) * win.w;
      for (int32_t x = 0; x < win.w; ++x) {
        // Through int64 (the sums are below 2^40): the same double, without the unsigned
        // conversion's branch.
        const double value = static_cast<double>(static_cast<int64_t>(col[x])) * norm + noise_scale * noise.At(full_row + x);
        dst[x] = static_cast<uint8_t>(std::clamp(value + 0.5, 0.0, 255.0));
      }
    }
  }

  // How many sub-exposures the motion needs: a bound on the largest image displacement over
  // the exposure (flat ground below; translation at the centre plus the zoom and the roll
  // about the optical axis at the corners, rotation about the other axes at the centre).
  int32_t BlurSamples(const CameraModel& m, const Truth& t, const Eigen::Matrix3d& R_WB, double exposure_s) const {
    if (p_.blur_samples <= 1) return 1;
    const Eigen::Matrix3d R_WC = R_WB * m.R_BC;
    const double h_m = std::max((t.p_WB_m + R_WB * m.p_BC_m).z(), 0.05);
    const Eigen::Vector3d v_C = R_WC.transpose() * t.v_W_mps;
    const Eigen::Vector3d w_C = m.R_BC.transpose() * t.omega_B_radps;
    const double f_px = std::max(m.fx, m.fy);
    const double r_px = 0.5 * std::sqrt(static_cast<double>(m.width) * m.width + static_cast<double>(m.height) * m.height);
    const double speed_pxps = f_px * v_C.head<2>().norm() / h_m + r_px * std::abs(v_C.z()) / h_m +
                              f_px * w_C.head<2>().norm() + r_px * std::abs(w_C.z());
    const double n = std::ceil(speed_pxps * exposure_s / p_.blur_px_per_sample);
    return static_cast<int32_t>(std::clamp(n, 1.0, static_cast<double>(std::min(p_.blur_samples, kMaxSamples))));
  }

 private:
  CameraModuleParams p_;
  uint64_t seed_;
  GroundRenderer renderer_;
  std::vector<uint8_t> sub_;   // blur scratch, sized once
  std::vector<uint32_t> acc_;
  std::vector<uint32_t> rows_;  // the lens blur's row pass
  std::vector<uint64_t> col_;   // its column pass, one window row per part
  Work work_;                   // this frame's, for its parts
  static constexpr uint32_t kPsfOne = 4096;  // the taps' sum
  std::vector<uint32_t> psf_taps_;  // the lens's point spread, 2r + 1 taps; empty: none
  Input<Truth> truth_;
  Input<FaultState> faults_;
  Input<io::CameraControl> control_;
  Input<io::CameraWindow> window_;
  Output<io::CameraFrame> frame_;
};

// ---- sim.payload_camera: the thermal payload -----------------------------------------------

struct PayloadCameraParams {
  int32_t width = 160, height = 120;      // Lepton-class core
  double hfov_rad = 0.995;                // 57 degrees
  double start_time_of_day_s = 10 * 3600; // mission clock at t = 0 (local solar time)
  double air_mean_k = 288.15;             // diurnal mean air temperature
  double air_amplitude_k = 6.0;           // diurnal half swing, peak at 15:00
  double surface_contrast_k = 8.0;        // dark surfaces run this much warmer in full sun
  double netd_k = 0.05;                   // noise-equivalent temperature difference
  static constexpr std::string_view kTypeName = "roost.sim.PayloadCameraParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "width", s.width, {.unit = "px", .min = 8, .max = 1024});
    v(2, "height", s.height, {.unit = "px", .min = 8, .max = 1024});
    v(3, "hfov_rad", s.hfov_rad, {.unit = "rad", .min = 0.1, .max = 2.5});
    v(4, "start_time_of_day_s", s.start_time_of_day_s, {.unit = "s", .min = 0, .max = 86400});
    v(5, "air_mean_k", s.air_mean_k, {.unit = "K", .min = 200, .max = 330});
    v(6, "air_amplitude_k", s.air_amplitude_k, {.unit = "K", .min = 0, .max = 30});
    v(7, "surface_contrast_k", s.surface_contrast_k, {.unit = "K", .min = 0, .max = 50});
    v(8, "netd_k", s.netd_k, {.unit = "K", .min = 0, .max = 5});
  }
};

struct PayloadCameraState {
  uint32_t last_capture = 0;
  int64_t images = 0;
  int64_t last_trigger_seq = 0;  // a trigger is a write (an edge), not a new id
  static constexpr std::string_view kTypeName = "roost.sim.PayloadCameraState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "last_capture", s.last_capture);
    v(2, "images", s.images);
    v(3, "last_trigger_seq", s.last_trigger_seq);
  }
};

CameraModel ThermalModel(const PayloadCameraParams& p) {
  CameraModel m;
  m.width = p.width;
  m.height = p.height;
  m.fx = m.fy = p.width / 2.0 / dmath::Tan(p.hfov_rad / 2);
  m.cx = (p.width - 1) / 2.0;
  m.cy = (p.height - 1) / 2.0;
  m.k1 = m.k2 = m.p1 = m.p2 = 0.0;
  return m;
}

// Surface temperature = diurnal air temperature + a solar term proportional to how dark the
// surface is (the ground texture's albedo), rendered through the same ray renderer as the
// downward camera, then NETD noise; one image per new capture request.
class PayloadCameraModule final : public StatefulModule<PayloadCameraState> {
 public:
  explicit PayloadCameraModule(ModuleInit& init)
      : p_(init.Params<PayloadCameraParams>()),
        renderer_(ThermalModel(p_), PadScene{}, init.seed()),
        albedo_(static_cast<size_t>(p_.width) * p_.height),
        seed_(init.seed()) {
    init.Declare("truth", &truth_);
    init.Declare("trigger", &trigger_);
    init.Declare("image", &image_);
  }
  void Step(const TickContext& ctx) override {
    // Edge-triggered, as a camera's trigger line is: a stack restarted by a kill numbers its
    // captures from 1 again, and an id the camera saw before the restart is still a new capture.
    const io::PayloadTrigger& trig = trigger_.Get();
    if (trigger_.seq() == state_.last_trigger_seq) return;
    state_.last_trigger_seq = trigger_.seq();
    if (trig.capture_id == 0) return;  // none requested
    state_.last_capture = trig.capture_id;
    const Truth& t = truth_.Get();
    const CameraModel& m = renderer_.model();
    const Eigen::Matrix3d R_WB = t.q_WB.toRotationMatrix();
    renderer_.Render(t.p_WB_m + R_WB * m.p_BC_m, R_WB * m.R_BC, 0.0, 1.0, 0, albedo_.data());
    const double hour = std::fmod(p_.start_time_of_day_s + ctx.t_ns * 1e-9, 86400.0) / 3600.0;
    const double air = p_.air_mean_k + p_.air_amplitude_k * dmath::Sin(2 * M_PI * (hour - 9.0) / 24.0);
    const double sun = std::max(0.0, dmath::Sin(2 * M_PI * (hour - 6.0) / 24.0));  // 06:00-18:00
    io::ThermalImage& img = image_.Mutable();
    if (img.pixels.bytes.size() != albedo_.size() * 2) {  // once
      img.width = static_cast<uint32_t>(m.width);
      img.height = static_cast<uint32_t>(m.height);
      img.pixels.bytes.assign(albedo_.size() * 2, '\0');
    }
    Rng rng(MixSeed(seed_, static_cast<uint64_t>(state_.images++)));
    for (size_t i = 0; i < albedo_.size(); ++i) {
      const double darkness = 1.0 - albedo_[i] / 255.0;
      const double k = air + p_.surface_contrast_k * sun * (darkness - 0.5) * 2.0 + rng.Normal(p_.netd_k);
      const uint16_t ck = static_cast<uint16_t>(std::clamp(std::nearbyint(k * 100.0), 0.0, 65535.0));
      img.pixels.bytes[2 * i] = static_cast<char>(ck & 0xff);
      img.pixels.bytes[2 * i + 1] = static_cast<char>(ck >> 8);
    }
    img.t_ns = ctx.t_ns;
    img.capture_id = trig.capture_id;
    image_.Commit(ctx);
  }

 private:
  PayloadCameraParams p_;
  GroundRenderer renderer_;
  std::vector<uint8_t> albedo_;
  uint64_t seed_;
  Input<Truth> truth_;
  Input<io::PayloadTrigger> trigger_;
  Output<io::ThermalImage> image_;
};

// ---- sim.faults: the scenario file's fault schedule ----------------------------------------

struct FaultsModuleParams {
  std::string scenario;  // path of the scenario file; "" for none
  Eigen::Vector3d pad_W_m = Eigen::Vector3d::Zero();
  PhaseParams phases;
  static constexpr std::string_view kTypeName = "roost.sim.FaultsModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "scenario", s.scenario, {.doc = "scenario file (YAML); empty: no faults"});
    v(2, "pad_W_m", s.pad_W_m, {.unit = "m", .doc = "landing point, site ENU (for the sortie phases)"});
    v(3, "approach_radius_m", s.phases.approach_radius_m, {.unit = "m", .min = 0.1, .max = 100});
    v(4, "descent_below_m", s.phases.descent_below_m, {.unit = "m", .min = 0.1, .max = 100});
  }
};

struct FaultsModuleState {
  FaultTriggers trig;
  static constexpr std::string_view kTypeName = "roost.sim.FaultsModuleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "phase_t_ns", s.trig.phase_t_ns, {.unit = "ns"});
    v(2, "fired_mask", s.trig.fired_mask);
    v(3, "phase", s.trig.phase);
    v(4, "sortie", s.trig.sortie);
  }
};

class FaultsModule final : public StatefulModule<FaultsModuleState> {
 public:
  explicit FaultsModule(ModuleInit& init) : p_(init.Params<FaultsModuleParams>()) {
    if (!p_.scenario.empty()) scenario_ = LoadScenario(p_.scenario);  // errors name file and key
    init.Declare("status", &status_);
    init.Declare("truth", &truth_);
    init.Declare("faults", &faults_);
    init.Declare("command", &command_);
  }
  void Step(const TickContext& ctx) override {
    const Truth& tr = truth_.Get();
    const Eigen::Vector3d d = tr.p_WB_m - p_.pad_W_m;
    const SortiePhase phase = ClassifyPhase(status_.Get().state, d.head<2>().norm(), d.z(), p_.phases);
    UpdateTriggers(scenario_, ctx.t_ns, phase, status_.Get().sortie, &state_.trig);
    EvaluateFaults(scenario_, ctx.t_ns, &state_.trig, &faults_.Mutable());
    faults_.Commit(ctx);
    // A scheduled operator command goes out on the tick that reaches its time (counter = index + 1).
    const int64_t prev_ns = ctx.t_ns - ctx.dt_ns;
    for (size_t i = 0; i < scenario_.commands.size(); ++i) {
      const ScheduledCommand& c = scenario_.commands[i];
      if (c.at_ns <= ctx.t_ns && (c.at_ns > prev_ns || (ctx.tick == 0 && c.at_ns <= ctx.t_ns))) {
        // The operator's console is trusted in the simulator; the base-station link (issue 10)
        // authenticates its own.
        command_.Write({ctx.t_ns, i + 1, c.command, true, ""}, ctx);
      }
    }
  }

 private:
  FaultsModuleParams p_;
  Scenario scenario_;
  Input<autonomy::AutonomyStatus> status_;
  Input<Truth> truth_;
  Output<FaultState> faults_;
  Output<io::Command> command_;
};

}  // namespace

CameraModel TrueCameraOf(const Schedule& world, const std::string& where) {
  for (const ScheduleInstance& inst : world.instances) {
    if (inst.module != "sim.camera") continue;
    const YAML::Node p = inst.params ? inst.params : YAML::Node(YAML::NodeType::Map);
    return TrueCamera(LoadParams<CameraModuleParams>(p, ParamContext{where, inst.name}));
  }
  throw ConfigError(where + ": the world has no sim.camera instance");
}

void RegisterModules(ModuleRegistry* r) {
  r->Add({"sim.faults", "world: scheduled faults from a scenario file", &Make<FaultsModule>});
  r->Add({"sim.vehicle", "world: 6-DoF multirotor, rotors, drag, wind and gusts, leg contact",
          &Make<VehicleModule>});
  r->Add({"sim.imu", "world: 6-axis IMU, counts + scale", &Make<ImuModule>});
  r->Add({"sim.baro", "world: barometer, ISA pressure with noise and drift", &Make<BaroModule>});
  r->Add({"sim.mag", "world: magnetometer with hard/soft iron and pad disturbance", &Make<MagModule>});
  r->Add({"sim.gps", "world: GPS receiver, WGS84 fixes with Gauss-Markov error and latency",
          &Make<GpsModule>});
  r->Add({"sim.power", "world: LiPo pack, CC-CV pad charger, contact detection", &Make<PowerModule>});
  r->Add({"sim.camera", "world: downward camera rendering the pad and its tag bundle, on request",
          &Make<CameraModule>});
  r->Add({"sim.payload_camera", "world: thermal payload camera, diurnal surface temperatures",
          &Make<PayloadCameraModule>});
}

}  // namespace roost::sim
