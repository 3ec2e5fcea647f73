#include "runtime/params.h"

#include <gtest/gtest.h>

namespace roost {
namespace {

struct Gps {
  double sigma_m = 0.5;
  std::array<double, 3> lever_arm_m{0, 0, 0.1};
  static constexpr std::string_view kTypeName = "roost.test.Gps";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "sigma_m", s.sigma_m, {.unit = "m", .min = 0.01, .max = 10});
    v(2, "lever_arm_m", s.lever_arm_m, {.unit = "m", .min = -1, .max = 1});
  }
};

struct EkfParams {
  double kp = 2.0;
  int32_t window = 10;
  bool enabled = true;
  std::string name = "ekf";
  Gps gps;
  double lo = 0.0;
  double hi = 1.0;
  static constexpr std::string_view kTypeName = "roost.test.EkfParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "kp", s.kp, {.unit = "1/s", .min = 0, .max = 100});
    v(2, "window", s.window, {.unit = "count", .min = 1, .max = 1000});
    v(3, "enabled", s.enabled);
    v(4, "name", s.name);
    v(5, "gps", s.gps);
    v(6, "lo", s.lo);
    v(7, "hi", s.hi);
  }
  std::string Validate() const { return lo < hi ? "" : "lo must be below hi"; }
};

EkfParams Load(const std::string& yaml) {
  return LoadParams<EkfParams>(YAML::Load(yaml), {"cfg.yaml", "ekf.params"});
}

std::string ErrorOf(const std::string& yaml) {
  try {
    Load(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ParamsTest, DefaultsAndOverrides) {
  const EkfParams d = LoadParams<EkfParams>(YAML::Node(), {"cfg.yaml", "ekf.params"});
  EXPECT_EQ(d.kp, 2.0);
  const EkfParams p = Load("{kp: 3.5, window: 20, enabled: false, name: x, gps: {sigma_m: 1.5}}");
  EXPECT_EQ(p.kp, 3.5);
  EXPECT_EQ(p.window, 20);
  EXPECT_FALSE(p.enabled);
  EXPECT_EQ(p.name, "x");
  EXPECT_EQ(p.gps.sigma_m, 1.5);
  EXPECT_EQ(p.gps.lever_arm_m[2], 0.1);  // untouched default
}

TEST(ParamsTest, ErrorsNameFileLineAndFullKey) {
  EXPECT_EQ(ErrorOf("kp: 1\nkq: 2\n"),
            "cfg.yaml:2: ekf.params.kq: unknown parameter (known: enabled, gps, hi, kp, lo, "
            "name, window)");
  EXPECT_EQ(ErrorOf("gps:\n  sigma_m: 20\n"),
            "cfg.yaml:2: ekf.params.gps.sigma_m: value 20 outside [0.01, 10] m");
  EXPECT_EQ(ErrorOf("kp: fast\n"), "cfg.yaml:1: ekf.params.kp: 'fast' is not a valid number");
  EXPECT_EQ(ErrorOf("kp: .nan\n"), "cfg.yaml:1: ekf.params.kp: value '.nan' is not finite");
  EXPECT_EQ(ErrorOf("window: 2.5\n"),
            "cfg.yaml:1: ekf.params.window: '2.5' is not a valid integer");
  EXPECT_EQ(ErrorOf("gps: {lever_arm_m: [0, 0]}\n"),
            "cfg.yaml:1: ekf.params.gps.lever_arm_m: expected a list of 3 values");
  EXPECT_EQ(ErrorOf("gps: {lever_arm_m: [0, 0, 2]}\n"),
            "cfg.yaml:1: ekf.params.gps.lever_arm_m[2]: value 2 outside [-1, 1] m");
  EXPECT_EQ(ErrorOf("lo: 2\nhi: 1\n"), "cfg.yaml:1: ekf.params: lo must be below hi");
  EXPECT_EQ(ErrorOf("gps: 3\n"), "cfg.yaml:1: ekf.params.gps: expected a map of parameters");
}

TEST(ParamsTest, SchemaListsDefaultsUnitsAndRanges) {
  const std::string schema = ParamsSchema(EkfParams{});
  EXPECT_NE(schema.find("  kp = 2 [1/s]  range 0 .. 100"), std::string::npos) << schema;
  EXPECT_NE(schema.find("  gps.sigma_m = 0.5 [m]"), std::string::npos) << schema;
}

TEST(ParamsTest, EffectiveValuesRoundTripThroughYaml) {
  const EkfParams p = Load("{kp: 0.1, gps: {lever_arm_m: [0.25, -0.5, 0.125]}}");
  const EkfParams q = Load(ParamsToYaml(p));
  EXPECT_EQ(q.kp, 0.1);
  EXPECT_EQ(q.gps.lever_arm_m[1], -0.5);
}

}  // namespace
}  // namespace roost
