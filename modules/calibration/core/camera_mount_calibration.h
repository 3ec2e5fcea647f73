// The downward camera's mount rotation R_BC and camera–IMU time offset from a flight's tag
// sightings (issue 18; not in the paper, which takes both from CAD). A batch least-squares
// problem on corner reprojection,
//
//   uv = π( R_CB(δ) (R_WI(t − Δt)⁻¹ (p_WP + R_WP p_P − p_WI(t − Δt)) − p_BC) ),
//
// with R_BC = R_BC,0 Exp(δ) (δ about the camera's axes), the frame stamped t showing the scene
// at t − Δt, and R_WP the pad's orientation (free with a 1° prior on its tilt, since a pad is
// never exactly level; a tilt fixed in W separates from one fixed in the body as the vehicle
// yaws). The trajectory (R_WI, p_WI) is, by what the input holds:
//
// - Visual-inertial (the raw IMU given; what `roost calibrate camera-mount` does): solved with
//   the mount. The flight is cut into windows of `window_s`; each has a free start position,
//   velocity and attitude (the estimator's, corrected by Exp(θ_w)) and its own bias corrections,
//   which walk from window to window at the IMU's bias random walk; inside a window the pose at
//   each exposure is the start state carried by the raw IMU's pre-integrated increments
//   (imu_preintegration.h, first order in the bias corrections), then over the last fraction of
//   a sample and Δt's correction at the rate and velocity there. The pad's position is held (the
//   windows' positions are free). Gravity in the increments ties the tilt; the tags tie the
//   position and attitude to the pad, frame by frame. The estimator's attitude error (0.2-0.9°,
//   wandering over tens of seconds in a calibration flight, its heading by ±2° in the spins) and
//   its centimetre position jitter only start the solve: on eight drawn airframes its error was
//   the whole of the earlier model's 0.3-0.8° (with the simulator's true trajectory the same
//   solve came within 0.05-0.08°).
// - Held (no IMU in the input): the estimator's states, interpolated (cubic Hermite) to each
//   exposure, the pad's position free per `segment_s` (the GPS-aided estimate wanders against
//   the fixed pad). Its attitude error passes into the mount.
//
// What makes it observable: the mount's tilt from the yaw spins (a mount tilt turns with the
// vehicle), its rotation about the optical axis from roll and pitch (rocking, dashes: the
// rotation about the body's x and y is seen about the camera's axes, and with the IMU also the
// accelerations' direction); Δt from the image motion under rotation (f ω Δt: 0.16 px per ms at
// 0.5 rad/s), so the flight rocks and spins over the pad with the camera on. Priors (the mount's
// tolerance, the offset's range, the pad's levelness, the estimator's attitude at a window's
// start) keep what a flight does not observe near the nominal and carry its uncertainty into the
// rest. The corners are weighted twice: by the prior σ, then by what the residuals show (their
// RMS times the frames' common error and its correlation over frames), so that the priors and
// bias walks weigh what they should; a parameter whose σ stays above the limits is reported not
// observable and written as the nominal. Visual-inertial, the time offset's 1σ also carries a
// uniform IMU sample's worth of timing (where inside its interval a sample belongs is one with
// the camera's offset). Pure library: Eigen and Ceres.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "modules/calibration/core/imu_preintegration.h"

namespace ceres {
class CostFunction;
}

namespace roost::calibration {

struct CameraCorner {
  Eigen::Vector3d p_P_m = Eigen::Vector3d::Zero();  // the tag corner in the pad frame (the bundle)
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // where it was seen, raw (distorted) image
};

// The estimator's state (estimator.nav): the trajectory the frames are placed on when no IMU is
// given, and the visual-inertial windows' starting point when it is.
struct CameraMountNav {
  int64_t t_ns = 0;
  Eigen::Vector3d p_WB_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_B_radps = Eigen::Vector3d::Zero();
};

// The trajectory at t (cubic Hermite in position and attitude on the states' velocity and rate,
// linear in those); false outside
// it or across a gap of more than 100 ms (estimator.nav is logged at 20 Hz).
bool InterpolateNav(const std::vector<CameraMountNav>& trajectory, int64_t t_ns, CameraMountNav* out);

struct CameraMountFrame {
  int64_t t_ns = 0;  // the frame's stamp
  // The pad from this frame alone with the nominal mount (bundle PnP): the initial values.
  Eigen::Vector3d p_WP_init_m = Eigen::Vector3d::Zero();
  double yaw_WP_init_rad = 0.0;
  std::vector<CameraCorner> corners;
};

struct CameraMountInput {
  // The camera's nominal intrinsics (data sheet): radial-tangential, as vision.pad takes them.
  // fx, fy, cx, cy are solved with the mount (a drawn airframe's focal length is ±3 % and its
  // principal point ±15 px off, and 15 px is 2.7° of mount rotation); the distortion is held.
  double fx = 315.5, fy = 315.5, cx = 375.5, cy = 239.5;
  double k1 = -0.25, k2 = 0.06, p1 = 0.0005, p2 = -0.0003;
  bool solve_intrinsics = true;
  double prior_sigma_focal = 0.03;        // fraction of the nominal
  double prior_sigma_principal_px = 15.0;
  Eigen::Vector3d p_BC_m = Eigen::Vector3d::Zero();       // held (±5 mm matter < 1 mm at the pad)
  Eigen::Vector3d rpy_BC_nominal_rad = Eigen::Vector3d::Zero();  // z-y-x, as vision.pad takes it
  std::vector<CameraMountFrame> frames;
  std::vector<CameraMountNav> trajectory;  // in time order, at 20 Hz or faster
  // Visual-inertial: the flight's raw IMU. Given, the trajectory is solved with the mount, window
  // by window, from the IMU's increments and the tags (the estimator's only starts it); empty, the
  // estimator's trajectory is held, and its attitude error (0.2-0.9°, wandering over tens of
  // seconds in a calibration flight) passes into the mount.
  std::vector<ImuSampleSi> imu;
  Eigen::Vector3d b_g_radps = Eigen::Vector3d::Zero();  // the estimator's bias estimates: the start
  Eigen::Vector3d b_a_mps2 = Eigen::Vector3d::Zero();
  double gravity_mps2 = 9.80665;
  double window_s = 3.0;            // a window's start pose and velocity are free; its biases walk
  double gyro_bias_walk = 4.0e-5;   // rad/s²/√Hz (the estimator's defaults, the data sheet's)
  double accel_bias_walk = 6.0e-3;  // m/s³/√Hz
  double window_attitude_sigma_rad = 0.05;  // the estimator's attitude at a window's start: a prior
  double segment_s = 4.0;        // without the IMU: the pad's position is free per segment this long
  double pixel_sigma_px = 0.5;   // prior corner σ (the covariance is rescaled by the residuals)
  double huber_px = 1.0;
  double outlier_px = 3.0;       // corners beyond this after the first solve are dropped
  double max_abs_time_offset_s = 0.1;
  double pad_level_sigma_rad = 0.017;  // the pad is installed level to about 1°
  double prior_sigma_rotation_rad = 0.052;   // the mount's tolerance, 3° (facts.md)
  double prior_sigma_time_offset_s = 0.03;   // USB cameras: 5-30 ms
  // Above these 1σ a parameter is reported not observable with the flight's motion, and held.
  double max_sigma_rotation_rad = 0.005;   // 0.29°
  double max_sigma_time_offset_s = 0.002;
  int32_t min_frames = 100;
  // The flight is also cut into this many stretches, each solved alone; their spread (batch
  // means) raises the reported σ where the errors are correlated longer than the residuals show.
  // What is observable is decided on the full solve's σ. 0 or 1: off.
  int32_t time_batches = 6;
};

struct CameraMountResult {
  bool ok = false;
  std::string error;
  Eigen::Vector3d rpy_BC_rad = Eigen::Vector3d::Zero();    // the calibrated mount, z-y-x
  Eigen::Vector3d delta_C_rad = Eigen::Vector3d::Zero();   // its correction about the camera's x, y, z
  Eigen::Vector3d sigma_delta_C_rad = Eigen::Vector3d::Zero();
  bool observable[3] = {false, false, false};              // per camera axis; false: the nominal
  double time_offset_s = 0.0, sigma_time_offset_s = 0.0;
  bool time_offset_observable = false;
  Eigen::Vector4d intrinsics = Eigen::Vector4d::Zero();        // fx, fy, cx, cy (px)
  Eigen::Vector4d sigma_intrinsics = Eigen::Vector4d::Zero();
  Eigen::Vector3d pad_rotvec_W = Eigen::Vector3d::Zero();  // the pad's orientation (angle-axis)
  double residual_autocorrelation = 1.0;  // frames; the covariance is scaled by it
  double design_effect = 1.0;             // corners of a frame share its pose error: scaled by it too
  int32_t frames = 0, corners = 0, outliers = 0, segments = 0, iterations = 0;
  bool visual_inertial = false;  // the trajectory solved from the IMU (windows), not the estimator's
  Eigen::Vector3d b_g_radps = Eigen::Vector3d::Zero(), b_a_mps2 = Eigen::Vector3d::Zero();  // mean over windows
  double rms_px = 0.0;
  // Batch means (CameraMountInput::time_batches): the stretches solved, and their σ of the mean.
  int32_t batches = 0;
  Eigen::Vector3d batch_sigma_delta_C_rad = Eigen::Vector3d::Zero();
  double batch_sigma_time_offset_s = 0.0;
};

CameraMountResult CalibrateCameraMount(const CameraMountInput& in);

// The corner projection of the model above, for tests (GradientChecker) and the tool's report.
// params: delta_C[3], dt_s[1], pad_rotvec_W[3], p_WP_m[3], fx fy cx cy[4].
// `at` is the trajectory at the stamp less the linearisation point dt0_s; the model moves the
// pose from there over dt_s − dt0_s at its rates (the solver re-linearises until the two agree,
// since holding the stamp's rate over all of Δt biased Δt by 0.3 ms in a rocking hover).
bool ProjectCameraMountCorner(const CameraMountInput& in, const CameraMountNav& at, double dt0_s, const CameraCorner& c,
                              const double* delta_C, const double* dt_s, const double* pad_rotvec_W,
                              const double* p_WP_m, const double* fxfycxcy, Eigen::Vector2d* uv_px);
// The solver's cost for one corner (autodiff), residual in prior-σ units: for GradientChecker.
std::unique_ptr<ceres::CostFunction> CameraMountCornerCost(const CameraMountInput& in, const CameraMountNav& at,
                                                           double dt0_s, const CameraCorner& c);

// The visual-inertial cost for one corner, for tests (GradientChecker): the window starts at
// in.imu's first sample with the estimator's attitude C_w, and the IMU is integrated to the last
// sample at or before t_exposure_ns (the frame's stamp less dt0_s). Parameters: delta_C[3], dt_s[1],
// pad_rotvec_W[3], fx fy cx cy[4], the window's p_w v_w θ_w[9], δb_a[3], δb_g[3].
std::unique_ptr<ceres::CostFunction> CameraMountViCornerCost(const CameraMountInput& in, const Eigen::Matrix3d& C_w,
                                                             int64_t t_exposure_ns, double dt0_s,
                                                             const Eigen::Vector3d& p_WP_m, const CameraCorner& c);

}  // namespace roost::calibration
