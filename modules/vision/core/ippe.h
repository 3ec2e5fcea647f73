// Infinitesimal Plane-based Pose Estimation of a square (Collins & Bartoli, IJCV 2014), the
// tag pose that seeds the bundle PnP (paper §III-B).
//
// Why not OpenCV's SOLVEPNP_IPPE_SQUARE, which this replaces: Debian builds libopencv-calib3d
// with the compiler's default contraction, so on aarch64 its arithmetic fuses multiply-adds and
// the same corners give other last bits than on x86-64. A log replayed across the two then
// diverged at its first camera frame (issue 22). Here every operation is one of Eigen's kernels
// (made identical across architectures by cmake/aarch64/) or IEEE arithmetic and dmath.
//
// The square's corners in its own frame are (−h, h), (h, h), (h, −h), (−h, −h), z = 0, the order
// OpenCV's IPPE_SQUARE takes; the image corners are pixels of an undistorted pinhole camera.
#pragma once

#include <array>

#include <Eigen/Core>

namespace roost::vision {

struct IppePose {
  Eigen::Matrix3d R_CT = Eigen::Matrix3d::Identity();  // square frame → camera
  Eigen::Vector3d t_CT_m = Eigen::Vector3d::Zero();    // square centre in the camera frame
  double rms_px = 0.0;                                 // reprojection RMS over the 4 corners
};

// The two poses IPPE finds for one square, the better (lower rms_px) first. Returns how many
// are valid: 0 when the corners are degenerate (collinear, or the homography has no solution),
// else 2.
int IppeSquare(const std::array<Eigen::Vector2d, 4>& corners_px, double half_size_m, double fx,
               double fy, double cx, double cy, std::array<IppePose, 2>* poses);

}  // namespace roost::vision
