// Downward camera of the simulated world (DESIGN.md §6): 752 × 480, ≈ 100° horizontal FOV,
// pinhole with radial-tangential distortion, rendering a textured ground and the landing pad with
// its AprilTag bundle (tag36h11 bitmaps from libapriltag), with pixel noise.
//
// Rendering is by rays: every output pixel's undistorted ray is computed once (iterative inverse
// of the distortion), and each frame intersects the rays with the ground plane and samples a
// mip-mapped texture of the pad (2 mm texels) or a tiled ground texture (1 cm texels). The mip
// level is chosen from the pixel footprint at the image centre. Noise comes from a precomputed
// Gaussian table walked with a seeded per-frame offset, so a frame costs no random draws per pixel.
//
// Frames: camera C is OpenCV's (x right, y down, z along the optical axis); mounted looking down,
// image up = body forward. Pad frame P: origin at the landing point, on the ground, yaw about W z.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace roost::sim {

struct CameraModel {
  int32_t width = 752;
  int32_t height = 480;
  double fx = 315.5, fy = 315.5;  // 100° horizontal FOV
  double cx = 375.5, cy = 239.5;  // pixel-centre convention (OpenCV)
  double k1 = -0.25, k2 = 0.06, p1 = 0.0005, p2 = -0.0003;
  // Camera pose in the body: position and rotation (C axes expressed in B).
  Eigen::Vector3d p_BC_m{0.0, 0.0, -0.06};
  Eigen::Matrix3d R_BC = (Eigen::Matrix3d() << 0, -1, 0, -1, 0, 0, 0, 0, -1).finished();
};

// Distorts a normalised undistorted point (x, y) = (X/Z, Y/Z); returns pixel coordinates.
Eigen::Vector2d ProjectNormalized(const CameraModel& m, const Eigen::Vector2d& xy);
// Inverse of ProjectNormalized (fixed-point iteration): the normalised undistorted point of a pixel.
Eigen::Vector2d UndistortPixel(const CameraModel& m, const Eigen::Vector2d& uv);
// Projects a point in the camera frame to distorted pixel coordinates; false behind the camera.
bool ProjectPoint(const CameraModel& m, const Eigen::Vector3d& p_C, Eigen::Vector2d* uv);

struct TagPlacement {
  int32_t id;
  double size_m;  // AprilTag convention: outer edge of the black border
  double x_m, y_m, yaw_rad;  // centre and rotation in the pad frame
};

// The real bundle (facts.md, apriltag_ros history, paper authors' calibration).
std::vector<TagPlacement> DefaultPadBundle();

struct PadScene {
  Eigen::Vector2d pad_origin_W_m{0, 0};  // landing point
  double pad_yaw_rad = 0.0;
  double pad_size_m = 0.9;
  std::vector<TagPlacement> tags = DefaultPadBundle();
};

// Corners of a tag in W (z = 0), AprilTag order: (−s/2, +s/2), (+s/2, +s/2), (+s/2, −s/2),
// (−s/2, −s/2) in the tag's own frame with x right, y up as seen from above.
std::array<Eigen::Vector3d, 4> TagCornersW(const PadScene& scene, const TagPlacement& t);

// A readout window on the sensor: top-left pixel and size.
struct PixelWindow {
  int32_t x0 = 0, y0 = 0, w = 0, h = 0;
};
PixelWindow FullWindow(const CameraModel& m);
// A requested window made valid for the sensor: w or h ≤ 0 means the full frame; otherwise moved
// and cut to lie on the sensor and made at least min_size on each side.
PixelWindow ClampWindow(const CameraModel& m, PixelWindow w, int32_t min_size);

class GroundRenderer {
 public:
  GroundRenderer(const CameraModel& model, const PadScene& scene, uint64_t seed);

  // Renders the view of a camera at p_WC with attitude R_WC into `pixels` (width × height,
  // mono8). `noise_dn` is the pixel noise σ, `gain` scales brightness (exposure variation).
  // `occlusion` in [0, 1] hides that fraction of the tag bundle's extent (from its western
  // edge) under a dark occluder (a fault: leaves, shadow, a person).
  void Render(const Eigen::Vector3d& p_WC_m, const Eigen::Matrix3d& R_WC, double noise_dn,
              double gain, uint64_t frame_index, uint8_t* pixels, double occlusion = 0.0) const;
  // The same view read out through a window: win.w × win.h pixels into `pixels`, each equal to
  // the full frame's pixel at (win.x0 + x, win.y0 + y).
  void Render(const Eigen::Vector3d& p_WC_m, const Eigen::Matrix3d& R_WC, double noise_dn,
              double gain, uint64_t frame_index, const PixelWindow& win, uint8_t* pixels,
              double occlusion = 0.0) const;

  const CameraModel& model() const { return model_; }

  // The pixel noise Render adds to a frame: pixel i of the full sensor gets noise_dn / 32 ×
  // At(i), the same for every window of that frame.
  struct NoiseStream {
    const int8_t* table;
    uint32_t offset, stride;
    int8_t At(size_t i) const { return table[(offset + stride * static_cast<uint32_t>(i)) & 0xffff]; }
  };
  NoiseStream NoiseOf(uint64_t frame_index) const;

 private:
  struct Level {
    int32_t w, h;
    std::vector<uint8_t> texels;
  };
  CameraModel model_;
  PadScene scene_;
  std::vector<Eigen::Vector3f> rays_C_;  // per output pixel, z = 1
  // Pad texture in pad coordinates: x in [x0, x0 + w*res), y likewise, mip levels.
  double pad_x0_, pad_y0_, pad_res_m_;
  double bundle_x0_, bundle_x1_, bundle_y0_, bundle_y1_;  // tags' extent, pad frame
  std::vector<Level> pad_mips_;
  // Tiled ground texture, mip levels.
  double ground_res_m_;
  std::vector<Level> ground_mips_;
  std::vector<int8_t> noise_;  // N(0, 1) × 32, 2^16 entries
  uint64_t seed_;
};

}  // namespace roost::sim
