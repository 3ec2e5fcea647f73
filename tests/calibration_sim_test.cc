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
#include "apps/roost/system_setup.h"
#include "logs/recorder.h"
#include "modules/calibration/core/bundle_calibration.h"
#include "modules/sim/airframe.h"
#include "modules/sim/core/camera.h"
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

// A recorded calibration flight (figure-eights, yaw spins and dashes, magnetometer fusion off)
// gives the magnetometer's orientation, the world field and the hard iron, the GPS lever arm and
// the pressure port's horizontal offset against the world's truth.
TEST(CalibrationSim, CalibrationFlightGivesTheExtrinsics) {
  const std::string dir = TempDir("roost_calflight_");
  app::RecordCalibrationFlight(dir, 1);  // take-off and the whole pattern
  int nav = 0;
  const app::ExtrinsicsSolution x = app::SolveExtrinsics(dir, 6.0, &nav);
  ASSERT_TRUE(x.result.mag.ok) << x.result.mag.error;  // the joint solve, not the fallback
  const calibration::MagCalibrationResult& r = x.mag();
  // Truth: the world's magnetometer (modules/sim/core/sensors.h defaults).
  const Eigen::Vector3d rpy(0.01, -0.005, 0.02), m_W(0.8, 21.5, -42.8), hard(3.0, -2.0, 1.0);
  std::printf("%d samples; rpy error (%+.3f, %+.3f, %+.3f) deg, 1σ (%.3f, %.3f, %.3f); m_W error (%+.3f, %+.3f, %+.3f) uT; "
              "hard iron error (%+.3f, %+.3f, %+.3f) uT; residual correlated over %.0f samples\n",
              r.samples, (r.rpy_IM_rad - rpy).x() / kDeg, (r.rpy_IM_rad - rpy).y() / kDeg, (r.rpy_IM_rad - rpy).z() / kDeg,
              r.sigma_rpy_rad.x() / kDeg, r.sigma_rpy_rad.y() / kDeg, r.sigma_rpy_rad.z() / kDeg, (r.m_W_ut - m_W).x(),
              (r.m_W_ut - m_W).y(), (r.m_W_ut - m_W).z(), (r.hard_iron_ut - hard).x(), (r.hard_iron_ut - hard).y(),
              (r.hard_iron_ut - hard).z(), r.correlation_samples);
  // On the logged attitude (magnetometer fusion off: its heading 10-20° off in the spins) the
  // orientation was 0.4-1.1° off on drawn airframes; on the windows' attitude it is within
  // 0.06° over 17 flights (calibration README). Over those flights the errors' RMS was 1.24
  // (q_IM) and 1.38 (hard iron) times the reported σ, so "3σ" here is 3σ of the spread seen,
  // not of the σ reported (this flight's pitch came out at 3.2 reported σ, 0.039°, when the
  // vehicle's rest on the pad became static).
  constexpr double kSigmaSeen = 1.4;
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT(std::abs(r.rpy_IM_rad(a) - rpy(a)), 0.15 * kDeg) << a;
    EXPECT_LT(std::abs(r.rpy_IM_rad(a) - rpy(a)), 3 * kSigmaSeen * r.sigma_rpy_rad(a)) << a;
    EXPECT_LT(std::abs(r.m_W_ut(a) - m_W(a)), 3 * kSigmaSeen * r.sigma_m_W_ut(a)) << a;
    EXPECT_LT(std::abs(r.hard_iron_ut(a) - hard(a)), 3 * kSigmaSeen * r.sigma_hard_iron_ut(a)) << a;
    EXPECT_LT(std::abs(r.hard_iron_ut(a) - hard(a)), 0.4) << a;
  }
  // GPS lever arm and pressure port (modules/sim/core/sensors.h defaults), from the same solve.
  const calibration::LeverArmResult& l = x.result;
  const Eigen::Vector3d p_IG(0.04, -0.03, 0.18), p_IP(0.03, 0.05, 0.04);
  const Eigen::Vector3d e = l.p_IG_m - p_IG, ep = l.p_IP_m - p_IP;
  std::printf("%d windows, %d GPS velocities; p_IG error (%+.1f, %+.1f, %+.1f) mm, 1σ (%.1f, %.1f, %.1f); p_IP error "
              "(%+.1f, %+.1f) mm, 1σ (%.1f, %.1f); b_p %.3f m (1σ %.3f)\n",
              l.windows, l.gps_used, 1e3 * e.x(), 1e3 * e.y(), 1e3 * e.z(), 1e3 * l.sigma_p_IG_m.x(),
              1e3 * l.sigma_p_IG_m.y(), 1e3 * l.sigma_p_IG_m.z(), 1e3 * ep.x(), 1e3 * ep.y(), 1e3 * l.sigma_p_IP_m.x(),
              1e3 * l.sigma_p_IP_m.y(), l.b_p_m, l.sigma_b_p_m);
  for (int a = 0; a < 3; ++a) {
    EXPECT_TRUE(l.p_IG_observable[a]) << a;
    EXPECT_LT(std::abs(e(a)), 0.01) << a;  // issue 9: ≤ 1 cm per axis
    EXPECT_LT(std::abs(e(a)), 3 * l.sigma_p_IG_m(a)) << a;
  }
  // This flight tilts too little for the port's horizontal offset (1σ ≈ 1 cm, its errors
  // 1.5× that): the tool must say so rather than write it. A port height offset is the baro
  // bias: never claimed.
  for (int a = 0; a < 3; ++a) EXPECT_FALSE(l.p_IP_observable[a]) << a;
  EXPECT_GT(l.sigma_p_IP_m.x(), 0.004);
  EXPECT_EQ(l.sigma_p_IP_m.z(), 0.0);
  EXPECT_EQ(l.p_IP_m.z(), 0.04);  // held at the log's nominal value
  fs::remove_all(dir);
}

// An airframe far from its nominal values (installed hard iron of tens of µT, soft iron, a
// magnetometer mount degrees off; the stack told none of it): the calibration flight still gives
// the magnetometer within issue 18's goals (≤ 1 µT, ≤ 0.3°) and the lever arm within 1 cm, each
// within its reported 3σ. Airframe 4242 is this test's own; the spread over other airframes is in
// the calibration README.
TEST(CalibrationSim, ADrawnAirframeIsCalibratedFromItsFlight) {
  const uint64_t airframe = 4242;
  Schedule truth = LoadScheduleFile("schedules/world_6dof.yaml");
  sim::ApplyAirframe(&truth, airframe, "world");
  YAML::Node mag, gps, imu;
  for (const auto& i : truth.instances) {
    if (i.name == "mag") mag = i.params;
    if (i.name == "gps") gps = i.params["gps"];
    if (i.name == "imu") imu = i.params;
  }
  const auto vec = [](const YAML::Node& n) {
    const auto v = n.as<std::vector<double>>();
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
  const auto rot = [](const Eigen::Vector3d& e) {
    return (Eigen::AngleAxisd(e.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(e.y(), Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(e.x(), Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
  };
  // The stack's frame is the IMU's, itself drawn ±1° from the body: the truths are in I.
  const Eigen::Matrix3d R_BI = rot(vec(imu["misalignment_rpy_rad"]));
  const Eigen::Matrix3d R_IM = R_BI.transpose() * rot(vec(mag["misalignment_rpy_rad"]));
  const Eigen::Vector3d rpy(std::atan2(R_IM(2, 1), R_IM(2, 2)), std::asin(-R_IM(2, 0)), std::atan2(R_IM(1, 0), R_IM(0, 0)));
  const Eigen::Vector3d hard = vec(mag["hard_iron_t"]) * 1e6;
  const Eigen::Vector3d p_IG = R_BI.transpose() * vec(gps["antenna_B_m"]);
  const std::string dir = TempDir("roost_calflight_airframe_");
  app::RecordCalibrationFlight(dir, 3, 650'000, airframe);
  int nav = 0;
  const app::ExtrinsicsSolution x = app::SolveExtrinsics(dir, 6.0, &nav);
  ASSERT_TRUE(x.result.mag.ok) << x.result.mag.error;
  const calibration::MagCalibrationResult& r = x.mag();
  std::printf("airframe %llu: hard iron (%.1f, %.1f, %.1f) uT, error (%+.3f, %+.3f, %+.3f) uT; rpy error (%+.3f, %+.3f, "
              "%+.3f) deg\n",
              static_cast<unsigned long long>(airframe), hard.x(), hard.y(), hard.z(), (r.hard_iron_ut - hard).x(),
              (r.hard_iron_ut - hard).y(), (r.hard_iron_ut - hard).z(), (r.rpy_IM_rad - rpy).x() / kDeg,
              (r.rpy_IM_rad - rpy).y() / kDeg, (r.rpy_IM_rad - rpy).z() / kDeg);
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT(std::abs(r.hard_iron_ut(a) - hard(a)), 1.0) << a;
    EXPECT_LT(std::abs(r.hard_iron_ut(a) - hard(a)), 3 * r.sigma_hard_iron_ut(a)) << a;
    EXPECT_LT(std::abs(r.rpy_IM_rad(a) - rpy(a)), 0.3 * kDeg) << a;
    EXPECT_LT(std::abs(r.rpy_IM_rad(a) - rpy(a)), 3 * r.sigma_rpy_rad(a)) << a;
  }
  const calibration::LeverArmResult& l = x.result;
  for (int a = 0; a < 3; ++a) EXPECT_LT(std::abs(l.p_IG_m(a) - p_IG(a)), 0.01) << a;
  // The gyro's scale factors are seen well enough to be written (the estimator divides them
  // out); the accelerometer's are not, and keep 0.
  const Eigen::Vector3d s_g = vec(imu["gyro_scale_error"]);
  std::printf("gyro scale error (%+.3f, %+.3f, %+.3f) %%, 1σ (%.3f, %.3f, %.3f) %%\n", 100 * (l.s_g - s_g).x(),
              100 * (l.s_g - s_g).y(), 100 * (l.s_g - s_g).z(), 100 * l.sigma_s_g.x(), 100 * l.sigma_s_g.y(),
              100 * l.sigma_s_g.z());
  for (int a = 0; a < 3; ++a) {
    EXPECT_TRUE(l.s_g_observable[a]) << a;
    EXPECT_LT(std::abs(l.s_g(a) - s_g(a)), 3 * l.sigma_s_g(a)) << a;
    EXPECT_LT(std::abs(l.s_g(a) - s_g(a)), 0.003) << a;
    EXPECT_FALSE(l.s_a_observable[a]) << a;
  }
  fs::remove_all(dir);
}

// A log that never left the pad is refused: no calibration from no motion.
TEST(CalibrationSim, ExtrinsicsFromALogWithoutAFlightAreRefused) {
  const std::string dir = TempDir("roost_noflight_");
  {
    app::SimSystem s = app::BuildSimSystem("schedules/roost_stack.yaml", "", 1, {});
    logs::RecorderOptions ro;
    ro.dir = dir;
    ro.world = s.world.get();
    ro.lossless = true;
    logs::Recorder rec(*s.system, app::MakeLogMeta(s, 1, "noflight"), ro);
    std::string err;
    ASSERT_TRUE(rec.Start(0, &err)) << err;
    for (int64_t t = 0; t < 8'000; ++t) s.system->Step(t);  // initialising on the pad
    rec.Finish();
  }
  int nav = 0;
  const calibration::MagCalibrationResult r = calibration::CalibrateMagnetometer(app::ReadMagFlight(dir, &nav));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("too few magnetometer samples"), std::string::npos) << r.error;
  const calibration::LeverArmResult l = calibration::CalibrateLeverArms(app::ReadLeverArmFlight(dir));
  EXPECT_FALSE(l.ok);
  EXPECT_NE(l.error.find("too few flight windows"), std::string::npos) << l.error;
  fs::remove_all(dir);
}

// The bundle from a flight's own log: the downward camera's frames of two landings, the
// intrinsics and tag list from the log's parameters, the first tag as the gauge at its logged
// pose. Scored against the world's pad (modules/sim/core/camera.h).
TEST(CalibrationSim, BundleFromTheLandingsOfAFlightLog) {
  const std::string dir = TempDir("roost_bundle_log_");
  {
    app::SimOverrides o;
    o.stack_sets = {"master.sorties=2"};
    app::SimSystem s = app::BuildSimSystem("schedules/roost_stack.yaml", "", 1, o);
    logs::RecorderOptions ro;
    ro.dir = dir;
    ro.world = s.world.get();
    ro.lossless = true;
    logs::Recorder rec(*s.system, app::MakeLogMeta(s, 1, "bundlelog"), ro);
    std::string err;
    ASSERT_TRUE(rec.Start(0, &err)) << err;
    for (int64_t t = 0; t < 260'000; ++t) s.system->Step(t);  // two sorties and their landings
    rec.Finish();
  }
  std::vector<vision::BundleTag> nominal;
  int frames = 0;
  const calibration::BundleCalibrationInput in = app::ReadBundleLog(dir, -1, 5, &nominal, &frames);
  const calibration::BundleCalibrationResult r = calibration::CalibrateBundle(in);
  ASSERT_TRUE(r.ok) << r.error;
  std::printf("%d frames read, %d used, %d corners, rms %.3f px\n", frames, r.frames_used, r.corners_used, r.rms_px);
  EXPECT_GT(r.frames_used, 30);
  const sim::PadScene scene;
  const sim::TagPlacement* master = nullptr;
  for (const auto& t : scene.tags) master = t.id == in.master_id ? &t : master;
  ASSERT_NE(master, nullptr);
  for (const auto& t : r.tags) {
    for (const auto& w : scene.tags) {
      if (w.id != t.id || w.id == in.master_id) continue;
      // Truth relative to the master, in the master's frame (the gauge of this calibration).
      const Eigen::Vector2d d = Eigen::Rotation2Dd(-master->yaw_rad) *
                                (Eigen::Vector2d(w.x_m, w.y_m) - Eigen::Vector2d(master->x_m, master->y_m));
      const Eigen::Vector2d e = t.p_PT_m.head<2>() - d;
      const double eyaw = std::remainder(t.yaw_rad - (w.yaw_rad - master->yaw_rad), 2 * M_PI);
      std::printf("tag %2d: error (%+.2f, %+.2f) mm, yaw %+.3f deg; 1σ (%.2f, %.2f) mm\n", t.id, 1e3 * e.x(), 1e3 * e.y(),
                  eyaw / kDeg, 1e3 * t.sigma_p_m.x(), 1e3 * t.sigma_p_m.y());
      EXPECT_LT(e.norm(), 0.002) << t.id;
      EXPECT_LT(std::abs(eyaw), 0.2 * kDeg) << t.id;
    }
  }
  fs::remove_all(dir);
}

TEST(CalibrationSim, BundleFromALogWithoutCameraFramesIsRefused) {
  const std::string dir = TempDir("roost_bundle_nolog_");
  {
    app::SimSystem s = app::BuildSimSystem("schedules/roost_stack.yaml", "", 1, {});
    logs::RecorderOptions ro;
    ro.dir = dir;
    ro.world = s.world.get();
    logs::Recorder rec(*s.system, app::MakeLogMeta(s, 1, "nocamera"), ro);
    std::string err;
    ASSERT_TRUE(rec.Start(0, &err)) << err;
    for (int64_t t = 0; t < 2'000; ++t) s.system->Step(t);  // on the pad: the camera never streams
    rec.Finish();
  }
  std::vector<vision::BundleTag> nominal;
  int frames = 0;
  try {
    app::ReadBundleLog(dir, -1, 5, &nominal, &frames);
    FAIL() << "calibrated from a log without camera frames";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no camera frames"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roost
