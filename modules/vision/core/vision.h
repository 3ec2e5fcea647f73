// Vision-based precision landing (paper §III-B): rectification, AprilTag detection of the pad's
// tag bundle, bundle PnP (IPPE initialisation, Levenberg–Marquardt refinement) and a recursive
// least-squares pad filter with exponential forgetting. Pure library: Eigen, OpenCV (imgproc,
// calib3d) and libapriltag; no runtime includes.
//
// Frames: C camera (OpenCV: x right, y down, z optical axis); P pad (origin at the landing point,
// on the ground, x along the bundle's heading, z up); W site ENU; B body FLU.
// Pixel convention: OpenCV's (integer coordinates at pixel centres). libapriltag reports corners
// +0.5 px off that convention; the detector subtracts it.
// Tag corner order (libapriltag's, and the bundle layout's): in the tag's own frame (x right,
// y up, seen from above) (−s/2, −s/2), (+s/2, −s/2), (+s/2, +s/2), (−s/2, +s/2) — libapriltag
// states its corners in a frame with y down in the image, hence the reversal against the
// renderer's listing (found by projecting known poses).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace roost::vision {

struct Intrinsics {
  int32_t width = 752, height = 480;
  double fx = 315.5, fy = 315.5, cx = 375.5, cy = 239.5;
  double k1 = -0.25, k2 = 0.06, p1 = 0.0005, p2 = -0.0003;  // radial-tangential
};

struct BundleTag {
  int32_t id = 0;
  double size_m = 0.15;       // outer edge of the black border
  double x_m = 0, y_m = 0;    // centre in the pad frame
  double yaw_rad = 0;         // about the pad's z
};

struct BundleLayout {
  std::vector<BundleTag> tags;
  const BundleTag* Find(int32_t id) const;
  std::array<Eigen::Vector3d, 4> Corners(const BundleTag& t) const;  // in P, z = 0
};

// ---- rectification ----------------------------------------------------------------------------

// Undistortion maps built once for the whole image (to a pinhole with the same fx, fy, cx, cy);
// each frame remaps only the region it needs.
class Rectifier {
 public:
  explicit Rectifier(const Intrinsics& k);
  ~Rectifier();
  // Rectifies [x0, x0+w) × [y0, y0+h) of the distorted image into `out` (w × h, row-major).
  void Rectify(const uint8_t* image, int32_t x0, int32_t y0, int32_t w, int32_t h, uint8_t* out) const;

 private:
  struct Maps;
  std::unique_ptr<Maps> maps_;
  Intrinsics k_;
};

// A readout window of the sensor (CameraFrame's x0, y0, width, height): true when it lies on a
// sensor of the intrinsics' size and `bytes` is exactly its pixel count.
bool WindowOnSensor(const Intrinsics& k, int64_t x0, int64_t y0, int64_t w, int64_t h, size_t bytes);
// Places a window's w × h pixels at (x0, y0) of a sensor-sized image (k.width wide); what the
// window did not read out is black.
void PlaceWindow(const Intrinsics& k, const uint8_t* window, int64_t x0, int64_t y0, int64_t w, int64_t h,
                 uint8_t* sensor);

// ---- detection --------------------------------------------------------------------------------

struct DetectorParams {
  double min_decision_margin = 30.0;
  int32_t max_hamming = 1;
  double edge_margin_px = 4.0;   // a corner this close to the searched region's edge: clipped tag
  bool refine_edges = true;
  // libapriltag skips a region whose local black-to-white difference is below this. The tags'
  // is 150–210 DN at a normal exposure; the ground's texture and pixel noise rarely reach 50 DN
  // in a 4×4 tile, and letting them through (libapriltag's default is 5) made the full-frame
  // search 25–35 ms instead of 4–10 ms, for no additional detection (roost bench vision).
  int32_t min_white_black_diff_dn = 50;
};

struct TagDetection {
  int32_t id = 0;
  int32_t hamming = 0;
  double decision_margin = 0;
  std::array<Eigen::Vector2d, 4> corners_px{};  // rectified image, OpenCV convention
};

struct DetectStats {
  int32_t raw = 0;            // what libapriltag returned
  int32_t not_in_bundle = 0;  // tag36h11 ids the bundle does not have
  int32_t weak = 0;           // decision margin or Hamming distance out of limits
  int32_t clipped = 0;        // at the region's edge
};

class TagDetector {
 public:
  TagDetector(const DetectorParams& p, const BundleLayout& bundle);
  ~TagDetector();
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;
  // Detects in a w × h mono8 region (row stride `stride`) whose top-left pixel is (x0, y0) of
  // the rectified image; corners come back in full-image coordinates.
  std::vector<TagDetection> Detect(const uint8_t* region, int32_t w, int32_t h, int32_t stride,
                                   int32_t x0, int32_t y0, float decimate, DetectStats* stats) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  DetectorParams p_;
  BundleLayout bundle_;
};

// The region to search: the bounding box in the (rectified) image of the bundle placed at
// pad_W with heading pad_yaw, seen from the camera pose (R_WC, p_WC), grown by margin_px and
// clipped to the image. False when the bundle is not in view (or the box is under 32 px).
bool BundleRoi(const Intrinsics& k, const BundleLayout& bundle, const Eigen::Matrix3d& R_WC,
               const Eigen::Vector3d& p_WC, const Eigen::Vector3d& pad_W, double pad_yaw, int margin_px,
               int* x0, int* y0, int* w, int* h);

// Pixel coordinates in the distorted (raw) image of a point of the rectified image: the camera's
// radial-tangential model applied to its normalised coordinates.
Eigen::Vector2d DistortPixel(const Intrinsics& k, const Eigen::Vector2d& uv_rect);

// The raw-image rectangle a readout window must cover so that rectifying the rectified region
// [x0, x0+w) × [y0, y0+h) reads only pixels inside it: the bounding box of its border's
// distorted image, grown by margin_px (the rectifier's bilinear taps) and clipped to the sensor.
void RawWindowFor(const Intrinsics& k, int x0, int y0, int w, int h, int margin_px, int* rx0,
                  int* ry0, int* rw, int* rh);

// Decimation for the detector at a height above the pad: the smallest tag that can still be
// decoded (≥ 1.2 px per tag36h11 cell) keeps ≥ 3 px per cell after decimation; one of 1, 1.5,
// 2, 3, 4 (the factors libapriltag handles).
float ChooseDecimation(const BundleLayout& bundle, const Intrinsics& k, double height_m);

// ---- bundle PnP -------------------------------------------------------------------------------

struct PnpParams {
  double pixel_sigma = 0.4;      // corner noise for the covariance
  int32_t max_iterations = 20;
  double max_rms_px = 3.0;       // worse than this: rejected
};

struct PnpResult {
  bool ok = false;
  Eigen::Matrix3d R_CP = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_CP_m = Eigen::Vector3d::Zero();  // pad origin in C
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();  // (δθ, δt), left perturbation
  double rms_px = 0;
  int32_t tags = 0, corners = 0, iterations = 0;
  bool flip_resolved_by_prior = false;  // the two IPPE solutions were told apart by gravity
};

// Pose of the pad in the camera from every corner of every detected bundle tag (pinhole image,
// already rectified). `up_C` is the expected direction of the pad's normal (W up) in C from the
// vehicle's attitude, used to tell apart the two IPPE solutions of near fronto-parallel tags.
PnpResult SolveBundlePnP(const std::vector<TagDetection>& dets, const BundleLayout& bundle,
                         const Intrinsics& k, const Eigen::Vector3d& up_C, const PnpParams& p);

// Reprojection residuals (pixels, 2 per corner) and their Jacobian in the left perturbation
// (R ← Exp(δθ) R, t ← t + δt), exposed for the derivative test.
void PnpResiduals(const std::vector<Eigen::Vector3d>& p_P, const std::vector<Eigen::Vector2d>& uv,
                  const Intrinsics& k, const Eigen::Matrix3d& R_CP, const Eigen::Vector3d& t_CP,
                  Eigen::VectorXd* r, Eigen::MatrixXd* J);

// ---- pad filter -------------------------------------------------------------------------------

// Recursive least squares with exponential forgetting over the pad's position and yaw in W
// (roll and pitch zero): θ = (x, y, z, ψ). Between measurements the estimate holds and its
// covariance grows by 1/λ per step.
struct PadFilterParams {
  double forgetting = 0.85;         // λ per 20 Hz step (memory ≈ 0.33 s)
  double gate = 16.0;               // χ²(4) outlier threshold
  double min_sigma_m = 0.003;       // floor of the measurement σ (model error)
  double min_sigma_yaw_rad = 0.003;
  double valid_sigma_m = 0.05;      // valid while the position σ is below this ...
  int64_t valid_age_ns = 3'000'000'000;  // ... and the last accepted measurement is this recent
  int32_t min_measurements = 3;
  double max_sigma_m = 100.0;       // forgetting stops growing the covariance here
};

struct PadFilterState {
  bool initialised = false;
  Eigen::Vector4d theta = Eigen::Vector4d::Zero();
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  int64_t last_t_ns = -1;
  int32_t accepted = 0, rejected = 0;
  double last_nis = 0;
};

struct PadMeasurement {
  int64_t t_ns = 0;
  Eigen::Vector3d p_WP_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0;
  Eigen::Matrix4d R = Eigen::Matrix4d::Identity();  // covariance of (x, y, z, ψ)
};

// One 20 Hz step: forgets (covariance grows), then fuses the measurement if any. Returns true
// if a measurement was accepted.
bool StepPadFilter(const PadFilterParams& p, const PadMeasurement* m, PadFilterState* s);
bool PadValid(const PadFilterParams& p, const PadFilterState& s, int64_t now_ns);

// The pad measurement from a PnP solution and the vehicle's pose: T_WP = T_WB T_BC T_CP,
// with roll and pitch of the pad discarded; covariance from the PnP covariance plus the vehicle
// pose's share: `extra_sigma_m` (the estimator's position jitter between frames) and the attitude
// σ times the range (0.3° at 4 m is already 2 cm).
// The body pose dt_s after a navigation state, at its rates held constant (ω_B in the body, v_W in
// W): a frame's exposure falls up to half a 20 Hz step from the nearest state, and at 0.5 rad/s
// the nearest state alone would place it 0.7° off.
void PoseAfter(const Eigen::Vector3d& p_WB, const Eigen::Vector3d& v_W, const Eigen::Quaterniond& q_WB,
               const Eigen::Vector3d& omega_B, double dt_s, Eigen::Vector3d* p_out, Eigen::Quaterniond* q_out);

PadMeasurement PadInWorld(const PnpResult& r, const Eigen::Vector3d& p_WB, const Eigen::Quaterniond& q_WB,
                          const Eigen::Vector3d& p_BC, const Eigen::Matrix3d& R_BC, int64_t t_ns,
                          double extra_sigma_m, double attitude_sigma_rad);

// ---- the pad as an anchor while GPS is lost -------------------------------------------------

// While GPS aids the estimator, the pad filter tracks the pad in the estimator's frame, and its
// last GPS-aided estimate is kept. When GPS is lost, the estimate drifts with the IMU (1–2 m/s
// after half a minute), and a pad that followed it would walk the vehicle off the real pad. So
// the pad is held at that estimate (the anchor; without one, at the first valid estimate of the
// outage), and each sighting instead becomes a fix of the
// vehicle for the estimator: p_WB = anchor − (p_WP_measured − p_WB_estimated). Only the measured
// offset enters; it is rotated by the estimated attitude. The fix's σ is the measurement's plus
// the anchor's. The anchor's σ is its filter σ plus `anchor_extra_sigma_m`, because the
// GPS-aligned frame moves by the receiver's correlated error between sorties.
//
// The same hold lands on the pad rather than in GPS's frame (`nav.precision_landing`, the
// landing's descent on vision): the pad is held where the last GPS-aided estimate put it, and
// every sighting fixes the vehicle against it. The anchor's own error is the same in every fix of
// that descent, an offset of the frame the landing happens in rather than noise, so a landing
// fix carries only the measurement's σ plus `landing_extra_sigma_m`: the estimate then follows
// the tags, and GPS's white error no longer moves the vehicle relative to the pad (79 % of the
// calm landing variance, docs/ERROR_BUDGET.md).
struct PadAnchorParams {
  double anchor_extra_sigma_m = 0.5;
  int64_t max_age_ns = 3'600'000'000'000;  // an anchor older than an hour is not used
  bool precision_landing = true;           // hold the pad through a landing's descent on vision
  double landing_extra_sigma_m = 0.01;
};

struct PadAnchor {
  bool have = false;                 // a pad estimate to hold exists
  bool gps_aided = false;            // ... made while GPS aided (else: in this outage's frame)
  Eigen::Vector4d theta = Eigen::Vector4d::Zero();  // (x, y, z, ψ) then
  Eigen::Vector3d sigma_m = Eigen::Vector3d::Zero();
  int64_t t_ns = -1;
  bool active = false;               // GPS lost: the pad is held, sightings fix the vehicle
  int64_t fixes = 0;
  int32_t activations = 0;
};

// Before the pad filter's step: switches to anchored when GPS stops aiding and a recent anchor
// exists (the filter is then set to the anchor, so the pad the landing follows is the held
// one), back when GPS aids again. Returns whether this step is anchored (no filter step then).
bool PadAnchorStep(const PadAnchorParams& p, const PadFilterParams& fp, bool gps_aiding, int64_t now_ns,
                   PadFilterState* f, PadAnchor* a);
// After a filter step that accepted a measurement: a valid estimate becomes the anchor if GPS
// aids, or if GPS is lost and no usable anchor exists (the pad seen first in the outage: held
// from then on, the drift relative to the pad stops; the absolute offset is the drift so far, and
// such an anchor is dropped when GPS returns).
void NotePadEstimate(const PadAnchorParams& p, const PadFilterParams& fp, const PadFilterState& f, bool gps_aiding,
                     int64_t now_ns, PadAnchor* a);
// The estimator stepped its position by dp_W_m (a deliberate reset: a GPS jump accepted, a
// re-initialisation): the pad, a point in the estimator's frame, steps with it, as do the held
// anchor and the filter's last measurement time is kept. Without this the new frame's sightings
// are outliers to the old estimate and the landing follows a pad metres off (campaign
// 3700000 run 17: a 4.8 m step at 0.9 m in the descent, a 33° lunge and a crash).
void ShiftPadForReset(const Eigen::Vector3d& dp_W_m, PadFilterState* f, PadAnchor* a);
// The vehicle fix from a measurement while anchored (p_WB_m the estimate the measurement used).
// `landing`: a precision landing's fix (the measurement's σ, see PadAnchorParams).
void PadFixFromAnchor(const PadAnchorParams& p, const PadAnchor& a, const PadMeasurement& m, bool landing,
                      const Eigen::Vector3d& p_WB_m, Eigen::Vector3d* fix_p_WB_m, Eigen::Vector3d* fix_sigma_m);

}  // namespace roost::vision
