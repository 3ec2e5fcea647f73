// The vision module's channels: the pad estimate the landing flies on, and its status.
#pragma once

#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "runtime/reflect.h"

namespace roost::vision {

struct PadEstimate {
  int64_t t_ns = 0;
  bool valid = false;             // converged and recent enough to land on
  bool initialised = false;
  Eigen::Vector3d p_WP_m = Eigen::Vector3d::Zero();  // landing point, site ENU (estimator's frame)
  double yaw_rad = 0.0;           // pad heading
  Eigen::Vector3d sigma_p_m = Eigen::Vector3d::Zero();
  double sigma_yaw_rad = 0.0;
  double age_s = 0.0;             // since the last accepted measurement
  double quality_rms_px = 0.0;    // reprojection RMS of the last solution
  int32_t tags_seen = 0;          // in the last frame
  int32_t accepted = 0, rejected = 0;
  // This step's bundle solution before the filter (paper Fig. 7): its exposure time (0: no
  // solution this step) and the vehicle's height above the landing point it gives, with the
  // estimator's attitude at the exposure.
  int64_t frame_t_ns = 0;
  double frame_height_m = 0.0;
  static constexpr std::string_view kTypeName = "roost.vision.PadEstimate";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "valid", s.valid);
    v(3, "initialised", s.initialised);
    v(4, "p_WP_m", s.p_WP_m, {.unit = "m"});
    v(5, "yaw_rad", s.yaw_rad, {.unit = "rad"});
    v(6, "sigma_p_m", s.sigma_p_m, {.unit = "m"});
    v(7, "sigma_yaw_rad", s.sigma_yaw_rad, {.unit = "rad"});
    v(8, "age_s", s.age_s, {.unit = "s"});
    v(9, "quality_rms_px", s.quality_rms_px, {.unit = "px"});
    v(10, "tags_seen", s.tags_seen);
    v(11, "accepted", s.accepted, {.doc = "measurements fused by the pad filter"});
    v(12, "rejected", s.rejected, {.doc = "outliers refused by its gate"});
    v(13, "frame_t_ns", s.frame_t_ns, {.unit = "ns", .doc = "this step's bundle solution's exposure; 0: none"});
    v(14, "frame_height_m", s.frame_height_m, {.unit = "m", .doc = "the vehicle above the landing point, from it"});
  }
};

struct VisionStatus {
  int64_t t_ns = 0;
  int64_t frames = 0;
  int64_t frames_rejected = 0;    // wrong size, empty, corrupt
  int64_t frames_without_nav = 0; // no usable estimate to place the pad
  int64_t roi_searches = 0, full_searches = 0;
  int64_t detections = 0, pnp_failures = 0;
  int64_t not_in_bundle = 0, weak = 0, clipped = 0;
  float last_decimate = 1.0f;
  int64_t flows = 0;                 // ground velocities published (GPS lost, full frames)
  int64_t flow_flat = 0, flow_ambiguous = 0, flow_off_frame = 0;  // matches refused, by reason
  static constexpr std::string_view kTypeName = "roost.vision.VisionStatus";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "frames", s.frames);
    v(3, "frames_rejected", s.frames_rejected);
    v(4, "frames_without_nav", s.frames_without_nav);
    v(5, "roi_searches", s.roi_searches);
    v(6, "full_searches", s.full_searches);
    v(7, "detections", s.detections, {.doc = "bundle tags accepted"});
    v(8, "pnp_failures", s.pnp_failures);
    v(9, "not_in_bundle", s.not_in_bundle);
    v(10, "weak", s.weak);
    v(11, "clipped", s.clipped);
    v(12, "last_decimate", s.last_decimate);
    v(13, "flows", s.flows, {.doc = "camera ground velocities published (GPS lost)"});
    v(14, "flow_flat", s.flow_flat, {.doc = "flow refused: too little texture"});
    v(15, "flow_ambiguous", s.flow_ambiguous, {.doc = "flow refused: no clear match"});
    v(16, "flow_off_frame", s.flow_off_frame, {.doc = "flow refused: the search left the frame"});
  }
};

}  // namespace roost::vision
