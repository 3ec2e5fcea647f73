#include "modules/mission/mission_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

#include "modules/math/core/geodesy.h"
#include "runtime/config_error.h"
#include "runtime/yaml_check.h"

namespace roost::mission {

const char kDefaultMissionYaml[] = R"(# Built-in default mission: a 20 m square at 6 m, hovering at two corners.
mission: default-square
frame: enu
mode: single
max_speed_mps: 3.0
max_accel_mps2: 2.0
takeoff_altitude_m: 5.0
approach_altitude_m: 4.0
descent_speed_mps: 0.7
geofence: {radius_m: 60, min_altitude_m: 1.0, max_altitude_m: 30}
waypoints:
  - {x: 10, y: -10, z: 6, yaw_deg: 0, hover_s: 0}
  - {x: 10, y: 10, z: 6, yaw_deg: 90, hover_s: 3}
  - {x: -10, y: 10, z: 6, yaw_deg: 180, hover_s: 0}
  - {x: -10, y: -10, z: 6, yaw_deg: 270, hover_s: 3}
)";

namespace {

// The mission's own reading helpers on top of the shared checks.
struct Ctx : YamlChecker {
  using YamlChecker::YamlChecker;
  using YamlChecker::Number;
  using YamlChecker::Text;
  double Number(const YAML::Node& map, const std::string& key, const std::string& path, double lo,
                double hi, const double* fallback) const {
    const YAML::Node n = map[key];
    if (!n) {
      if (fallback) return *fallback;
      Fail(map, path, "missing");
    }
    const double v = Number(n, path);
    if (v < lo || v > hi) {
      Fail(n, path, "out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]: " + std::to_string(v));
    }
    return v;
  }
  std::string Text(const YAML::Node& map, const std::string& key, const std::string& fallback) const {
    const YAML::Node n = map[key];
    return n ? Text(n, key) : fallback;
  }
};

}  // namespace

namespace {
MissionPlan ParseMissionChecked(const std::string& text, const std::string& file, const SiteOrigin& site,
                                const trajectory::Limits& vehicle) {
  const Ctx c(file);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(file + ":1: a mission is a map (mission:, waypoints:, ...)");
  c.Keys(root, {"mission", "frame", "mode", "max_speed_mps", "max_accel_mps2", "max_vertical_speed_mps",
                "takeoff_altitude_m", "approach_altitude_m", "descent_speed_mps", "geofence", "waypoints", "capture"},
         "");
  MissionPlan m;
  m.name = c.Text(root, "mission", file);
  const std::string frame = c.Text(root, "frame", "enu");
  if (frame != "enu" && frame != "wgs84") c.Fail(root["frame"], "frame", "expected enu or wgs84, got '" + frame + "'");
  const std::string mode = c.Text(root, "mode", "single");
  if (mode != "single" && mode != "continuous") c.Fail(root["mode"], "mode", "expected single or continuous");
  m.continuous = mode == "continuous";
  // Payload captures (issue 10): at every waypoint reached, unless `capture: none` or a
  // waypoint's own `capture: false`.
  const std::string capture = c.Text(root, "capture", "waypoints");
  if (capture != "waypoints" && capture != "none") {
    c.Fail(root["capture"], "capture", "expected waypoints or none, got '" + capture + "'");
  }
  m.max_speed_mps = c.Number(root, "max_speed_mps", "max_speed_mps", 0.1, vehicle.max_speed_mps, &m.max_speed_mps);
  m.max_accel_mps2 = c.Number(root, "max_accel_mps2", "max_accel_mps2", 0.1, vehicle.max_accel_mps2, &m.max_accel_mps2);
  m.max_vertical_speed_mps = c.Number(root, "max_vertical_speed_mps", "max_vertical_speed_mps", 0.1,
                                      vehicle.max_vertical_speed_mps, &m.max_vertical_speed_mps);
  m.descent_speed_mps = c.Number(root, "descent_speed_mps", "descent_speed_mps", 0.1, 1.5, &m.descent_speed_mps);
  const YAML::Node fence = root["geofence"];
  if (!fence) c.Fail(root, "geofence", "missing (radius_m, min_altitude_m, max_altitude_m)");
  if (!fence.IsMap()) c.Fail(c.KeyNode(root, "geofence"), "geofence", "expected a map (radius_m, min_altitude_m, max_altitude_m)");
  c.Keys(fence, {"radius_m", "min_altitude_m", "max_altitude_m"}, "geofence");
  m.geofence_radius_m = c.Number(fence, "radius_m", "geofence.radius_m", 1, 5000, nullptr);
  m.geofence_min_altitude_m = c.Number(fence, "min_altitude_m", "geofence.min_altitude_m", 0.5, 500, nullptr);
  m.geofence_max_altitude_m = c.Number(fence, "max_altitude_m", "geofence.max_altitude_m", 1, 500, nullptr);
  if (m.geofence_max_altitude_m <= m.geofence_min_altitude_m) {
    c.Fail(fence["max_altitude_m"], "geofence.max_altitude_m", "must exceed min_altitude_m");
  }
  m.takeoff_altitude_m = c.Number(root, "takeoff_altitude_m", "takeoff_altitude_m", m.geofence_min_altitude_m,
                                  m.geofence_max_altitude_m, &m.takeoff_altitude_m);
  m.approach_altitude_m = c.Number(root, "approach_altitude_m", "approach_altitude_m", m.geofence_min_altitude_m,
                                   m.geofence_max_altitude_m, &m.approach_altitude_m);
  const YAML::Node wps = root["waypoints"];
  if (!wps || !wps.IsSequence() || wps.size() == 0) c.Fail(wps ? wps : root, "waypoints", "missing or empty");
  const dmath::LocalTangentPlane enu(site.lat_deg, site.lon_deg, site.alt_m);
  for (size_t i = 0; i < wps.size(); ++i) {
    const YAML::Node w = wps[i];
    const std::string k = "waypoints[" + std::to_string(i) + "]";
    if (!w.IsMap()) c.Fail(w, k, "expected a map");
    trajectory::Waypoint wp;
    if (frame == "enu") {
      c.Keys(w, {"x", "y", "z", "yaw_deg", "hover_s", "capture", "camera"}, k);
      wp.p_W_m = {c.Number(w, "x", k + ".x", -1e5, 1e5, nullptr), c.Number(w, "y", k + ".y", -1e5, 1e5, nullptr),
                  c.Number(w, "z", k + ".z", -1e4, 1e4, nullptr)};
    } else {
      c.Keys(w, {"lat", "lon", "alt", "yaw_deg", "hover_s", "capture", "camera"}, k);
      const double lat = c.Number(w, "lat", k + ".lat", -90, 90, nullptr);
      const double lon = c.Number(w, "lon", k + ".lon", -180, 180, nullptr);
      const double alt = c.Number(w, "alt", k + ".alt", -500, 9000, nullptr);
      double e, n, u;
      enu.Forward(lat, lon, alt, &e, &n, &u);
      wp.p_W_m = {e, n, u};
    }
    const double zero = 0.0;
    wp.yaw_rad = c.Number(w, "yaw_deg", k + ".yaw_deg", -720, 720, &zero) * M_PI / 180.0;
    wp.hover_s = c.Number(w, "hover_s", k + ".hover_s", 0, 3600, &zero);
    const auto flag = [&](const char* key, bool fallback) {
      if (!w[key]) return fallback;
      try {
        return w[key].as<bool>();
      } catch (const YAML::Exception&) {
        c.Fail(w[key], k + "." + key, "expected true or false");
      }
      return fallback;
    };
    m.capture.push_back(flag("capture", capture == "waypoints"));
    m.camera.push_back(flag("camera", false));
    if (wp.p_W_m.head<2>().norm() > m.geofence_radius_m) {
      c.Fail(w, k, "outside the geofence: " + std::to_string(wp.p_W_m.head<2>().norm()) + " m from home > radius " +
                       std::to_string(m.geofence_radius_m));
    }
    if (wp.p_W_m.z() < m.geofence_min_altitude_m || wp.p_W_m.z() > m.geofence_max_altitude_m) {
      c.Fail(w, k, "altitude " + std::to_string(wp.p_W_m.z()) + " m outside the geofence [" +
                       std::to_string(m.geofence_min_altitude_m) + ", " + std::to_string(m.geofence_max_altitude_m) + "]");
    }
    m.waypoints.push_back(wp);
  }
  // Feasible as planned: from above home at take-off height, through every waypoint, and back.
  trajectory::Limits l = vehicle;
  l.max_speed_mps = m.max_speed_mps;
  l.max_accel_mps2 = m.max_accel_mps2;
  l.max_vertical_speed_mps = m.max_vertical_speed_mps;
  std::vector<trajectory::Waypoint> pass = m.waypoints;
  pass.push_back({Eigen::Vector3d(0, 0, m.approach_altitude_m), m.waypoints.back().yaw_rad, 0.0});
  trajectory::Trajectory t;
  trajectory::Feasibility f;
  if (!trajectory::Plan({Eigen::Vector3d(0, 0, m.takeoff_altitude_m), 0.0, 0.0}, pass, l, &t, &f)) {
    c.Fail(wps, "waypoints", "infeasible for this vehicle: " + f.reason);
  }
  m.planned_duration_s = t.duration_s;
  return m;
}
}  // namespace

MissionPlan ParseMission(const std::string& text, const std::string& file, const SiteOrigin& site,
                         const trajectory::Limits& vehicle) {
  try {
    return ParseMissionChecked(text, file, site, vehicle);
  } catch (const YAML::Exception& e) {
    // A conversion the checks above did not foresee: still an error naming the file and line,
    // never an exception of the YAML library escaping to the caller (a tick, for link plans).
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

}  // namespace roost::mission
