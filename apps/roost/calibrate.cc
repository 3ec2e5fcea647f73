// `roost calibrate bundle DIR`: the tag bundle from a folder of camera images (camera.yaml with
// the intrinsics, tags.yaml with the ids, sizes and master, frames/*.png), and
// `roost sim --scenario bundle-survey --out DIR`, which renders such a folder in the simulator
// with its truth (truth.yaml) so the calibration can be scored.
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <xxhash.h>
#include <yaml-cpp/yaml.h>

#include "apps/roost/commands.h"
#include "apps/roost/yaml_files.h"
#include "logs/log_file.h"
#include "modules/calibration/core/bundle_calibration.h"
#include "modules/calibration/core/camera_mount_calibration.h"
#include "modules/calibration/core/lever_arm_calibration.h"
#include "modules/calibration/core/mag_calibration.h"
#include "modules/estimator/core/eskf.h"
#include "modules/estimator/msgs.h"
#include "modules/io/msgs.h"
#include "replay/replay.h"
#include "runtime/wire.h"
#include "modules/sim/core/camera.h"
#include "modules/vision/core/vision.h"
#include "runtime/config_error.h"
#include "runtime/wall_clock.h"
#include "roost_git_hash.h"  // generated at build time

namespace roost::app {
namespace {

namespace fs = std::filesystem;

}  // namespace

// The survey: a hand-held camera over the pad with a 15 cm master tag (id 0) at the landing
// point, as the paper calibrates it; poses seeded, heights 0.6–2.5 m, tilts up to 20°.
void WriteBundleSurvey(const std::string& dir, int views, uint64_t seed) {
  sim::CameraModel cam;
  sim::PadScene scene;
  scene.tags.insert(scene.tags.begin(), {0, 0.15, 0.0, 0.0, 0.0});
  sim::GroundRenderer renderer(cam, scene, seed);
  fs::create_directories(dir + "/frames");
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<uint8_t> px(static_cast<size_t>(cam.width) * cam.height);
  for (int i = 0; i < views; ++i) {
    const double h = 0.6 + 0.95 * (1 + u(g));
    const Eigen::Vector3d p_WC(0.35 * u(g), 0.45 + 0.45 * u(g), h);
    const Eigen::Matrix3d R_WC = (Eigen::AngleAxisd(M_PI * u(g), Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(0.35 * u(g), Eigen::Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(0.35 * u(g), Eigen::Vector3d::UnitY()))
                                     .toRotationMatrix();
    renderer.Render(p_WC, R_WC, 2.0, 1.0, static_cast<uint64_t>(i), px.data());
    char name[64];
    std::snprintf(name, sizeof name, "/frames/%04d.png", i);
    const cv::Mat img(cam.height, cam.width, CV_8UC1, px.data());
    if (!cv::imwrite(dir + name, img)) throw ConfigError(dir + name + ": cannot write");
  }
  std::ofstream c(dir + "/camera.yaml");
  c << "# Intrinsics of the simulated downward camera (radial-tangential distortion).\n"
    << "width: " << cam.width << "\nheight: " << cam.height << "\nfx: " << cam.fx << "\nfy: " << cam.fy
    << "\ncx: " << cam.cx << "\ncy: " << cam.cy << "\nk1: " << cam.k1 << "\nk2: " << cam.k2 << "\np1: " << cam.p1
    << "\np2: " << cam.p2 << "\n";
  std::ofstream t(dir + "/tags.yaml");
  t << "# The tags to calibrate (tag36h11) and the master at the landing point (the gauge).\nmaster_id: 0\ntags:\n";
  for (const auto& tag : scene.tags) t << "  - {id: " << tag.id << ", size_m: " << tag.size_m << "}\n";
  std::ofstream tr(dir + "/truth.yaml");
  tr.precision(9);
  tr << "# Simulator truth: tag centres and yaw in the pad frame.\ntags:\n";
  for (const auto& tag : scene.tags) {
    tr << "  - {id: " << tag.id << ", size_m: " << tag.size_m << ", x_m: " << tag.x_m << ", y_m: " << tag.y_m
       << ", z_m: 0, yaw_rad: " << tag.yaw_rad << "}\n";
  }
  if (!c || !t || !tr) throw ConfigError(dir + ": cannot write the survey files");
  std::printf("bundle survey: %d views, camera.yaml, tags.yaml, truth.yaml in %s\n", views, dir.c_str());
}

namespace {

// Rectifies and detects every listed tag in each frame `next` yields (false: no more frames).
calibration::BundleCalibrationInput DetectBundle(const vision::Intrinsics& k, const std::map<int32_t, double>& tags,
                                                 int32_t master_id,
                                                 const std::function<bool(std::vector<uint8_t>*)>& next,
                                                 int* frames_read) {
  calibration::BundleCalibrationInput in;
  in.camera = {k.fx, k.fy, k.cx, k.cy};
  in.master_id = master_id;
  in.tag_size_m = tags;
  vision::BundleLayout layout;
  for (const auto& [id, size] : tags) layout.tags.push_back({id, size, 0, 0, 0});
  const vision::Rectifier rect(k);
  vision::DetectorParams dp;
  const vision::TagDetector det(dp, layout);
  std::vector<uint8_t> raw, rectified(static_cast<size_t>(k.width) * k.height);
  int frame = 0;
  while (next(&raw)) {
    rect.Rectify(raw.data(), 0, 0, k.width, k.height, rectified.data());
    for (const vision::TagDetection& d : det.Detect(rectified.data(), k.width, k.height, k.width, 0, 0, 1.0f, nullptr)) {
      in.observations.push_back({frame, d.id, d.corners_px});
    }
    ++frame;
  }
  *frames_read = frame;
  return in;
}

}  // namespace

// Detection of every listed tag in every frame of a folder, rectified.
calibration::BundleCalibrationInput ReadBundleSurvey(const std::string& dir, int* frames_read) {
  const std::string cfile = dir + "/camera.yaml", tfile = dir + "/tags.yaml";
  const YAML::Node c = LoadYaml(cfile), t = LoadYaml(tfile);
  const vision::Intrinsics k = ReadIntrinsicsYaml(c, cfile);
  const int32_t master_id = Required<int>(t, "master_id", tfile);
  if (!t["tags"] || !t["tags"].IsSequence()) throw ConfigError(tfile + ": tags: expected a list of {id, size_m}");
  std::map<int32_t, double> tags;
  for (size_t i = 0; i < t["tags"].size(); ++i) {
    const YAML::Node n = t["tags"][i];
    const std::string where = tfile + ": tags[" + std::to_string(i) + "]";
    const int id = Required<int>(n, "id", where);
    const double size = Required<double>(n, "size_m", where);
    if (id < 0 || id > 586 || !(size > 0.01 && size < 5)) throw ConfigError(where + ": id 0..586 and size_m 0.01..5 m");
    tags[id] = size;
  }
  const std::vector<fs::path> files = SurveyFrames(dir);
  size_t i = 0;
  return DetectBundle(
      k, tags, master_id,
      [&](std::vector<uint8_t>* px) {
        if (i >= files.size()) return false;
        const fs::path& f = files[i++];
        const cv::Mat img = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
        if (img.empty() || img.cols != k.width || img.rows != k.height || !img.isContinuous()) {
          throw ConfigError(f.string() + ": not a " + std::to_string(k.width) + "x" + std::to_string(k.height) +
                            " grey image (camera.yaml)");
        }
        px->assign(img.data, img.data + img.total());
        return true;
      },
      frames_read);
}

// The downward camera's frames recorded in a flight's log (`input.camera`), with the intrinsics
// and the bundle's tag list from the log's own parameters (the vision instance). Every
// `every`-th frame is used: consecutive frames at 20 Hz add little geometry.
// vision.pad's `camera` parameter as a log's parameters carry it (throws YAML::Exception).
vision::Intrinsics IntrinsicsOf(const YAML::Node& c) {
  vision::Intrinsics k;
  k.width = c["width"].as<int>();
  k.height = c["height"].as<int>();
  k.fx = c["fx"].as<double>();
  k.fy = c["fy"].as<double>();
  k.cx = c["cx"].as<double>();
  k.cy = c["cy"].as<double>();
  k.k1 = c["k1"].as<double>();
  k.k2 = c["k2"].as<double>();
  k.p1 = c["p1"].as<double>();
  k.p2 = c["p2"].as<double>();
  return k;
}

calibration::BundleCalibrationInput ReadBundleLog(const std::string& path, int32_t master_id, int every,
                                                  std::vector<vision::BundleTag>* nominal, int* frames_read) {
  std::string err;
  const auto files = replay::LogFilesOf(path, &err);
  if (files.empty()) throw ConfigError(path + ": no logs (" + err + ")");
  vision::Intrinsics k;
  std::map<int32_t, double> tags;
  std::vector<std::vector<uint8_t>> frames;
  int64_t n = 0;
  for (const std::string& file : files) {
    logs::LogFile f;
    if (!f.Open(file, &err)) throw ConfigError(err);
    if (tags.empty()) {
      try {
        const YAML::Node v = YAML::Load(f.meta().stack_params_yaml)["vision"];
        k = IntrinsicsOf(v["camera"]);
        for (const YAML::Node& t : v["bundle"]) {
          vision::BundleTag b;
          b.id = t["id"].as<int>();
          b.size_m = t["size_m"].as<double>();
          b.x_m = t["x_m"].as<double>();
          b.y_m = t["y_m"].as<double>();
          b.yaw_rad = t["yaw_rad"].as<double>();
          tags[b.id] = b.size_m;
          nominal->push_back(b);
        }
      } catch (const YAML::Exception& e) {
        throw ConfigError(file + ": the log's parameters lack the vision instance's camera and bundle (" + e.msg + ")");
      }
    }
    const uint16_t cam = f.FindChannel("input", "camera");
    if (!cam) continue;
    for (const auto& m : f.messages()) {
      if (m.channel_id != cam) continue;
      if (n++ % every != 0) continue;
      io::CameraFrame fr;
      if (!wire::Decode(f.data(m), &fr)) {
        throw ConfigError(file + ": camera input at tick " + std::to_string(m.tick) + " does not decode");
      }
      const int64_t fw = fr.width, fh = fr.height, fx0 = fr.x0, fy0 = fr.y0;
      if (!vision::WindowOnSensor(k, fx0, fy0, fw, fh, fr.pixels.bytes.size())) {
        throw ConfigError(file + ": camera frame at tick " + std::to_string(m.tick) + " is " + std::to_string(fw) +
                          "x" + std::to_string(fh) + " at (" + std::to_string(fx0) + ", " + std::to_string(fy0) +
                          ") with " + std::to_string(fr.pixels.bytes.size()) + " bytes, not a window of the vision camera " +
                          std::to_string(k.width) + "x" + std::to_string(k.height));
      }
      // A readout window goes back onto the sensor; what it did not read out stays black.
      std::vector<uint8_t>& px = frames.emplace_back(static_cast<size_t>(k.width) * k.height);
      vision::PlaceWindow(k, reinterpret_cast<const uint8_t*>(fr.pixels.bytes.data()), fx0, fy0, fw, fh, px.data());
    }
  }
  if (frames.empty()) throw ConfigError(path + ": no camera frames in this log (input.camera)");
  if (master_id < 0) master_id = nominal->front().id;
  if (!tags.count(master_id)) throw ConfigError(path + ": master tag " + std::to_string(master_id) + " is not in the bundle");
  size_t i = 0;
  return DetectBundle(
      k, tags, master_id,
      [&](std::vector<uint8_t>* px) {
        if (i >= frames.size()) return false;
        *px = std::move(frames[i++]);
        return true;
      },
      frames_read);
}

// The camera mount problem from a flight's log: every camera frame detected offline (rectified
// full frame, decimation 1, the bundle of the log's vision parameters), the estimator's trajectory,
// and each frame's pad from bundle PnP with the log's mount as the initial values.
// An estimate a calibration can use: ok, or degraded. An airframe whose hard iron is far from
// the nominal has its magnetometer rejected by the filter (degraded) while tilt and heading come
// from gravity and the GPS-aided dynamics: the selection must not depend on the nominal being
// right.
bool Usable(int32_t status) {
  return status == static_cast<int32_t>(estimator::Status::kOk) ||
         status == static_cast<int32_t>(estimator::Status::kDegraded);
}

// A logged IMU sample in SI units, in the IMU's axes.
calibration::ImuSampleSi ImuSi(const io::ImuSample& s) {
  calibration::ImuSampleSi x;
  x.t_ns = s.t_ns;
  for (int i = 0; i < 3; ++i) {
    x.a_I_mps2(i) = s.accel_counts[i] * s.accel_scale;
    x.omega_I_radps(i) = s.gyro_counts[i] * s.gyro_scale;
  }
  return x;
}
bool Finite(const calibration::ImuSampleSi& x) { return x.a_I_mps2.allFinite() && x.omega_I_radps.allFinite(); }

struct CameraMountRead {
  calibration::CameraMountInput in;
  vision::Intrinsics camera;  // the log's (nominal)
  int64_t offset_nominal_ns = 0;
  int frames = 0, frames_with_tags = 0;
};

CameraMountRead ReadCameraMountFlight(const std::string& path) {
  std::string err;
  const auto files = replay::LogFilesOf(path, &err);
  if (files.empty()) throw ConfigError(path + ": no logs (" + err + ")");
  CameraMountRead out;
  calibration::CameraMountInput& in = out.in;
  vision::Intrinsics k;
  vision::BundleLayout layout;
  struct Raw {
    int64_t t_ns;
    std::vector<vision::TagDetection> dets;
  };
  std::vector<Raw> raws;
  std::unique_ptr<vision::Rectifier> rect;
  std::unique_ptr<vision::TagDetector> det;
  for (const std::string& file : files) {
    logs::LogFile f;
    if (!f.Open(file, &err)) throw ConfigError(err);
    if (!rect) {
      try {
        const YAML::Node v = YAML::Load(f.meta().stack_params_yaml)["vision"];
        k = IntrinsicsOf(v["camera"]);
        for (const YAML::Node& t : v["bundle"]) {
          layout.tags.push_back({t["id"].as<int>(), t["size_m"].as<double>(), t["x_m"].as<double>(),
                                 t["y_m"].as<double>(), t["yaw_rad"].as<double>()});
        }
        for (int i = 0; i < 3; ++i) {
          in.p_BC_m(i) = v["p_BC_m"][i].as<double>();
          in.rpy_BC_nominal_rad(i) = v["rpy_BC_rad"][i].as<double>();
        }
        if (v["camera_time_offset_ns"]) out.offset_nominal_ns = v["camera_time_offset_ns"].as<int64_t>();
      } catch (const YAML::Exception& e) {
        throw ConfigError(file + ": the log's parameters lack the vision instance's camera, mount and bundle (" + e.msg + ")");
      }
      in.fx = k.fx, in.fy = k.fy, in.cx = k.cx, in.cy = k.cy;
      in.k1 = k.k1, in.k2 = k.k2, in.p1 = k.p1, in.p2 = k.p2;
      rect = std::make_unique<vision::Rectifier>(k);
      det = std::make_unique<vision::TagDetector>(vision::DetectorParams{}, layout);
    }
    const uint16_t cam = f.FindChannel("input", "camera"), nav_id = f.FindChannel("output", "estimator.nav");
    if (!nav_id) throw ConfigError(file + ": no estimator.nav in this log (record it: schedules/roost_stack.yaml log.record)");
    const uint16_t imu_id = f.FindChannel("input", "imu"), health_id = f.FindChannel("output", "estimator.health");
    std::vector<uint8_t> sensor(static_cast<size_t>(k.width) * k.height), rectified(sensor.size());
    for (const auto& m : f.messages()) {
      if (m.channel_id == imu_id && imu_id) {
        // The raw IMU: the visual-inertial solve's trajectory (the estimator's only starts it).
        io::ImuSample smp;
        if (!wire::Decode(f.data(m), &smp)) throw ConfigError(file + ": imu input at tick " + std::to_string(m.tick) + " does not decode");
        const calibration::ImuSampleSi x = ImuSi(smp);
        if (Finite(x) && (in.imu.empty() || x.t_ns > in.imu.back().t_ns)) in.imu.push_back(x);
      } else if (m.channel_id == health_id && health_id) {
        // The biases as the filter had them while airborne: where the solve starts.
        estimator::EstimatorHealth h;
        if (!wire::Decode(f.data(m), &h)) throw ConfigError(file + ": estimator.health at tick " + std::to_string(m.tick) + " does not decode");
        if (Usable(h.status) && !in.trajectory.empty() && in.trajectory.back().p_WB_m.z() > 2.0) {
          in.b_g_radps = h.b_g_radps;
          in.b_a_mps2 = h.b_a_mps2;
        }
      } else if (m.channel_id == nav_id) {
        estimator::NavState n;
        if (!wire::Decode(f.data(m), &n)) throw ConfigError(file + ": estimator.nav at tick " + std::to_string(m.tick) + " does not decode");
        if (n.status != 2 && n.status != 3) continue;
        if (!in.trajectory.empty() && n.t_ns <= in.trajectory.back().t_ns) continue;
        in.trajectory.push_back({n.t_ns, n.p_WB_m, n.v_W_mps, n.q_WB, n.omega_B_radps});
      } else if (m.channel_id == cam && cam) {
        io::CameraFrame fr;
        if (!wire::Decode(f.data(m), &fr)) throw ConfigError(file + ": camera input at tick " + std::to_string(m.tick) + " does not decode");
        if (!vision::WindowOnSensor(k, fr.x0, fr.y0, fr.width, fr.height, fr.pixels.bytes.size())) {
          throw ConfigError(file + ": camera frame at tick " + std::to_string(m.tick) + " is not a window of the vision camera");
        }
        ++out.frames;
        std::fill(sensor.begin(), sensor.end(), uint8_t{0});
        vision::PlaceWindow(k, reinterpret_cast<const uint8_t*>(fr.pixels.bytes.data()), fr.x0, fr.y0, fr.width, fr.height,
                            sensor.data());
        rect->Rectify(sensor.data(), 0, 0, k.width, k.height, rectified.data());
        auto dets = det->Detect(rectified.data(), k.width, k.height, k.width, 0, 0, 1.0f, nullptr);
        if (!dets.empty()) raws.push_back({fr.t_ns, std::move(dets)});
      }
    }
  }
  const Eigen::Matrix3d R_BC0 = (Eigen::AngleAxisd(in.rpy_BC_nominal_rad.z(), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(in.rpy_BC_nominal_rad.y(), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(in.rpy_BC_nominal_rad.x(), Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
  for (const Raw& r : raws) {
    calibration::CameraMountNav n;
    if (!calibration::InterpolateNav(in.trajectory, r.t_ns - out.offset_nominal_ns, &n)) continue;
    const Eigen::Matrix3d R_WC = n.q_WB.toRotationMatrix() * R_BC0;
    const vision::PnpResult pnp = vision::SolveBundlePnP(r.dets, layout, k, R_WC.transpose() * Eigen::Vector3d::UnitZ(), {});
    if (!pnp.ok) continue;
    calibration::CameraMountFrame fr;
    fr.t_ns = r.t_ns;
    const Eigen::Matrix3d R_WP = R_WC * pnp.R_CP;
    fr.p_WP_init_m = n.p_WB_m + n.q_WB * in.p_BC_m + R_WC * pnp.t_CP_m;
    fr.yaw_WP_init_rad = std::atan2(R_WP(1, 0), R_WP(0, 0));
    for (const vision::TagDetection& d : r.dets) {
      const vision::BundleTag* t = layout.Find(d.id);
      if (!t) continue;
      const auto corners = layout.Corners(*t);
      // Back to the raw image, where the camera's own intrinsics apply (the rectification used
      // the nominal ones).
      for (int c = 0; c < 4; ++c) fr.corners.push_back({corners[c], vision::DistortPixel(k, d.corners_px[c])});
    }
    in.frames.push_back(std::move(fr));
  }
  out.frames_with_tags = static_cast<int>(in.frames.size());
  out.camera = k;
  return out;
}

// Where a calibration came from: the airframe the log's stack was configured for, and a digest of
// the log's bytes (every file, in order), so a calibration names the flight it was made from.
struct Provenance {
  std::string airframe_id = "nominal";
  std::string hash;
  int files = 0;
};

Provenance ProvenanceOf(const std::string& path) {
  Provenance p;
  std::string err;
  XXH64_state_t* st = XXH64_createState();
  XXH64_reset(st, 0);
  for (const std::string& file : replay::LogFilesOf(path, &err)) {
    std::ifstream in(file, std::ios::binary);
    std::vector<char> buf(1 << 20);
    while (in) {
      in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
      XXH64_update(st, buf.data(), static_cast<size_t>(in.gcount()));
    }
    if (p.files++ == 0) {
      logs::LogFile f;
      if (f.Open(file, &err)) {
        const YAML::Node id = YAML::Load(f.meta().stack_params_yaml)["estimator"]["airframe_id"];
        if (id) p.airframe_id = id.as<std::string>();
      }
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(XXH64_digest(st)));
  XXH64_freeState(st);
  p.hash = hex;
  return p;
}


// Magnetometer samples with the logged attitude, in flight and away from the pad's metal.
std::vector<calibration::MagSampleWithAttitude> ReadMagFlight(const std::string& path, int* nav_samples) {
  std::string err;
  const auto files = replay::LogFilesOf(path, &err);
  if (files.empty()) throw ConfigError(path + ": no logs (" + err + ")");
  std::vector<calibration::MagSampleWithAttitude> out;
  *nav_samples = 0;
  for (const std::string& file : files) {
    logs::LogFile f;
    if (!f.Open(file, &err)) throw ConfigError(err);
    const uint16_t mag_id = f.FindChannel("input", "mag");
    const uint16_t nav_id = f.FindChannel("output", "estimator.nav");
    if (!mag_id) throw ConfigError(file + ": no magnetometer input in this log");
    if (!nav_id) throw ConfigError(file + ": no estimator.nav in this log (record it: schedules/roost_stack.yaml log.record)");
    std::vector<std::pair<int64_t, estimator::NavState>> nav;
    std::vector<std::pair<int64_t, io::MagSample>> mag;
    for (const auto& m : f.messages()) {
      if (m.channel_id == nav_id) {
        estimator::NavState n;
        if (!wire::Decode(f.data(m), &n)) throw ConfigError(file + ": estimator.nav at tick " + std::to_string(m.tick) + " does not decode");
        nav.emplace_back(m.tick, n);
      } else if (m.channel_id == mag_id) {
        io::MagSample s;
        if (!wire::Decode(f.data(m), &s)) throw ConfigError(file + ": mag input at tick " + std::to_string(m.tick) + " does not decode");
        mag.emplace_back(m.tick, s);
      }
    }
    *nav_samples += static_cast<int>(nav.size());
    size_t j = 0;
    for (const auto& [tick, s] : mag) {
      while (j + 1 < nav.size() && nav[j + 1].first <= tick) ++j;
      if (j + 1 >= nav.size() || nav[j].first > tick) continue;
      const estimator::NavState& a = nav[j].second;
      const estimator::NavState& b = nav[j + 1].second;
      if (!Usable(a.status) || !Usable(b.status)) continue;
      // Airborne and clear of the pad (its field decays with the cube of the distance).
      if (a.p_WB_m.z() < 2.0 || a.p_WB_m.head<2>().norm() < 3.0) continue;
      const double w = static_cast<double>(tick - nav[j].first) / static_cast<double>(nav[j + 1].first - nav[j].first);
      calibration::MagSampleWithAttitude x;
      x.t_ns = s.t_ns;
      x.q_WI = a.q_WB.slerp(w, b.q_WB);
      for (int i = 0; i < 3; ++i) x.m_M_ut(i) = s.field_counts[i] * s.scale * 1e6;
      if (!x.m_M_ut.allFinite()) continue;
      out.push_back(x);
    }
  }
  return out;
}

// Raw IMU, GPS velocity and pressure height of a calibration flight, with the estimator's
// attitude and biases, cut into airborne spans (estimator ok, ≥ 2 m above the pad).
calibration::LeverArmInput ReadLeverArmFlight(const std::string& path) {
  std::string err;
  const auto files = replay::LogFilesOf(path, &err);
  if (files.empty()) throw ConfigError(path + ": no logs (" + err + ")");
  calibration::LeverArmInput in;
  double origin_alt_m = 0;
  bool have_health = false;
  int64_t span_begin = -1, last_nav = -1;
  for (const std::string& file : files) {
    logs::LogFile f;
    if (!f.Open(file, &err)) throw ConfigError(err);
    try {
      const YAML::Node params = YAML::Load(f.meta().stack_params_yaml);
      origin_alt_m = params["estimator"]["origin_alt_m"].as<double>();
      const YAML::Node cal = params["estimator"]["filter"]["calibration"];
      for (int i = 0; cal && i < 3; ++i) {
        if (cal["p_IP_m"]) in.p_IP_nominal_m(i) = cal["p_IP_m"][i].as<double>();
        if (cal["p_IG_m"]) in.p_IG_nominal_m(i) = cal["p_IG_m"][i].as<double>();
      }
    } catch (const YAML::Exception& e) {
      throw ConfigError(file + ": the log's stack parameters lack estimator.origin_alt_m (" + e.msg + ")");
    }
    const uint16_t imu_id = f.FindChannel("input", "imu"), gps_id = f.FindChannel("input", "gps");
    const uint16_t baro_id = f.FindChannel("input", "baro"), nav_id = f.FindChannel("output", "estimator.nav");
    const uint16_t health_id = f.FindChannel("output", "estimator.health");
    if (!imu_id || !gps_id || !baro_id) throw ConfigError(file + ": the log lacks the imu, gps or baro input");
    if (!nav_id || !health_id) throw ConfigError(file + ": no estimator.nav / estimator.health in this log");
    auto bad = [&](const char* what, int64_t tick) {
      return ConfigError(file + ": " + what + " at tick " + std::to_string(tick) + " does not decode");
    };
    for (const auto& m : f.messages()) {
      if (m.channel_id == imu_id) {
        io::ImuSample s;
        if (!wire::Decode(f.data(m), &s)) throw bad("imu input", m.tick);
        const calibration::ImuSampleSi x = ImuSi(s);
        if (Finite(x)) in.imu.push_back(x);
      } else if (m.channel_id == gps_id) {
        io::GpsFix g;
        if (!wire::Decode(f.data(m), &g)) throw bad("gps input", m.tick);
        if (g.fix_type < 3) continue;
        calibration::GpsSampleW x;
        x.t_ns = g.fix_t_ns;
        x.v_W_mps = {g.vel_ned_mm_s[1] * 1e-3, g.vel_ned_mm_s[0] * 1e-3, -g.vel_ned_mm_s[2] * 1e-3};
        x.h_W_m = g.alt_mm * 1e-3 - origin_alt_m;
        in.gps.push_back(x);
      } else if (m.channel_id == baro_id) {
        io::BaroSample b;
        if (!wire::Decode(f.data(m), &b)) throw bad("baro input", m.tick);
        in.baro.push_back({b.t_ns, estimator::PressureHeight(b.pressure_counts * b.pressure_scale)});
      } else if (m.channel_id == nav_id) {
        estimator::NavState n;
        if (!wire::Decode(f.data(m), &n)) throw bad("estimator.nav", m.tick);
        in.attitude.push_back({n.t_ns, n.q_WB});
        const bool airborne = Usable(n.status) && n.p_WB_m.z() > 2.0;
        if (airborne && span_begin < 0) span_begin = n.t_ns;
        if ((!airborne || n.t_ns - last_nav > 100'000'000) && span_begin >= 0 && last_nav > span_begin) {
          in.spans_ns.emplace_back(span_begin, last_nav);
          span_begin = airborne ? n.t_ns : -1;
        }
        last_nav = n.t_ns;
      } else if (m.channel_id == health_id) {
        estimator::EstimatorHealth h;
        if (!wire::Decode(f.data(m), &h)) throw bad("estimator.health", m.tick);
        // The biases as the filter had them mid-flight (the last ones while airborne).
        if (span_begin >= 0 && Usable(h.status)) {
          in.b_g_radps = h.b_g_radps;
          in.b_a_mps2 = h.b_a_mps2;
          have_health = true;
        }
      }
    }
  }
  if (span_begin >= 0 && last_nav > span_begin) in.spans_ns.emplace_back(span_begin, last_nav);
  if (!have_health && !in.spans_ns.empty()) throw ConfigError(path + ": no estimator health while airborne");
  auto by_time = [](const auto& a, const auto& b) { return a.t_ns < b.t_ns; };
  std::stable_sort(in.gps.begin(), in.gps.end(), by_time);  // fixes arrive late, in order
  return in;
}

ExtrinsicsSolution SolveExtrinsics(const std::string& log, double window_s, int* nav_samples) {
  ExtrinsicsSolution x;
  const auto samples = ReadMagFlight(log, nav_samples);
  // The magnetometer on the logged attitude first: the starting point of the joint solve, and
  // what is written if that fails.
  x.first = calibration::CalibrateMagnetometer(samples);
  if (!x.first.ok) throw ConfigError(log + ": extrinsics: " + x.first.error + "; no calibration file written");
  x.input = ReadLeverArmFlight(log);
  x.input.window_s = window_s;
  x.input.mag = samples;
  x.input.mag_init = &x.first;
  x.result = calibration::CalibrateLeverArms(x.input);
  x.input.mag_init = nullptr;  // x.first moves with x
  if (!x.result.ok) throw ConfigError(log + ": extrinsics: " + x.result.error + "; no calibration file written");
  return x;
}

std::string CalibrateExtrinsics(const std::string& log, const std::string& out, double window_s) {
  int nav = 0;
  const ExtrinsicsSolution x = SolveExtrinsics(log, window_s, &nav);
  std::printf("%zu magnetometer samples in flight (of %d estimator states)\n", x.input.mag.size(), nav);
  const calibration::MagCalibrationResult& r0 = x.first;
  const calibration::LeverArmInput& lin = x.input;
  const calibration::LeverArmResult& l = x.result;
  std::printf("magnetometer on the logged attitude: rpy_IM %+.3f %+.3f %+.3f deg, residual RMS %.3f uT; %s\n",
              r0.rpy_IM_rad.x() * 180 / M_PI, r0.rpy_IM_rad.y() * 180 / M_PI, r0.rpy_IM_rad.z() * 180 / M_PI, r0.rms_ut,
              l.mag.ok ? "refined with the GPS and IMU below" : ("kept: " + l.mag.error).c_str());
  if (l.mag.ok) {
    std::printf("magnetometer delay behind its stamps %+.3f ms (1σ %.3f), reported only\n", l.mag_delay_s * 1e3,
                l.sigma_mag_delay_s * 1e3);
    std::printf("jackknife 1σ (over %d groups of windows): rpy_IM %.3f %.3f %.3f deg, p_IG %.1f %.1f %.1f mm (the "
                "covariance's kept for p_IG)\n", lin.jackknife_groups, l.jackknife_sigma_mag_rot_rad.x() * 180 / M_PI,
                l.jackknife_sigma_mag_rot_rad.y() * 180 / M_PI, l.jackknife_sigma_mag_rot_rad.z() * 180 / M_PI,
                l.jackknife_sigma_p_IG_m.x() * 1e3, l.jackknife_sigma_p_IG_m.y() * 1e3, l.jackknife_sigma_p_IG_m.z() * 1e3);
  }
  const calibration::MagCalibrationResult& r = x.mag();
  // A parameter the motion did not observe keeps its nominal value (the log's calibration).
  Eigen::Vector3d p_IG = l.p_IG_m, p_IP = l.p_IP_m;
  for (int i = 0; i < 3; ++i) {
    if (!l.p_IG_observable[i]) p_IG(i) = lin.p_IG_nominal_m(i);
    if (!l.p_IP_observable[i]) p_IP(i) = lin.p_IP_nominal_m(i);
  }
  const std::string dir = fs::is_directory(log) ? log : fs::path(log).parent_path().string();
  const std::string path = out.empty() ? dir + "/calibration.yaml" : out;
  std::ofstream f(path);
  f.precision(6);
  f << std::fixed;
  f << "# roost calibrate extrinsics " << log << "\n# magnetometer: " << r.samples << " samples, RMS " << r.rms_ut
    << " uT; 1σ rpy_IM (" << r.sigma_rpy_rad.transpose() << ") rad, m_W (" << r.sigma_m_W_ut.transpose()
    << ") uT, hard iron (" << r.sigma_hard_iron_ut.transpose() << ") uT.\n"
    << "# GPS and baro: " << l.windows << " pre-integrated windows, " << l.gps_used << " GPS velocities (RMS "
    << l.rms_vel_mps << " m/s), " << l.baro_used << " pressure heights (RMS " << l.rms_baro_m << " m);\n"
    << "# 1σ p_IG (" << l.sigma_p_IG_m.transpose() << ") m, p_IP (" << l.sigma_p_IP_m.transpose() << ") m.\n"
    << "# baro bias b_p " << l.b_p_m << " m (1σ " << l.sigma_b_p_m
    << "): not a calibration, it drifts; the estimator re-aligns it at every initialisation.\n";
  for (const std::string& w : r.warnings) f << "# warning: " << w << "\n";
  for (const std::string& w : l.warnings) f << "# warning: " << w << "\n";
  f << "p_IG_m: [" << p_IG.x() << ", " << p_IG.y() << ", " << p_IG.z() << "]\n"
    << "rpy_IM_rad: [" << r.rpy_IM_rad.x() << ", " << r.rpy_IM_rad.y() << ", " << r.rpy_IM_rad.z() << "]\n"
    << "m_W_ut: [" << r.m_W_ut.x() << ", " << r.m_W_ut.y() << ", " << r.m_W_ut.z() << "]\n"
    << "hard_iron_M_ut: [" << r.hard_iron_ut.x() << ", " << r.hard_iron_ut.y() << ", " << r.hard_iron_ut.z() << "]\n"
    << "p_IP_m: [" << p_IP.x() << ", " << p_IP.y() << ", " << p_IP.z() << "]\n";
  {
    // The scale factors the flight saw; 0 (none) for an axis it did not.
    Eigen::Vector3d s_a = Eigen::Vector3d::Zero(), s_g = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
      if (l.s_a_observable[i]) s_a(i) = l.s_a(i);
      if (l.s_g_observable[i]) s_g(i) = l.s_g(i);
    }
    f << "accel_scale: [" << s_a.x() << ", " << s_a.y() << ", " << s_a.z() << "]\n"
      << "gyro_scale: [" << s_g.x() << ", " << s_g.y() << ", " << s_g.z() << "]\n";
  }
  {
    const Provenance pv = ProvenanceOf(log);
    f << "provenance: {airframe_id: \"" << pv.airframe_id << "\", source: \"" << log << "\", source_xxh64: \""
      << pv.hash << "\", files: " << pv.files << ", mag_rms_ut: " << r.rms_ut << ", gps_vel_rms_mps: " << l.rms_vel_mps
      << ", baro_rms_m: " << l.rms_baro_m << ", tool: \"roost " << ROOST_VERSION << " " << ROOST_GIT_HASH << "\"}\n";
  }
  {
    const Eigen::Matrix3d& S = r.soft_iron;  // column-major, as the estimator's parameter reads it
    f << "soft_iron_M: [" << S(0, 0) << ", " << S(1, 0) << ", " << S(2, 0) << ", " << S(0, 1) << ", " << S(1, 1)
      << ", " << S(2, 1) << ", " << S(0, 2) << ", " << S(1, 2) << ", " << S(2, 2) << "]\n";
  }
  if (!f) throw ConfigError(path + ": cannot write");
  std::printf("rpy_IM %+.3f %+.3f %+.3f deg (1σ %.3f %.3f %.3f)\n", r.rpy_IM_rad.x() * 180 / M_PI,
              r.rpy_IM_rad.y() * 180 / M_PI, r.rpy_IM_rad.z() * 180 / M_PI, r.sigma_rpy_rad.x() * 180 / M_PI,
              r.sigma_rpy_rad.y() * 180 / M_PI, r.sigma_rpy_rad.z() * 180 / M_PI);
  std::printf("m_W    %+.3f %+.3f %+.3f uT (1σ %.3f %.3f %.3f)\n", r.m_W_ut.x(), r.m_W_ut.y(), r.m_W_ut.z(),
              r.sigma_m_W_ut.x(), r.sigma_m_W_ut.y(), r.sigma_m_W_ut.z());
  std::printf("hard   %+.3f %+.3f %+.3f uT (1σ %.3f %.3f %.3f); residual RMS %.3f uT, correlated over %.0f samples\n",
              r.hard_iron_ut.x(), r.hard_iron_ut.y(), r.hard_iron_ut.z(), r.sigma_hard_iron_ut.x(),
              r.sigma_hard_iron_ut.y(), r.sigma_hard_iron_ut.z(), r.rms_ut, r.correlation_samples);
  std::printf("soft   diag %+.4f %+.4f %+.4f, off %+.4f %+.4f %+.4f (1σ %.4f %.4f %.4f, %.4f %.4f %.4f); "
              "%d samples left out by the second pass\n",
              r.soft_iron(0, 0), r.soft_iron(1, 1), r.soft_iron(2, 2), r.soft_iron(0, 1), r.soft_iron(0, 2),
              r.soft_iron(1, 2), r.sigma_soft_iron(0), r.sigma_soft_iron(1), r.sigma_soft_iron(2),
              r.sigma_soft_iron(3), r.sigma_soft_iron(4), r.sigma_soft_iron(5), r.rejected);
  std::printf("p_IG   %+.4f %+.4f %+.4f m (1σ %.4f %.4f %.4f); %d windows, %d GPS velocities, RMS %.3f m/s\n",
              l.p_IG_m.x(), l.p_IG_m.y(), l.p_IG_m.z(), l.sigma_p_IG_m.x(), l.sigma_p_IG_m.y(), l.sigma_p_IG_m.z(),
              l.windows, l.gps_used, l.rms_vel_mps);
  std::printf("       rotation rate RMS %.2f %.2f %.2f rad/s about x y z; start-tilt corrections RMS %.3f deg, heading %.2f "
              "deg; residuals correlated over %.1f samples\n", l.rms_rate_radps.x(), l.rms_rate_radps.y(),
              l.rms_rate_radps.z(), l.rms_tilt_correction_rad * 180 / M_PI, l.rms_heading_correction_rad * 180 / M_PI,
              l.correlation_samples);
  std::printf("p_IP   %+.4f %+.4f (z held %+.4f) m (1σ %.4f %.4f); %d pressure heights, RMS %.3f m\n", l.p_IP_m.x(),
              l.p_IP_m.y(), l.p_IP_m.z(), l.sigma_p_IP_m.x(), l.sigma_p_IP_m.y(), l.baro_used, l.rms_baro_m);
  const Eigen::Vector3d sa = 100 * l.s_a, ssa = 100 * l.sigma_s_a, sg = 100 * l.s_g, ssg = 100 * l.sigma_s_g;
  std::printf("IMU scale: accel %+.3f %+.3f %+.3f %% (1σ %.3f %.3f %.3f), gyro %+.3f %+.3f %+.3f %% (1σ %.3f "
              "%.3f %.3f)\n",
              sa.x(), sa.y(), sa.z(), ssa.x(), ssa.y(), ssa.z(), sg.x(), sg.y(), sg.z(), ssg.x(), ssg.y(), ssg.z());
  std::printf("b_p    %+.3f m (1σ %.3f), reported only; accel bias %+.3f %+.3f %+.3f m/s^2; solved in %.2f s\n",
              l.b_p_m, l.sigma_b_p_m, l.b_a_mps2.x(), l.b_a_mps2.y(), l.b_a_mps2.z(), l.solve_s);
  for (const std::string& w : r.warnings) std::printf("warning: %s\n", w.c_str());
  for (const std::string& w : l.warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("wrote %s\n", path.c_str());
  return path;
}

std::string CalibrateCameraMount(const std::string& log, const std::string& out, bool hold_intrinsics) {
  const int64_t t0 = WallClockNs();
  CameraMountRead rd = ReadCameraMountFlight(log);
  rd.in.solve_intrinsics = !hold_intrinsics;
  std::printf("%d camera frames, %d with the bundle placed; %zu estimator states (%.1f s of detection)\n", rd.frames,
              rd.frames_with_tags, rd.in.trajectory.size(), static_cast<double>(WallClockNs() - t0) * 1e-9);
  const calibration::CameraMountResult r = calibration::CalibrateCameraMount(rd.in);
  if (!r.ok) throw ConfigError(log + ": camera-mount: " + r.error + "; no file written");
  const double offset_s = r.time_offset_observable ? r.time_offset_s : rd.offset_nominal_ns * 1e-9;
  const std::string dir = fs::is_directory(log) ? log : fs::path(log).parent_path().string();
  const std::string path = out.empty() ? dir + "/camera_mount.yaml" : out;
  const Provenance pv = ProvenanceOf(log);
  std::ofstream f(path);
  f.precision(6);
  f << std::fixed;
  f << "# roost calibrate camera-mount " << log << "\n# " << r.frames << " frames, " << r.corners << " corners ("
    << r.outliers << " left out), " << r.segments
    << (r.visual_inertial ? " visual-inertial windows" : " pad segments") << ", reprojection RMS " << r.rms_px << " px\n"
    << "# 1σ of the rotation about the camera's x, y, z: (" << (r.sigma_delta_C_rad * 180 / M_PI).transpose()
    << ") deg; time offset 1σ " << r.sigma_time_offset_s * 1e3 << " ms (the larger of the solve's and the spread of "
    << r.batches << " stretches solved alone)\n";
  const char* axes[3] = {"x", "y", "z (optical axis)"};
  for (int i = 0; i < 3; ++i) {
    if (!r.observable[i]) f << "# warning: rotation about the camera's " << axes[i] << " not observable with this flight: nominal kept\n";
  }
  if (!r.time_offset_observable) f << "# warning: time offset not observable with this flight (rotate over the pad): nominal kept\n";
  f << "# intrinsics: fx fy cx cy 1σ (" << r.sigma_intrinsics.transpose() << ") px; distortion the log's\n";
  const vision::Intrinsics& k = rd.camera;
  f << "camera: {width: " << k.width << ", height: " << k.height << ", fx: " << r.intrinsics(0) << ", fy: "
    << r.intrinsics(1) << ", cx: " << r.intrinsics(2) << ", cy: " << r.intrinsics(3) << ", k1: " << k.k1
    << ", k2: " << k.k2 << ", p1: " << k.p1 << ", p2: " << k.p2 << "}\n";
  f << "rpy_BC_rad: [" << r.rpy_BC_rad.x() << ", " << r.rpy_BC_rad.y() << ", " << r.rpy_BC_rad.z() << "]\n"
    << "camera_time_offset_ns: " << static_cast<int64_t>(std::llround(offset_s * 1e9)) << "\n"
    << "provenance: {airframe_id: \"" << pv.airframe_id << "\", source: \"" << log << "\", source_xxh64: \"" << pv.hash
    << "\", files: " << pv.files << ", rms_px: " << r.rms_px << ", frames: " << r.frames << ", tool: \"roost "
    << ROOST_VERSION << " " << ROOST_GIT_HASH << "\"}\n";
  if (!f) throw ConfigError(path + ": cannot write");
  std::printf("rotation correction about the camera's x y z: %+.3f %+.3f %+.3f deg (1σ %.3f %.3f %.3f)%s\n",
              r.delta_C_rad.x() * 180 / M_PI, r.delta_C_rad.y() * 180 / M_PI, r.delta_C_rad.z() * 180 / M_PI,
              r.sigma_delta_C_rad.x() * 180 / M_PI, r.sigma_delta_C_rad.y() * 180 / M_PI,
              r.sigma_delta_C_rad.z() * 180 / M_PI, r.observable[2] ? "" : " (z not observable: nominal)");
  std::printf("intrinsics fx %.2f fy %.2f cx %.2f cy %.2f px (1σ %.2f %.2f %.2f %.2f; nominal %.2f %.2f %.2f %.2f)\n",
              r.intrinsics(0), r.intrinsics(1), r.intrinsics(2), r.intrinsics(3), r.sigma_intrinsics(0),
              r.sigma_intrinsics(1), r.sigma_intrinsics(2), r.sigma_intrinsics(3), rd.camera.fx, rd.camera.fy,
              rd.camera.cx, rd.camera.cy);
  std::printf("batch means over %d stretches: 1σ rotation %.3f %.3f %.3f deg, time offset %.2f ms\n", r.batches,
              r.batch_sigma_delta_C_rad.x() * 180 / M_PI, r.batch_sigma_delta_C_rad.y() * 180 / M_PI,
              r.batch_sigma_delta_C_rad.z() * 180 / M_PI, r.batch_sigma_time_offset_s * 1e3);
  if (r.visual_inertial) {
    std::printf("visual-inertial: the trajectory from %zu IMU samples and the tags in %d windows; biases gyro %+.5f %+.5f "
                "%+.5f rad/s, accel %+.4f %+.4f %+.4f m/s^2\n",
                rd.in.imu.size(), r.segments, r.b_g_radps.x(), r.b_g_radps.y(), r.b_g_radps.z(), r.b_a_mps2.x(),
                r.b_a_mps2.y(), r.b_a_mps2.z());
  }
  std::printf("time offset %.2f ms (1σ %.2f)%s; RMS %.3f px over %d corners, %d left out; residuals correlated over "
              "%.1f frames, design effect %.1f; %d iterations, %.1f s\n",
              r.time_offset_s * 1e3, r.sigma_time_offset_s * 1e3, r.time_offset_observable ? "" : " (not observable: nominal)",
              r.rms_px, r.corners, r.outliers, r.residual_autocorrelation, r.design_effect, r.iterations,
              static_cast<double>(WallClockNs() - t0) * 1e-9);
  // Scored against the simulator's truth when the flight left one.
  const std::string truth = dir + "/truth.yaml";
  if (fs::exists(truth)) {
    try {
      const YAML::Node all = YAML::LoadFile(truth);
      const YAML::Node c = all["camera"];
      Eigen::Vector3d e;
      for (int i = 0; i < 3; ++i) e(i) = c["mount_rpy_rad"][i].as<double>();
      auto zyx = [](const Eigen::Vector3d& a) {
        return (Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX())).toRotationMatrix();
      };
      // The estimator's attitude is the IMU's: the mount the stack needs is the camera's in the
      // IMU frame, which a drawn airframe's IMU axes (±1°) move off the body's.
      Eigen::Matrix3d R_BI = Eigen::Matrix3d::Identity();
      if (all["imu"] && all["imu"]["misalignment_rpy_rad"]) {
        Eigen::Vector3d mis;
        for (int i = 0; i < 3; ++i) mis(i) = all["imu"]["misalignment_rpy_rad"][i].as<double>();
        R_BI = zyx(mis);
      }
      const Eigen::Matrix3d R_true = R_BI.transpose() * zyx(e) * zyx(rd.in.rpy_BC_nominal_rad),
                            R_est = zyx(r.rpy_BC_rad);
      const Eigen::AngleAxisd d(R_est.transpose() * R_true), d0(zyx(rd.in.rpy_BC_nominal_rad).transpose() * R_true);
      const Eigen::Vector3d err = d.axis() * d.angle() * 180 / M_PI, err0 = d0.axis() * d0.angle() * 180 / M_PI;
      const double dt_true = c["time_offset_ns"].as<double>() * 1e-9;
      const double fe = c["focal_error"].as<double>();
      const double ox = c["principal_offset_px"][0].as<double>(), oy = c["principal_offset_px"][1].as<double>();
      const vision::Intrinsics sheet;  // the world's camera is the data sheet's with the airframe's errors
      std::printf("against truth.yaml: intrinsics error fx %+.2f fy %+.2f cx %+.2f cy %+.2f px%s\n",
                  r.intrinsics(0) - sheet.fx * (1 + fe), r.intrinsics(1) - sheet.fy * (1 + fe),
                  r.intrinsics(2) - sheet.cx - ox, r.intrinsics(3) - sheet.cy - oy,
                  hold_intrinsics ? " (held: the log's)" : "");
      std::printf("against truth.yaml: the mount in the IMU frame (the estimator's attitude)\n");
      std::printf("against truth.yaml: rotation error about x y z %+.3f %+.3f %+.3f deg (%.3f deg; the nominal was "
                  "%.3f off: %+.3f %+.3f %+.3f), time offset error %+.2f ms (truth %.2f ms)\n",
                  err.x(), err.y(), err.z(), d.angle() * 180 / M_PI, d0.angle() * 180 / M_PI, err0.x(), err0.y(), err0.z(),
                  (offset_s - dt_true) * 1e3, dt_true * 1e3);
    } catch (const YAML::Exception& ex) {
      std::printf("truth.yaml: no camera mount in it (%s)\n", ex.what());
    }
  }
  std::printf("wrote %s\n", path.c_str());
  return path;
}

std::string CalibrateBundleFrom(const std::string& dir, const std::string& out, bool six, int master, int every) {
  const int64_t t0 = WallClockNs();
  int frames = 0;
  const bool from_log = !fs::exists(dir + "/camera.yaml");
  std::vector<vision::BundleTag> nominal;
  calibration::BundleCalibrationInput in =
      from_log ? ReadBundleLog(dir, master, every, &nominal, &frames) : ReadBundleSurvey(dir, &frames);
  in.full_6dof = six;
  const double detect_s = static_cast<double>(WallClockNs() - t0) * 1e-9;
  std::printf("%d frames, %zu tag detections (%.1f s)\n", frames, in.observations.size(), detect_s);
  calibration::BundleCalibrationResult r = calibration::CalibrateBundle(in);
  if (!r.ok) throw ConfigError(dir + ": bundle calibration: " + r.error + "; no bundle file written");
  if (from_log) {
    // The gauge: the master keeps its pose in the log's bundle, so the landing point stays
    // where the vehicle has been landing (a survey puts a master tag on it instead).
    for (const vision::BundleTag& m : nominal) {
      if (m.id != in.master_id) continue;
      const Eigen::Rotation2Dd R(m.yaw_rad);
      for (auto& t : r.tags) {
        const Eigen::Vector2d xy = R * t.p_PT_m.head<2>() + Eigen::Vector2d(m.x_m, m.y_m);
        t.p_PT_m.head<2>() = xy;
        t.yaw_rad = std::remainder(t.yaw_rad + m.yaw_rad, 2 * M_PI);
        const Eigen::Matrix2d C = R.toRotationMatrix() * t.sigma_p_m.head<2>().cwiseAbs2().asDiagonal() *
                                  R.toRotationMatrix().transpose();
        t.sigma_p_m.head<2>() = C.diagonal().cwiseSqrt();
      }
    }
  }
  const std::string out_dir = fs::is_directory(dir) ? dir : fs::path(dir).parent_path().string();
  const std::string path = out.empty() ? out_dir + "/bundle.yaml" : out;
  std::ofstream f(path);
  f.precision(6);
  f << std::fixed;
  f << "# roost calibrate bundle " << dir << ": " << r.frames_used << " frames, " << r.corners_used
    << " corners, reprojection RMS " << r.rms_px << " px, " << r.outliers << " outlier corners\n"
    << "# Load with roost sim --bundle " << path << " (the vision module's bundle). 1σ per tag in comments.\n"
    << "bundle:\n";
  for (const auto& t : r.tags) {
    f << "  - {id: " << t.id << ", size_m: " << t.size_m << ", x_m: " << t.p_PT_m.x() << ", y_m: " << t.p_PT_m.y()
      << ", yaw_rad: " << t.yaw_rad << "}  # z " << t.p_PT_m.z() << " m; 1σ x " << t.sigma_p_m.x() << " y "
      << t.sigma_p_m.y() << " z " << t.sigma_p_m.z() << " m, yaw " << t.sigma_yaw_rad << " rad; " << t.views
      << " views\n";
  }
  if (from_log) {
    // Where the bundle was flown: a pad serves any vehicle, so the stack reads this without
    // refusing another airframe's (unlike the sensor calibrations).
    const Provenance pv = ProvenanceOf(dir);
    f << "provenance: {airframe_id: \"" << pv.airframe_id << "\", source: \"" << dir << "\", source_xxh64: \""
      << pv.hash << "\", files: " << pv.files << ", rms_px: " << r.rms_px << ", frames: " << r.frames_used
      << ", tool: \"roost " << ROOST_VERSION << " " << ROOST_GIT_HASH << "\"}\n";
  }
  if (!f) throw ConfigError(path + ": cannot write");
  std::printf("reprojection RMS %.3f px over %d corners in %d frames; %d outlier corners; solved in %.2f s (%d iterations)\n",
              r.rms_px, r.corners_used, r.frames_used, r.outliers, r.solve_s, r.iterations);
  YAML::Node truth;
  if (!from_log && fs::exists(dir + "/truth.yaml")) truth = LoadYaml(dir + "/truth.yaml");
  for (const auto& t : r.tags) {
    std::printf("  tag %3d  x %+.4f  y %+.4f  z %+.4f m  yaw %+8.3f deg   1σ %.1f %.1f %.1f mm %.3f deg", t.id,
                t.p_PT_m.x(), t.p_PT_m.y(), t.p_PT_m.z(), t.yaw_rad * 180 / M_PI, 1e3 * t.sigma_p_m.x(),
                1e3 * t.sigma_p_m.y(), 1e3 * t.sigma_p_m.z(), t.sigma_yaw_rad * 180 / M_PI);
    for (const vision::BundleTag& n : nominal) {
      if (n.id != t.id) continue;
      std::printf("   change from the log's bundle %+.1f %+.1f mm %+.3f deg", 1e3 * (t.p_PT_m.x() - n.x_m),
                  1e3 * (t.p_PT_m.y() - n.y_m), std::remainder(t.yaw_rad - n.yaw_rad, 2 * M_PI) * 180 / M_PI);
    }
    if (truth && truth["tags"]) {
      for (const auto& n : truth["tags"]) {
        if (n["id"].as<int>() != t.id) continue;
        const double ex = t.p_PT_m.x() - n["x_m"].as<double>(), ey = t.p_PT_m.y() - n["y_m"].as<double>();
        const double ez = t.p_PT_m.z() - n["z_m"].as<double>();
        const double eyaw = std::remainder(t.yaw_rad - n["yaw_rad"].as<double>(), 2 * M_PI);
        std::printf("   truth error %+.1f %+.1f %+.1f mm %+.3f deg", 1e3 * ex, 1e3 * ey, 1e3 * ez, eyaw * 180 / M_PI);
      }
    }
    std::printf("\n");
  }
  std::printf("wrote %s\n", path.c_str());
  return path;
}

void AddCalibrateCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("calibrate", "Offline calibration with Ceres: the tag bundle and the sensor extrinsics");
  cmd->require_subcommand(1);
  auto* dir = Keep<std::string>();
  auto* out = Keep<std::string>();
  auto* six = Keep<bool>(false);
  CLI::App* b = cmd->add_subcommand(
      "bundle", "Calibrate the pad's tag bundle from a folder of images (camera.yaml, tags.yaml, frames/*.png; "
                "`roost sim --scenario bundle-survey --out DIR` renders one) or from the camera frames of a flight's log");
  auto* master = Keep<int>(-1);
  auto* every = Keep<int>(5);
  b->add_option("dir", *dir, "survey folder (camera.yaml, tags.yaml, frames/), or a flight's run directory or log")
      ->required();
  b->add_option("--out", *out, "bundle file to write (default DIR/bundle.yaml)");
  b->add_flag("--full-6dof", *six, "tags also get roll and pitch (default: x, y, z, yaw)");
  b->add_option("--master", *master, "from a log: the tag that fixes the gauge, kept at its pose in the log's bundle "
                                     "(default: the bundle's first)");
  b->add_option("--every", *every, "from a log: use every N-th camera frame")->check(CLI::Range(1, 1000));
  b->callback([dir, out, six, master, every] { CalibrateBundleFrom(*dir, *out, *six, *master, *every); });

  auto* edir = Keep<std::string>();
  auto* eout = Keep<std::string>();
  CLI::App* e = cmd->add_subcommand(
      "extrinsics", "GPS lever arm, magnetometer orientation, world field, hard iron and pressure port from a calibration flight's log "
                    "(`roost sim --scenario calibration-flight --out DIR`); writes a calibration file");
  e->add_option("log", *edir, "run directory or MCAP file of the calibration flight")->required();
  e->add_option("--out", *eout, "calibration file to write (default: beside the log, calibration.yaml)");
  auto* window_s = Keep<double>(6.0);
  e->add_option("--window-s", *window_s, "IMU pre-integration window (s); longer windows carry more rotation each, "
                                         "shorter ones less IMU drift")->check(CLI::Range(1.0, 30.0));
  e->callback([edir, eout, window_s] { CalibrateExtrinsics(*edir, *eout, *window_s); });

  auto* cdir = Keep<std::string>();
  auto* cout_path = Keep<std::string>();
  CLI::App* cm = cmd->add_subcommand(
      "camera-mount", "The downward camera's rotation in the body and its time offset (exposure to stamp) from a flight's "
                      "tag sightings against the estimator's trajectory (the calibration flight's manoeuvres over the pad); "
                      "writes a camera mount file for roost sim --camera-mount");
  cm->add_option("log", *cdir, "run directory or MCAP file (roost sim --scenario calibration-flight --out DIR)")->required();
  cm->add_option("--out", *cout_path, "file to write (default: beside the log, camera_mount.yaml)");
  auto* hold_k = Keep<bool>(false);
  cm->add_flag("--hold-intrinsics", *hold_k, "keep the log's focal length and principal point (calibrated elsewhere)");
  cm->callback([cdir, cout_path, hold_k] { CalibrateCameraMount(*cdir, *cout_path, *hold_k); });
  AddCalibrateCameraCommand(cmd);
}

}  // namespace roost::app
