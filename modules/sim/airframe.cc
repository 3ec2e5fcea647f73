#include "modules/sim/airframe.h"

#include <cmath>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "modules/sim/core/random.h"
#include "modules/sim/reflection.h"
#include "runtime/params.h"

namespace roost::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

// FNV-1a: a quantity's stream from its name, so adding a quantity does not move the others.
uint64_t NameHash(const std::string& s) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

class Draw {
 public:
  explicit Draw(uint64_t seed) : seed_(seed) {}
  Rng For(const std::string& name) const { return Rng(MixSeed(seed_, NameHash(name))); }
  static double Sym(Rng& r, double range) { return (2.0 * r.Uniform() - 1.0) * range; }
  static double Between(Rng& r, double lo, double hi) { return lo + (hi - lo) * r.Uniform(); }
  Eigen::Vector3d Sym3(const std::string& name, double range) const {
    Rng r = For(name);
    return {Sym(r, range), Sym(r, range), Sym(r, range)};
  }

 private:
  uint64_t seed_;
};

template <class P>
P Load(const YAML::Node& node, const std::string& where, const std::string& key) {
  return LoadParams<P>(node ? node : YAML::Node(YAML::NodeType::Map), ParamContext{where, key});
}

YAML::Node ToNode(const auto& p) { return YAML::Load(ParamsToYaml(p)); }

}  // namespace

std::string ApplyAirframe(Schedule* world, uint64_t airframe_seed, const std::string& where) {
  const Draw d(airframe_seed);
  std::ostringstream out;
  out.precision(17);
  out << "airframe_seed: " << airframe_seed << "\n";
  for (auto& inst : world->instances) {
    if (!inst.params || !inst.params.IsMap()) inst.params = YAML::Node(YAML::NodeType::Map);
    const std::string key = inst.name + ".params";
    if (inst.module == "sim.vehicle") {
      VehicleParams v = Load<VehicleParams>(inst.params["vehicle"], where, key + ".vehicle");
      Rng r = d.For(inst.name + ".vehicle");
      v.mass_kg *= 1.0 + Draw::Sym(r, 0.05);
      for (int i = 0; i < 3; ++i) v.inertia_kgm2[i] *= 1.0 + Draw::Sym(r, 0.10);
      v.k_thrust *= 1.0 + Draw::Sym(r, 0.05);
      const double tau = 1.0 + Draw::Sym(r, 0.20);
      v.rotor_tau_up_s *= tau;
      v.rotor_tau_down_s *= tau;
      inst.params["vehicle"] = ToNode(v);
      out << inst.name << ": {mass_kg: " << v.mass_kg << ", inertia_kgm2: [" << v.inertia_kgm2[0] << ", "
          << v.inertia_kgm2[1] << ", " << v.inertia_kgm2[2] << "], k_thrust: " << v.k_thrust
          << ", rotor_tau_up_s: " << v.rotor_tau_up_s << "}\n";
    } else if (inst.module == "sim.mag") {
      MagParams m = Load<MagParams>(inst.params, where, key);
      Rng r = d.For(inst.name + ".hard_iron");
      for (int i = 0; i < 3; ++i) m.hard_iron_t[i] = (r.Uniform() < 0.5 ? -1 : 1) * Draw::Between(r, 10e-6, 100e-6);
      Rng s = d.For(inst.name + ".soft_iron");
      Eigen::Matrix3d si = Eigen::Matrix3d::Identity();
      for (int i = 0; i < 3; ++i) si(i, i) += Draw::Sym(s, 0.05);
      for (int i = 0; i < 3; ++i) {
        for (int j = i + 1; j < 3; ++j) si(i, j) = si(j, i) = Draw::Sym(s, 0.05);
      }
      m.soft_iron = si;
      m.misalignment_rpy_rad += d.Sym3(inst.name + ".mount", 3.0 * kDeg);
      inst.params = ToNode(m);
      out << inst.name << ": {hard_iron_ut: [" << m.hard_iron_t.x() * 1e6 << ", " << m.hard_iron_t.y() * 1e6 << ", "
          << m.hard_iron_t.z() * 1e6 << "], misalignment_rpy_rad: [" << m.misalignment_rpy_rad.x() << ", "
          << m.misalignment_rpy_rad.y() << ", " << m.misalignment_rpy_rad.z() << "]}\n";
    } else if (inst.module == "sim.imu") {
      ImuParams m = Load<ImuParams>(inst.params, where, key);
      m.gyro_scale_error += d.Sym3(inst.name + ".gyro_scale", 0.01);
      m.accel_scale_error += d.Sym3(inst.name + ".accel_scale", 0.01);
      m.misalignment_rpy_rad += d.Sym3(inst.name + ".axes", 1.0 * kDeg);
      inst.params = ToNode(m);
      out << inst.name << ": {gyro_scale_error: [" << m.gyro_scale_error.x() << ", " << m.gyro_scale_error.y() << ", "
          << m.gyro_scale_error.z() << "], accel_scale_error: [" << m.accel_scale_error.x() << ", "
          << m.accel_scale_error.y() << ", " << m.accel_scale_error.z() << "], misalignment_rpy_rad: ["
          << m.misalignment_rpy_rad.x() << ", " << m.misalignment_rpy_rad.y() << ", " << m.misalignment_rpy_rad.z()
          << "]}\n";
    } else if (inst.module == "sim.gps") {
      GpsParams g = Load<GpsParams>(inst.params["gps"], where, key + ".gps");
      g.antenna_B_m += d.Sym3(inst.name + ".antenna", 0.02);
      inst.params["gps"] = ToNode(g);
      out << inst.name << ": {antenna_B_m: [" << g.antenna_B_m.x() << ", " << g.antenna_B_m.y() << ", "
          << g.antenna_B_m.z() << "]}\n";
    } else if (inst.module == "sim.baro") {
      BaroParams b = Load<BaroParams>(inst.params, where, key);
      b.port_B_m += d.Sym3(inst.name + ".port", 0.02);
      inst.params = ToNode(b);
      out << inst.name << ": {port_B_m: [" << b.port_B_m.x() << ", " << b.port_B_m.y() << ", " << b.port_B_m.z()
          << "]}\n";
    } else if (inst.module == "sim.camera") {
      // Camera parameters are set one key at a time: the module's struct is its own.
      Rng r = d.For(inst.name + ".intrinsics");
      const double focal = Draw::Sym(r, 0.03);
      const double cx = Draw::Sym(r, 15.0), cy = Draw::Sym(r, 15.0);
      // The lens: facts.md gives no range ("unknown until calibrated"). Lenses of one model
      // differ by a few per cent in their radial terms; the tangential ones come from the
      // lens's centring in its mount.
      Rng l = d.For(inst.name + ".distortion");
      const double dk1 = Draw::Sym(l, 0.0125), dk2 = Draw::Sym(l, 0.006);  // 5 %, 10 % of the nominal
      const double dp1 = Draw::Sym(l, 0.0003), dp2 = Draw::Sym(l, 0.0003);
      const Eigen::Vector3d rpy = d.Sym3(inst.name + ".mount_rotation", 3.0 * kDeg);
      const Eigen::Vector3d off = d.Sym3(inst.name + ".mount_offset", 0.005);
      Rng t = d.For(inst.name + ".timing");
      const double offset_ns = Draw::Between(t, 5e6, 30e6);
      const double jitter_ns = Draw::Between(t, 1e6, 3e6);
      YAML::Node& p = inst.params;
      p["focal_error"] = focal;
      p["principal_offset_px"] = std::vector<double>{cx, cy};
      p["distortion_error"] = std::vector<double>{dk1, dk2, dp1, dp2};
      p["mount_rpy_rad"] = std::vector<double>{rpy.x(), rpy.y(), rpy.z()};
      p["mount_offset_m"] = std::vector<double>{off.x(), off.y(), off.z()};
      p["time_offset_ns"] = offset_ns;
      p["time_jitter_ns"] = jitter_ns;
      p["tag_draw_seed"] = (MixSeed(airframe_seed, NameHash(inst.name + ".tags")) >> 1) | 1ULL;  // fits an int64
      p["tag_position_sigma_m"] = 0.0015;
      p["tag_yaw_sigma_rad"] = 0.5 * kDeg;
      p["tag_scale_sigma"] = 0.0025;
      out << inst.name << ": {focal_error: " << focal << ", principal_offset_px: [" << cx << ", " << cy
          << "], distortion_error: [" << dk1 << ", " << dk2 << ", " << dp1 << ", " << dp2 << "], mount_rpy_rad: [" << rpy.x() << ", " << rpy.y() << ", " << rpy.z() << "], mount_offset_m: ["
          << off.x() << ", " << off.y() << ", " << off.z() << "], time_offset_ms: " << offset_ns * 1e-6
          << ", time_jitter_ms: " << jitter_ns * 1e-6 << "}\n";
    }
  }
  return out.str();
}

}  // namespace roost::sim
