// Error-state EKF for GPS-inertial navigation with sensor calibration states: the paper's
// §III-A, state of Eq. (1), measurement models of Eq. (2a–d). Pure library (Eigen only).
//
// Frames and conventions
//   W  site frame, ENU (x east, y north, z up), origin at the landing point.
//   I  IMU frame = body frame B (FLU); the IMU sits at the centre of mass.
//   M  magnetometer frame.  G: GPS antenna phase centre.  P: pressure port.
//   Quaternions are Hamilton, Eigen storage; q_WI rotates I vectors into W (v_W = q_WI * v_I),
//   C(q) is its rotation matrix. Exp(θ) maps a rotation vector to a unit quaternion.
//
// Nominal state x (Eq. 1, plus b_gps, wind and drag, see below)
//   p_WI_m, v_W_mps, q_WI, b_g_radps, b_a_mps2, p_IG_m, q_IM, m_W_ut, b_p_m, p_IP_m, b_gps_W_m,
//   w_W_mps (horizontal mean wind, E and N), g_W_mps (horizontal gust, E and N), k_drag_per_s
//   (rotor drag coefficient at hover thrust)
// Error state δx (36): additive for vectors; for the two rotations a right (local) perturbation,
//   q_WI = q̂_WI ⊗ Exp(δθ),   q_IM = q̂_IM ⊗ Exp(δφ).
//   layout: δp 0, δv 3, δθ 6, δb_g 9, δb_a 12, δp_IG 15, δφ 18, δm_W 21, δb_p 24, δp_IP 25,
//           δb_gps 28, δw 31, δg 33, δk_d 35.
//
// Process model (1 kHz nominal, covariance every 5 samples = 200 Hz on the mean rates)
//   ṗ = v,  v̇ = C(q)(a_m − b_a − n_a) + g_W,  q̇ = ½ q ⊗ (ω_m − b_g − n_g),
//   ḃ_g = n_bg, ḃ_a = n_ba, ṁ_W = n_m, ḃ_p = n_bp, ḃ_gps = −b_gps/τ + n_gps, ẇ = n_w,
//   ġ = −g/τ_g + n_g (gusts: first-order Gauss–Markov), k̇_d = n_kd; calibrations constant.
// Measurements
//   (2a) z_gps_pos = p + C(q) p_IG + b_gps                       (W, m)
//   (2b) z_gps_vel = v + C(q) (ω × p_IG),  ω = ω_m − b_g           (W, m/s)
//   (2c) z_press   = e_z^T (p + C(q) p_IP) + b_p                   (m, ISA pressure height)
//   (2d) z_mag     = C(q_IM)^T C(q_WI)^T m_W                       (M, µT, hard iron removed)
//   (pad) z_pad    = p                                               (W, m; not in the paper)
//   (drag) z_drag  = [a_m − b_a]_xy = −k_d √(f_z/g) [C(q)^T (v − w − g)]_xy    (I, m/s²; not in the paper)
//          f_z = [a_m − b_a]_z is the thrust per mass; rotor drag grows with the summed rotor
//          speed, which goes as √thrust (Faessler et al. 2018; PX4 EKF2's aid_sources/drag).
// Deviations from the paper, with reasons (also in the module README):
//   - b_gps: receivers' errors are correlated over a minute (Gauss–Markov, τ ≈ 60 s); fused as
//     white noise at 20 Hz the filter would claim decimetres while truth is off by a metre, and
//     fail any consistency (NEES) test. Three first-order Gauss–Markov states absorb it.
//   - (2b) rotates the lever-arm velocity into W (the paper writes [ω]× p_ig without C(q)), and
//     (2c) uses the pressure-port offset p_IP, which is in the state but not in the paper's 2c.
//   - the pad fix: while GPS is lost, vision.pad turns each sighting of the tag bundle into a
//     position of the IMU against the pad's position held from the last GPS-aided sighting
//     (the tags' offset rotated by the estimated attitude). Without it the IMU-only drift
//     (1–2 m/s after 30 s) walked the vehicle off the pad in the descent (issue 17).
//   - drag fusion: a multirotor's horizontal specific force is its rotor drag, proportional to
//     the velocity through the air in the rotor plane. Fused at 50 Hz on 20-sample means while
//     airborne, it learns the wind while GPS is good and bounds the velocity error while GPS is
//     lost (the IMU alone drifted 70–90 m in a 40 s outage in the campaigns, issue 17). k_d
//     is a state, held at the airframe's value (learning it in flight with wind and gusts was
//     ill-conditioned); it and the wind are kept across re-initialisations. Gusts get states of their own: a gust changes the air velocity at
//     once while the IMU says the vehicle's velocity cannot, which is how the filter tells
//     them apart without GPS; folded into a random-walk wind they became 20–40 m of drift.
//   - GPS latency: the filter runs on a delayed horizon (fusion_delay_ns behind the newest IMU
//     sample), fuses every measurement at its own validity time in time order; an output
//     predictor integrates every IMU sample to "now" and receives each correction through the
//     error-state transition over the delay (first order), re-integrating the buffered samples
//     exactly at most every output_resync_ns so the first-order residuals cannot accumulate.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace roost::estimator {

inline constexpr int kN = 36;  // error-state dimension
enum Idx : int {
  kP = 0, kV = 3, kTh = 6, kBg = 9, kBa = 12, kPig = 15, kPhi = 18, kMw = 21, kBp = 24, kPip = 25,
  kBgps = 28, kW = 31, kG = 33, kKd = 35
};
using Cov = Eigen::Matrix<double, kN, kN>;
using ErrVec = Eigen::Matrix<double, kN, 1>;

// Calibration of the sensor extrinsics, as `roost calibrate extrinsics` writes it.
struct Calibration {
  Eigen::Vector3d p_IG_m{0.0, 0.0, 0.0};        // GPS antenna in I
  Eigen::Vector3d rpy_IM_rad{0.0, 0.0, 0.0};    // magnetometer orientation (z-y-x), q_IM
  Eigen::Vector3d m_W_ut{0.8, 21.5, -42.8};     // world field, ENU, µT
  Eigen::Vector3d hard_iron_M_ut{0.0, 0.0, 0.0};  // removed from every sample
  Eigen::Vector3d p_IP_m{0.0, 0.0, 0.0};        // pressure port in I
  // Soft iron S: a sample is m = S m_true + h, so the filter fuses S⁻¹ (m − h) (PX4's CAL_MAG
  // scale and off-diagonals, applied before fusion as there). Identity: none.
  Eigen::Matrix3d soft_iron_M = Eigen::Matrix3d::Identity();
  // The IMU's scale factors per axis: a reading is (1 + s) times the truth (facts.md: ±1 % before
  // calibration). The filter divides every sample by (1 + s) before it uses it. 0: none.
  Eigen::Vector3d accel_scale{0.0, 0.0, 0.0};
  Eigen::Vector3d gyro_scale{0.0, 0.0, 0.0};
  // Cross-field check at load: "" when valid.
  std::string Validate() const {
    const double det = soft_iron_M.determinant();
    if (!std::isfinite(det) || det < 0.5 || det > 2.0) {
      return "soft_iron_M: determinant " + std::to_string(det) + " is not within 0.5 .. 2 (a soft iron is near identity)";
    }
    return "";
  }
};

struct EskfParams {
  Calibration calibration;
  // IMU noise (continuous-time densities).
  double gyro_noise_density = 3.4e-4;    // rad/s/√Hz
  double gyro_bias_walk = 4.0e-5;        // rad/s²/√Hz
  double accel_noise_density = 4.0e-3;   // m/s²/√Hz
  double accel_bias_walk = 6.0e-3;       // m/s³/√Hz
  double mag_field_walk = 0.01;          // µT/√s (slow field and soft-iron changes)
  double baro_bias_walk = 0.04;          // m/√s (weather and thermal drift)
  double calibration_walk = 0.0;         // m/√s and rad/√s for p_IG, φ, p_IP
  double gps_bias_sigma_h_m = 0.8;       // receiver's correlated error, steady state
  double gps_bias_sigma_v_m = 1.5;
  double gps_bias_tau_s = 60.0;
  // Measurement noise.
  double gps_pos_sigma_h_m = 0.2;        // white part
  double gps_pos_sigma_v_m = 0.3; 
  double gps_vel_sigma_mps = 0.1; 
  double baro_sigma_m = 0.09;
  double mag_sigma_ut = 0.09;
  // Drag fusion.
  bool drag_fusion = true;
  double drag_coef_per_s = 0.4;          // nominal airframe's k_d at hover thrust (learnt in flight)
  double drag_sigma_mps2 = 0.15;         // per 20-sample mean: rotor lag and model error dominate
  int32_t drag_samples = 20;             // IMU samples averaged per fusion (50 Hz)
  double drag_min_height_m = 0.5;        // legs and ground effect below this: not fused
  double drag_max_rate_radps = 2.0;      // fast rotations: the rotors lag the model
  double drag_reset_sigma_v_mps = 2.0;   // velocity σ after sustained drag rejection without GPS
  // On the legs (on_ground) the drag cadence fuses zero velocity instead, at this σ per update
  // (PX4 EKF2 fuses zero velocity at rest); 0: off. Without it a tilt error (an airframe's IMU
  // axes, 1°) ran the estimate 1.2 m over the pad in 6 s while the vehicle sat still, and the
  // re-landing lifted off 0.4 m/s wrong (airframes campaign run 305).
  double ground_zero_velocity_sigma_mps = 0.1;  // 0.05 moved the yaw 2.2° on the pad (flight_sitl_test)
  double wind_walk_mps = 0.02;           // m/s/√s: slow changes of the mean wind
  // Gusts (per horizontal axis): their σ is learnt while GPS aids, from the gust estimates'
  // mean square over gust_learn_tau_s, within [gust_sigma_min_mps, gust_sigma_mps].
  double gust_sigma_mps = 2.0;           // the most the filter assumes, and the prior
  double gust_sigma_min_mps = 0.2;
  double gust_learn_tau_s = 30.0;
  double gust_tau_s = 2.0;               // gust correlation time
  double drag_coef_walk = 0.0;           // 1/s/√s; 0: k_d is held at what it was
  double init_sigma_wind_mps = 3.0;      // at each take-off: the wind on the pad is unobserved
  // Learning k_d in flight together with the wind and the gusts is poorly conditioned (their
  // product is what the drag sees): in gusts it ran from 0.4 to 1.5 1/s and took the attitude
  // with it. So it starts, and stays, at drag_coef_per_s unless these two are raised.
  double init_sigma_drag_coef = 1e-3;
  // Gating: chi-square thresholds on the normalised innovation squared (99.9 %).
  double gate_gps_pos = 16.27;           // 3 dof
  double gate_gps_vel = 16.27;
  double gate_baro = 10.83;              // 1 dof
  double gate_mag = 16.27;
  double gate_pad = 16.27;
  double gate_drag = 13.82;              // 2 dof
  double gate_flow = 13.82;              // 2 dof
  // Sustained rejection for this long resets the affected states.
  int64_t reset_after_ns = 3'000'000'000;
  // No GPS position reset below this height (site frame): in the touch-down a reset's step is
  // chased along the ground; on the ground the next take-off re-initialises anyway.
  double gps_reset_min_height_m = 1.0;
  // GPS back after this long without a fix: horizontal position and velocity are reset to it
  // (and the step reported) rather than fused; the height stays the baro's. A fused 10 m step
  // after a 38 s outage reached the position controller as an error, which dashed at 6 m/s into
  // the touch-down and tipped over (issue 17, run 747); PX4 EKF2 resets on resuming GNSS the same
  // way. Below gps_reset_min_height_m the fix is neither reset to nor fused until the vehicle is
  // higher (or the next take-off re-initialises): a 0.8 m step in a touch-down was chased along
  // the ground (campaign 1400000 run 404).
  int64_t gps_resume_reset_ns = 5'000'000'000;
  // A magnetometer reading whose magnitude differs from |m_W| by more than this fraction is
  // disturbed (metal pad, motors): it is not fused, and neither initialises nor resets yaw.
  double mag_magnitude_tolerance = 0.05;
  double mag_inclination_tolerance_rad = 0.05;
  // The metal charging pad is a known source at a known place: its field (≈ 18 µT·(0.3 m/d)³)
  // falls below the sensor noise beyond ~1.7 m. Samples taken closer are counted, not fused.
  Eigen::Vector3d mag_pad_W_m = Eigen::Vector3d::Zero();
  double mag_pad_exclusion_m = 2.0;
  // Latency handling.
  int64_t fusion_delay_ns = 150'000'000;  // ≥ the largest sensor latency (GPS 120 ms)
  int64_t output_resync_ns = 50'000'000;  // output predictor re-integrated at most this often
  // Initialisation (paper: 10 s accelerometer averaging before take-off).
  int64_t init_duration_ns = 10'000'000'000;
  double init_max_gyro_radps = 0.05;      // 50 ms mean above this: moving, restart averaging
  double init_max_accel_dev_mps2 = 1.0;   // 50 ms mean |a| − g beyond this: moving (≫ bias)
  double init_level_sigma_rad = 0.035;    // prior: the pad is level to about 2°
  double init_yaw_hint_sigma_rad = 0.035; // yaw from the hint (pad heading, sat on it within 2°)
  // The previous estimate (the vehicle still on the pad since) overrides a disagreeing hint when
  // its 1σ is below this.
  double init_previous_yaw_max_sigma_rad = 0.1;
  double init_sigma_v_mps = 0.05;
  double init_sigma_bg_radps = 5e-4;      // after the 10 s static average (noise 1e-4)
  double init_sigma_ba_mps2 = 0.2;        // IMU turn-on bias
  double init_sigma_yaw_rad = 0.05;
  double init_sigma_p_IG_m = 0.02;
  double init_sigma_phi_rad = 0.02;
  double init_sigma_m_W_ut = 0.2;         // a declination model is good to ~0.5° (0.2 µT)
  double init_sigma_p_IP_m = 0.01;
  bool init_gyro_bias_from_average = true;  // paper: zero; the static average is far better
  // Paper: the calibration states (p_IG, q_IM, m_W, p_IP) are initialised once per deployment
  // and carried with their covariance across every re-initialisation.
  bool init_keep_calibration = true;
  // Health.
  // IMU silence that fails the filter (latched). Shorter gaps are integrated across (the
  // propagation uses the samples' own stamps); a 29 ms driver glitch once failed it at 20 ms
  // and sent a campaign run into a blind emergency descent (issue 17).
  int64_t imu_timeout_ns = 100'000'000;
  int64_t gps_timeout_ns = 500'000'000;
  int64_t baro_timeout_ns = 500'000'000;
  int64_t mag_timeout_ns = 500'000'000;
  double fail_position_sigma_m = 50.0;
  double gravity_mps2 = 9.80665;
};

enum class Status : int32_t {
  kUninitialised = 0, kInitialising = 1, kOk = 2, kDegraded = 3, kFailed = 4
};
enum class Sensor : int32_t { kGpsPos = 0, kGpsVel = 1, kBaro = 2, kMag = 3, kPad = 4, kDrag = 5 };
inline constexpr int kSensors = 6;

struct Nominal {
  Eigen::Vector3d p_WI_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WI = Eigen::Quaterniond::Identity();
  Eigen::Vector3d b_g_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_a_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_IG_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_IM = Eigen::Quaterniond::Identity();
  Eigen::Vector3d m_W_ut = Eigen::Vector3d::Zero();
  double b_p_m = 0.0;
  Eigen::Vector3d p_IP_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_gps_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector2d w_W_mps = Eigen::Vector2d::Zero();
  Eigen::Vector2d g_W_mps = Eigen::Vector2d::Zero();
  double k_drag_per_s = 0.0;
};

struct ImuMeas {
  int64_t t_ns = 0;
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  // specific force, I
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();
};
struct GpsMeas {
  int64_t t_ns = 0;  // validity time
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  // The receiver's reported accuracy (1σ; 0: not reported): horizontal and vertical position,
  // speed. A receiver that reports itself degraded is believed (PX4 EKF2 does likewise).
  double h_acc_m = 0.0, v_acc_m = 0.0, s_acc_mps = 0.0;
};
struct BaroMeas {
  int64_t t_ns = 0;
  double height_m = 0.0;  // ISA pressure height
};
struct MagMeas {
  int64_t t_ns = 0;
  Eigen::Vector3d field_M_ut = Eigen::Vector3d::Zero();  // raw, hard iron not yet removed
};

// A position fix of the IMU from the pad's tags (validity time: the camera frame's), with its
// 1σ per axis.
struct PadFixMeas {
  int64_t t_ns = 0;
  Eigen::Vector3d p_WI_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_m = Eigen::Vector3d::Constant(0.1);
};

// The horizontal ground velocity of the camera from the downward camera's flow (vision.pad,
// core/flow.h; validity: between its two exposures), with its 1σ per axis. Fused only while GPS
// does not aid and the vehicle is not on its legs; the camera's lever arm (ω × p_BC, 6 cm) is
// neglected.
struct FlowMeas {
  int64_t t_ns = 0;
  Eigen::Vector2d v_W_mps = Eigen::Vector2d::Zero();
  double sigma_mps = 0.2;
};

// A measurement waiting for the delayed horizon to reach its time.
struct Pending {
  int32_t kind = 0;  // 0 GPS, 1 baro, 2 mag, 3 pad fix (b: its σ), 4 flow (a: v_x, v_y, σ)
  int64_t t_ns = 0;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // GPS position, mag field, baro (x)
  Eigen::Vector3d b = Eigen::Vector3d::Zero();  // GPS velocity
  Eigen::Vector3d c = Eigen::Vector3d::Zero();  // GPS reported accuracy (h, v, speed)
};

struct SensorHealth {
  int64_t accepted = 0;
  int64_t rejected = 0;       // failed the chi-square gate
  int64_t invalid = 0;        // non-finite or out of range: never fused
  int64_t late = 0;           // arrived after the delayed horizon had passed its time
  int64_t excluded = 0;       // magnetometer: taken inside the pad's exclusion radius
  int64_t resets = 0;         // sustained rejection → states reset
  double last_nis = 0.0;
  int64_t last_t_ns = -1;     // last sample received
  int64_t rejecting_since_ns = -1;  // -1: last sample accepted
  // Measurement time of the last sample the delayed horizon processed, fused or not: a gap in
  // these is an outage (rejected samples are not one; they have their own reset).
  int64_t last_horizon_t_ns = -1;
};

// A step the filter made on purpose (reset), reported so consumers (controller) can absorb it.
struct ResetEvent {
  int32_t counter = 0;
  Eigen::Vector3d dp_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d dv_W_mps = Eigen::Vector3d::Zero();
  double dyaw_rad = 0.0;
  double db_p_m = 0.0;
  // The step put the vehicle where the tags say it is against the held pad (a pad fix reset):
  // the estimate was wrong, not the frame, so what is held in the frame (the pad, the plan)
  // stays where it is.
  bool onto_pad = false;
};

// Hints for (re-)initialisation, e.g. the pad heading when the pad disturbs the magnetometer.
// The position hint is the pad's surveyed position when the vehicle is known to sit on it
// (charger contact): far better than a GPS fix, and it initialises b_gps to the receiver's error.
struct InitHint {
  bool yaw_valid = false;
  double yaw_rad = 0.0;  // ENU, from east, counter-clockwise
  bool position_valid = false;
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();  // IMU position
  double position_sigma_m = 0.05;
};

inline constexpr int kImuRing = 256;
inline constexpr int kPendingCap = 32;

struct EskfState {
  Status status = Status::kUninitialised;
  int32_t init_restarts = 0;        // averaging restarted because the vehicle moved
  int32_t init_yaw_source = 0;      // 0 none, 1 magnetometer, 2 hint, 3 previous estimate
  bool init_calibration_carried = false;  // the last initialisation kept the learnt calibration
  int64_t t_ns = 0;                 // filter (delayed horizon) time
  Nominal x;
  Cov P = Cov::Zero();
  // Output predictor: the state at the newest IMU sample.
  int64_t out_t_ns = 0;
  int64_t out_resync_t_ns = 0;     // horizon time of the last exact re-integration
  Nominal out;
  Eigen::Vector3d out_omega_I_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d out_accel_W_mps2 = Eigen::Vector3d::Zero();  // kinematic, gravity removed
  // IMU samples not yet consumed by the delayed horizon, oldest first.
  std::array<ImuMeas, kImuRing> ring{};
  int32_t ring_head = 0, ring_count = 0;
  int64_t imu_overflow = 0;         // ring full: oldest consumed early (horizon shortened)
  int64_t imu_out_of_order = 0;
  int64_t imu_invalid = 0;
  int64_t last_imu_t_ns = -1;
  Eigen::Vector3d horizon_gyro_radps = Eigen::Vector3d::Zero();  // raw rate at the horizon
  // Covariance accumulation between 200 Hz propagations.
  Eigen::Vector3d cov_acc_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d cov_gyro_sum = Eigen::Vector3d::Zero();
  int32_t cov_n = 0;
  int64_t cov_t_ns = 0;             // time the covariance refers to
  // Drag fusion: IMU samples at the horizon accumulated for the next fusion.
  Eigen::Vector3d drag_acc_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d drag_gyro_sum = Eigen::Vector3d::Zero();
  int32_t drag_n = 0;
  double gust_var_m2ps2 = -1.0;     // learnt gust variance per axis; < 0: not yet, the prior
  std::array<Pending, kPendingCap> pending{};
  int32_t pending_count = 0;
  int64_t pending_overflow = 0;
  std::array<SensorHealth, kSensors> health{};
  ResetEvent reset;
  // Initialisation accumulators.
  int64_t init_start_ns = 0;
  int64_t init_n = 0;
  // Stillness is judged on 50-sample windows: single samples are too noisy to tell.
  int32_t win_n = 0;
  Eigen::Vector3d win_acc_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d win_gyro_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d init_acc_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d init_gyro_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d init_mag_sum = Eigen::Vector3d::Zero();
  int64_t init_mag_n = 0;
  Eigen::Vector3d init_gps_sum = Eigen::Vector3d::Zero();
  int64_t init_gps_n = 0;
  double init_baro_sum = 0.0;
  int64_t init_baro_n = 0;
  InitHint hint;
  bool had_estimate = false;         // a previous run of the filter left a yaw estimate
  double previous_yaw_rad = 0.0;
  double previous_yaw_sigma_rad = 0.0;  // its 1σ when it was left; 0: not usable (failed, never)
  // Set by the caller: the vehicle rests on its legs (the autopilot's touch-down). No rotor drag
  // is fused then, whatever the estimated height says (campaign 1400000 run 97: 0.4 m of height
  // error after a GPS outage let drag fuse on the pad, and the estimate ran off at the wind's
  // 3.5 m/s while the vehicle sat still).
  bool on_ground = false;
  SensorHealth zero_velocity;  // the zero-velocity updates on the legs (see drag_samples)
  SensorHealth flow;           // the camera's ground velocity (excluded: while GPS aids)
};

// ---- the filter's operations (time is the samples' own) -------------------------------------

// Starts (or restarts) initialisation: the vehicle must be at rest for init_duration_ns.
void RequestInit(const EskfParams& p, int64_t t_ns, const InitHint& hint, EskfState* s);
// One IMU sample: during initialisation it is averaged; afterwards it advances the delayed
// horizon (fusing every pending measurement whose time has come) and the output predictor.
// Stops the filter (status kUninitialised) until the next RequestInit: what it has learnt of
// the biases and calibrations stays in the state, queued measurements are dropped. For a vehicle
// landed with its motors off, whose estimate the next take-off re-initialises anyway.
void Standby(EskfState* s);
void AddImu(const EskfParams& p, const ImuMeas& m, EskfState* s);
void AddGps(const EskfParams& p, const GpsMeas& m, EskfState* s);
void AddBaro(const EskfParams& p, const BaroMeas& m, EskfState* s);
void AddMag(const EskfParams& p, const MagMeas& m, EskfState* s);
void AddPadFix(const EskfParams& p, const PadFixMeas& m, EskfState* s);
void AddFlow(const EskfParams& p, const FlowMeas& m, EskfState* s);
// The gust σ the process noise uses now (learnt, or the prior).
double GustSigma(const EskfParams& p, const EskfState& s);
// GPS position is aiding the filter: received within gps_timeout_ns and not rejected for long.
bool GpsAiding(const EskfParams& p, const EskfState& s, int64_t now_ns);
// Status from the sensors' ages and the covariance, at time now_ns.
void UpdateHealth(const EskfParams& p, int64_t now_ns, EskfState* s);

// ---- the mathematics, exposed for the Jacobian tests ------------------------------------------

Eigen::Quaterniond ExpQ(const Eigen::Vector3d& theta);
Eigen::Vector3d LogQ(const Eigen::Quaterniond& q);
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);
// x ⊕ δx and x ⊖ y under the error-state definition above.
Nominal BoxPlus(const Nominal& x, const ErrVec& dx);
ErrVec BoxMinus(const Nominal& x, const Nominal& y);

// Nominal strapdown step over dt with one IMU sample (zero-order hold); b_gps decays.
void PropagateNominal(const EskfParams& p, const ImuMeas& m, double dt_s, Nominal* x);

// Error-state transition δx' = F δx over dt for the IMU values used by the nominal step. F
// differs from the identity only in the δp, δv, δθ and δb_gps rows; these blocks are kept.
struct Transition {
  double dt_s = 0.0;
  Eigen::Matrix3d p_th, p_ba, v_th, v_ba, th_th, th_bg;
  double gps_phi = 1.0;
  double gust_phi = 1.0;
};
Transition MakeTransition(const EskfParams& p, const Nominal& x, const Eigen::Vector3d& accel_m,
                          const Eigen::Vector3d& gyro_m, double dt_s);
Cov DenseTransition(const Transition& t);
// Diagonal of the discrete process noise over dt, for gusts of the given steady-state σ.
ErrVec ProcessNoiseDiagonal(const EskfParams& p, double dt_s, double gust_sigma_mps);
// P ← F P F^T + Q on the blocks (about 40× fewer operations than the dense product).
void PropagateCovariance(const Transition& t, const ErrVec& q_diag, Cov* P);

// Predicted measurements h(x) and their Jacobians ∂h/∂δx.
Eigen::Vector3d PredictGpsPos(const Nominal& x);
Eigen::Matrix<double, 3, kN> JacobianGpsPos(const Nominal& x);
Eigen::Vector3d PredictGpsVel(const Nominal& x, const Eigen::Vector3d& gyro_m);
Eigen::Matrix<double, 3, kN> JacobianGpsVel(const Nominal& x, const Eigen::Vector3d& gyro_m);
double PredictBaro(const Nominal& x);
Eigen::Matrix<double, 1, kN> JacobianBaro(const Nominal& x);
Eigen::Vector3d PredictPadFix(const Nominal& x);
Eigen::Matrix<double, 3, kN> JacobianPadFix(const Nominal& x);
Eigen::Vector2d PredictFlow(const Nominal& x);
Eigen::Matrix<double, 2, kN> JacobianFlow(const Nominal& x);
Eigen::Vector3d PredictMag(const Nominal& x);
Eigen::Matrix<double, 3, kN> JacobianMag(const Nominal& x);
// Drag: the horizontal specific force for a thrust per mass f_z (m/s², a known input).
Eigen::Vector2d PredictDrag(const EskfParams& p, const Nominal& x, double f_z_mps2);
Eigen::Matrix<double, 2, kN> JacobianDrag(const EskfParams& p, const Nominal& x, double f_z_mps2);

// ISA pressure height (m) of a static pressure (Pa): the inverse of the standard atmosphere.
double PressureHeight(double pressure_pa);
double Yaw(const Eigen::Quaterniond& q_WI);

}  // namespace roost::estimator
