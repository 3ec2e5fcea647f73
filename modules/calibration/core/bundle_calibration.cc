#include "modules/calibration/core/bundle_calibration.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <tuple>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <opencv2/calib3d.hpp>

namespace roost::calibration {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

// The tag's corners in its own frame (see the header for the order).
std::array<Vector3d, 4> LocalCorners(double size_m) {
  const double h = size_m / 2;
  return {Vector3d(-h, -h, 0), Vector3d(h, -h, 0), Vector3d(h, h, 0), Vector3d(-h, h, 0)};
}

Matrix3d TagRotation(double yaw, double roll, double pitch) {
  return (Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Vector3d::UnitX()))
      .toRotationMatrix();
}

// One corner's reprojection: camera block (angle-axis, t: P → C), tag block (x, y, z, yaw, roll,
// pitch), the corner's offset in the tag frame fixed.
struct CornerResidual {
  CornerResidual(const Vector3d& local, const Vector2d& uv, const PinholeIntrinsics& k) : local_(local), uv_(uv), k_(k) {}
  template <class T>
  bool operator()(const T* cam, const T* tag, T* r) const {
    const T cy = cos(tag[3]), sy = sin(tag[3]);
    const T cp = cos(tag[5]), sp = sin(tag[5]);
    const T cr = cos(tag[4]), sr = sin(tag[4]);
    // R = Rz(yaw) Ry(pitch) Rx(roll) applied to the local corner.
    const T lx = T(local_.x()), ly = T(local_.y()), lz = T(local_.z());
    const T x1 = lx, y1 = cr * ly - sr * lz, z1 = sr * ly + cr * lz;  // Rx
    const T x2 = cp * x1 + sp * z1, y2 = y1, z2 = -sp * x1 + cp * z1;  // Ry
    const T p_P[3] = {tag[0] + cy * x2 - sy * y2, tag[1] + sy * x2 + cy * y2, tag[2] + z2};
    T p_C[3];
    ceres::AngleAxisRotatePoint(cam, p_P, p_C);
    p_C[0] += cam[3];
    p_C[1] += cam[4];
    p_C[2] += cam[5];
    r[0] = T(k_.fx) * p_C[0] / p_C[2] + T(k_.cx) - T(uv_.x());
    r[1] = T(k_.fy) * p_C[1] / p_C[2] + T(k_.cy) - T(uv_.y());
    return true;
  }
  Vector3d local_;
  Vector2d uv_;
  PinholeIntrinsics k_;
};

struct Pose {  // X_C = R X_P + t
  Matrix3d R = Matrix3d::Identity();
  Vector3d t = Vector3d::Zero();
};

cv::Mat CameraMatrix(const PinholeIntrinsics& k) {
  return (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
}

// Pose of a planar point set (object → camera) by IPPE, the better of its two solutions.
bool PlanarPose(const std::vector<Vector3d>& obj, const std::vector<Vector2d>& img, const PinholeIntrinsics& k,
                Pose* out, double* rms_px) {
  if (obj.size() < 4) return false;
  std::vector<cv::Point3d> o;
  std::vector<cv::Point2d> p;
  for (size_t i = 0; i < obj.size(); ++i) {
    o.emplace_back(obj[i].x(), obj[i].y(), obj[i].z());
    p.emplace_back(img[i].x(), img[i].y());
  }
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat errs;
  try {
    const int n = cv::solvePnPGeneric(o, p, CameraMatrix(k), cv::Mat(), rvecs, tvecs, false, cv::SOLVEPNP_IPPE,
                                      cv::noArray(), cv::noArray(), errs);
    if (n < 1) return false;
  } catch (const cv::Exception&) {
    return false;
  }
  int best = 0;
  for (int i = 1; i < static_cast<int>(rvecs.size()); ++i) {
    if (errs.at<double>(i) < errs.at<double>(best)) best = i;
  }
  cv::Mat R;
  cv::Rodrigues(rvecs[best], R);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out->R(r, c) = R.at<double>(r, c);
    out->t(r) = tvecs[best].at<double>(r);
  }
  if (rms_px) *rms_px = errs.at<double>(best);
  return out->t.z() > 0;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double CircularMedian(const std::vector<double>& a) {
  // About the circular mean, then the median of the wrapped offsets.
  double s = 0, c = 0;
  for (double x : a) {
    s += std::sin(x);
    c += std::cos(x);
  }
  const double m = std::atan2(s, c);
  std::vector<double> d;
  for (double x : a) d.push_back(std::remainder(x - m, 2 * M_PI));
  return std::remainder(m + Median(d), 2 * M_PI);
}

}  // namespace

std::array<Vector3d, 4> TagCornersP(double size_m, const Vector3d& p, double yaw, double roll, double pitch) {
  const Matrix3d R = TagRotation(yaw, roll, pitch);
  std::array<Vector3d, 4> out;
  const auto local = LocalCorners(size_m);
  for (int i = 0; i < 4; ++i) out[i] = p + R * local[i];
  return out;
}

BundleCalibrationResult CalibrateBundle(const BundleCalibrationInput& in) {
  BundleCalibrationResult res;
  if (in.observations.empty()) {
    res.error = "no tag observations (no camera frames, or no tag detected in any)";
    return res;
  }
  if (!in.tag_size_m.count(in.master_id)) {
    res.error = "the master tag " + std::to_string(in.master_id) + " is not in the tag list";
    return res;
  }
  // Observations by frame, only of listed tags; views per tag.
  std::map<int32_t, std::vector<const TagObservation*>> by_frame;
  std::map<int32_t, int32_t> views;
  for (const TagObservation& o : in.observations) {
    if (!in.tag_size_m.count(o.tag_id)) continue;
    by_frame[o.frame].push_back(&o);
    ++views[o.tag_id];
  }
  if (!views.count(in.master_id)) {
    res.error = "the master tag " + std::to_string(in.master_id) + " is never seen";
    return res;
  }
  std::string few;
  for (const auto& [id, size] : in.tag_size_m) {
    if (views[id] < in.min_views_per_tag) few += (few.empty() ? "" : ", ") + std::to_string(id) + " (" + std::to_string(views[id]) + ")";
  }
  if (!few.empty()) {
    res.error = "too few views (need " + std::to_string(in.min_views_per_tag) + ") of tag(s) " + few;
    return res;
  }

  // ---- initialisation by chaining ------------------------------------------------------------
  std::map<int32_t, std::array<double, 6>> tag;  // x, y, z, yaw, roll, pitch
  tag[in.master_id] = {0, 0, 0, 0, 0, 0};
  std::map<int32_t, Pose> cam;
  for (bool grew = true; grew;) {
    grew = false;
    // Cameras that see placed tags: PnP on all their placed corners.
    for (const auto& [frame, obs] : by_frame) {
      std::vector<Vector3d> obj;
      std::vector<Vector2d> img;
      for (const TagObservation* o : obs) {
        auto it = tag.find(o->tag_id);
        if (it == tag.end()) continue;
        const auto& t = it->second;
        const auto c = TagCornersP(in.tag_size_m.at(o->tag_id), Vector3d(t[0], t[1], t[2]), t[3], t[4], t[5]);
        for (int i = 0; i < 4; ++i) {
          obj.push_back(c[i]);
          img.push_back(o->corners_px[i]);
        }
      }
      Pose p;
      if (!obj.empty() && PlanarPose(obj, img, in.camera, &p, nullptr)) cam[frame] = p;
    }
    // Unplaced tags seen by a placed camera: the median of their placements.
    std::map<int32_t, std::vector<std::array<double, 4>>> cand;
    for (const auto& [frame, obs] : by_frame) {
      auto ci = cam.find(frame);
      if (ci == cam.end()) continue;
      for (const TagObservation* o : obs) {
        if (tag.count(o->tag_id)) continue;
        const auto local = LocalCorners(in.tag_size_m.at(o->tag_id));
        Pose ct;
        if (!PlanarPose({local.begin(), local.end()}, {o->corners_px.begin(), o->corners_px.end()}, in.camera, &ct, nullptr)) {
          continue;
        }
        const Matrix3d R_PT = ci->second.R.transpose() * ct.R;
        const Vector3d p_PT = ci->second.R.transpose() * (ct.t - ci->second.t);
        cand[o->tag_id].push_back({p_PT.x(), p_PT.y(), p_PT.z(), std::atan2(R_PT(1, 0), R_PT(0, 0))});
      }
    }
    for (const auto& [id, c] : cand) {
      std::vector<double> x, y, z, yaw;
      for (const auto& e : c) {
        x.push_back(e[0]);
        y.push_back(e[1]);
        z.push_back(e[2]);
        yaw.push_back(e[3]);
      }
      tag[id] = {Median(x), Median(y), Median(z), CircularMedian(yaw), 0, 0};
      grew = true;
    }
  }
  std::string unreached;
  for (const auto& [id, size] : in.tag_size_m) {
    if (!tag.count(id)) unreached += (unreached.empty() ? "" : ", ") + std::to_string(id);
  }
  if (!unreached.empty()) {
    res.error = "tag(s) " + unreached + " are not connected to the master by any chain of co-visible tags";
    return res;
  }

  // ---- joint refinement ------------------------------------------------------------------------
  std::map<int32_t, std::array<double, 6>> cam_block;
  for (const auto& [frame, p] : cam) {
    const Eigen::AngleAxisd aa(p.R);
    const Vector3d r = aa.angle() * aa.axis();
    cam_block[frame] = {r.x(), r.y(), r.z(), p.t.x(), p.t.y(), p.t.z()};
  }
  struct Corner {
    int32_t frame, tag_id, index;
    ceres::ResidualBlockId id;
  };
  ceres::Solver::Summary summary;
  std::vector<Corner> corners;
  std::set<std::tuple<int32_t, int32_t, int>> out_set;  // (frame, tag, corner) dropped as outliers
  auto build_and_solve = [&](ceres::Problem* problem) {
    corners.clear();
    for (const auto& [frame, obs] : by_frame) {
      if (!cam_block.count(frame)) continue;
      for (const TagObservation* o : obs) {
        const auto local = LocalCorners(in.tag_size_m.at(o->tag_id));
        for (int i = 0; i < 4; ++i) {
          if (out_set.count({frame, o->tag_id, i})) continue;
          auto* cost = new ceres::AutoDiffCostFunction<CornerResidual, 2, 6, 6>(
              new CornerResidual(local[i], o->corners_px[i], in.camera));
          const auto id = problem->AddResidualBlock(cost, new ceres::HuberLoss(in.huber_px), cam_block[frame].data(),
                                                    tag[o->tag_id].data());
          corners.push_back({frame, o->tag_id, i, id});
        }
      }
    }
    for (auto& [id, t] : tag) {
      if (!problem->HasParameterBlock(t.data())) continue;
      if (id == in.master_id) {
        problem->SetParameterBlockConstant(t.data());
      } else if (!in.full_6dof) {
        problem->SetManifold(t.data(), new ceres::SubsetManifold(6, {4, 5}));  // flat tags: x, y, z, yaw
      }
    }
    ceres::Solver::Options opt;
    opt.linear_solver_type = ceres::SPARSE_SCHUR;
    opt.max_num_iterations = 100;
    opt.function_tolerance = 1e-10;
    opt.parameter_tolerance = 1e-10;
    opt.num_threads = 1;
    ceres::Solve(opt, problem, &summary);
    res.iterations += static_cast<int32_t>(summary.iterations.size());
    res.solve_s += summary.total_time_in_seconds;
  };
  auto residual_of = [&](ceres::Problem& problem, const Corner& c) {
    double r[2];
    double cost = 0;
    problem.EvaluateResidualBlock(c.id, false, &cost, r, nullptr);
    return Vector2d(r[0], r[1]);
  };
  ceres::Problem::Options popt;
  auto problem = std::make_unique<ceres::Problem>(popt);
  build_and_solve(problem.get());
  for (const Corner& c : corners) {
    if (residual_of(*problem, c).norm() > in.outlier_px) out_set.insert({c.frame, c.tag_id, c.index});
  }
  if (!out_set.empty()) {
    problem = std::make_unique<ceres::Problem>(popt);
    build_and_solve(problem.get());
  }
  if (summary.termination_type == ceres::FAILURE) {
    res.error = "the solver failed: " + summary.message;
    return res;
  }
  double sq = 0;
  for (const Corner& c : corners) sq += residual_of(*problem, c).squaredNorm();
  const int m = 2 * static_cast<int>(corners.size());
  const int n = 6 * static_cast<int>(cam_block.size()) + (in.full_6dof ? 6 : 4) * (static_cast<int>(tag.size()) - 1);
  res.corners_used = static_cast<int32_t>(corners.size());
  res.frames_used = static_cast<int32_t>(cam_block.size());
  res.outliers = static_cast<int32_t>(out_set.size());
  std::set<int32_t> of;
  for (const auto& [f, t, i] : out_set) of.insert(f);
  res.outlier_frames.assign(of.begin(), of.end());
  res.rms_px = std::sqrt(sq / std::max(m, 1));
  if (m <= n) {
    res.error = "degenerate: " + std::to_string(m) + " residuals for " + std::to_string(n) + " unknowns";
    return res;
  }
  const double s2 = std::max(sq / (m - n), in.corner_sigma_floor_px * in.corner_sigma_floor_px);  // px²

  // ---- uncertainty ---------------------------------------------------------------------------------
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::SPARSE_QR;
  copt.num_threads = 1;
  ceres::Covariance cov(copt);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (auto& [id, t] : tag) {
    if (id != in.master_id) blocks.emplace_back(t.data(), t.data());
  }
  const bool have_cov = cov.Compute(blocks, problem.get());
  for (auto& [id, t] : tag) {
    CalibratedTag ct;
    ct.id = id;
    ct.size_m = in.tag_size_m.at(id);
    ct.p_PT_m = Vector3d(t[0], t[1], t[2]);
    ct.yaw_rad = std::remainder(t[3], 2 * M_PI);
    ct.roll_rad = t[4];
    ct.pitch_rad = t[5];
    ct.views = views[id];
    if (id != in.master_id && have_cov) {
      double c[36];
      cov.GetCovarianceBlock(t.data(), t.data(), c);
      ct.sigma_p_m = Vector3d(std::sqrt(std::max(0.0, c[0] * s2)), std::sqrt(std::max(0.0, c[7] * s2)),
                              std::sqrt(std::max(0.0, c[14] * s2)));
      ct.sigma_yaw_rad = std::sqrt(std::max(0.0, c[21] * s2));
    }
    if (id == in.master_id) {
      res.tags.insert(res.tags.begin(), ct);
    } else {
      res.tags.push_back(ct);
    }
  }
  if (!have_cov) {
    res.error = "the covariance could not be computed (rank-deficient: too little motion between views?)";
    return res;
  }
  res.ok = true;
  return res;
}

}  // namespace roost::calibration
