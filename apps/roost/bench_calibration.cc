// `roost bench calibration`: solve time of each calibration on its own simulator scenario
// (issue 9), with the error against the scenario's truth so a faster solve cannot hide a worse
// one. The bundle: a rendered survey of the pad with a master tag at the landing point. The
// extrinsics: a recorded calibration flight, then the magnetometer and the lever-arm solves.
// Reading the inputs (detection, log decoding) is timed apart from the solves.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "apps/roost/commands.h"
#include "modules/calibration/core/bundle_calibration.h"
#include "modules/calibration/core/lever_arm_calibration.h"
#include "modules/calibration/core/mag_calibration.h"
#include "modules/sim/core/camera.h"
#include "runtime/config_error.h"
#include "runtime/wall_clock.h"

namespace roost::app {
namespace fs = std::filesystem;

namespace {

double Since(int64_t t0) { return static_cast<double>(WallClockNs() - t0) * 1e-9; }

void BundleBench(const std::string& dir, int views, uint64_t seed) {
  int64_t t0 = WallClockNs();
  WriteBundleSurvey(dir, views, seed);
  const double render_s = Since(t0);
  t0 = WallClockNs();
  int frames = 0;
  const calibration::BundleCalibrationInput in = ReadBundleSurvey(dir, &frames);
  const double detect_s = Since(t0);
  t0 = WallClockNs();
  const calibration::BundleCalibrationResult r = calibration::CalibrateBundle(in);
  const double solve_s = Since(t0);
  if (!r.ok) throw ConfigError(dir + ": bundle calibration failed: " + r.error);
  // Truth: the world's pad (modules/sim/core/camera.h) with the survey's master at the origin.
  double worst_mm = 0, worst_deg = 0;
  for (const auto& t : r.tags) {
    if (t.id == in.master_id) continue;
    for (const sim::TagPlacement& p : sim::DefaultPadBundle()) {
      if (p.id != t.id) continue;
      worst_mm = std::max(worst_mm, 1e3 * (t.p_PT_m - Eigen::Vector3d(p.x_m, p.y_m, 0.0)).head<2>().cwiseAbs().maxCoeff());
      worst_deg = std::max(worst_deg, std::abs(std::remainder(t.yaw_rad - p.yaw_rad, 2 * M_PI)) * 180 / M_PI);
    }
  }
  std::printf("bundle      %4d views: render %.1f s, detect %.1f s; solve + covariance %.2f s (Ceres %.2f s, %d iterations); "
              "%zu tags, %d corners, RMS %.3f px; worst tag error %.2f mm, %.3f deg (goals 2 mm, 0.2 deg)\n",
              frames, render_s, detect_s, solve_s, r.solve_s, r.iterations, r.tags.size(), r.corners_used, r.rms_px,
              worst_mm, worst_deg);
}

void ExtrinsicsBench(const std::string& dir, uint64_t seed) {
  int64_t t0 = WallClockNs();
  RecordCalibrationFlight(dir, seed);
  const double fly_s = Since(t0);
  t0 = WallClockNs();
  int nav = 0;
  const auto mag = ReadMagFlight(dir, &nav);
  calibration::LeverArmInput lin = ReadLeverArmFlight(dir);
  const double read_s = Since(t0);
  t0 = WallClockNs();
  const calibration::MagCalibrationResult m = calibration::CalibrateMagnetometer(mag);
  const double mag_s = Since(t0);
  t0 = WallClockNs();
  const calibration::LeverArmResult l = calibration::CalibrateLeverArms(lin);
  const double lever_s = Since(t0);
  if (!m.ok) throw ConfigError(dir + ": magnetometer calibration failed: " + m.error);
  if (!l.ok) throw ConfigError(dir + ": lever-arm calibration failed: " + l.error);
  // What `roost calibrate extrinsics` writes: both in one batch, from the two above.
  t0 = WallClockNs();
  lin.mag = mag;
  lin.mag_init = &m;
  const calibration::LeverArmResult j = calibration::CalibrateLeverArms(lin);
  const double joint_s = Since(t0);
  if (!j.ok || !j.mag.ok) throw ConfigError(dir + ": joint calibration failed: " + j.error + j.mag.error);
  // Truth: the world's sensors (modules/sim/core/sensors.h defaults).
  const Eigen::Vector3d rpy(0.01, -0.005, 0.02), p_IG(0.04, -0.03, 0.18);
  const Eigen::Vector3d e_rpy = (m.rpy_IM_rad - rpy) * 180 / M_PI, e_ig = 1e3 * (l.p_IG_m - p_IG);
  std::printf("extrinsics  fly and record %.1f s, read the log %.1f s\n", fly_s, read_s);
  std::printf("  magnetometer %6d samples: solve + covariance %.2f s; q_IM error %+.3f %+.3f %+.3f deg (on the logged attitude)\n",
              m.samples, mag_s, e_rpy.x(), e_rpy.y(), e_rpy.z());
  std::printf("  lever arms   %6d GPS velocities in %d windows: solve + covariance %.2f s (Ceres %.2f s); "
              "p_IG error %+.1f %+.1f %+.1f mm, 1σ %.1f %.1f %.1f mm (goal 10)\n",
              l.gps_used, l.windows, lever_s, l.solve_s, e_ig.x(), e_ig.y(), e_ig.z(), 1e3 * l.sigma_p_IG_m.x(),
              1e3 * l.sigma_p_IG_m.y(), 1e3 * l.sigma_p_IG_m.z());
  const Eigen::Vector3d e_j = (j.mag.rpy_IM_rad - rpy) * 180 / M_PI, e_jg = 1e3 * (j.p_IG_m - p_IG);
  std::printf("  joint        GPS, IMU and magnetometer: solve + covariance + jackknife %.2f s (Ceres %.2f s); q_IM error "
              "%+.3f %+.3f %+.3f deg, 1σ %.3f %.3f %.3f (goal 0.3); p_IG error %+.1f %+.1f %+.1f mm\n",
              joint_s, j.solve_s, e_j.x(), e_j.y(), e_j.z(), j.mag.sigma_rpy_rad.x() * 180 / M_PI,
              j.mag.sigma_rpy_rad.y() * 180 / M_PI, j.mag.sigma_rpy_rad.z() * 180 / M_PI, e_jg.x(), e_jg.y(), e_jg.z());
}

}  // namespace

void RunCalibrationBench(int views, uint64_t seed) {
  const fs::path base = fs::temp_directory_path() / ("roost_bench_calibration_" + std::to_string(seed));
  fs::remove_all(base);
  BundleBench((base / "survey").string(), views, seed);
  ExtrinsicsBench((base / "flight").string(), seed);
  fs::remove_all(base);
}

}  // namespace roost::app
