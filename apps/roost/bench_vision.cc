// `roost bench vision`: the paper's Figs. 6–7 in the simulated world. At each altitude, frames
// rendered at seeded random poses above the pad (heading, small tilt, pixel noise, gain
// variation, rotational motion blur) go through rectification, detection, bundle PnP; the
// height error (2σ) and the detection rate are reported for the whole bundle, the 48 cm tag
// alone and the 15 cm tags alone, with the cost per frame for a full-frame search and for the
// region of interest around the predicted pad, the pad's tilt error, and the height error at the
// first tag's own centre (what the paper's Fig. 6 measures; the others are at the pad centre).
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "apps/roost/commands.h"
#include "modules/sim/core/camera.h"
#include "modules/sim/core/random.h"
#include "modules/vision/core/vision.h"
#include "runtime/wall_clock.h"

namespace roost::app {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

struct Config {
  const char* name;
  std::vector<int> ids;
};

vision::BundleLayout LayoutOf(const std::vector<int>& ids) {
  vision::BundleLayout b;
  for (const sim::TagPlacement& t : sim::DefaultPadBundle()) {
    for (int id : ids)
      if (id == t.id) b.tags.push_back({t.id, t.size_m, t.x_m, t.y_m, t.yaw_rad});
  }
  return b;
}

}  // namespace

void RunVisionBench(int frames_per_altitude, const std::string& csv_path) {
  sim::CameraModel cam;
  sim::PadScene scene;
  sim::GroundRenderer renderer(cam, scene, 11);
  vision::Intrinsics k;
  vision::Rectifier rect(k);
  const std::vector<Config> configs = {{"bundle", {5, 11, 16, 25}}, {"tag48", {25}}, {"tag15", {5, 11, 16}}};
  std::vector<uint8_t> raw(752 * 480), sub(752 * 480), rectified(752 * 480);
  std::vector<double> acc(752 * 480);
  std::ofstream csv(csv_path);
  csv << "altitude_m,config,frames,detected,rate,height_err_2sigma_m,height_err_mean_m,full_ms,roi_ms,tilt_err_rms2_deg,"
         "first_tag_height_err_rms2_m\n";
  std::printf("%-9s %-7s %8s %12s %14s %9s %8s %5s %10s %10s\n", "alt (m)", "tags", "detected", "2σ dz (m)", "mean dz (m)",
              "full ms", "ROI ms", "dec", "2rms tilt", "2rms dz@tag");
  sim::Rng rng(2026);
  for (double alt = 0.5; alt <= 6.01; alt += 0.5) {
    // The same frames for every configuration.
    struct Frame {
      Matrix3d R_WC;
      Vector3d p_WC;
      std::vector<uint8_t> px;
    };
    std::vector<Frame> frames;
    for (int f = 0; f < frames_per_altitude; ++f) {
      // Above the bundle's middle (tags span y 0.41–1.14 m of the pad), small offsets and tilt.
      const Vector3d p_WB(0.03 + rng.Normal(0.15), 0.75 + rng.Normal(0.15), alt + 0.12);
      const double yaw = M_PI * (2.0 * rng.Uniform() - 1.0);
      const double roll = rng.Normal(0.03), pitch = rng.Normal(0.03);
      const Matrix3d R_WB = (Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll, Vector3d::UnitX())).toRotationMatrix();
      Frame fr{R_WB * cam.R_BC, p_WB + R_WB * cam.p_BC_m, std::vector<uint8_t>(752 * 480)};
      // Rotational motion blur: three sub-exposures over 4 ms at a 0.3 rad/s body rate.
      const Vector3d w_axis = Vector3d(rng.Normal(1.0), rng.Normal(1.0), rng.Normal(0.3)).normalized();
      std::fill(acc.begin(), acc.end(), 0.0);
      for (int s = -1; s <= 1; ++s) {
        const Matrix3d dR = Eigen::AngleAxisd(0.3 * 0.002 * s, w_axis).toRotationMatrix();
        renderer.Render(fr.p_WC, fr.R_WC * dR, 2.0, 1.0 + rng.Normal(0.03), static_cast<uint64_t>(f * 3 + s + 1), sub.data());
        for (size_t i = 0; i < sub.size(); ++i) acc[i] += sub[i];
      }
      for (size_t i = 0; i < acc.size(); ++i) fr.px[i] = static_cast<uint8_t>(std::lround(acc[i] / 3.0));
      frames.push_back(std::move(fr));
    }
    for (const Config& c : configs) {
      const vision::BundleLayout b = LayoutOf(c.ids);
      vision::TagDetector det(vision::DetectorParams{}, b);
      const float decimate = vision::ChooseDecimation(b, k, alt);  // the module's policy
      int detected = 0;
      double sum = 0, sum2 = 0, tilt2 = 0, tag_dz2 = 0;
      int64_t full_ns = 0, roi_ns = 0;
      int roi_frames = 0;
      for (const Frame& fr : frames) {
        const Vector3d up_C = fr.R_WC.transpose() * Vector3d::UnitZ();
        int64_t t0 = WallClockNs();
        rect.Rectify(fr.px.data(), 0, 0, 752, 480, rectified.data());
        const auto dets = det.Detect(rectified.data(), 752, 480, 752, 0, 0, decimate, nullptr);
        const vision::PnpResult r = vision::SolveBundlePnP(dets, b, k, up_C, vision::PnpParams{});
        full_ns += WallClockNs() - t0;
        // ROI from a prediction 0.2 m off (what the pad filter and the estimator give).
        int x0, y0, w, h;
        if (vision::BundleRoi(k, b, fr.R_WC, fr.p_WC + Vector3d(0.2, -0.1, 0.0), Vector3d::Zero(), 0.0, 40, &x0,
                              &y0, &w, &h)) {
          t0 = WallClockNs();
          rect.Rectify(fr.px.data(), x0, y0, w, h, rectified.data());
          const auto d2 = det.Detect(rectified.data(), w, h, w, x0, y0, decimate, nullptr);
          const vision::PnpResult r2 = vision::SolveBundlePnP(d2, b, k, up_C, vision::PnpParams{});
          roi_ns += WallClockNs() - t0;
          ++roi_frames;
          (void)r2;
        }
        if (!r.ok) continue;
        ++detected;
        const Vector3d t_true = fr.R_WC.transpose() * (-fr.p_WC);
        const double dz = (fr.R_WC * (r.t_CP_m - t_true)).z();
        sum += dz;
        sum2 += dz * dz;
        // The pad's tilt error (its normal against the true one) and the height error at the
        // first tag's own centre: the pad centre's error is the tag's plus the tilt times the
        // lever arm between them (paper §V: 0.95 m for the 48 cm tag).
        const Vector3d n_true = fr.R_WC.transpose() * Vector3d::UnitZ();
        tilt2 += std::pow(std::acos(std::min(1.0, std::abs(r.R_CP.col(2).dot(n_true)))), 2);
        const Vector3d p_tag(b.tags.front().x_m, b.tags.front().y_m, 0.0);
        const Vector3d tag_est = r.R_CP * p_tag + r.t_CP_m, tag_true = fr.R_WC.transpose() * (p_tag - fr.p_WC);
        tag_dz2 += std::pow((fr.R_WC * (tag_est - tag_true)).z(), 2);
      }
      const int n = frames_per_altitude;
      const double mean = detected ? sum / detected : 0.0;
      const double sd = detected > 1 ? std::sqrt(std::max(0.0, (sum2 - detected * mean * mean) / (detected - 1))) : 0.0;
      const double full_ms = full_ns * 1e-6 / n, roi_ms = roi_frames ? roi_ns * 1e-6 / roi_frames : 0.0;
      const double tilt_2s_deg = detected ? 2 * std::sqrt(tilt2 / detected) * 180 / M_PI : NAN;
      const double tag_dz_2s = detected ? 2 * std::sqrt(tag_dz2 / detected) : NAN;
      if (detected > 1) {
        std::printf("%-9.1f %-7s %5d/%-3d %12.4f %14.4f %9.2f %8.2f %5.1f %10.2f %10.4f\n", alt, c.name, detected, n, 2 * sd,
                    mean, full_ms, roi_ms, decimate, tilt_2s_deg, tag_dz_2s);
      } else {
        std::printf("%-9.1f %-7s %5d/%-3d %12s %14s %9.2f %8.2f %5.1f\n", alt, c.name, detected, n, "-", "-", full_ms, roi_ms, decimate);
      }
      csv << alt << "," << c.name << "," << n << "," << detected << "," << static_cast<double>(detected) / n << ","
          << (detected > 1 ? 2 * sd : NAN) << "," << (detected ? mean : NAN) << "," << full_ms << "," << roi_ms << ","
          << tilt_2s_deg << "," << tag_dz_2s << "\n";
    }
  }
  std::printf("written: %s (decimation from the smallest decodable tag's cell size; pixel noise 2 DN, 3-sample rotational blur)\n",
              csv_path.c_str());
}

}  // namespace roost::app
