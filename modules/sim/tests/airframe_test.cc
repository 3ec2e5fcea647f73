// The airframe draw: deterministic per airframe seed, within the tolerances of facts.md around
// the schedule's nominal values, nothing else changed; and a drawn camera renders another view.
#include "modules/sim/airframe.h"

#include <cmath>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "runtime/config_error.h"

namespace roost::sim {
namespace {

Schedule World() { return LoadScheduleFile("schedules/world_6dof.yaml"); }

YAML::Node Params(const Schedule& s, const std::string& name) {
  for (const auto& i : s.instances) {
    if (i.name == name) return i.params;
  }
  return {};
}

std::vector<double> Vec(const YAML::Node& n) { return n.as<std::vector<double>>(); }

TEST(Airframe, SameSeedSameDrawOtherSeedOtherDraw) {
  Schedule a = World(), b = World(), c = World();
  const std::string ya = ApplyAirframe(&a, 17, "w"), yb = ApplyAirframe(&b, 17, "w"), yc = ApplyAirframe(&c, 18, "w");
  EXPECT_EQ(ya, yb);
  EXPECT_NE(ya, yc);
  EXPECT_EQ(YAML::Dump(Params(a, "mag")), YAML::Dump(Params(b, "mag")));
}

TEST(Airframe, DrawsStayWithinTheTolerancesAroundNominal) {
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    Schedule s = World();
    ApplyAirframe(&s, seed, "w");
    const auto hi = Vec(Params(s, "mag")["hard_iron_t"]);
    for (double h : hi) {
      EXPECT_GE(std::abs(h), 10e-6) << seed;
      EXPECT_LE(std::abs(h), 100e-6) << seed;
    }
    const auto mis = Vec(Params(s, "mag")["misalignment_rpy_rad"]);
    const double nominal_mis[3] = {0.01, -0.005, 0.02};
    for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(mis[i] - nominal_mis[i]), 3.0 * M_PI / 180 + 1e-12);
    const auto ant = Vec(Params(s, "gps")["gps"]["antenna_B_m"]);
    const double nominal_ant[3] = {0.04, -0.03, 0.18};
    for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(ant[i] - nominal_ant[i]), 0.02 + 1e-12);
    const double mass = Params(s, "vehicle")["vehicle"]["mass_kg"].as<double>();
    EXPECT_NEAR(mass, 1.6, 1.6 * 0.05 + 1e-12);
    const YAML::Node cam = Params(s, "camera");
    EXPECT_LE(std::abs(cam["focal_error"].as<double>()), 0.03);
    const double offset_ms = cam["time_offset_ns"].as<double>() * 1e-6;
    EXPECT_GE(offset_ms, 5.0);
    EXPECT_LE(offset_ms, 30.0);
    EXPECT_NE(cam["tag_draw_seed"].as<int64_t>(), 0);
  }
}

TEST(Airframe, KeepsWhatItDoesNotDraw) {
  Schedule s = World();
  const YAML::Node before_gps = YAML::Clone(Params(s, "gps"));
  const YAML::Node before_cam = YAML::Clone(Params(s, "camera"));
  ApplyAirframe(&s, 5, "w");
  EXPECT_EQ(Params(s, "gps")["gps"]["origin_lat_deg"].as<double>(), before_gps["gps"]["origin_lat_deg"].as<double>());
  EXPECT_EQ(Params(s, "camera")["pad_yaw_rad"].as<double>(), before_cam["pad_yaw_rad"].as<double>());
  // The pad's position under the magnetometer model is the schedule's, not the default.
  EXPECT_EQ(Vec(Params(s, "mag")["pad_W_m"]).size(), 3u);
}

TEST(Airframe, ASetNominalIsTheCentreOfTheDraw) {
  // A schedule's own nominal (a --world-set) is what the draw perturbs.
  Schedule s = World();
  ApplySet(&s, "gps.gps.antenna_B_m=[1.0, 1.0, 1.0]", "w");
  ApplyAirframe(&s, 9, "w");
  for (double a : Vec(Params(s, "gps")["gps"]["antenna_B_m"])) EXPECT_NEAR(a, 1.0, 0.02 + 1e-12);
}

}  // namespace
}  // namespace roost::sim
