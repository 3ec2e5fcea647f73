#include "modules/sim/core/camera.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <algorithm>
#include <type_traits>
#include <cmath>

#include "modules/math/core/dmath.h"
#include "modules/math/core/rotation.h"
#include "modules/sim/core/random.h"

namespace roost::sim {
namespace {

// Halves a texture by 2×2 box filtering (one mip level).
std::vector<uint8_t> Halve(const std::vector<uint8_t>& src, int32_t w, int32_t h, int32_t* w2,
                           int32_t* h2) {
  *w2 = std::max(1, w / 2);
  *h2 = std::max(1, h / 2);
  std::vector<uint8_t> out(static_cast<size_t>(*w2) * *h2);
  for (int32_t y = 0; y < *h2; ++y) {
    for (int32_t x = 0; x < *w2; ++x) {
      const int32_t sx = std::min(2 * x, w - 2), sy = std::min(2 * y, h - 2);
      const int sum = src[sy * w + sx] + src[sy * w + sx + 1] + src[(sy + 1) * w + sx] +
                      src[(sy + 1) * w + sx + 1];
      out[y * *w2 + x] = static_cast<uint8_t>((sum + 2) / 4);
    }
  }
  return out;
}

inline int32_t FloorToInt(float f) {
  // std::floor is a libm call at the baseline x86-64 ISA; this is exact for |f| < 2^31.
  const int32_t i = static_cast<int32_t>(f);
  return i - (f < static_cast<float>(i));
}

// Caller guarantees 0 <= u < w - 1 and 0 <= v < h - 1.
inline float BilinearInside(const uint8_t* t, int32_t w, float u, float v) {
  const int32_t x = static_cast<int32_t>(u), y = static_cast<int32_t>(v);
  const float fx = u - x, fy = v - y;
  const uint8_t* r0 = t + y * w + x;
  const uint8_t* r1 = r0 + w;
  const float top = r0[0] + fx * (r0[1] - r0[0]);
  const float bottom = r1[0] + fx * (r1[1] - r1[0]);
  return top + fy * (bottom - top);
}

inline float BilinearWrap(const uint8_t* t, int32_t w, int32_t h, float u, float v) {
  // Power-of-two sizes: wrap by masking.
  const int32_t iu = FloorToInt(u), iv = FloorToInt(v);
  const float fu = static_cast<float>(iu), fv = static_cast<float>(iv);
  const int32_t x = iu & (w - 1), y = iv & (h - 1);
  const int32_t x1 = (x + 1) & (w - 1), y1 = (y + 1) & (h - 1);
  const float fx = u - fu, fy = v - fv;
  const float top = t[y * w + x] + fx * (t[y * w + x1] - t[y * w + x]);
  const float bottom = t[y1 * w + x] + fx * (t[y1 * w + x1] - t[y1 * w + x]);
  return top + fy * (bottom - top);
}

}  // namespace

Eigen::Vector2d ProjectNormalized(const CameraModel& m, const Eigen::Vector2d& xy) {
  const double x = xy.x(), y = xy.y(), r2 = x * x + y * y;
  const double radial = 1 + m.k1 * r2 + m.k2 * r2 * r2;
  const double xd = x * radial + 2 * m.p1 * x * y + m.p2 * (r2 + 2 * x * x);
  const double yd = y * radial + m.p1 * (r2 + 2 * y * y) + 2 * m.p2 * x * y;
  return {m.fx * xd + m.cx, m.fy * yd + m.cy};
}

Eigen::Vector2d UndistortPixel(const CameraModel& m, const Eigen::Vector2d& uv) {
  // Newton's method on the distortion map (fixed-point iteration diverges in the corners of a
  // wide-angle lens); the Jacobian is by central differences, the map being smooth.
  const Eigen::Vector2d target((uv.x() - m.cx) / m.fx, (uv.y() - m.cy) / m.fy);
  auto distort = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d q = ProjectNormalized(m, p);
    return Eigen::Vector2d((q.x() - m.cx) / m.fx, (q.y() - m.cy) / m.fy);
  };
  Eigen::Vector2d p = target;
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector2d f = distort(p) - target;
    if (f.norm() < 1e-12) break;  // 1e-12 normalised ≈ 3e-10 px
    const double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (distort(p + Eigen::Vector2d(h, 0)) - distort(p - Eigen::Vector2d(h, 0))) / (2 * h);
    J.col(1) = (distort(p + Eigen::Vector2d(0, h)) - distort(p - Eigen::Vector2d(0, h))) / (2 * h);
    p -= J.inverse() * f;
  }
  return p;
}

bool ProjectPoint(const CameraModel& m, const Eigen::Vector3d& p_C, Eigen::Vector2d* uv) {
  if (p_C.z() <= 1e-6) return false;
  *uv = ProjectNormalized(m, {p_C.x() / p_C.z(), p_C.y() / p_C.z()});
  return true;
}

std::vector<TagPlacement> DefaultPadBundle() {
  return {{5, 0.15, -0.2541, 0.4854, 0.0},
          {11, 0.15, 0.0421, 0.4854, 0.0},
          {16, 0.15, 0.3211, 0.4854, 0.0},
          {25, 0.48, 0.0336, 0.9046, M_PI / 2}};
}

std::array<Eigen::Vector3d, 4> TagCornersW(const PadScene& sc, const TagPlacement& t) {
  const double h = t.size_m / 2;
  const Eigen::Vector2d local[4] = {{-h, h}, {h, h}, {h, -h}, {-h, -h}};
  const Eigen::Matrix2d r_tag = dmath::Rot2(t.yaw_rad), r_pad = dmath::Rot2(sc.pad_yaw_rad);
  std::array<Eigen::Vector3d, 4> out;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d p_P = Eigen::Vector2d(t.x_m, t.y_m) + r_tag * local[i];
    const Eigen::Vector2d p_W = sc.pad_origin_W_m + r_pad * p_P;
    out[i] = {p_W.x(), p_W.y(), 0.0};
  }
  return out;
}

GroundRenderer::GroundRenderer(const CameraModel& model, const PadScene& scene, uint64_t seed)
    : model_(model), scene_(scene), seed_(seed) {
  // Undistorted rays of every output pixel: invert the distortion by fixed-point iteration.
  rays_C_.resize(static_cast<size_t>(model.width) * model.height);
  for (int32_t v = 0; v < model.height; ++v) {
    for (int32_t u = 0; u < model.width; ++u) {
      const Eigen::Vector2d xy = UndistortPixel(model, {static_cast<double>(u), static_cast<double>(v)});
      rays_C_[v * model.width + u] = {static_cast<float>(xy.x()), static_cast<float>(xy.y()), 1.0f};
    }
  }

  Rng rng(seed);
  // Ground: 512 × 512 tile at 1 cm, smooth blotches plus grain (grass/gravel-like).
  ground_res_m_ = 0.01;
  {
    const int32_t n = 512;
    std::vector<uint8_t> g(static_cast<size_t>(n) * n);
    // The blotches' waves, tabulated per row, column and diagonal (cos(A − B) expanded), so the
    // tile costs 7·512 trigonometric calls rather than 4 per pixel.
    const double a = 2 * M_PI / n;
    std::vector<double> s3x(n), c2y(n), c11x(n), s11x(n), c5y(n), s5y(n), s7d(2 * n);
    for (int32_t i = 0; i < n; ++i) {
      s3x[i] = dmath::Sin(a * 3 * i + 1.0);
      c2y[i] = dmath::Cos(a * 2 * i);
      dmath::SinCos(a * 11 * i, &s11x[i], &c11x[i]);
      dmath::SinCos(a * 5 * i, &s5y[i], &c5y[i]);
    }
    for (int32_t i = 0; i < 2 * n; ++i) s7d[i] = dmath::Sin(a * 7 * i);
    for (int32_t y = 0; y < n; ++y) {
      for (int32_t x = 0; x < n; ++x) {
        const double s = 18 * s3x[x] * c2y[y] + 12 * s7d[x + y] + 8 * (c11x[x] * c5y[y] + s11x[x] * s5y[y]);
        g[y * n + x] = static_cast<uint8_t>(std::clamp(105 + s + rng.Normal(12.0), 0.0, 255.0));
      }
    }
    ground_mips_.push_back({n, n, std::move(g)});
    while (ground_mips_.back().w > 4) {
      Level l;
      l.texels = Halve(ground_mips_.back().texels, ground_mips_.back().w, ground_mips_.back().h, &l.w, &l.h);
      ground_mips_.push_back(std::move(l));
    }
  }
  // Pad texture at 2 mm over the pad and every tag (with its white border), in pad coordinates.
  pad_res_m_ = 0.002;
  double x0 = -scene.pad_size_m / 2, x1 = scene.pad_size_m / 2;
  double y0 = -scene.pad_size_m / 2, y1 = scene.pad_size_m / 2;
  for (const auto& t : scene.tags) {
    const double r = t.size_m * 10.0 / 8.0 * 0.75;  // half-diagonal of the bordered tag
    x0 = std::min(x0, t.x_m - r);
    x1 = std::max(x1, t.x_m + r);
    y0 = std::min(y0, t.y_m - r);
    y1 = std::max(y1, t.y_m + r);
  }
  bundle_x0_ = 1e9;
  bundle_x1_ = -1e9;
  bundle_y0_ = 1e9;
  bundle_y1_ = -1e9;
  for (const auto& t : scene.tags) {
    const double r = t.size_m * 10.0 / 8.0 * 0.75;
    bundle_x0_ = std::min(bundle_x0_, t.x_m - r);
    bundle_x1_ = std::max(bundle_x1_, t.x_m + r);
    bundle_y0_ = std::min(bundle_y0_, t.y_m - r);
    bundle_y1_ = std::max(bundle_y1_, t.y_m + r);
  }
  pad_x0_ = x0 - 0.05;
  pad_y0_ = y0 - 0.05;
  const int32_t w = static_cast<int32_t>(std::ceil((x1 - x0 + 0.1) / pad_res_m_));
  const int32_t h = static_cast<int32_t>(std::ceil((y1 - y0 + 0.1) / pad_res_m_));
  std::vector<uint8_t> pad(static_cast<size_t>(w) * h);
  apriltag_family_t* fam = tag36h11_create();
  std::vector<image_u8_t*> bitmaps;
  for (const auto& t : scene.tags) bitmaps.push_back(apriltag_to_image(fam, t.id));
  // Tag value at a pad point (235 white, 25 black), or -1 outside every tag.
  std::vector<double> tag_cos, tag_sin;
  for (const auto& t : scene.tags) {
    tag_cos.push_back(dmath::Cos(-t.yaw_rad));
    tag_sin.push_back(dmath::Sin(-t.yaw_rad));
  }
  auto tag_value = [&](double px, double py) {
    for (size_t k = 0; k < scene.tags.size(); ++k) {
      const auto& t = scene.tags[k];
      const double c = tag_cos[k], s = tag_sin[k];
      const double lx = c * (px - t.x_m) - s * (py - t.y_m);
      const double ly = s * (px - t.x_m) + c * (py - t.y_m);
      const image_u8_t* b = bitmaps[k];
      const double cell = t.size_m / (b->width - 2);  // the bitmap has a 1-cell white border
      const double u = lx / cell + b->width / 2.0, v = -ly / cell + b->height / 2.0;
      if (u >= 0 && v >= 0 && u < b->width && v < b->height) {
        return b->buf[static_cast<int>(v) * b->stride + static_cast<int>(u)] ? 235.0 : 25.0;
      }
    }
    return -1.0;
  };
  for (int32_t j = 0; j < h; ++j) {
    for (int32_t i = 0; i < w; ++i) {
      const double px = pad_x0_ + (i + 0.5) * pad_res_m_, py = pad_y0_ + (j + 0.5) * pad_res_m_;
      double value = tag_value(px, py);
      // Texels on a cell edge get the area average of 4 × 4 sub-samples, so edges sit at their
      // true sub-texel position (a 2 mm texel is 0.6 px at 1 m).
      const double e = pad_res_m_ * 0.5;
      if (tag_value(px - e, py - e) != value || tag_value(px + e, py + e) != value ||
          tag_value(px - e, py + e) != value || tag_value(px + e, py - e) != value) {
        double sum = 0;
        for (int sy = 0; sy < 4; ++sy) {
          for (int sx = 0; sx < 4; ++sx) {
            const double qx = px + (sx - 1.5) * pad_res_m_ / 4, qy = py + (sy - 1.5) * pad_res_m_ / 4;
            const double tv = tag_value(qx, qy);
            sum += tv >= 0 ? tv : 150.0;
          }
        }
        value = sum / 16;
      }
      if (value < 0) {
        const bool on_pad = std::abs(px) <= scene.pad_size_m / 2 && std::abs(py) <= scene.pad_size_m / 2;
        value = on_pad ? 150 + rng.Normal(3.0) : -1;  // -1: ground shows through
      }
      if (value < 0) {
        // Ground shows through: bake the ground texture in, so a frame samples one texture here.
        const Eigen::Vector2d w_xy = scene.pad_origin_W_m + dmath::Rot2(scene.pad_yaw_rad) * Eigen::Vector2d(px, py);
        const Level& g0 = ground_mips_[0];
        value = BilinearWrap(g0.texels.data(), g0.w, g0.h, static_cast<float>(w_xy.x() / ground_res_m_),
                             static_cast<float>(w_xy.y() / ground_res_m_));
      }
      pad[j * w + i] = static_cast<uint8_t>(std::clamp(value, 0.0, 255.0));
    }
  }
  for (auto* b : bitmaps) image_u8_destroy(b);
  tag36h11_destroy(fam);
  pad_mips_.push_back({w, h, std::move(pad)});
  while (pad_mips_.back().w > 8 && pad_mips_.back().h > 8) {
    Level l;
    l.texels = Halve(pad_mips_.back().texels, pad_mips_.back().w, pad_mips_.back().h, &l.w, &l.h);
    pad_mips_.push_back(std::move(l));
  }
  noise_.resize(1 << 16);
  for (auto& n : noise_) n = static_cast<int8_t>(std::clamp(std::nearbyint(rng.Normal() * 32.0), -127.0, 127.0));
}

void GroundRenderer::Render(const Eigen::Vector3d& p_WC, const Eigen::Matrix3d& R_WC,
                            double noise_dn, double gain, uint64_t frame_index,
                            uint8_t* out, double occlusion) const {
  Render(p_WC, R_WC, noise_dn, gain, frame_index, FullWindow(model_), out, occlusion);
}

GroundRenderer::NoiseStream GroundRenderer::NoiseOf(uint64_t frame_index) const {
  Rng rng(MixSeed(seed_, frame_index));
  const uint32_t offset = static_cast<uint32_t>(rng.NextU64());
  const uint32_t stride = static_cast<uint32_t>(rng.NextU64() | 1);
  return {noise_.data(), offset, stride};
}

PixelWindow FullWindow(const CameraModel& m) { return {0, 0, m.width, m.height}; }

PixelWindow ClampWindow(const CameraModel& m, PixelWindow w, int32_t min_size) {
  if (w.w <= 0 || w.h <= 0) return FullWindow(m);
  min_size = std::min({min_size, m.width, m.height});
  w.x0 = std::clamp(w.x0, 0, m.width - min_size);
  w.y0 = std::clamp(w.y0, 0, m.height - min_size);
  w.w = std::clamp(w.w, min_size, m.width - w.x0);
  w.h = std::clamp(w.h, min_size, m.height - w.y0);
  return w;
}

void GroundRenderer::Render(const Eigen::Vector3d& p_WC, const Eigen::Matrix3d& R_WC,
                            double noise_dn, double gain, uint64_t frame_index,
                            const PixelWindow& win, uint8_t* out, double occlusion) const {
  const float occ_x1 = static_cast<float>(bundle_x0_ + std::clamp(occlusion, 0.0, 1.0) * (bundle_x1_ - bundle_x0_));
  const float occ_x0 = static_cast<float>(bundle_x0_), occ_y0 = static_cast<float>(bundle_y0_),
              occ_y1 = static_cast<float>(bundle_y1_);
  const bool occluded = occlusion > 0.0;
  const CameraModel& m = model_;
  // Mip level from the footprint of the centre pixel.
  const Eigen::Vector3d axis = R_WC.col(2);
  const double range = axis.z() < -1e-3 ? p_WC.z() / -axis.z() : 100.0;
  const double footprint = range / m.fx;
  // floor(log2 x) for x ≥ 1 is frexp's exponent − 1: exact, where libm's log2 is not.
  auto floor_log2 = [](double x) {
    int e = 0;
    std::frexp(std::max(x, 1.0), &e);
    return e - 1;
  };
  const int pad_level = std::clamp(floor_log2(footprint / pad_res_m_), 0, static_cast<int>(pad_mips_.size()) - 1);
  const int ground_level =
      std::clamp(floor_log2(footprint / ground_res_m_), 0, static_cast<int>(ground_mips_.size()) - 1);
  const Level& pl = pad_mips_[pad_level];
  const Level& gl = ground_mips_[ground_level];
  const float pad_scale = static_cast<float>(1.0 / (pad_res_m_ * (1 << pad_level)));
  const float ground_scale = static_cast<float>(1.0 / (ground_res_m_ * (1 << ground_level)));
  // Pad frame: W → P rotation, so rays are intersected once and looked up in both textures.
  const double cp = dmath::Cos(scene_.pad_yaw_rad), sp = dmath::Sin(scene_.pad_yaw_rad);
  const Eigen::Matrix3f R = R_WC.cast<float>();
  const float cxw = static_cast<float>(p_WC.x()), cyw = static_cast<float>(p_WC.y()),
              czw = static_cast<float>(p_WC.z());
  const float ox = static_cast<float>(scene_.pad_origin_W_m.x()), oy = static_cast<float>(scene_.pad_origin_W_m.y());
  const NoiseStream ns = NoiseOf(frame_index);
  const uint32_t offset = ns.offset, stride = ns.stride;
  const float noise_scale = static_cast<float>(noise_dn / 32.0);
  const float g = static_cast<float>(gain);
  // The ground point of a pixel's ray, in the site frame (wx, wy) and the pad frame (px, py);
  // false for sky.
  struct Coords {
    float wx, wy, px, py;
  };
  auto exact = [&](size_t i, Coords* c) {
    const Eigen::Vector3f& r = rays_C_[i];
    const float dx = R(0, 0) * r.x() + R(0, 1) * r.y() + R(0, 2);
    const float dy = R(1, 0) * r.x() + R(1, 1) * r.y() + R(1, 2);
    const float dz = R(2, 0) * r.x() + R(2, 1) * r.y() + R(2, 2);
    if (!(dz < -1e-6f)) return false;
    const float t = -czw / dz;
    c->wx = cxw + t * dx;
    c->wy = cyw + t * dy;
    const float rx = c->wx - ox, ry = c->wy - oy;
    c->px = static_cast<float>(cp) * rx + static_cast<float>(sp) * ry;
    c->py = -static_cast<float>(sp) * rx + static_cast<float>(cp) * ry;
    return true;
  };
  // By value: the char-typed store into `out` may alias anything the lambda reads by
  // reference, which would force every captured value to be reloaded after each pixel.
  const uint8_t* const ptex = pl.texels.data();
  const int32_t ptw = pl.w, pth = pl.h;
  const uint8_t* const gtex = gl.texels.data();
  const int32_t gtw = gl.w, gth = gl.h;
  const float pad_x0f = static_cast<float>(pad_x0_), pad_y0f = static_cast<float>(pad_y0_);
  const int8_t* const noise = noise_.data();
  // i: the pixel on the full sensor (its ray and its noise), o: its place in the window.
  // `noisy`: std::true_type, or std::false_type when the noise is 0 (the blur's sub-exposures):
  // value · g + 0 · n is value · g to the bit (value · g ≥ 0), so skipping it changes nothing.
  auto shade = [=](auto noisy, size_t i, size_t o, const Coords& c, bool sky) {
    float value = 200.0f;  // sky
    if (!sky) {
      const float u = (c.px - pad_x0f) * pad_scale - 0.5f;
      const float v = (c.py - pad_y0f) * pad_scale - 0.5f;
      if (occluded && c.px >= occ_x0 && c.px < occ_x1 && c.py >= occ_y0 && c.py < occ_y1) {
        value = 60.0f;
      } else if (u >= 0 && v >= 0 && u < ptw - 1 && v < pth - 1) {
        value = BilinearInside(ptex, ptw, u, v);  // pad, tags and baked ground
      } else {
        value = BilinearWrap(gtex, gtw, gth, c.wx * ground_scale, c.wy * ground_scale);
      }
    }
    if constexpr (decltype(noisy)::value) {
      value = value * g + noise_scale * noise[(offset + stride * static_cast<uint32_t>(i)) & 0xffff];
    } else {
      value = value * g;
    }
    out[o] = static_cast<uint8_t>(std::clamp(value + 0.5f, 0.0f, 255.0f));
  };
  // Ground coordinates are exact at the corners of kBlock × kBlock pixel blocks and
  // interpolated bilinearly inside (the map is smooth over 8 px; tests/camera_test checks the
  // rendered corners against the projection); a block that
  // sees the sky at a corner is computed pixel by pixel.
  // A window walks the same block grid as the full frame (blocks cut by its edge are
  // interpolated from the same corners), so its pixels equal the full frame's, bit for bit.
  constexpr int32_t kBlock = 8;
  const int32_t W = m.width, H = m.height;
  const int32_t wx0 = win.x0, wy0 = win.y0, wx1 = win.x0 + win.w, wy1 = win.y0 + win.h, ww = win.w;
  auto out_index = [=](int32_t x, int32_t y) {
    return static_cast<size_t>(y - wy0) * ww + static_cast<size_t>(x - wx0);
  };
  auto blocks = [&](auto noisy) {
    for (int32_t y0 = wy0 / kBlock * kBlock; y0 < wy1; y0 += kBlock) {
      const int32_t y1 = std::min(y0 + kBlock, H - 1);
      const int32_t ys = std::max(y0, wy0), ye = std::min(y0 + kBlock, wy1);
      for (int32_t x0 = wx0 / kBlock * kBlock; x0 < wx1; x0 += kBlock) {
        const int32_t x1 = std::min(x0 + kBlock, W - 1);
        const int32_t xs = std::max(x0, wx0), xe = std::min(x0 + kBlock, wx1);
        Coords c00, c10, c01, c11;
        const bool ok = exact(static_cast<size_t>(y0) * W + x0, &c00) &&
                        exact(static_cast<size_t>(y0) * W + x1, &c10) &&
                        exact(static_cast<size_t>(y1) * W + x0, &c01) &&
                        exact(static_cast<size_t>(y1) * W + x1, &c11);
        if (!ok || x1 == x0 || y1 == y0) {
          for (int32_t y = ys; y < ye; ++y) {
            for (int32_t x = xs; x < xe; ++x) {
              Coords c;
              const size_t i = static_cast<size_t>(y) * W + x;
              const bool ground = exact(i, &c);
              shade(noisy, i, out_index(x, y), c, !ground);
            }
          }
          continue;
        }
        const float inv_w = 1.0f / static_cast<float>(x1 - x0), inv_h = 1.0f / static_cast<float>(y1 - y0);
        for (int32_t y = ys; y < ye; ++y) {
          const float ty = (y - y0) * inv_h;
          const Coords l{c00.wx + ty * (c01.wx - c00.wx), c00.wy + ty * (c01.wy - c00.wy),
                         c00.px + ty * (c01.px - c00.px), c00.py + ty * (c01.py - c00.py)};
          const Coords r{c10.wx + ty * (c11.wx - c10.wx), c10.wy + ty * (c11.wy - c10.wy),
                         c10.px + ty * (c11.px - c10.px), c10.py + ty * (c11.py - c10.py)};
          // Incremental along the row: the coordinates are linear in x inside the block. A block
          // cut by the window's left edge is stepped from its own left edge all the same.
          const Coords d{(r.wx - l.wx) * inv_w, (r.wy - l.wy) * inv_w, (r.px - l.px) * inv_w,
                         (r.py - l.py) * inv_w};
          Coords c = l;
          size_t i = static_cast<size_t>(y) * W + x0;
          for (int32_t x = x0; x < xe; ++x, ++i) {
            if (x >= xs) shade(noisy, i, out_index(x, y), c, false);
            c.wx += d.wx;
            c.wy += d.wy;
            c.px += d.px;
            c.py += d.py;
          }
        }
      }
    }
  };
  if (noise_scale != 0.0f) {
    blocks(std::true_type{});
  } else {
    blocks(std::false_type{});
  }
}

}  // namespace roost::sim
