// Rotations from angles through the deterministic functions (dmath.h), for the tick path:
// Eigen's AngleAxis calls std::sin/std::cos, whose bits depend on the CPU (see README.md).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "modules/math/core/dmath.h"

namespace roost::dmath {

// Rotation by `angle` [rad] about the unit vector `axis`.
inline Eigen::Quaterniond QuatAxisAngle(double angle, const Eigen::Vector3d& axis) {
  double s, c;
  SinCos(0.5 * angle, &s, &c);
  return Eigen::Quaterniond(c, s * axis.x(), s * axis.y(), s * axis.z());
}
// About z (yaw), the common case.
inline Eigen::Quaterniond QuatYaw(double yaw) {
  return QuatAxisAngle(yaw, Eigen::Vector3d::UnitZ());
}
inline Eigen::Matrix3d RotYaw(double yaw) {
  double s, c;
  SinCos(yaw, &s, &c);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}
// The planar rotation by `angle` [rad] (Eigen::Rotation2D calls std::sin/std::cos too).
inline Eigen::Matrix2d Rot2(double angle) {
  double s, c;
  SinCos(angle, &s, &c);
  Eigen::Matrix2d R;
  R << c, -s, s, c;
  return R;
}
// Z-Y-X (yaw, pitch, roll) angles rpy = (roll, pitch, yaw): R = Rz(yaw)·Ry(pitch)·Rx(roll).
inline Eigen::Quaterniond QuatRpy(const Eigen::Vector3d& rpy) {
  return QuatAxisAngle(rpy.z(), Eigen::Vector3d::UnitZ()) *
         QuatAxisAngle(rpy.y(), Eigen::Vector3d::UnitY()) *
         QuatAxisAngle(rpy.x(), Eigen::Vector3d::UnitX());
}
// The rotation vector w (axis × angle); identity for w = 0.
inline Eigen::Quaterniond QuatRotationVector(const Eigen::Vector3d& w) {
  const double a = w.norm();
  return a > 0 ? QuatAxisAngle(a, w / a) : Eigen::Quaterniond::Identity();
}

}  // namespace roost::dmath
