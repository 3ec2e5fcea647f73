#include "modules/vision/core/flow.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace roost::vision {

void ShrinkFrame(const uint8_t* rectified, int32_t w, int32_t h, int32_t shrink,
                 std::vector<uint8_t>* out) {
  const int32_t sw = w / shrink, sh = h / shrink, n = shrink * shrink;
  out->resize(static_cast<size_t>(sw) * sh);
  for (int32_t y = 0; y < sh; ++y) {
    for (int32_t x = 0; x < sw; ++x) {
      int32_t sum = 0;
      for (int32_t dy = 0; dy < shrink; ++dy) {
        const uint8_t* row = rectified + static_cast<size_t>(y * shrink + dy) * w + x * shrink;
        for (int32_t dx = 0; dx < shrink; ++dx) sum += row[dx];
      }
      (*out)[static_cast<size_t>(y) * sw + x] = static_cast<uint8_t>((sum + n / 2) / n);
    }
  }
}

Eigen::Vector2d FlowPatchCentre(const FlowParams& p, int32_t w_full, int32_t h_full) {
  const int32_t s = p.shrink, px0 = (w_full / s - p.patch_w) / 2,
                py0 = (h_full / s - p.patch_h) / 2;
  // Shrunk pixel (x, y) covers [s x, s x + s) of the full frame, centred at s x + (s − 1) / 2.
  const double half = 0.5 * (s - 1);
  return {(px0 + 0.5 * (p.patch_w - 1)) * s + half, (py0 + 0.5 * (p.patch_h - 1)) * s + half};
}

FlowMatch MatchFlow(const FlowParams& p, const uint8_t* older, const uint8_t* newer, size_t size,
                    int32_t w_full, int32_t h_full, const Eigen::Vector2d& predict_px) {
  FlowMatch m;
  const int32_t s = p.shrink, sw = w_full / s, sh = h_full / s;
  if (size != static_cast<size_t>(sw) * sh || p.patch_w + 2 * p.search_px >= sw ||
      p.patch_h + 2 * p.search_px >= sh) {
    m.reason = 3;
    return m;
  }
  const int32_t px0 = (sw - p.patch_w) / 2, py0 = (sh - p.patch_h) / 2;
  m.c1_px = FlowPatchCentre(p, w_full, h_full);
  // Texture: a flat patch (sky, a uniform floor) matches anywhere.
  int64_t grad = 0;
  for (int32_t y = py0; y < py0 + p.patch_h; ++y) {
    for (int32_t x = px0; x < px0 + p.patch_w - 1; ++x) {
      const size_t i = static_cast<size_t>(y) * sw + x;
      grad += std::abs(older[i + 1] - older[i]) + std::abs(older[i + sw] - older[i]);
    }
  }
  m.texture = static_cast<double>(grad) / (2.0 * p.patch_h * (p.patch_w - 1));
  if (m.texture < p.min_texture) {
    m.reason = 1;
    return m;
  }
  // Search window centre: the rotation's prediction of the patch centre, as an integer offset.
  const int32_t ox = static_cast<int32_t>(std::lround((predict_px.x() - m.c1_px.x()) / s));
  const int32_t oy = static_cast<int32_t>(std::lround((predict_px.y() - m.c1_px.y()) / s));
  const int32_t r = p.search_px, side = 2 * r + 1;
  if (px0 + ox - r < 0 || py0 + oy - r < 0 || px0 + ox + r + p.patch_w > sw ||
      py0 + oy + r + p.patch_h > sh) {
    m.reason = 3;
    return m;
  }
  std::vector<int64_t> sad(static_cast<size_t>(side) * side);
  for (int32_t dy = -r; dy <= r; ++dy) {
    for (int32_t dx = -r; dx <= r; ++dx) {
      int64_t acc = 0;
      for (int32_t y = 0; y < p.patch_h; ++y) {
        const uint8_t* a = older + static_cast<size_t>(py0 + y) * sw + px0;
        const uint8_t* b = newer + static_cast<size_t>(py0 + oy + dy + y) * sw + px0 + ox + dx;
        for (int32_t x = 0; x < p.patch_w; ++x) acc += std::abs(a[x] - b[x]);
      }
      sad[static_cast<size_t>(dy + r) * side + dx + r] = acc;
    }
  }
  const auto best_it = std::min_element(sad.begin(), sad.end());
  const int32_t bi = static_cast<int32_t>(best_it - sad.begin());
  const int32_t bx = bi % side - r, by = bi / side - r;
  std::vector<int64_t> sorted = sad;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const int64_t median = sorted[sorted.size() / 2];
  m.sad_ratio = median > 0 ? static_cast<double>(*best_it) / static_cast<double>(median) : 1.0;
  if (m.sad_ratio > p.max_sad_ratio || std::abs(bx) == r || std::abs(by) == r) {
    m.reason = 2;  // no clear minimum, or it lies on the search's edge
    return m;
  }
  // Sub-pixel: a parabola through the minimum and its two neighbours, per axis.
  auto at = [&](int32_t x, int32_t y) {
    return static_cast<double>(sad[static_cast<size_t>(y + r) * side + x + r]);
  };
  auto vertex = [](double lo, double mid, double hi) {
    const double den = lo - 2 * mid + hi;
    return den > 0 ? std::clamp(0.5 * (lo - hi) / den, -0.5, 0.5) : 0.0;
  };
  const double fx = bx + vertex(at(bx - 1, by), at(bx, by), at(bx + 1, by));
  const double fy = by + vertex(at(bx, by - 1), at(bx, by), at(bx, by + 1));
  m.c2_px = m.c1_px + Eigen::Vector2d((ox + fx) * s, (oy + fy) * s);
  m.ok = true;
  return m;
}

namespace {

Eigen::Vector3d Ray(const Intrinsics& k, const Eigen::Vector2d& px) {
  return {(px.x() - k.cx) / k.fx, (px.y() - k.cy) / k.fy, 1.0};
}

}  // namespace

Eigen::Vector2d RotationOnlyPixel(const Intrinsics& k, const Eigen::Matrix3d& R_WC1,
                                  const Eigen::Matrix3d& R_WC2, const Eigen::Vector2d& c1_px) {
  const Eigen::Vector3d d2 = R_WC2.transpose() * (R_WC1 * Ray(k, c1_px));
  if (!(d2.z() > 1e-6)) return c1_px;
  return {k.fx * d2.x() / d2.z() + k.cx, k.fy * d2.y() / d2.z() + k.cy};
}

bool FlowVelocity(const Intrinsics& k, const Eigen::Matrix3d& R_WC1, const Eigen::Matrix3d& R_WC2,
                  double h1_m, double h2_m, double dt_s, const Eigen::Vector2d& c1_px,
                  const Eigen::Vector2d& c2_px, Eigen::Vector2d* v_W_mps) {
  const Eigen::Vector3d r1 = R_WC1 * Ray(k, c1_px), r2 = R_WC2 * Ray(k, c2_px);
  if (!(r1.z() < -0.2) || !(r2.z() < -0.2) || !(dt_s > 0))
    return false;  // within ~78° of straight down
  // The ground point from each camera: p_WC,i + h_i r_i / (−r_i,z); equal, so the cameras moved by
  // the difference of the offsets.
  const Eigen::Vector2d off1 = (h1_m / -r1.z()) * r1.head<2>(),
                        off2 = (h2_m / -r2.z()) * r2.head<2>();
  *v_W_mps = (off1 - off2) / dt_s;
  return true;
}

}  // namespace roost::vision
