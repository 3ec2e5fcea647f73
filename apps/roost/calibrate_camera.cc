// `roost sim --scenario camera-survey --out DIR`: a hand-held camera survey of a flat tag grid,
// rendered with the airframe's true camera; and `roost calibrate camera DIR`: the intrinsics
// from such a folder (camera.yaml with the data sheet's intrinsics, target.yaml with the grid,
// frames/*.png), written for `roost sim --camera FILE` and `roost calibrate camera-mount
// --hold-intrinsics`.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <xxhash.h>
#include <yaml-cpp/yaml.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/roost/commands.h"
#include "apps/roost/yaml_files.h"
#include "modules/calibration/core/camera_intrinsics_calibration.h"
#include "modules/sim/airframe.h"
#include "modules/sim/core/camera.h"
#include "modules/sim/sim_modules.h"
#include "modules/vision/core/vision.h"
#include "roost_git_hash.h"  // generated at build time
#include "runtime/config_error.h"
#include "runtime/data_path.h"
#include "runtime/schedule.h"
#include "runtime/wall_clock.h"

namespace roost::app {
namespace {

namespace fs = std::filesystem;

constexpr int kDetectionPasses = 2;
constexpr const char* kNames[8] = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2"};

// Kalibr's default AprilGrid: 6 × 6 tag36h11 tags of 88 mm, 26.4 mm apart, ids 0–35, printed
// flat; its centre is the target frame's origin.
std::vector<vision::BundleTag> SurveyGrid() {
  std::vector<vision::BundleTag> tags;
  const double size = 0.088, pitch = 0.088 * 1.3;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c)
      tags.push_back({r * 6 + c, size, (c - 2.5) * pitch, (2.5 - r) * pitch, 0.0});
  }
  return tags;
}

calibration::IntrinsicVector ToVector(const vision::Intrinsics& k) {
  calibration::IntrinsicVector v;
  v << k.fx, k.fy, k.cx, k.cy, k.k1, k.k2, k.p1, k.p2;
  return v;
}

void WriteCameraYaml(std::ostream& f, const vision::Intrinsics& k) {
  f << "camera: {width: " << k.width << ", height: " << k.height << ", fx: " << k.fx
    << ", fy: " << k.fy << ", cx: " << k.cx << ", cy: " << k.cy << ", k1: " << k.k1
    << ", k2: " << k.k2 << ", p1: " << k.p1 << ", p2: " << k.p2 << "}\n";
}

struct CameraSurvey {
  calibration::CameraIntrinsicsInput in;  // views: filled by DetectGrid
  vision::Intrinsics nominal;
  vision::BundleLayout grid;
  std::vector<cv::Mat> images;
  std::string airframe_id = "nominal";
  std::string hash;
  int frames = 0, frames_with_grid = 0;
};

// The tags of the grid in every frame, detected in the frame rectified with the model `k` onto
// a pinhole canvas large enough to hold the whole raw image (a rectification onto the raw
// image's own size, as vision.pad's, cuts off its corners, where the distortion shows), and
// taken back to the raw image through the same model. Detected on the raw image, the corners
// sit up to 0.2 px radially outward 200 px from the centre: the quad fit's straight edges on
// curved ones. Rectified with a model close to the lens, the edges are straight.
void DetectGrid(const vision::Intrinsics& k, CameraSurvey* s) {
  // The canvas: the raw border's undistorted extent, at the same focal lengths.
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const cv::Vec4d dist(k.k1, k.k2, k.p1, k.p2);
  std::vector<cv::Point2d> border, undist;
  for (int i = 0; i <= 16; ++i) {
    const double a = (k.width - 1) * i / 16.0, b = (k.height - 1) * i / 16.0;
    border.insert(border.end(), {{a, 0}, {a, k.height - 1.0}, {0, b}, {k.width - 1.0, b}});
  }
  cv::undistortPoints(border, undist, K, dist);
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (const cv::Point2d& q : undist)
    x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
  const double cx = -x0 * k.fx + 2, cy = -y0 * k.fy + 2;
  const int w = static_cast<int>(std::ceil((x1 - x0) * k.fx)) + 4,
            h = static_cast<int>(std::ceil((y1 - y0) * k.fy)) + 4;
  const cv::Matx33d Kc(k.fx, 0, cx, 0, k.fy, cy, 0, 0, 1);
  cv::Mat map1, map2;
  cv::initUndistortRectifyMap(K, dist, cv::Matx33d::eye(), Kc, cv::Size(w, h), CV_32FC1, map1,
                              map2);
  vision::DetectorParams dp;
  const vision::TagDetector det(dp, s->grid);
  vision::Intrinsics back = k;  // the canvas's pinhole, distorted by the model onto the raw image
  s->in.views.clear();
  s->frames_with_grid = 0;
  cv::Mat canvas;
  for (const cv::Mat& img : s->images) {
    cv::remap(img, canvas, map1, map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(128));
    calibration::TargetView v;
    for (const vision::TagDetection& d : det.Detect(canvas.data, w, h, w, 0, 0, 1.0f, nullptr)) {
      const vision::BundleTag* tag = s->grid.Find(d.id);
      if (tag == nullptr) continue;
      const std::array<Eigen::Vector3d, 4> p = s->grid.Corners(*tag);
      for (int i = 0; i < 4; ++i) {
        // Canvas pixel → normalised → the raw image through the model.
        const Eigen::Vector2d n((d.corners_px[i].x() - cx) / k.fx,
                                (d.corners_px[i].y() - cy) / k.fy);
        const Eigen::Vector2d raw =
            vision::DistortPixel(back, {n.x() * k.fx + k.cx, n.y() * k.fy + k.cy});
        if (raw.x() < 0 || raw.y() < 0 || raw.x() > k.width - 1 || raw.y() > k.height - 1) continue;
        v.corners.push_back({p[i].head<2>(), raw, d.id});
      }
    }
    if (!v.corners.empty()) {
      ++s->frames_with_grid;
      s->in.views.push_back(std::move(v));
    }
  }
}

// Reads a survey folder: the data sheet's intrinsics, the grid and the frames.
CameraSurvey ReadCameraSurvey(const std::string& dir) {
  CameraSurvey s;
  const std::string cfile = dir + "/camera.yaml", tfile = dir + "/target.yaml";
  const YAML::Node c = LoadYaml(cfile), t = LoadYaml(tfile);
  s.nominal = ReadIntrinsicsYaml(c, cfile);
  if (c["airframe_id"]) s.airframe_id = Required<std::string>(c, "airframe_id", cfile);
  if (!t["tags"] || !t["tags"].IsSequence() || t["tags"].size() == 0) {
    throw ConfigError(tfile + ": tags: expected a list of {id, size_m, x_m, y_m}");
  }
  for (size_t i = 0; i < t["tags"].size(); ++i) {
    const YAML::Node n = t["tags"][i];
    const std::string where = tfile + ": tags[" + std::to_string(i) + "]";
    vision::BundleTag tag;
    tag.id = Required<int>(n, "id", where);
    tag.size_m = Required<double>(n, "size_m", where);
    tag.x_m = Required<double>(n, "x_m", where);
    tag.y_m = Required<double>(n, "y_m", where);
    tag.yaw_rad = n["yaw_rad"] ? Required<double>(n, "yaw_rad", where) : 0.0;
    if (tag.id < 0 || tag.id > 586 || !(tag.size_m > 0.005 && tag.size_m < 5)) {
      throw ConfigError(where + ": id 0..586 and size_m 0.005..5 m");
    }
    if (s.grid.Find(tag.id))
      throw ConfigError(where + ": id " + std::to_string(tag.id) + " listed twice");
    s.grid.tags.push_back(tag);
  }
  const std::vector<fs::path> files = SurveyFrames(dir);
  const vision::Intrinsics& k = s.nominal;
  s.in.width = k.width;
  s.in.height = k.height;
  s.in.nominal = ToVector(k);
  XXH64_state_t* st = XXH64_createState();
  XXH64_reset(st, 0);
  for (const fs::path& f : files) {
    cv::Mat img = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
    if (img.empty() || img.cols != k.width || img.rows != k.height || !img.isContinuous()) {
      XXH64_freeState(st);
      throw ConfigError(f.string() + ": not a " + std::to_string(k.width) + "x" +
                        std::to_string(k.height) + " grey image (camera.yaml)");
    }
    XXH64_update(st, img.data, img.total());
    s.images.push_back(std::move(img));
  }
  s.frames = static_cast<int>(s.images.size());
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(XXH64_digest(st)));
  XXH64_freeState(st);
  s.hash = hex;
  return s;
}

}  // namespace

std::vector<std::filesystem::path> SurveyFrames(const std::string& dir) {
  std::vector<fs::path> files;
  if (fs::is_directory(dir + "/frames")) {
    for (const auto& e : fs::directory_iterator(dir + "/frames")) {
      if (e.path().extension() == ".png" || e.path().extension() == ".pgm")
        files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw ConfigError(dir + "/frames: no camera frames (*.png, *.pgm)");
  return files;
}

vision::Intrinsics ReadIntrinsicsYaml(const YAML::Node& c, const std::string& file) {
  vision::Intrinsics k;
  k.width = Required<int>(c, "width", file);
  k.height = Required<int>(c, "height", file);
  k.fx = Required<double>(c, "fx", file);
  k.fy = Required<double>(c, "fy", file);
  k.cx = Required<double>(c, "cx", file);
  k.cy = Required<double>(c, "cy", file);
  k.k1 = Required<double>(c, "k1", file);
  k.k2 = Required<double>(c, "k2", file);
  k.p1 = Required<double>(c, "p1", file);
  k.p2 = Required<double>(c, "p2", file);
  if (k.width < 16 || k.height < 16 || !(k.fx > 0) || !(k.fy > 0))
    throw ConfigError(file + ": implausible intrinsics");
  return k;
}

void WriteCameraSurvey(const std::string& dir, int views, uint64_t seed,
                       const std::string& stack_schedule,
                       const std::vector<std::string>& world_sets, uint64_t airframe_seed) {
  // The world this stack flies in, with the airframe's draw: its camera is the one surveyed.
  const Schedule stack = LoadScheduleFile(stack_schedule);
  if (stack.world.empty())
    throw ConfigError(stack_schedule + ": no world: key (the camera to survey)");
  Schedule world = LoadScheduleFile(stack.world);
  for (const std::string& set : world_sets) ApplySet(&world, set, stack.world);
  if (airframe_seed != 0) sim::ApplyAirframe(&world, airframe_seed, stack.world);
  const sim::CameraModel cam = sim::TrueCameraOf(world, stack.world);
  sim::PadScene scene;
  scene.pad_size_m = 0.8;
  scene.tags.clear();
  for (const vision::BundleTag& t : SurveyGrid())
    scene.tags.push_back({t.id, t.size_m, t.x_m, t.y_m, t.yaw_rad});
  const sim::GroundRenderer renderer(cam, scene, seed);
  fs::create_directories(dir + "/frames");
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<uint8_t> px(static_cast<size_t>(cam.width) * cam.height);
  for (int i = 0; i < views;) {
    // A point of the grid on the ray of a pixel anywhere in the image, 0.45–1.1 m away, the
    // camera tilted up to 50° from looking straight down at it, at any heading: the grid reaches
    // into the image's corners, where the distortion is largest.
    const Eigen::Vector3d q_W(0.3 * u(g), 0.3 * u(g), 0.0);
    const Eigen::Vector2d pixel(cam.width * (0.5 + 0.48 * u(g)), cam.height * (0.5 + 0.48 * u(g)));
    const double dist = 0.45 + 0.325 * (1 + u(g));
    const double tilt = 50.0 * M_PI / 180 * std::sqrt(std::abs(u(g)));
    const double tilt_dir = M_PI * u(g), yaw = M_PI * u(g);
    const Eigen::Matrix3d R_WC =
        (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(tilt_dir), std::sin(tilt_dir), 0)) *
         Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    const Eigen::Vector2d xy = sim::UndistortPixel(cam, pixel);
    const Eigen::Vector3d ray_W = R_WC * Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
    if (!(ray_W.z() < -0.3)) continue;  // the ray must come down onto the grid
    const Eigen::Vector3d p_WC = q_W - ray_W * dist;
    if (p_WC.z() < 0.2) continue;
    renderer.Render(p_WC, R_WC, 2.0, 1.0, static_cast<uint64_t>(i), px.data());
    char name[64];
    std::snprintf(name, sizeof name, "/frames/%04d.png", i);
    const cv::Mat img(cam.height, cam.width, CV_8UC1, px.data());
    if (!cv::imwrite(dir + name, img)) throw ConfigError(dir + name + ": cannot write");
    ++i;
  }
  const vision::Intrinsics nominal;  // the data sheet's, as vision.pad's defaults
  std::ofstream c(dir + "/camera.yaml");
  c.precision(9);
  c << "# The camera's data sheet intrinsics (radial-tangential), the calibration's starting "
       "point,\n"
    << "# and the airframe the camera belongs to (the calibration file's provenance).\n"
    << "airframe_id: \""
    << (airframe_seed != 0 ? "airframe-" + std::to_string(airframe_seed) : std::string("nominal"))
    << "\"\nwidth: " << nominal.width << "\nheight: " << nominal.height << "\nfx: " << nominal.fx
    << "\nfy: " << nominal.fy << "\ncx: " << nominal.cx << "\ncy: " << nominal.cy
    << "\nk1: " << nominal.k1 << "\nk2: " << nominal.k2 << "\np1: " << nominal.p1
    << "\np2: " << nominal.p2 << "\n";
  std::ofstream t(dir + "/target.yaml");
  t << "# The calibration target: a flat grid of tag36h11 tags (Kalibr's AprilGrid 6x6, 88 mm, "
       "spacing 0.3).\n"
       "tags:\n";
  for (const vision::BundleTag& tag : SurveyGrid()) {
    t << "  - {id: " << tag.id << ", size_m: " << tag.size_m << ", x_m: " << tag.x_m
      << ", y_m: " << tag.y_m << "}\n";
  }
  std::ofstream tr(dir + "/truth.yaml");
  tr.precision(9);
  tr << "# Simulator truth: the camera rendered.\ncamera: {fx: " << cam.fx << ", fy: " << cam.fy
     << ", cx: " << cam.cx << ", cy: " << cam.cy << ", k1: " << cam.k1 << ", k2: " << cam.k2
     << ", p1: " << cam.p1 << ", p2: " << cam.p2 << "}\n";
  if (!c || !t || !tr) throw ConfigError(dir + ": cannot write the survey files");
  std::printf("camera survey: %d views, camera.yaml, target.yaml, truth.yaml in %s\n", views,
              dir.c_str());
}

std::string CalibrateCamera(const std::string& dir, const std::string& out) {
  const int64_t t0 = WallClockNs();
  CameraSurvey s = ReadCameraSurvey(dir);
  // Detected through the data sheet's model first, then through the first solve's: the second
  // rectification leaves the tags' edges straight.
  vision::Intrinsics k = s.nominal;
  calibration::CameraIntrinsicsResult r;
  for (int pass = 0; pass < kDetectionPasses; ++pass) {
    const int64_t t1 = WallClockNs();
    DetectGrid(k, &s);
    std::printf("pass %d: %d frames, %d with the grid (%.1f s of detection)\n", pass + 1, s.frames,
                s.frames_with_grid, static_cast<double>(WallClockNs() - t1) * 1e-9);
    r = calibration::CalibrateCameraIntrinsics(s.in);
    if (!r.ok) throw ConfigError(dir + ": camera: " + r.error + "; no file written");
    k.fx = r.intrinsics(0), k.fy = r.intrinsics(1), k.cx = r.intrinsics(2), k.cy = r.intrinsics(3);
    k.k1 = r.intrinsics(4), k.k2 = r.intrinsics(5), k.p1 = r.intrinsics(6), k.p2 = r.intrinsics(7);
  }
  const std::string path = out.empty() ? dir + "/intrinsics.yaml" : out;
  std::ofstream f(path);
  f.precision(8);
  f << "# roost calibrate camera " << dir << "\n# " << r.views << " views (" << r.views_dropped
    << " dropped), " << r.corners << " corners (" << r.outliers << " left out), reprojection RMS "
    << r.rms_px << " px, image coverage " << 100 * r.coverage << " %, largest tilt "
    << r.max_tilt_deg << " deg\n# systematic residual " << r.systematic_px
    << " px; 1σ clustered by view, times the image cells' design effect " << r.cell_design_effect
    << "\n";
  for (const std::string& w : r.warnings) f << "# warning: " << w << "\n";
  WriteCameraYaml(f, k);
  f << "sigma: {";
  for (int i = 0; i < 8; ++i) f << (i ? ", " : "") << kNames[i] << ": " << r.sigma(i);
  f << "}\nprovenance: {airframe_id: \"" << s.airframe_id << "\", source: \"" << dir
    << "\", source_xxh64: \"" << s.hash << "\", files: " << s.frames << ", rms_px: " << r.rms_px
    << ", views: " << r.views << ", tool: \"roost " << ROOST_VERSION << " " << ROOST_GIT_HASH
    << "\"}\n";
  if (!f) throw ConfigError(path + ": cannot write");
  const calibration::IntrinsicVector nominal = ToVector(s.nominal);
  for (int i = 0; i < 8; ++i) {
    std::printf("%s %+11.5f (1σ %.5f; data sheet %+.5f)\n", kNames[i], r.intrinsics(i), r.sigma(i),
                nominal(i));
  }
  std::printf(
      "RMS %.3f px over %d corners in %d views, %d left out; coverage %.0f %%, largest tilt %.0f "
      "deg; "
      "systematic %.3f px (RMS of the image cells' mean residual); σ clustered by view, times the "
      "cells' "
      "design effect %.2f: %.1f× the white-noise σ (fx); %d iterations, %.1f s in all\n",
      r.rms_px, r.corners, r.views, r.outliers, 100 * r.coverage, r.max_tilt_deg, r.systematic_px,
      r.cell_design_effect, r.sigma(0) / std::max(r.sigma_white(0), 1e-300), r.iterations,
      static_cast<double>(WallClockNs() - t0) * 1e-9);
  for (const std::string& w : r.warnings) std::printf("warning: %s\n", w.c_str());
  // Scored against the simulator's truth when the survey left one.
  const std::string truth = dir + "/truth.yaml";
  if (fs::exists(truth)) {
    const YAML::Node c = LoadYaml(truth)["camera"];
    if (c) {
      std::printf("against truth.yaml:");
      for (int i = 0; i < 8; ++i) {
        const double e = r.intrinsics(i) - c[kNames[i]].as<double>();
        std::printf(" %s %+.4g (%.1fσ)", kNames[i], e, std::abs(e) / std::max(r.sigma(i), 1e-300));
      }
      std::printf("\n");
    }
  }
  std::printf("wrote %s\n", path.c_str());
  return path;
}

void AddCalibrateCameraCommand(CLI::App* calibrate) {
  auto* dir = Keep<std::string>();
  auto* out = Keep<std::string>();
  CLI::App* c = calibrate->add_subcommand(
      "camera",
      "The downward camera's intrinsics (focal lengths, principal point, radial-tangential "
      "distortion) from a "
      "survey of a flat tag grid (roost sim --scenario camera-survey --out DIR); writes a file for "
      "roost sim --camera");
  c->add_option("dir", *dir, "survey folder: camera.yaml (data sheet), target.yaml, frames/*.png")
      ->required();
  c->add_option("--out", *out, "file to write (default: DIR/intrinsics.yaml)");
  c->callback([dir, out] { CalibrateCamera(*dir, *out); });
}

}  // namespace roost::app
