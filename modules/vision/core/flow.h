// Ground velocity from the downward camera (optical flow; issue 17: GPS-denied flight in
// gusts, where rotor drag alone leaves the velocity off by the gust). Not in the paper, which
// flew with GPS or VICON; PX4 fuses a flow sensor's rates the same way (EKF2 `optical_flow`).
//
// Two consecutive rectified frames, each shrunk 4× by box averaging, are registered by block
// matching: the centre patch of the older frame is searched for in the newer one around where
// the rotation between the two exposures moves it (integer SAD, then a parabola through the
// minimum and its neighbours for the sub-pixel shift). The matched pixel fixes the camera's
// translation over flat ground at a known height below it:
//
//   r_i = R_WC,i K⁻¹ c_i,   v_W,xy = ( h_1 r_1 / (−r_1,z) − h_2 r_2 / (−r_2,z) )_xy / Δt
//
// with c_1 the patch centre in the older frame, c_2 where it was found in the newer, R_WC,i the
// cameras' attitudes at the exposures and h_i their heights above the ground. Both rays meet
// the ground at the same point, which cancels: only the attitude, the heights and the pixel
// shift enter, none of the estimator's horizontal position. Pure library: Eigen; integer
// arithmetic for the matching, so it is bit-exact on every machine.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "modules/vision/core/vision.h"

namespace roost::vision {

struct FlowParams {
  int32_t shrink = 4;                  // box-average factor
  int32_t patch_w = 96, patch_h = 64;  // in shrunk pixels, centred
  int32_t search_px = 10;              // ± around the rotation's prediction, shrunk pixels
  double min_texture = 4.0;            // mean |gradient| of the patch (DN per shrunk pixel)
  double max_sad_ratio = 0.8;          // best SAD / the search's median SAD: above, ambiguous
  double match_sigma_px = 1.0;         // 1σ of the matched shift in full-resolution pixels
  double min_height_m = 0.5;
};

// A frame shrunk by box averaging (w / shrink × h / shrink), from a full rectified frame.
void ShrinkFrame(const uint8_t* rectified, int32_t w, int32_t h, int32_t shrink,
                 std::vector<uint8_t>* out);

struct FlowMatch {
  bool ok = false;
  Eigen::Vector2d c1_px =
      Eigen::Vector2d::Zero();  // the patch centre in the older frame (full resolution)
  Eigen::Vector2d c2_px = Eigen::Vector2d::Zero();  // where it was found in the newer frame
  double texture = 0.0, sad_ratio = 1.0;
  int32_t reason = 0;  // 0 ok, 1 flat, 2 ambiguous, 3 off the frame
};

// The centre of the matched patch, full-resolution pixels (near the image's centre).
Eigen::Vector2d FlowPatchCentre(const FlowParams& p, int32_t w_full, int32_t h_full);

// Registers the older shrunk frame's centre patch in the newer one (both `size` bytes),
// searched around the pixel `predict_px` (full resolution) where the rotation alone would move
// the patch centre.
FlowMatch MatchFlow(const FlowParams& p, const uint8_t* older, const uint8_t* newer, size_t size,
                    int32_t w_full, int32_t h_full, const Eigen::Vector2d& predict_px);

// Where the older frame's pixel c1 appears in the newer one if the camera only rotated
// (R_WC at the two exposures; the rectified pinhole K of `k`).
Eigen::Vector2d RotationOnlyPixel(const Intrinsics& k, const Eigen::Matrix3d& R_WC1,
                                  const Eigen::Matrix3d& R_WC2, const Eigen::Vector2d& c1_px);

// The horizontal ground velocity of the camera (site frame) between the exposures, from the
// match; false when a ray does not point down at the ground. `h1_m`, `h2_m`: the camera's
// height above the ground at each exposure; dt_s between them.
bool FlowVelocity(const Intrinsics& k, const Eigen::Matrix3d& R_WC1, const Eigen::Matrix3d& R_WC2,
                  double h1_m, double h2_m, double dt_s, const Eigen::Vector2d& c1_px,
                  const Eigen::Vector2d& c2_px, Eigen::Vector2d* v_W_mps);

}  // namespace roost::vision
