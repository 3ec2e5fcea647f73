// Calibration of the landing pad's tag bundle (paper §III-B: the bundle is calibrated offline with
// a master tag at the landing point). Pure library: Eigen, Ceres, OpenCV calib3d (IPPE).
//
// Input: tag corners detected in rectified images (pinhole intrinsics) from many camera poses.
// 1. Initialisation by chaining: the master tag defines the pad frame P. Each single tag's pose in
//    a camera comes from IPPE on its four corners (the better of the two solutions by reprojection);
//    a camera that sees a tag already placed gets its pose from it, and every other tag it sees
//    is placed through that camera. Repeated until nothing new is placed, so a tag needs only a
//    chain of co-visible tags to the master, not the master itself (the original MATLAB tool
//    needed the master in every view, facts.md).
// 2. Joint refinement (bundle adjustment) of every tag pose — x, y, z and yaw by default (the pad
//    is flat), full 6-DoF on request — and every camera pose T_CP (angle-axis, translation) on the
//    corner reprojection error with a Huber loss, master held fixed (the gauge). Corners whose
//    residual exceeds `outlier_px` after the first solve are dropped and the problem solved again.
// 3. Uncertainty: ceres::Covariance of each tag block, scaled by the residual variance.
//
// Corner order in a tag's own frame (x right, y up seen from above), as vision::BundleLayout:
// (−s/2, −s/2), (+s/2, −s/2), (+s/2, +s/2), (−s/2, +s/2).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace roost::calibration {

struct PinholeIntrinsics {
  double fx = 315.5, fy = 315.5, cx = 375.5, cy = 239.5;
};

struct TagObservation {
  int32_t frame = 0;
  int32_t tag_id = 0;
  std::array<Eigen::Vector2d, 4> corners_px{};  // rectified image
};

struct BundleCalibrationInput {
  PinholeIntrinsics camera;
  std::map<int32_t, double> tag_size_m;  // every tag to calibrate, with its printed size
  int32_t master_id = 0;
  std::vector<TagObservation> observations;
  bool full_6dof = false;    // tags also get roll and pitch
  double huber_px = 1.0;
  double outlier_px = 3.0;   // a corner this far off after the first solve is dropped
  int32_t min_views_per_tag = 3;
  // The covariance is scaled by the corner residual variance, but never below this σ: rendered
  // or printed tags and rectification leave ≈ 0.1 px of model error that no residual shows
  // (a survey of 200 rendered frames fits to 0.06 px RMS, yet its tags are 0.1–0.3 mm off).
  double corner_sigma_floor_px = 0.15;
};

struct CalibratedTag {
  int32_t id = 0;
  double size_m = 0;
  Eigen::Vector3d p_PT_m = Eigen::Vector3d::Zero();  // tag centre in P
  double yaw_rad = 0, roll_rad = 0, pitch_rad = 0;   // roll/pitch only with full_6dof
  Eigen::Vector3d sigma_p_m = Eigen::Vector3d::Zero();  // 1σ
  double sigma_yaw_rad = 0;
  int32_t views = 0;
};

struct BundleCalibrationResult {
  bool ok = false;
  std::string error;                 // why not ok (names the tags or views concerned)
  std::vector<CalibratedTag> tags;   // master first
  int32_t frames_used = 0;
  int32_t corners_used = 0;
  int32_t outliers = 0;              // corners dropped
  std::vector<int32_t> outlier_frames;
  double rms_px = 0;                 // reprojection RMS of the corners kept
  int32_t iterations = 0;
  double solve_s = 0;                // Ceres' own timing
};

// Throws nothing: bad input (no observations, master never seen, a tag with too few views, a tag
// no chain reaches) comes back as ok = false with the reason.
BundleCalibrationResult CalibrateBundle(const BundleCalibrationInput& in);

// The corners of a tag at (p, yaw[, roll, pitch]) in P — the model both stages use.
std::array<Eigen::Vector3d, 4> TagCornersP(double size_m, const Eigen::Vector3d& p_PT_m, double yaw_rad,
                                           double roll_rad = 0, double pitch_rad = 0);

}  // namespace roost::calibration
