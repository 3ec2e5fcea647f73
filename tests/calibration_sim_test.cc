// Bundle calibration end to end against the simulator's truth: rendered survey views (the
// camera's distortion, noise and texture filtering), rectification and AprilTag detection by the
// vision pipeline, then the Ceres calibration; and the survey folders it must refuse.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "apps/roost/commands.h"
#include "modules/calibration/core/bundle_calibration.h"
#include "runtime/config_error.h"

namespace roost {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180;

std::string TempDir(const char* name) {
  const std::string d = (fs::temp_directory_path() / (std::string(name) + std::to_string(::getpid()))).string();
  fs::remove_all(d);
  return d;
}

TEST(CalibrationSim, RenderedSurveyGivesTheBundleWithinTolerance) {
  const std::string dir = TempDir("roost_survey_");
  app::WriteBundleSurvey(dir, 80, 7);
  int frames = 0;
  const calibration::BundleCalibrationInput in = app::ReadBundleSurvey(dir, &frames);
  EXPECT_EQ(frames, 80);
  const calibration::BundleCalibrationResult r = calibration::CalibrateBundle(in);
  ASSERT_TRUE(r.ok) << r.error;
  std::printf("%d frames, %d corners, rms %.3f px, %d outliers, solve %.3f s\n", r.frames_used, r.corners_used,
              r.rms_px, r.outliers, r.solve_s);
  const YAML::Node truth = YAML::LoadFile(dir + "/truth.yaml");
  ASSERT_EQ(r.tags.size(), truth["tags"].size());
  for (const auto& t : r.tags) {
    for (const auto& n : truth["tags"]) {
      if (n["id"].as<int>() != t.id) continue;
      const Eigen::Vector3d e = t.p_PT_m - Eigen::Vector3d(n["x_m"].as<double>(), n["y_m"].as<double>(), n["z_m"].as<double>());
      const double eyaw = std::remainder(t.yaw_rad - n["yaw_rad"].as<double>(), 2 * M_PI);
      std::printf("tag %2d: error (%+.2f, %+.2f, %+.2f) mm, yaw %+.3f deg; 1σ (%.2f, %.2f, %.2f) mm, %.3f deg\n", t.id,
                  1e3 * e.x(), 1e3 * e.y(), 1e3 * e.z(), eyaw / kDeg, 1e3 * t.sigma_p_m.x(), 1e3 * t.sigma_p_m.y(),
                  1e3 * t.sigma_p_m.z(), t.sigma_yaw_rad / kDeg);
      for (int a = 0; a < 3; ++a) EXPECT_LT(std::abs(e(a)), 0.002) << t.id;
      EXPECT_LT(std::abs(eyaw), 0.2 * kDeg) << t.id;
      if (t.id == in.master_id) continue;
      for (int a = 0; a < 3; ++a) EXPECT_LT(std::abs(e(a)), 3 * t.sigma_p_m(a)) << t.id << " axis " << a;
      EXPECT_LT(std::abs(eyaw), 3 * t.sigma_yaw_rad) << t.id;
    }
  }
  fs::remove_all(dir);
}

TEST(CalibrationSim, SurveyFoldersThatCannotBeCalibratedAreRefused) {
  const std::string dir = TempDir("roost_survey_bad_");
  app::WriteBundleSurvey(dir, 4, 3);
  // The master named in tags.yaml is never in view.
  {
    std::ofstream t(dir + "/tags.yaml");
    t << "master_id: 7\ntags:\n  - {id: 7, size_m: 0.15}\n  - {id: 5, size_m: 0.15}\n";
  }
  int frames = 0;
  const auto r = calibration::CalibrateBundle(app::ReadBundleSurvey(dir, &frames));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("master tag 7 is never seen"), std::string::npos) << r.error;
  // No frames at all.
  fs::remove_all(dir + "/frames");
  fs::create_directories(dir + "/frames");
  try {
    app::ReadBundleSurvey(dir, &frames);
    FAIL() << "read a survey without frames";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no camera frames"), std::string::npos) << e.what();
  }
  // A malformed camera file names its key.
  {
    std::ofstream c(dir + "/camera.yaml");
    c << "width: 752\nheight: 480\nfx: nope\n";
  }
  try {
    app::ReadBundleSurvey(dir, &frames);
    FAIL() << "read a malformed camera.yaml";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("camera.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fx"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roost
