// The downward camera's mount rotation R_BC and camera–IMU time offset from a flight's tag
// sightings against the estimator's pose (issue 18; not in the paper, which takes both from
// CAD). A batch least-squares problem on corner reprojection:
//
//   uv = π( R_CB(δ) Exp(ω_B Δt) R_WB⁻¹ (p_WP,s + R_WP p_P − p_WB + v_W Δt − R_WB p_BC) )
//
// with R_BC = R_BC,0 Exp(δ) (δ about the camera's axes), the frame stamped t showing the scene
// at t − Δt (the body moved back over Δt at the estimator's body rate ω_B and velocity v_W),
// R_WP the pad's orientation (free with a 1° prior on its tilt, since a pad is never exactly
// level, and a tilt fixed in W separates from one fixed in the body as the vehicle yaws), and
// p_WP,s the pad's position in W, free per segment of `segment_s`: the GPS-aided estimate
// wanders by decimetres against the fixed pad over a minute (the receiver's correlated error),
// and one pad position for the flight would pour that wander into the rotation.
//
// What makes it observable: roll and pitch of the mount from the tags' plane seen against
// gravity (the estimator's tilt) over all headings (yaw spins over the pad); Δt from the image
// motion under rotation (f ω Δt: 0.16 px per ms at 0.5 rad/s), so the flight rocks and spins
// over the pad with the camera on. The yaw of the mount about the optical axis is nearly
// degenerate with the pad's heading (only tilt separates them). Priors (the mount's tolerance,
// the offset's range, the pad's levelness) keep what a flight does not observe near the nominal
// and carry its uncertainty into the rest; a parameter whose σ stays above the limits is reported
// not observable and written as the nominal. Pure library: Eigen and Ceres.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ceres {
class CostFunction;
}

namespace roost::calibration {

struct CameraCorner {
  Eigen::Vector3d p_P_m = Eigen::Vector3d::Zero();  // the tag corner in the pad frame (the bundle)
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // where it was seen, raw (distorted) image
};

// The estimator's state (estimator.nav), the trajectory the frames are placed on.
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
  std::vector<CameraMountNav> trajectory;  // in time order, at 50 Hz or faster
  double segment_s = 4.0;        // the pad's position is free per segment this long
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

}  // namespace roost::calibration
