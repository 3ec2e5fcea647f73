// Mission files: the shipped ones load; every kind of bad mission is refused with an error that
// names the file, the line and the key.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "modules/mission/mission_file.h"
#include "runtime/config_error.h"

namespace roost::mission {
namespace {

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseMission(text, "m.yaml", SiteOrigin{}, trajectory::Limits{});
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const char kGood[] = R"(mission: t
frame: enu
geofence: {radius_m: 50, min_altitude_m: 1, max_altitude_m: 30}
waypoints:
  - {x: 10, y: 0, z: 5, hover_s: 1}
  - {x: 0, y: 10, z: 6}
)";

TEST(MissionFile, ShippedMissionsAndTheDefaultLoad) {
  const trajectory::Limits l;
  EXPECT_EQ(ParseMission(kDefaultMissionYaml, "(default)", {}, l).waypoints.size(), 4u);
  EXPECT_TRUE(ParseMission(Read("config/missions/survey.yaml"), "survey.yaml", {}, l).continuous);
  const MissionPlan w = ParseMission(Read("config/missions/inspection_wgs84.yaml"), "inspection.yaml", {}, l);
  ASSERT_EQ(w.waypoints.size(), 3u);
  // 47.37710 N is 0.0002° (≈ 22 m) north of the site origin, at 415 − 408 = 7 m.
  EXPECT_NEAR(w.waypoints[0].p_W_m.y(), 22.2, 0.3);
  EXPECT_NEAR(w.waypoints[0].p_W_m.z(), 7.0, 0.05);
  EXPECT_EQ(ErrorOf(kGood), "");
}

TEST(MissionFile, BadMissionsNameFileLineAndKey) {
  struct Case {
    std::string text, expect;
  };
  const std::string head = "mission: t\ngeofence: {radius_m: 50, min_altitude_m: 1, max_altitude_m: 30}\n";
  const std::vector<Case> cases = {
      {head + "waypoints:\n  - {x: .nan, y: 0, z: 5}\n", "m.yaml:4: waypoints[0].x: not a finite number"},
      {head + "waypoints:\n  - {x: 1, z: 5}\n", "m.yaml:4: waypoints[0].y: missing"},
      {head + "waypoints:\n  - {x: 1, y: 0, z: 5, hover_s: -2}\n", "m.yaml:4: waypoints[0].hover_s: out of range"},
      {head + "waypoints:\n  - {x: 80, y: 0, z: 5}\n", "m.yaml:4: waypoints[0]: outside the geofence"},
      {head + "waypoints:\n  - {x: 1, y: 0, z: 45}\n", "m.yaml:4: waypoints[0]: altitude 45"},
      {head + "waypoints:\n  - {x: 1, y: 0, z: 5, speed: 3}\n", "m.yaml:4: waypoints[0].speed: unknown key"},
      {head + "waypoints: []\n", "m.yaml:3: waypoints: missing or empty"},
      {"mission: t\nwaypoints:\n  - {x: 1, y: 0, z: 5}\n", "m.yaml:1: geofence: missing"},
      {head + "max_speed_mps: 40\nwaypoints:\n  - {x: 1, y: 0, z: 5}\n", "m.yaml:3: max_speed_mps: out of range"},
      {head + "mode: forever\nwaypoints:\n  - {x: 1, y: 0, z: 5}\n", "m.yaml:3: mode: expected single or continuous"},
      {head + "frame: wgs84\nwaypoints:\n  - {x: 1, y: 0, z: 5}\n", "m.yaml:5: waypoints[0].x: unknown key"},
      {"mission: [unclosed\n", "m.yaml:"},
      // Values of the wrong YAML kind (issue 17: `mission: [1, 2]` aborted roost base send-mission).
      {"mission: [1, 2]\n" + head.substr(11) + "waypoints:\n  - {x: 1, y: 0, z: 5}\n", "m.yaml:1: mission: expected a text value"},
      {head + "mode: {a: 1}\nwaypoints:\n  - {x: 1, y: 0, z: 5}\n", "m.yaml:3: mode: expected a text value"},
      {head + "capture: [x]\nwaypoints:\n  - {x: 1, y: 0, z: 5}\n", "m.yaml:3: capture: expected a text value"},
      {head + "frame: [enu]\nwaypoints:\n  - {x: 1, y: 0, z: 5}\n", "m.yaml:3: frame: expected a text value"},
      {head + "waypoints: 5\n", "m.yaml:3: waypoints"},
      {head + "waypoints: {x: 1}\n", "m.yaml:3: waypoints"},
      {head + "waypoints:\n  - [1, 2, 3]\n", "m.yaml:4: waypoints[0]"},
      {head + "waypoints:\n  - {x: {a: 1}, y: 0, z: 5}\n", "m.yaml:4: waypoints[0].x: not a number"},
      {head + "waypoints:\n  - {x: 1, y: 0, z: 5, capture: [1]}\n", "m.yaml:4: waypoints[0].capture"},
      {head + "waypoints:\n  - {x: 1, y: 0, z: 5, camera: maybe}\n", "m.yaml:4: waypoints[0].camera: expected true or false"},
      {"mission: t\ngeofence: [1, 2]\nwaypoints:\n  - {x: 1, y: 0, z: 5}\n", "m.yaml:2: geofence"},
      {"[a]: 1\n", "m.yaml:1:"},
      {"- 1\n- 2\n", "m.yaml:1: a mission is a map"},
  };
  for (const Case& c : cases) {
    const std::string e = ErrorOf(c.text);
    EXPECT_NE(e.find(c.expect), std::string::npos) << "expected '" << c.expect << "', got '" << e << "'\n" << c.text;
  }
}

TEST(MissionFile, CameraWaypoints) {
  const MissionPlan m = ParseMission(
      "mission: t\ngeofence: {radius_m: 50, min_altitude_m: 1, max_altitude_m: 30}\nwaypoints:\n"
      "  - {x: 1, y: 0, z: 5}\n  - {x: 0, y: 0, z: 3, camera: true, hover_s: 2}\n  - {x: 0, y: 1, z: 3, camera: false}\n",
      "m.yaml", {}, trajectory::Limits{});
  ASSERT_EQ(m.camera.size(), 3u);
  EXPECT_FALSE(m.camera[0]);
  EXPECT_TRUE(m.camera[1]);
  EXPECT_FALSE(m.camera[2]);
}

TEST(MissionFile, InfeasibleForTheVehicleIsRefused) {
  trajectory::Limits weak;
  weak.max_thrust_accel_mps2 = 10.0;  // barely above hover: no margin to manoeuvre
  weak.min_thrust_accel_mps2 = 9.7;
  std::string e;
  try {
    ParseMission(kGood, "m.yaml", {}, weak);
  } catch (const ConfigError& err) {
    e = err.what();
  }
  // The line of a block sequence is its first item.
  EXPECT_NE(e.find("m.yaml:5: waypoints: infeasible for this vehicle"), std::string::npos) << e;
}

}  // namespace
}  // namespace roost::mission
