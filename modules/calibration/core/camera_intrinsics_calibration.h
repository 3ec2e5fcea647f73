// The downward camera's intrinsics from a survey of a flat target (issue 18; the paper takes
// them from the manufacturer's calibration). Zhang's method, as OpenCV's calibrateCamera and
// Kalibr's camera calibration do it: a target of known geometry (a grid of AprilTags) seen in
// many tilted views, and one batch least-squares problem on corner reprojection
//
//   uv = K · d(k1, k2, p1, p2; (x, y) = X_C / Z_C),   X_C = R_v p_T + t_v
//
// with the pinhole K (fx, fy, cx, cy), vision.pad's radial-tangential distortion d, and a pose
// (R_v, t_v) per view. Each view is initialised from the homography of its corners undistorted
// with the nominal intrinsics (the data sheet's), decomposed as H ∝ K [r1 r2 t].
//
// What makes it observable: the focal lengths from the views' tilt (a fronto-parallel view ties
// f to the distance only), the principal point and the distortion from corners spread over the
// whole image, into its corners. The tool reports the coverage and refuses a survey that leaves
// a parameter unobserved. The covariance is the sandwich estimator clustered by view (what the
// corners of a view share, a tag's detection error or the pose's, comes from the residuals),
// scaled by the design effect of the image's cells (8 × 6): the model's error in one region of
// the image, which more views do not average out.
// Pure library: Eigen and Ceres.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ceres {
class CostFunction;
}

namespace roost::calibration {

// fx, fy, cx, cy (px), k1, k2, p1, p2 — vision::Intrinsics's order.
using IntrinsicVector = Eigen::Matrix<double, 8, 1>;

struct TargetCorner {
  Eigen::Vector2d p_T_m = Eigen::Vector2d::Zero();  // on the target's plane (z = 0)
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // where it was seen, raw (distorted) image
  int32_t tag = 0;  // the tag's id (for reports; a view's corners are clustered together)
};

struct TargetView {
  std::vector<TargetCorner> corners;
};

struct CameraIntrinsicsInput {
  int32_t width = 752, height = 480;
  IntrinsicVector nominal =
      (IntrinsicVector() << 315.5, 315.5, 375.5, 239.5, -0.25, 0.06, 0.0005, -0.0003).finished();
  std::vector<TargetView> views;
  double pixel_sigma_px = 0.3;  // prior corner σ (the covariance is rescaled by the residuals)
  double huber_px = 1.0;
  double outlier_px = 2.0;  // corners beyond this after the first solve are dropped
  int32_t min_views = 10;
  int32_t min_corners_per_view = 8;
  // Coverage: the image in a grid of 8 × 6 cells; at least this fraction of them must hold a
  // corner, and each of the four corner cells one (the distortion is largest there).
  double min_coverage = 0.6;
  // Above these 1σ the survey is refused (the parameter is not observed).
  double max_sigma_focal_px = 1.0, max_sigma_principal_px = 1.0, max_sigma_k = 0.005,
         max_sigma_p = 0.0005;
};

struct CameraIntrinsicsResult {
  bool ok = false;
  std::string error;
  std::vector<std::string> warnings;
  IntrinsicVector intrinsics = IntrinsicVector::Zero();
  IntrinsicVector sigma =
      IntrinsicVector::Zero();  // clustered by view, times the cells' design effect
  IntrinsicVector sigma_white =
      IntrinsicVector::Zero();  // as if every corner's error were independent
  int32_t views = 0, views_dropped = 0, corners = 0, outliers = 0, iterations = 0;
  double rms_px = 0.0, coverage = 0.0, max_tilt_deg = 0.0;
  double cell_design_effect =
      1.0;                     // corners in one region of the image share the model's error there
  double systematic_px = 0.0;  // RMS over the image's cells of their mean residual
  std::vector<double> view_rms_px;  // per view used, in input order of the views kept
};

CameraIntrinsicsResult CalibrateCameraIntrinsics(const CameraIntrinsicsInput& in);

// The model above for one corner: params are the view's angle-axis and translation (6) and the
// intrinsics (8). False behind the camera.
bool ProjectTargetCorner(const double* pose, const double* intrinsics, const Eigen::Vector2d& p_T_m,
                         Eigen::Vector2d* uv_px);
// The solver's cost for one corner (autodiff), residual in prior-σ units: for GradientChecker.
std::unique_ptr<ceres::CostFunction> TargetCornerCost(const TargetCorner& c, double pixel_sigma_px);

// A view's pose from its corners (homography on the corners undistorted with `intrinsics`):
// angle-axis and translation of the target in the camera. False on a degenerate view.
bool InitialTargetPose(const TargetView& v, const IntrinsicVector& intrinsics, double* pose);

}  // namespace roost::calibration
