#include "modules/vision/vision_module.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "modules/estimator/msgs.h"
#include "modules/io/msgs.h"
#include "modules/math/core/rotation.h"
#include "modules/vision/core/flow.h"
#include "modules/vision/core/vision.h"
#include "modules/vision/msgs.h"

namespace roost {

template <>
struct Reflection<vision::Intrinsics> {
  static constexpr std::string_view kTypeName = "roost.vision.Intrinsics";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "width", s.width, {.unit = "px", .min = 16, .max = 8192});
    v(2, "height", s.height, {.unit = "px", .min = 16, .max = 8192});
    v(3, "fx", s.fx, {.unit = "px", .min = 1, .max = 1e5});
    v(4, "fy", s.fy, {.unit = "px", .min = 1, .max = 1e5});
    v(5, "cx", s.cx, {.unit = "px", .min = 0, .max = 8192});
    v(6, "cy", s.cy, {.unit = "px", .min = 0, .max = 8192});
    v(7, "k1", s.k1, {.min = -2, .max = 2});
    v(8, "k2", s.k2, {.min = -2, .max = 2});
    v(9, "p1", s.p1, {.min = -1, .max = 1});
    v(10, "p2", s.p2, {.min = -1, .max = 1});
  }
};

template <>
struct Reflection<vision::BundleTag> {
  static constexpr std::string_view kTypeName = "roost.vision.BundleTag";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "id", s.id, {.min = 0, .max = 586, .doc = "tag36h11 id"});
    v(2, "size_m", s.size_m, {.unit = "m", .min = 0.01, .max = 5});
    v(3, "x_m", s.x_m, {.unit = "m", .min = -10, .max = 10});
    v(4, "y_m", s.y_m, {.unit = "m", .min = -10, .max = 10});
    v(5, "yaw_rad", s.yaw_rad, {.unit = "rad", .min = -7, .max = 7});
  }
};

template <>
struct Reflection<vision::PadAnchor> {
  static constexpr std::string_view kTypeName = "roost.vision.PadAnchor";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "have", s.have);
    v(2, "theta", s.theta);
    v(3, "sigma_m", s.sigma_m, {.unit = "m"});
    v(4, "t_ns", s.t_ns, {.unit = "ns"});
    v(5, "active", s.active);
    v(6, "fixes", s.fixes);
    v(7, "activations", s.activations);
    v(8, "gps_aided", s.gps_aided);
  }
};

template <>
struct Reflection<vision::PadFilterState> {
  static constexpr std::string_view kTypeName = "roost.vision.PadFilterState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "initialised", s.initialised);
    v(2, "theta", s.theta);
    v(3, "P", s.P);
    v(4, "last_t_ns", s.last_t_ns, {.unit = "ns"});
    v(5, "accepted", s.accepted);
    v(6, "rejected", s.rejected);
    v(7, "last_nis", s.last_nis);
  }
};

namespace vision {
namespace {

struct PadModuleParams {
  Intrinsics camera;
  Eigen::Vector3d p_BC_m{0.0, 0.0, -0.06};  // camera in the body
  Eigen::Vector3d rpy_BC_rad{M_PI, 0.0, -M_PI / 2};  // z-y-x: optical axis down, image up = forward
  // The bundle (calibration file; the real pad's layout by default). The landing point is the
  // pad frame's origin.
  std::vector<BundleTag> bundle = {{5, 0.15, -0.2541, 0.4854, 0.0},
                                   {11, 0.15, 0.0421, 0.4854, 0.0},
                                   {16, 0.15, 0.3211, 0.4854, 0.0},
                                   {25, 0.48, 0.0336, 0.9046, M_PI / 2}};
  Eigen::Vector3d pad_prior_W_m{0.0, 0.0, 0.0};  // where the pad is expected before any fix
  double roi_margin_px = 40.0;
  double min_decision_margin = 30.0;
  int32_t max_hamming = 1;
  double pixel_sigma = 0.4;
  // Short memory (≈ 0.3 s): the pad is fixed, but the estimator's own position wanders with the
  // GPS, and what the landing needs is the pad relative to the estimate now.
  double forgetting = 0.85;
  double valid_sigma_m = 0.05;
  double pose_jitter_sigma_m = 0.02;       // estimator position noise between frames
  double min_attitude_sigma_rad = 0.003;   // floor under the estimator's reported attitude σ
  // Readout window (area of interest): while tracking, ask the camera for only the region where
  // the bundle will be in the next frame, grown by what the view can move in a frame and by the
  // pad estimate's error (the search region is cut to it).
  bool readout_window = true;
  double window_margin_px = 32.0;
  double window_lead_s = 0.05;  // one frame at 20 Hz: where the camera will be at the next frame
  PadAnchorParams anchor;
  int32_t min_white_black_diff_dn = 50;  // DetectorParams: regions of less local contrast are skipped
  // A frame stamped t shows the scene at t − this (exposure to stamp: the sensor's readout and
  // the USB transfer); `roost calibrate camera-mount` measures it. 0: the stamp is the exposure.
  int64_t camera_time_offset_ns = 0;
  // Ground velocity from consecutive full frames while GPS is lost (core/flow.h).
  bool flow = true;
  FlowParams flow_params;
  static constexpr std::string_view kTypeName = "roost.vision.PadModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "camera", s.camera);
    v(2, "p_BC_m", s.p_BC_m, {.unit = "m", .min = -2, .max = 2});
    v(3, "rpy_BC_rad", s.rpy_BC_rad, {.unit = "rad", .min = -7, .max = 7, .doc = "camera rotation in the body, z-y-x"});
    v(4, "bundle", s.bundle);
    v(5, "pad_prior_W_m", s.pad_prior_W_m, {.unit = "m", .min = -1e4, .max = 1e4});
    v(6, "roi_margin_px", s.roi_margin_px, {.unit = "px", .min = 0, .max = 1000});
    v(7, "min_decision_margin", s.min_decision_margin, {.min = 0, .max = 500});
    v(8, "max_hamming", s.max_hamming, {.min = 0, .max = 2});
    v(9, "pixel_sigma", s.pixel_sigma, {.unit = "px", .min = 0.01, .max = 10});
    v(10, "forgetting", s.forgetting, {.min = 0.5, .max = 1});
    v(11, "valid_sigma_m", s.valid_sigma_m, {.unit = "m", .min = 0.001, .max = 10});
    v(12, "pose_jitter_sigma_m", s.pose_jitter_sigma_m, {.unit = "m", .min = 0, .max = 10});
    v(13, "min_attitude_sigma_rad", s.min_attitude_sigma_rad, {.unit = "rad", .min = 0, .max = 1});
    v(14, "readout_window", s.readout_window, {.doc = "ask the camera for the bundle's window while tracking"});
    v(15, "window_margin_px", s.window_margin_px, {.unit = "px", .min = 0, .max = 1000,
                                                    .doc = "around the bundle's predicted box"});
    v(16, "window_lead_s", s.window_lead_s, {.unit = "s", .min = 0, .max = 1, .doc = "frame interval"});
    v(17, "anchor_extra_sigma_m", s.anchor.anchor_extra_sigma_m, {.unit = "m", .min = 0, .max = 10,
        .doc = "GPS lost: the held pad's σ beyond its filter σ (the receiver's error between sorties)"});
    v(18, "anchor_max_age_ns", s.anchor.max_age_ns, {.unit = "ns", .min = 1e9, .max = 1e14,
        .doc = "GPS lost: a held pad older than this is not used"});
    v(24, "precision_landing", s.anchor.precision_landing,
      {.doc = "the landing's descent on vision holds the pad and fixes the vehicle against it (GPS aiding)"});
    v(25, "landing_extra_sigma_m", s.anchor.landing_extra_sigma_m, {.unit = "m", .min = 0, .max = 10,
        .doc = "a precision landing's fix: σ beyond the measurement's"});
    v(19, "min_white_black_diff_dn", s.min_white_black_diff_dn, {.unit = "DN", .min = 1, .max = 255,
        .doc = "regions of less local black-to-white contrast are not searched for tags (the tags': 150-210 DN)"});
    v(20, "camera_time_offset_ns", s.camera_time_offset_ns, {.unit = "ns", .min = -1e8, .max = 1e8,
        .doc = "a frame stamped t shows the scene at t - this (roost calibrate camera-mount)"});
    v(21, "flow", s.flow, {.doc = "GPS lost: the ground velocity from consecutive full frames (optical flow)"});
    v(22, "flow_match_sigma_px", s.flow_params.match_sigma_px, {.unit = "px", .min = 0.05, .max = 20,
        .doc = "1σ of the flow's matched shift"});
    v(23, "flow_search_px", s.flow_params.search_px, {.unit = "px", .min = 2, .max = 40,
        .doc = "flow search, in pixels of the 4x shrunk frame, around the rotation's prediction"});
  }
};

struct PadModuleState {
  PadFilterState filter;
  VisionStatus status;
  int64_t frame_seq = 0;
  double last_rms_px = 0.0;
  int32_t last_tags = 0;
  io::CameraWindow window;  // the readout window last asked for
  PadAnchor anchor;
  // The navigation state at each of the last steps: a frame is placed in the world with the pose
  // of its exposure, not of the step that processes it (the camera's and vision's latency).
  std::vector<estimator::NavState> nav_history;
  // The last full frame shrunk for the flow, with its exposure's time, attitude and height.
  Blob flow_frame;
  int64_t flow_t_ns = -1;
  Eigen::Quaterniond flow_q_WC = Eigen::Quaterniond::Identity();
  double flow_height_m = 0.0;
  // The estimator's reset counter the pad was last expressed against (-1: not yet seen).
  int32_t nav_reset_counter = -1;
  int64_t nav_resets_unshifted = 0;  // more than one reset between two steps: the pad dropped
  static constexpr std::string_view kTypeName = "roost.vision.PadModuleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "filter", s.filter);
    v(2, "status", s.status);
    v(3, "frame_seq", s.frame_seq);
    v(4, "last_rms_px", s.last_rms_px, {.unit = "px"});
    v(5, "last_tags", s.last_tags);
    v(6, "window", s.window);
    v(7, "anchor", s.anchor);
    v(8, "nav_history", s.nav_history);
    v(9, "flow_frame", s.flow_frame);
    v(10, "flow_t_ns", s.flow_t_ns, {.unit = "ns"});
    v(11, "flow_q_WC", s.flow_q_WC);
    v(12, "flow_height_m", s.flow_height_m, {.unit = "m"});
    v(13, "nav_reset_counter", s.nav_reset_counter);
    v(14, "nav_resets_unshifted", s.nav_resets_unshifted);
  }
};

Eigen::Matrix3d FromRpy(const Eigen::Vector3d& rpy) {
  return dmath::QuatRpy(rpy).toRotationMatrix();
}

class PadModule final : public StatefulModule<PadModuleState> {
 public:
  explicit PadModule(ModuleInit& init)
      : p_(init.Params<PadModuleParams>()),
        layout_{p_.bundle},
        R_BC_(FromRpy(p_.rpy_BC_rad)),
        rect_(p_.camera),
        detector_(DetectorParams{p_.min_decision_margin, p_.max_hamming, 4.0, true, p_.min_white_black_diff_dn},
                  layout_),
        rectified_(static_cast<size_t>(p_.camera.width) * p_.camera.height),  // once, not per frame
        sensor_(rectified_.size()) {
    filter_params_.forgetting = p_.forgetting;
    filter_params_.valid_sigma_m = p_.valid_sigma_m;
    init.Declare("camera", &camera_);
    init.Declare("nav", &nav_);
    init.Declare("pad", &pad_);
    init.Declare("status", &status_);
    init.Declare("window", &window_);
    init.Declare("fix", &fix_);
    init.Declare("flow", &flow_);
  }

  void Step(const TickContext& ctx) override {
    RememberNav();
    FollowNavReset();
    const PadMeasurement* m = nullptr;
    PadMeasurement meas;
    if (camera_.seq() != state_.frame_seq) {
      state_.frame_seq = camera_.seq();
      if (Process(ctx, &meas)) m = &meas;
    }
    const estimator::NavState& nav = nav_.Get();
    // A precision landing holds the pad like an outage does, in GPS's frame (see PadAnchorParams).
    const bool landing = p_.anchor.precision_landing && nav.precision_landing && nav.gps_aiding;
    if (PadAnchorStep(p_.anchor, filter_params_, nav.gps_aiding && !landing, ctx.t_ns, &state_.filter,
                      &state_.anchor)) {
      // GPS lost, or landing: the pad holds still and the sighting fixes the vehicle instead.
      if (m) {
        estimator::PadFix& fx = fix_.Mutable();
        fx.t_ns = m->t_ns;
        PadFixFromAnchor(p_.anchor, state_.anchor, *m, landing, meas_p_WB_, &fx.p_WB_m, &fx.sigma_m);
        fix_.Commit(ctx);
        state_.filter.last_t_ns = m->t_ns;  // seen: the held pad stays valid
        ++state_.anchor.fixes;
      }
    } else if (StepPadFilter(filter_params_, m, &state_.filter)) {
      NotePadEstimate(p_.anchor, filter_params_, state_.filter, nav.gps_aiding, ctx.t_ns, &state_.anchor);
    }
    RequestWindow(ctx);
    state_.status.t_ns = ctx.t_ns;
    status_.Write(state_.status, ctx);
    const PadFilterState& f = state_.filter;
    PadEstimate& e = pad_.Mutable();
    e.t_ns = ctx.t_ns;
    e.initialised = f.initialised;
    e.valid = PadValid(filter_params_, f, ctx.t_ns);
    e.p_WP_m = f.theta.head<3>();
    e.yaw_rad = f.theta(3);
    e.sigma_p_m = f.P.diagonal().head<3>().cwiseMax(0.0).cwiseSqrt();
    e.sigma_yaw_rad = std::sqrt(std::max(0.0, f.P(3, 3)));
    e.age_s = f.initialised ? static_cast<double>(ctx.t_ns - f.last_t_ns) * 1e-9 : 0.0;
    e.quality_rms_px = state_.last_rms_px;
    e.tags_seen = state_.last_tags;
    e.accepted = f.accepted;
    e.rejected = f.rejected;
    e.frame_t_ns = m ? m->t_ns : 0;
    e.frame_height_m = m ? meas_p_WB_.z() - m->p_WP_m.z() : 0.0;
    pad_.Commit(ctx);
  }

 private:
  bool Process(const TickContext& ctx, PadMeasurement* out) {
    VisionStatus& st = state_.status;
    ++st.frames;
    const io::CameraFrame& fr = camera_.Get();
    const Intrinsics& k = p_.camera;
    const int64_t fw = fr.width, fh = fr.height, fx0 = fr.x0, fy0 = fr.y0;
    if (!WindowOnSensor(k, fx0, fy0, fw, fh, fr.pixels.bytes.size())) {
      ++st.frames_rejected;  // off the sensor or truncated: nothing in it can be trusted
      return false;
    }
    const int64_t t_exposure_ns = fr.t_ns - p_.camera_time_offset_ns;
    const estimator::NavState* at = NavAt(t_exposure_ns);
    if (!at) {
      ++st.frames_without_nav;  // exposed before the history, or across an estimator reset
      return false;
    }
    if (at->status != 2 && at->status != 3) {
      ++st.frames_without_nav;
      return false;
    }
    estimator::NavState nav = *at;  // moved to the exposure at its rates
    PoseAfter(at->p_WB_m, at->v_W_mps, at->q_WB, at->omega_B_radps, static_cast<double>(t_exposure_ns - at->t_ns) * 1e-9,
              &nav.p_WB_m, &nav.q_WB);
    const Eigen::Matrix3d R_WC = nav.q_WB.toRotationMatrix() * R_BC_;
    const Eigen::Vector3d p_WC = nav.p_WB_m + nav.q_WB * p_.p_BC_m;
    // Where to look: the pad filter's estimate while it is fresh, else search the whole frame.
    const bool fresh = Fresh(ctx);
    const Eigen::Vector3d pad_W = fresh ? Eigen::Vector3d(state_.filter.theta.head<3>()) : p_.pad_prior_W_m;
    const double pad_yaw = fresh ? state_.filter.theta(3) : 0.0;
    int x0 = 0, y0 = 0, w = k.width, h = k.height;
    if (fresh && BundleRoi(k, layout_, R_WC, p_WC, pad_W, pad_yaw, static_cast<int>(p_.roi_margin_px), &x0, &y0,
                           &w, &h)) {
      ++st.roi_searches;
    } else {
      x0 = y0 = 0, w = k.width, h = k.height;
      ++st.full_searches;
    }
    // A windowed frame: search only what it covers, placed on the sensor (the rest is black,
    // where the rectifier's taps near the window's border may land).
    const uint8_t* image = reinterpret_cast<const uint8_t*>(fr.pixels.bytes.data());
    if (fw != k.width || fh != k.height) {
      PlaceWindow(k, image, fx0, fy0, fw, fh, sensor_.data());
      image = sensor_.data();
      const int ix0 = std::max<int>(x0, static_cast<int>(fx0)), iy0 = std::max<int>(y0, static_cast<int>(fy0));
      const int ix1 = std::min<int>(x0 + w, static_cast<int>(fx0 + fw)), iy1 = std::min<int>(y0 + h, static_cast<int>(fy0 + fh));
      if (ix1 - ix0 < 32 || iy1 - iy0 < 32) {
        state_.last_tags = 0;
        return false;  // the window missed where the pad is now expected
      }
      x0 = ix0, y0 = iy0, w = ix1 - ix0, h = iy1 - iy0;
    }
    const double height = std::max(0.2, p_WC.z() - pad_W.z());
    const float decimate = ChooseDecimation(layout_, k, height);
    st.last_decimate = decimate;
    rect_.Rectify(image, x0, y0, w, h, rectified_.data());
    const bool full_frame = x0 == 0 && y0 == 0 && w == k.width && h == k.height && fw == k.width && fh == k.height;
    if (full_frame) {
      Flow(ctx, nav, t_exposure_ns, R_WC, height);
    } else {
      state_.flow_t_ns = -1;  // a window: the next full frame starts a new pair
    }
    DetectStats ds;
    const std::vector<TagDetection> dets = detector_.Detect(rectified_.data(), w, h, w, x0, y0, decimate, &ds);
    st.detections += static_cast<int64_t>(dets.size());
    st.not_in_bundle += ds.not_in_bundle;
    st.weak += ds.weak;
    st.clipped += ds.clipped;
    state_.last_tags = static_cast<int32_t>(dets.size());
    if (dets.empty()) return false;
    PnpParams pp;
    pp.pixel_sigma = p_.pixel_sigma;
    const PnpResult r = SolveBundlePnP(dets, layout_, k, R_WC.transpose() * Eigen::Vector3d::UnitZ(), pp);
    if (!r.ok) {
      ++st.pnp_failures;
      return false;
    }
    state_.last_rms_px = r.rms_px;
    const double att_sigma = std::max(p_.min_attitude_sigma_rad, nav.sigma_theta_rad.maxCoeff());
    *out = PadInWorld(r, nav.p_WB_m, nav.q_WB, p_.p_BC_m, R_BC_, t_exposure_ns, p_.pose_jitter_sigma_m, att_sigma);
    meas_p_WB_ = nav.p_WB_m;
    return true;
  }

  // The ground velocity between the last full frame and this one (rectified_ holds it), while
  // GPS is lost: core/flow.h. The frame is kept for the next one either way.
  void Flow(const TickContext& ctx, const estimator::NavState& nav, int64_t t_exposure_ns, const Eigen::Matrix3d& R_WC,
            double height_m) {
    const Intrinsics& k = p_.camera;
    if (!p_.flow || nav.gps_aiding || height_m < p_.flow_params.min_height_m) {
      state_.flow_t_ns = -1;
      return;
    }
    ShrinkFrame(rectified_.data(), k.width, k.height, p_.flow_params.shrink, &shrunk_);
    const int64_t dt_ns = t_exposure_ns - state_.flow_t_ns;
    if (state_.flow_t_ns >= 0 && dt_ns > 0 && dt_ns <= 150'000'000 &&
        state_.flow_frame.bytes.size() == shrunk_.size()) {
      const Eigen::Matrix3d R_WC1 = state_.flow_q_WC.toRotationMatrix();
      const Eigen::Vector2d c1 = FlowPatchCentre(p_.flow_params, k.width, k.height);
      const FlowMatch m = MatchFlow(p_.flow_params, reinterpret_cast<const uint8_t*>(state_.flow_frame.bytes.data()),
                                    shrunk_.data(), shrunk_.size(), k.width, k.height,
                                    RotationOnlyPixel(k, R_WC1, R_WC, c1));
      VisionStatus& st = state_.status;
      Eigen::Vector2d v;
      const double dt_s = static_cast<double>(dt_ns) * 1e-9;
      if (m.ok && FlowVelocity(k, R_WC1, R_WC, state_.flow_height_m, height_m, dt_s, m.c1_px, m.c2_px, &v)) {
        estimator::FlowVelocity& out = flow_.Mutable();
        out.t_ns = state_.flow_t_ns + dt_ns / 2;
        out.v_W_mps = v;
        // The matched shift's σ at this height, over the frame interval.
        out.sigma_mps = p_.flow_params.match_sigma_px * 0.5 * (state_.flow_height_m + height_m) / k.fx / dt_s;
        out.height_m = height_m;
        flow_.Commit(ctx);
        ++st.flows;
      } else if (m.reason == 1) {
        ++st.flow_flat;
      } else if (m.reason == 2) {
        ++st.flow_ambiguous;
      } else {
        ++st.flow_off_frame;
      }
    }
    state_.flow_frame.bytes.assign(shrunk_.begin(), shrunk_.end());
    state_.flow_t_ns = t_exposure_ns;
    state_.flow_q_WC = Eigen::Quaterniond(R_WC);
    state_.flow_height_m = height_m;
  }

  static constexpr size_t kNavHistory = 8;     // 400 ms at 20 Hz
  static constexpr int64_t kNavMatchNs = 25'000'000;  // half a step

  // The pad lives in the estimator's frame: when that frame steps, so does the pad.
  void FollowNavReset() {
    const estimator::NavState& n = nav_.Get();
    if (state_.nav_reset_counter < 0 || n.reset_counter < state_.nav_reset_counter) {
      state_.nav_reset_counter = n.reset_counter;  // the first state seen, or a restarted estimator
      return;
    }
    const int32_t steps = n.reset_counter - state_.nav_reset_counter;
    state_.nav_reset_counter = n.reset_counter;
    if (steps == 1) {
      // A reset onto a pad fix corrected the vehicle against the held pad: shifting the pad with
      // it would re-create the disagreement, reset after reset (campaign 4100000 run 32: three
      // resets of 4-6 m in 10 s walked the held pad 16 m off, and the landing came down 6.9 m
      // away).
      if (!n.reset_onto_pad) ShiftPadForReset(n.reset_dp_W_m, &state_.filter, &state_.anchor);
    } else if (steps > 1) {
      // Only the last step's size is published: the pad is searched for again.
      state_.filter.initialised = false;
      state_.anchor.have = false;
      ++state_.nav_resets_unshifted;
    }
  }

  void RememberNav() {
    auto& h = state_.nav_history;
    if (h.capacity() < kNavHistory) h.reserve(kNavHistory);
    if (h.size() == kNavHistory) h.erase(h.begin());
    h.push_back(nav_.Get());
  }
  // The remembered state nearest the exposure time (within half a step), provided no estimator
  // reset lies between it and now (the frame would be placed in the frame before the reset).
  const estimator::NavState* NavAt(int64_t t_ns) const {
    const estimator::NavState* best = nullptr;
    int64_t best_dt = kNavMatchNs + 1;
    for (const auto& n : state_.nav_history) {
      const int64_t dt = n.t_ns > t_ns ? n.t_ns - t_ns : t_ns - n.t_ns;
      if (dt < best_dt) best_dt = dt, best = &n;
    }
    if (best && best->reset_counter != nav_.Get().reset_counter) return nullptr;
    return best;
  }

  bool Fresh(const TickContext& ctx) const {
    return state_.filter.initialised && ctx.t_ns - state_.filter.last_t_ns < 1'000'000'000;
  }

  // The window for the next frame: around where the bundle will be while the last frame saw
  // tags and the pad estimate is fresh, else the full frame (searching, or a window that lost
  // the bundle). Sent only when it changes.
  void RequestWindow(const TickContext& ctx) {
    io::CameraWindow want;  // full frame
    const estimator::NavState& nav = nav_.Get();
    if (p_.readout_window && state_.last_tags > 0 && Fresh(ctx) && (nav.status == 2 || nav.status == 3)) {
      const Intrinsics& k = p_.camera;
      const Eigen::Matrix3d R_WC = nav.q_WB.toRotationMatrix() * R_BC_;
      const Eigen::Vector3d p_WC = nav.p_WB_m + nav.q_WB * p_.p_BC_m + nav.v_W_mps * p_.window_lead_s;
      int x0, y0, w, h;
      if (BundleRoi(k, layout_, R_WC, p_WC, state_.filter.theta.head<3>(), state_.filter.theta(3),
                    static_cast<int>(p_.window_margin_px), &x0, &y0, &w, &h)) {
        int rx0, ry0, rw, rh;
        RawWindowFor(k, x0, y0, w, h, 2, &rx0, &ry0, &rw, &rh);
        if (static_cast<int64_t>(rw) * rh < static_cast<int64_t>(k.width) * k.height) {
          want.x0 = static_cast<uint32_t>(rx0);
          want.y0 = static_cast<uint32_t>(ry0);
          want.width = static_cast<uint32_t>(rw);
          want.height = static_cast<uint32_t>(rh);
        }
      }
    }
    io::CameraWindow& last = state_.window;
    if (want.x0 == last.x0 && want.y0 == last.y0 && want.width == last.width && want.height == last.height) return;
    want.t_ns = ctx.t_ns;
    last = want;
    window_.Write(want, ctx);
  }

  PadModuleParams p_;
  BundleLayout layout_;
  Eigen::Matrix3d R_BC_;
  Rectifier rect_;
  TagDetector detector_;
  PadFilterParams filter_params_;
  std::vector<uint8_t> rectified_;  // scratch, sized once
  std::vector<uint8_t> sensor_;     // a windowed frame placed on the full sensor, sized once
  Input<io::CameraFrame> camera_;
  Input<estimator::NavState> nav_;
  Output<PadEstimate> pad_;
  Output<VisionStatus> status_;
  Output<io::CameraWindow> window_;
  Output<estimator::PadFix> fix_;
  Output<estimator::FlowVelocity> flow_;
  std::vector<uint8_t> shrunk_;  // scratch for the flow, sized at the first use
  Eigen::Vector3d meas_p_WB_ = Eigen::Vector3d::Zero();  // the estimate the last measurement used (set before use)
};

}  // namespace

void RegisterModules(ModuleRegistry* r) {
  r->Add({"vision.pad", "stack: AprilTag bundle → pad pose (bundle PnP, RLS with forgetting), 20 Hz",
          &Make<PadModule>});
}

}  // namespace vision
}  // namespace roost
