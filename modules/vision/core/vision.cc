#include "modules/vision/core/vision.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "modules/math/core/rotation.h"
#include "modules/vision/core/ippe.h"

namespace roost::vision {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

Matrix3d Skew(const Vector3d& v) {
  Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Matrix3d ExpSO3(const Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Matrix3d::Identity() + Skew(w);
  return dmath::QuatAxisAngle(a, w / a).toRotationMatrix();
}

Matrix3d RotZ(double yaw) { return dmath::RotYaw(yaw); }

struct Correspondences {
  std::vector<Vector3d> p_P;
  std::vector<Vector2d> uv;
};

Correspondences Collect(const std::vector<TagDetection>& dets, const BundleLayout& b, int32_t* tags) {
  Correspondences c;
  *tags = 0;
  for (const TagDetection& d : dets) {
    const BundleTag* t = b.Find(d.id);
    if (!t) continue;
    const auto corners = b.Corners(*t);
    for (int i = 0; i < 4; ++i) {
      c.p_P.push_back(corners[i]);
      c.uv.push_back(d.corners_px[i]);
    }
    ++*tags;
  }
  return c;
}

double Rms(const Eigen::VectorXd& r) {
  return r.size() > 0 ? std::sqrt(r.squaredNorm() / (static_cast<double>(r.size()) / 2.0)) : 0.0;
}

}  // namespace

// ---- bundle -----------------------------------------------------------------------------------

const BundleTag* BundleLayout::Find(int32_t id) const {
  for (const BundleTag& t : tags)
    if (t.id == id) return &t;
  return nullptr;
}

std::array<Vector3d, 4> BundleLayout::Corners(const BundleTag& t) const {
  const double h = t.size_m / 2;
  const Vector2d local[4] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};  // libapriltag's order
  const Eigen::Matrix2d r = dmath::Rot2(t.yaw_rad);
  std::array<Vector3d, 4> out;
  for (int i = 0; i < 4; ++i) {
    const Vector2d q = r * local[i] + Vector2d(t.x_m, t.y_m);
    out[i] = {q.x(), q.y(), 0.0};
  }
  return out;
}

// ---- rectification ----------------------------------------------------------------------------

struct Rectifier::Maps {
  cv::Mat map1, map2;  // CV_16SC2 + CV_16UC1: fixed-point maps, the fast remap path
};

Rectifier::Rectifier(const Intrinsics& k) : maps_(std::make_unique<Maps>()), k_(k) {
  // OpenCV would spread cv::remap over a thread pool of its own, one thread per core: threads no
  // schedule shows, competing with the 1 kHz tick thread. Where vision runs is the runtime's
  // choice (a LET worker); OpenCV runs on the calling thread.
  cv::setNumThreads(0);
  const cv::Mat K = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 4) << k.k1, k.k2, k.p1, k.p2);
  cv::initUndistortRectifyMap(K, D, cv::Mat(), K, cv::Size(k.width, k.height), CV_16SC2,
                              maps_->map1, maps_->map2);
}

Rectifier::~Rectifier() = default;

void Rectifier::Rectify(const uint8_t* image, int32_t x0, int32_t y0, int32_t w, int32_t h,
                        uint8_t* out) const {
  const cv::Mat src(k_.height, k_.width, CV_8UC1, const_cast<uint8_t*>(image));
  cv::Mat dst(h, w, CV_8UC1, out);
  const cv::Rect roi(x0, y0, w, h);
  cv::remap(src, dst, maps_->map1(roi), maps_->map2(roi), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar(0));
}

bool WindowOnSensor(const Intrinsics& k, int64_t x0, int64_t y0, int64_t w, int64_t h, size_t bytes) {
  return w >= 1 && h >= 1 && x0 >= 0 && y0 >= 0 && x0 + w <= k.width && y0 + h <= k.height &&
         bytes == static_cast<size_t>(w * h);
}

void PlaceWindow(const Intrinsics& k, const uint8_t* window, int64_t x0, int64_t y0, int64_t w, int64_t h,
                 uint8_t* sensor) {
  std::fill(sensor, sensor + static_cast<size_t>(k.width) * k.height, 0);
  for (int64_t r = 0; r < h; ++r) std::copy_n(window + r * w, w, sensor + (y0 + r) * k.width + x0);
}

// ---- detection --------------------------------------------------------------------------------

struct TagDetector::Impl {
  apriltag_family_t* family = nullptr;
  apriltag_detector_t* detector = nullptr;
};

TagDetector::TagDetector(const DetectorParams& p, const BundleLayout& bundle)
    : impl_(std::make_unique<Impl>()), p_(p), bundle_(bundle) {
  impl_->family = tag36h11_create();
  impl_->detector = apriltag_detector_create();
  apriltag_detector_add_family_bits(impl_->detector, impl_->family, std::max(0, p.max_hamming));
  impl_->detector->nthreads = 1;  // the tick is single-threaded; determinism too
  impl_->detector->quad_sigma = 0.0f;
  impl_->detector->refine_edges = p.refine_edges;
  impl_->detector->decode_sharpening = 0.25;
  impl_->detector->qtp.min_white_black_diff = p.min_white_black_diff_dn;
}

TagDetector::~TagDetector() {
  apriltag_detector_destroy(impl_->detector);
  tag36h11_destroy(impl_->family);
}

std::vector<TagDetection> TagDetector::Detect(const uint8_t* region, int32_t w, int32_t h,
                                              int32_t stride, int32_t x0, int32_t y0,
                                              float decimate, DetectStats* stats) const {
  std::vector<TagDetection> out;
  DetectStats st;
  if (!region || w < 16 || h < 16) {
    if (stats) *stats = st;
    return out;
  }
  impl_->detector->quad_decimate = std::max(1.0f, decimate);
  image_u8_t im{w, h, stride, const_cast<uint8_t*>(region)};
  zarray_t* found = apriltag_detector_detect(impl_->detector, &im);
  st.raw = zarray_size(found);
  for (int i = 0; i < zarray_size(found); ++i) {
    apriltag_detection_t* d = nullptr;
    zarray_get(found, i, &d);
    if (!bundle_.Find(d->id)) {
      ++st.not_in_bundle;
      continue;
    }
    if (d->hamming > p_.max_hamming || d->decision_margin < p_.min_decision_margin) {
      ++st.weak;
      continue;
    }
    TagDetection t;
    t.id = d->id;
    t.hamming = d->hamming;
    t.decision_margin = d->decision_margin;
    bool clipped = false;
    for (int c = 0; c < 4; ++c) {
      const double u = d->p[c][0], v = d->p[c][1];
      clipped = clipped || u < p_.edge_margin_px || v < p_.edge_margin_px ||
                u > w - 1 - p_.edge_margin_px || v > h - 1 - p_.edge_margin_px;
      // libapriltag's corners are +0.5 px off OpenCV's pixel-centre convention.
      t.corners_px[c] = Vector2d(u - 0.5 + x0, v - 0.5 + y0);
    }
    if (clipped) {
      ++st.clipped;
      continue;
    }
    out.push_back(t);
  }
  apriltag_detections_destroy(found);
  // Detection order from libapriltag depends on the image only; sort by id for a stable order.
  std::sort(out.begin(), out.end(), [](const TagDetection& a, const TagDetection& b) { return a.id < b.id; });
  if (stats) *stats = st;
  return out;
}

bool BundleRoi(const Intrinsics& k, const BundleLayout& b, const Matrix3d& R_WC, const Vector3d& p_WC,
               const Vector3d& pad_W, double pad_yaw, int margin, int* x0, int* y0, int* w, int* h) {
  const Matrix3d R_WP = RotZ(pad_yaw);
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (const BundleTag& t : b.tags) {
    for (const Vector3d& c : b.Corners(t)) {
      const Vector3d X = R_WC.transpose() * (pad_W + R_WP * c - p_WC);
      if (X.z() <= 0.05) continue;
      const double u = k.fx * X.x() / X.z() + k.cx, v = k.fy * X.y() / X.z() + k.cy;
      u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
    }
  }
  if (u1 < u0 || u1 < 0 || v1 < 0 || u0 > k.width || v0 > k.height) return false;
  *x0 = std::clamp(static_cast<int>(u0) - margin, 0, k.width - 1);
  *y0 = std::clamp(static_cast<int>(v0) - margin, 0, k.height - 1);
  *w = std::clamp(static_cast<int>(u1) + margin, 0, k.width) - *x0;
  *h = std::clamp(static_cast<int>(v1) + margin, 0, k.height) - *y0;
  return *w >= 32 && *h >= 32;
}

Vector2d DistortPixel(const Intrinsics& k, const Vector2d& uv) {
  const double x = (uv.x() - k.cx) / k.fx, y = (uv.y() - k.cy) / k.fy;
  const double r2 = x * x + y * y;
  const double radial = 1.0 + k.k1 * r2 + k.k2 * r2 * r2;
  const double xd = x * radial + 2 * k.p1 * x * y + k.p2 * (r2 + 2 * x * x);
  const double yd = y * radial + k.p1 * (r2 + 2 * y * y) + 2 * k.p2 * x * y;
  return {k.fx * xd + k.cx, k.fy * yd + k.cy};
}

void RawWindowFor(const Intrinsics& k, int x0, int y0, int w, int h, int margin, int* rx0, int* ry0,
                  int* rw, int* rh) {
  // The distortion bends straight edges, so the border is sampled, not just its corners.
  constexpr int kSamples = 8;
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  auto add = [&](double u, double v) {
    const Vector2d d = DistortPixel(k, {u, v});
    u0 = std::min(u0, d.x()), v0 = std::min(v0, d.y()), u1 = std::max(u1, d.x()), v1 = std::max(v1, d.y());
  };
  const double xa = x0, xb = x0 + w - 1, ya = y0, yb = y0 + h - 1;
  for (int i = 0; i <= kSamples; ++i) {
    const double f = static_cast<double>(i) / kSamples;
    add(xa + f * (xb - xa), ya);
    add(xa + f * (xb - xa), yb);
    add(xa, ya + f * (yb - ya));
    add(xb, ya + f * (yb - ya));
  }
  *rx0 = std::clamp(static_cast<int>(std::floor(u0)) - margin, 0, k.width - 1);
  *ry0 = std::clamp(static_cast<int>(std::floor(v0)) - margin, 0, k.height - 1);
  *rw = std::clamp(static_cast<int>(std::ceil(u1)) + 1 + margin, *rx0 + 1, k.width) - *rx0;
  *rh = std::clamp(static_cast<int>(std::ceil(v1)) + 1 + margin, *ry0 + 1, k.height) - *ry0;
}

float ChooseDecimation(const BundleLayout& b, const Intrinsics& k, double height_m) {
  const double h = std::max(height_m, 0.2);
  double cell_px = 0.0;  // of the smallest decodable tag
  for (const BundleTag& t : b.tags) {
    const double px = k.fx * (t.size_m / 8.0) / h;  // tag36h11: 8 cells across the black border
    if (px >= 1.2 && (cell_px == 0.0 || px < cell_px)) cell_px = px;
  }
  // libapriltag decimates by integer factors, and by 1.5 as its one special case (2.5 and 3.5
  // lost every 48 cm tag in the bench).
  float best = 1.0f;
  for (const float d : {1.5f, 2.0f, 3.0f, 4.0f})
    if (cell_px / d >= 3.0) best = d;
  return best;
}

// ---- PnP ----------------------------------------------------------------------------------------

void PnpResiduals(const std::vector<Vector3d>& p_P, const std::vector<Vector2d>& uv, const Intrinsics& k,
                  const Matrix3d& R, const Vector3d& t, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
  const int n = static_cast<int>(p_P.size());
  r->resize(2 * n);
  if (J) J->resize(2 * n, 6);
  for (int i = 0; i < n; ++i) {
    const Vector3d Rp = R * p_P[i];
    const Vector3d X = Rp + t;
    const double iz = 1.0 / X.z();
    (*r)(2 * i) = k.fx * X.x() * iz + k.cx - uv[i].x();
    (*r)(2 * i + 1) = k.fy * X.y() * iz + k.cy - uv[i].y();
    if (!J) continue;
    Eigen::Matrix<double, 2, 3> dpi;
    dpi << k.fx * iz, 0, -k.fx * X.x() * iz * iz, 0, k.fy * iz, -k.fy * X.y() * iz * iz;
    J->block<2, 3>(2 * i, 0) = dpi * (-Skew(Rp));  // X = Exp(δθ) R p + t
    J->block<2, 3>(2 * i, 3) = dpi;
  }
}

PnpResult SolveBundlePnP(const std::vector<TagDetection>& dets, const BundleLayout& bundle,
                         const Intrinsics& k, const Vector3d& up_C, const PnpParams& p) {
  PnpResult res;
  const Correspondences c = Collect(dets, bundle, &res.tags);
  res.corners = static_cast<int32_t>(c.p_P.size());
  if (res.tags == 0) return res;
  // Candidates: both IPPE solutions of every tag, expressed as the pad's pose.
  struct Candidate {
    Matrix3d R;
    Vector3d t;
    double rms;
    bool upright;
  };
  std::vector<Candidate> cand;
  Eigen::VectorXd r;
  for (const TagDetection& d : dets) {
    const BundleTag* tag = bundle.Find(d.id);
    if (!tag) continue;
    std::array<IppePose, 2> sols;
    const int n_sol = IppeSquare(d.corners_px, tag->size_m / 2, k.fx, k.fy, k.cx, k.cy, &sols);
    for (int s = 0; s < n_sol; ++s) {
      // IPPE's square is (−h, h), (h, h), (h, −h), (−h, −h) in its own frame; against our corner
      // order that frame is the tag frame turned 180° about x (y and z reversed).
      const Matrix3d R_CT = sols[s].R_CT * Eigen::Vector3d(1, -1, -1).asDiagonal();
      const Vector3d t_CT = sols[s].t_CT_m;
      // T_CP = T_CT · T_TP, with T_PT = (Rz(yaw), (x, y, 0)).
      const Matrix3d R_PT = RotZ(tag->yaw_rad);
      const Vector3d p_PT(tag->x_m, tag->y_m, 0.0);
      Candidate cd;
      cd.R = R_CT * R_PT.transpose();
      cd.t = t_CT - cd.R * p_PT;
      PnpResiduals(c.p_P, c.uv, k, cd.R, cd.t, &r, nullptr);
      cd.rms = Rms(r);
      // The pad's normal must point back at the camera, near where the attitude says it is.
      const Vector3d n = cd.R.col(2);
      cd.upright = up_C.norm() < 0.5 || n.dot(up_C.normalized()) > dmath::Cos(30.0 * M_PI / 180.0);
      cand.push_back(cd);
    }
  }
  if (cand.empty()) return res;
  const auto best_any = std::min_element(cand.begin(), cand.end(), [](const Candidate& a, const Candidate& b) { return a.rms < b.rms; });
  const Candidate* best = nullptr;
  for (const Candidate& cd : cand)
    if (cd.upright && (!best || cd.rms < best->rms)) best = &cd;
  if (!best) return res;  // every solution contradicts gravity: not the pad, or not upright
  res.flip_resolved_by_prior = !best_any->upright;
  Matrix3d R = best->R;
  Vector3d t = best->t;
  // Levenberg–Marquardt on all corners.
  Eigen::MatrixXd J;
  PnpResiduals(c.p_P, c.uv, k, R, t, &r, &J);
  double cost = r.squaredNorm(), lambda = 1e-3;
  for (int it = 0; it < p.max_iterations; ++it) {
    res.iterations = it + 1;
    const Eigen::Matrix<double, 6, 6> A = J.transpose() * J;
    const Eigen::Matrix<double, 6, 1> g = J.transpose() * r;
    Eigen::Matrix<double, 6, 6> Ad = A;
    Ad.diagonal() += lambda * A.diagonal().cwiseMax(1e-9);
    const Eigen::Matrix<double, 6, 1> dx = Ad.ldlt().solve(-g);
    const Matrix3d R2 = ExpSO3(dx.head<3>()) * R;
    const Vector3d t2 = t + dx.tail<3>();
    Eigen::VectorXd r2;
    PnpResiduals(c.p_P, c.uv, k, R2, t2, &r2, nullptr);
    const double cost2 = r2.squaredNorm();
    if (cost2 < cost) {
      R = R2;
      t = t2;
      cost = cost2;
      lambda = std::max(lambda * 0.3, 1e-9);
      PnpResiduals(c.p_P, c.uv, k, R, t, &r, &J);
      if (dx.norm() < 1e-10) break;
    } else {
      lambda *= 10;
      if (lambda > 1e6) break;
    }
  }
  Eigen::JacobiSVD<Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  R = svd.matrixU() * svd.matrixV().transpose();  // back onto SO(3)
  res.R_CP = R;
  res.t_CP_m = t;
  res.rms_px = Rms(r);
  const Eigen::Matrix<double, 6, 6> info = J.transpose() * J / (p.pixel_sigma * p.pixel_sigma);
  res.cov = info.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  res.ok = res.rms_px <= p.max_rms_px && t.z() > 0 && res.cov.allFinite();
  return res;
}

// ---- pad filter ---------------------------------------------------------------------------------

bool StepPadFilter(const PadFilterParams& p, const PadMeasurement* m, PadFilterState* s) {
  if (s->initialised) {
    s->P /= p.forgetting;  // forget: the old information counts less
    // ... but not without bound: between landings (minutes without a frame) 1/λ^n would
    // overflow to inf and poison the next fix with NaN.
    const double worst = s->P.diagonal().maxCoeff();
    if (worst > p.max_sigma_m * p.max_sigma_m) s->P *= p.max_sigma_m * p.max_sigma_m / worst;
  }
  if (!m) return false;
  Eigen::Matrix4d R = m->R;
  R(0, 0) = std::max(R(0, 0), p.min_sigma_m * p.min_sigma_m);
  R(1, 1) = std::max(R(1, 1), p.min_sigma_m * p.min_sigma_m);
  R(2, 2) = std::max(R(2, 2), p.min_sigma_m * p.min_sigma_m);
  R(3, 3) = std::max(R(3, 3), p.min_sigma_yaw_rad * p.min_sigma_yaw_rad);
  const Eigen::Vector4d z(m->p_WP_m.x(), m->p_WP_m.y(), m->p_WP_m.z(), m->yaw_rad);
  if (!s->initialised) {
    s->theta = z;
    s->P = R;
    s->initialised = true;
    s->last_t_ns = m->t_ns;
    s->accepted = 1;
    return true;
  }
  Eigen::Vector4d y = z - s->theta;
  y(3) = std::remainder(y(3), 2 * M_PI);
  const Eigen::Matrix4d S = s->P + R;
  const Eigen::LDLT<Eigen::Matrix4d> ldlt(S);
  s->last_nis = y.dot(ldlt.solve(y));
  if (s->accepted >= p.min_measurements && s->last_nis > p.gate) {
    ++s->rejected;
    return false;
  }
  const Eigen::Matrix4d K = s->P * ldlt.solve(Eigen::Matrix4d::Identity());
  s->theta += K * y;
  s->theta(3) = std::remainder(s->theta(3), 2 * M_PI);
  s->P = (Eigen::Matrix4d::Identity() - K) * s->P;
  s->P = 0.5 * (s->P + s->P.transpose()).eval();
  s->last_t_ns = m->t_ns;
  ++s->accepted;
  return true;
}

bool PadValid(const PadFilterParams& p, const PadFilterState& s, int64_t now_ns) {
  return s.initialised && s.accepted >= p.min_measurements &&
         std::sqrt(std::max(s.P(0, 0), s.P(1, 1))) < p.valid_sigma_m &&
         now_ns - s.last_t_ns <= p.valid_age_ns;
}

void PoseAfter(const Eigen::Vector3d& p_WB, const Eigen::Vector3d& v_W, const Eigen::Quaterniond& q_WB,
               const Eigen::Vector3d& omega_B, double dt_s, Eigen::Vector3d* p_out, Eigen::Quaterniond* q_out) {
  *q_out = (q_WB * dmath::QuatRotationVector(omega_B * dt_s)).normalized();
  *p_out = p_WB + v_W * dt_s;
}

PadMeasurement PadInWorld(const PnpResult& r, const Vector3d& p_WB, const Eigen::Quaterniond& q_WB,
                          const Vector3d& p_BC, const Matrix3d& R_BC, int64_t t_ns, double extra_sigma_m,
                          double attitude_sigma_rad) {
  PadMeasurement m;
  m.t_ns = t_ns;
  const Matrix3d R_WC = q_WB.toRotationMatrix() * R_BC;
  const Vector3d p_WC = p_WB + q_WB * p_BC;
  const Matrix3d R_WP = R_WC * r.R_CP;
  m.p_WP_m = p_WC + R_WC * r.t_CP_m;
  m.yaw_rad = dmath::Atan2(R_WP(1, 0), R_WP(0, 0));
  m.R.setZero();
  m.R.topLeftCorner<3, 3>() = R_WC * r.cov.bottomRightCorner<3, 3>() * R_WC.transpose();
  m.R(3, 3) = (R_WC * r.cov.topLeftCorner<3, 3>() * R_WC.transpose())(2, 2);
  const double range = r.t_CP_m.norm();
  const double pose_var = extra_sigma_m * extra_sigma_m + (attitude_sigma_rad * range) * (attitude_sigma_rad * range);
  m.R.topLeftCorner<3, 3>() += pose_var * Matrix3d::Identity();
  m.R(3, 3) += attitude_sigma_rad * attitude_sigma_rad;
  return m;
}

bool PadAnchorStep(const PadAnchorParams& p, const PadFilterParams& fp, bool gps_aiding, int64_t now_ns,
                   PadFilterState* f, PadAnchor* a) {
  if (gps_aiding) {
    a->active = false;
    if (!a->gps_aided) a->have = false;  // held in a drifted frame: of no use once GPS is back
    return false;
  }
  if (!a->active) {
    if (!a->have || now_ns - a->t_ns > p.max_age_ns) return false;
    a->active = true;
    ++a->activations;
    f->initialised = true;
    f->theta = a->theta;
    f->P.setZero();
    for (int i = 0; i < 3; ++i) f->P(i, i) = a->sigma_m[i] * a->sigma_m[i];
    f->P(3, 3) = 1e-4;
    f->accepted = std::max(f->accepted, fp.min_measurements);
  }
  return true;
}

void ShiftPadForReset(const Eigen::Vector3d& dp_W_m, PadFilterState* f, PadAnchor* a) {
  if (f->initialised) f->theta.head<3>() += dp_W_m;
  // An anchor held in GPS's frame moves with the frame; one held in an outage's drifted frame
  // moves with it too (the reset is a step of that same frame).
  if (a->have) a->theta.head<3>() += dp_W_m;
}

void NotePadEstimate(const PadAnchorParams& p, const PadFilterParams& fp, const PadFilterState& f, bool gps_aiding,
                     int64_t now_ns, PadAnchor* a) {
  if (!PadValid(fp, f, now_ns)) return;
  if (!gps_aiding && a->have && now_ns - a->t_ns <= p.max_age_ns) return;  // a usable anchor is held
  a->have = true;
  a->gps_aided = gps_aiding;
  a->theta = f.theta;
  a->sigma_m = f.P.diagonal().head<3>().cwiseMax(0.0).cwiseSqrt();
  a->t_ns = now_ns;
}

void PadFixFromAnchor(const PadAnchorParams& p, const PadAnchor& a, const PadMeasurement& m, bool landing,
                      const Vector3d& p_WB_m, Vector3d* fix_p_WB_m, Vector3d* fix_sigma_m) {
  *fix_p_WB_m = a.theta.head<3>() - (m.p_WP_m - p_WB_m);
  for (int i = 0; i < 3; ++i) {
    const double s = landing ? p.landing_extra_sigma_m * p.landing_extra_sigma_m + m.R(i, i)
                             : a.sigma_m[i] * a.sigma_m[i] + p.anchor_extra_sigma_m * p.anchor_extra_sigma_m + m.R(i, i);
    (*fix_sigma_m)[i] = std::sqrt(s);
  }
}

}  // namespace roost::vision
