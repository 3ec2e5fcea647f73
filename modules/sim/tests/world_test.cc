// The 6-DoF world schedule driven by scripted motor commands: it rests, charges on the pad,
// climbs when the rotors exceed hover speed, and its sensors report what happened.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "modules/io/msgs.h"
#include "modules/io/home_store.h"
#include "modules/link/onboard_module.h"
#include "modules/sim/core/vehicle.h"
#include "modules/sim/msgs.h"
#include "modules/sim/sim_modules.h"
#include "runtime/graph.h"
#include "runtime/testing/alloc_counter.h"

namespace roost::sim {
namespace {

struct World {
  std::unique_ptr<Graph> g;
  int motors;
  explicit World(const std::string& overrides = "", uint64_t seed = 1) {
    static ModuleRegistry reg = [] {
      ModuleRegistry r;
      RegisterModules(&r);
      io::RegisterModules(&r);  // the home store driver is part of the world
      link::RegisterModules(&r);  // so is the payload link's onboard driver
      return r;
    }();
    Schedule s = LoadScheduleFile("schedules/world_6dof.yaml");
    if (!overrides.empty()) {
      const YAML::Node o = YAML::Load(overrides);
      for (auto& inst : s.instances) {
        if (o[inst.name]) inst.params = o[inst.name];
      }
    }
    g = Graph::Build(s, reg, seed);
    motors = g->InputIndex("motors");
  }
  template <class T>
  const T& Out(const std::string& name) const {
    return *static_cast<const T*>(g->output_channel(g->OutputIndex(name)).data());
  }
  const Channel& Ch(const std::string& name) const { return g->output_channel(g->OutputIndex(name)); }
  void Run(int64_t from, int64_t n, uint16_t throttle) {
    io::MotorCommand m;
    m.throttle = {throttle, throttle, throttle, throttle};
    for (int64_t t = from; t < from + n; ++t) {
      g->BeginTick(t);
      m.t_ns = t * 1'000'000;
      g->WriteInput(motors, &m, t);
      g->Step(t);
    }
  }
};

uint16_t ThrottleFor(double thrust_per_rotor) {
  const VehicleParams p;
  return static_cast<uint16_t>(std::lround(RotorSpeedForThrust(p, thrust_per_rotor) / p.rotor_max_radps * 65535));
}

TEST(WorldTest, RestsOnThePadAndChargesWithMotorsOff) {
  World w("power: {battery: {initial_soc: 0.5}}");
  w.Run(0, 3000, 0);
  const auto& t = w.Out<Truth>("truth");
  for (bool c : t.leg_contact) EXPECT_TRUE(c);
  EXPECT_LT(t.v_W_mps.norm(), 1e-6);
  const auto& ch = w.Out<io::ChargerStatus>("charger");
  EXPECT_TRUE(ch.contact);
  EXPECT_EQ(ch.state, 2);  // constant current
  EXPECT_NEAR(ch.current_ma, 6000, 1);
  const auto& pt = w.Out<PowerTruth>("power_truth");
  EXPECT_GT(pt.soc, 0.5);
  // The IMU at rest reads +g on z, in counts.
  const auto& imu = w.Out<io::ImuSample>("imu");
  EXPECT_NEAR(imu.accel_counts[2] * imu.accel_scale, 9.80665, 0.8);  // noise + turn-on bias
}

TEST(WorldTest, ClimbsAboveHoverThrustAndSensorsFollow) {
  const VehicleParams vp;
  World w;
  w.Run(0, 1000, 0);
  const auto& baro0 = w.Out<io::BaroSample>("baro");
  const double p0 = baro0.pressure_counts * baro0.pressure_scale;
  const int64_t gps_seq0 = w.Ch("gps").seq();
  w.Run(1000, 3000, ThrottleFor(1.15 * vp.mass_kg * vp.gravity_mps2 / 4));
  const auto& t = w.Out<Truth>("truth");
  EXPECT_GT(t.p_WB_m.z(), 2.0);  // 0.15 g for ~3 s, minus rotor spin-up
  for (bool c : w.Out<Truth>("truth").leg_contact) EXPECT_FALSE(c);
  const auto& baro = w.Out<io::BaroSample>("baro");
  EXPECT_LT(baro.pressure_counts * baro.pressure_scale, p0 - 12.0 * 1.5);  // ~12 Pa per metre
  EXPECT_EQ(w.Ch("gps").seq() - gps_seq0, 60);  // 20 Hz for 3 s
  const auto& gps = w.Out<io::GpsFix>("gps");
  EXPECT_EQ(gps.t_ns - gps.fix_t_ns, 120'000'000);
  EXPECT_EQ(gps.fix_type, 3u);
  const auto& ch = w.Out<io::ChargerStatus>("charger");
  EXPECT_FALSE(ch.contact);
  const auto& pw = w.Out<io::PowerSample>("power");
  EXPECT_GT(pw.current_ma, 5000);  // hover-class propulsion power
}

TEST(WorldTest, CameraStreamsOnlyWhenAsked) {
  World w;
  w.Run(0, 500, 0);
  EXPECT_EQ(w.Ch("camera").seq(), 0);  // not asked: no frames
  const io::CameraControl on{0, true};
  for (int64_t t = 500; t < 1000; ++t) {
    w.g->BeginTick(t);
    w.g->WriteInput(w.g->InputIndex("camera_control"), &on, t);
    w.g->Step(t);
  }
  EXPECT_EQ(w.Ch("camera").seq(), 10);  // 20 Hz for 0.5 s
  const auto& f = w.Out<io::CameraFrame>("camera");
  EXPECT_EQ(f.width, 752u);
  EXPECT_EQ(f.pixels.bytes.size(), 752u * 480u);
}

TEST(WorldTest, ScenarioFaultsReachTheSensors) {
  // GPS silent in [1, 2) s; the charger makes contact without current; motor 1 fails at 3 s.
  const std::string dir = ::testing::TempDir();
  const std::string path = dir + "/roost_faults_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << "faults:\n"
                         "  - {type: gps_outage, start_s: 1, duration_s: 1}\n"
                         "  - {type: charger_no_current, start_s: 0, duration_s: 2.5}\n"
                         "  - {type: motor_failure, start_s: 3, motor: 1}\n";
  World w("faults: {scenario: " + path + "}\npower: {battery: {initial_soc: 0.5}}");
  w.Run(0, 1200, 0);  // fixes measured before 1 s still arrive (120 ms latency)
  const int64_t seq_at_1200 = w.Ch("gps").seq();
  w.Run(1200, 900, 0);
  EXPECT_EQ(w.Ch("gps").seq(), seq_at_1200) << "fixes during the outage";
  EXPECT_EQ(w.Out<io::ChargerStatus>("charger").state, 1);  // contact without current
  EXPECT_EQ(w.Out<io::ChargerStatus>("charger").current_ma, 0);
  w.Run(2100, 700, 0);
  EXPECT_GT(w.Ch("gps").seq(), seq_at_1200);
  EXPECT_EQ(w.Out<io::ChargerStatus>("charger").state, 2);  // charging again
  // Full hover thrust with one motor dead: the vehicle cannot climb level.
  const VehicleParams vp;
  w.Run(2800, 1000, ThrottleFor(0.9 * vp.mass_kg * vp.gravity_mps2 / 3));
  const auto& t = w.Out<Truth>("truth");
  EXPECT_EQ(t.rotor_radps[1] > 0, true);  // the rotor spins; its thrust is gone
  EXPECT_GT(std::abs(t.omega_B_radps.x()) + std::abs(t.omega_B_radps.y()) +
                (1.0 - std::abs(t.q_WB.w())), 0.01);  // it tips
}

TEST(WorldTest, PayloadCameraImagesFollowTheDiurnalCycle) {
  auto mean_kelvin = [](const std::string& overrides) {
    World w(overrides);
    w.Run(0, 100, 0);
    const io::PayloadTrigger trig{0, 1};
    for (int64_t t = 100; t < 160; ++t) {  // the 20 Hz group fires once in any 50 ticks
      w.g->BeginTick(t);
      if (t == 100) w.g->WriteInput(w.g->InputIndex("payload_trigger"), &trig, t);
      w.g->Step(t);
    }
    EXPECT_EQ(w.Ch("payload").seq(), 1) << "one image per trigger, not one per tick";
    const auto& img = w.Out<io::ThermalImage>("payload");
    EXPECT_EQ(img.capture_id, 1u);
    EXPECT_EQ(img.pixels.bytes.size(), 160u * 120u * 2);
    double sum = 0;
    for (size_t i = 0; i < img.pixels.bytes.size(); i += 2) {
      sum += (static_cast<uint8_t>(img.pixels.bytes[i]) | static_cast<uint8_t>(img.pixels.bytes[i + 1]) << 8) * 0.01;
    }
    return sum / (img.pixels.bytes.size() / 2);
  };
  {
    // A trigger is an edge: a stack restarted after a kill numbers its captures from 1 again,
    // and the same id written again is a new capture.
    World w("");
    w.Run(0, 100, 0);
    const io::PayloadTrigger one{0, 1};
    for (int64_t t = 100; t < 400; ++t) {
      w.g->BeginTick(t);
      if (t == 100 || t == 300) w.g->WriteInput(w.g->InputIndex("payload_trigger"), &one, t);
      w.g->Step(t);
    }
    EXPECT_EQ(w.Ch("payload").seq(), 2);
  }
  const double afternoon = mean_kelvin("payload: {start_time_of_day_s: 54000}");  // 15:00
  const double night = mean_kelvin("payload: {start_time_of_day_s: 10800}");      // 03:00
  EXPECT_NEAR(afternoon - night, 2 * 6.0, 1.5);  // diurnal swing, peak 15:00, trough 03:00
}

TEST(WorldTest, HardLandingIsACrash) {
  World w("vehicle: {initial_p_W_m: [0, 0, 3]}");  // dropped from 3 m: ~7.7 m/s at impact
  w.Run(0, 1500, 0);
  const auto& t = w.Out<Truth>("truth");
  EXPECT_TRUE(t.crashed);
  EXPECT_GT(t.crash_impact_mps, 5.0);
  World soft("vehicle: {initial_p_W_m: [0, 0, 0.05]}");
  soft.Run(0, 1500, 0);
  EXPECT_FALSE(soft.Out<Truth>("truth").crashed);
}

TEST(WorldTest, MotionBlurSmearsAFastRotatingView) {
  // Vehicle spinning fast in yaw over the pad, long exposure: the blurred frame has less
  // high-frequency content than the sharp one.
  auto sharpness = [](const std::string& overrides) {
    World w(overrides);
    io::CameraControl on{0, true};
    for (int64_t t = 0; t < 60; ++t) {
      w.g->BeginTick(t);
      w.g->WriteInput(w.g->InputIndex("camera_control"), &on, t);
      w.g->Step(t);
    }
    const auto& f = w.Out<io::CameraFrame>("camera");
    double s = 0;
    for (size_t i = 1; i < f.pixels.bytes.size(); ++i) {
      s += std::abs(static_cast<uint8_t>(f.pixels.bytes[i]) - static_cast<uint8_t>(f.pixels.bytes[i - 1]));
    }
    return s;
  };
  // Spinning at 10 rad/s in yaw; a 20 ms exposure sweeps 0.2 rad.
  const std::string pose = "vehicle: {initial_p_W_m: [0, 0, 1.5], initial_omega_B_radps: [0, 0, 10]}\n";
  const double sharp = sharpness(pose + "camera: {noise_dn: 0, exposure_ns: 2e7, blur_samples: 1}");
  const double blurred = sharpness(pose + "camera: {noise_dn: 0, exposure_ns: 2e7, blur_samples: 8}");
  EXPECT_GT(sharp, 0);
  // Without rotation (the vehicle only falls, 0.6 m/s) the same settings change the image far less.
  const std::string still = "vehicle: {initial_p_W_m: [0, 0, 1.5]}\n";
  const double s0 = sharpness(still + "camera: {noise_dn: 0, exposure_ns: 2e7, blur_samples: 1}");
  const double s1 = sharpness(still + "camera: {noise_dn: 0, exposure_ns: 2e7, blur_samples: 8}");
  std::printf("sharpness ratio blurred/sharp: spinning %.3f, not spinning %.3f\n", blurred / sharp, s1 / s0);
  EXPECT_LT(blurred / sharp, s1 / s0 - 0.15);
}

// The camera's first frame and the truth at its tick (no stamp offset in the nominal world).
struct FirstFrame {
  io::CameraFrame frame;
  Truth truth;
};
FirstFrame RenderFirstFrame(const std::string& overrides, const io::CameraWindow& window = {}) {
  World w(overrides);
  io::CameraControl on{0, true};
  FirstFrame out;
  std::vector<Truth> truths;
  for (int64_t t = 0; t < 50; ++t) {  // the first frame is published at its release + 40 ticks
    w.g->BeginTick(t);
    w.g->WriteInput(w.g->InputIndex("camera_control"), &on, t);
    if (t == 0) w.g->WriteInput(w.g->InputIndex("camera_window"), &window, t);
    w.g->Step(t);
    truths.push_back(w.Out<Truth>("truth"));
  }
  out.frame = w.Out<io::CameraFrame>("camera");
  const int64_t tick = out.frame.t_ns / 1'000'000;
  EXPECT_LT(tick, 10) << "the first frame";
  out.truth = truths[static_cast<size_t>(tick)];
  return out;
}

TEST(WorldTest, MotionBlurLengthIsImageVelocityTimesExposure) {
  // Level flight at 3 m/s, 2 m up, a 20 ms exposure: the ground slides fx·v/h·T ≈ 9 px across
  // the image centre. The blur length is measured as the box filter along an image axis that
  // turns the sharp frame (the scene at mid-exposure) into the blurred one best.
  const std::string pose = "vehicle: {initial_p_W_m: [0, 0, 2], initial_v_W_mps: [3, 0, 0]}\n";
  const std::string cam = "camera: {noise_dn: 0, gain_walk_sigma: 0, exposure_ns: 2e7, ";
  const FirstFrame sharp = RenderFirstFrame(pose + cam + "blur_samples: 1}");
  const FirstFrame blurred = RenderFirstFrame(pose + cam + "blur_samples: 32, blur_px_per_sample: 0.25}");
  const CameraModel m;
  const double h_m = sharp.truth.p_WB_m.z() + m.p_BC_m.z();  // level: the camera's height
  const double expected_px = m.fx * sharp.truth.v_W_mps.norm() / h_m * 0.02;
  const int32_t W = static_cast<int32_t>(sharp.frame.width);
  auto at = [W](const io::CameraFrame& f, double x, double y) {  // bilinear
    const int32_t x0 = static_cast<int32_t>(std::floor(x)), y0 = static_cast<int32_t>(std::floor(y));
    const double ax = x - x0, ay = y - y0;
    auto p = [&](int32_t u, int32_t v) { return static_cast<double>(static_cast<uint8_t>(f.pixels.bytes[v * W + u])); };
    return (1 - ay) * ((1 - ax) * p(x0, y0) + ax * p(x0 + 1, y0)) + ay * ((1 - ax) * p(x0, y0 + 1) + ax * p(x0 + 1, y0 + 1));
  };
  double best_sse = 1e300, best_px = 0;
  int best_axis = -1;
  for (int axis = 0; axis < 2; ++axis) {
    for (double len = 0.5; len <= 20.0; len += 0.05) {
      double sse = 0;
      for (int32_t v = 180; v < 300; v += 2) {
        for (int32_t u = 316; u < 436; u += 2) {
          double box = 0;
          constexpr int kTaps = 48;
          for (int k = 0; k < kTaps; ++k) {
            const double d = len * ((k + 0.5) / kTaps - 0.5);
            box += at(sharp.frame, u + (axis == 0 ? d : 0), v + (axis == 1 ? d : 0));
          }
          const double e = box / kTaps - static_cast<uint8_t>(blurred.frame.pixels.bytes[v * W + u]);
          sse += e * e;
        }
      }
      if (sse < best_sse) best_sse = sse, best_px = len, best_axis = axis;
    }
  }
  std::printf("blur: expected %.2f px (fx v T / h), measured %.2f px along image %c\n", expected_px, best_px,
              best_axis == 0 ? 'x' : 'y');
  EXPECT_EQ(best_axis, 1) << "flying along the body's x moves the image along its y (R_BC)";
  EXPECT_NEAR(best_px, expected_px, 0.1 * expected_px);
  // Hovering, the same settings need one exposure: the frame is the sharp one, byte for byte.
  const std::string still = "vehicle: {initial_p_W_m: [0, 0, 2]}\n";
  EXPECT_EQ(RenderFirstFrame(still + cam + "blur_samples: 32}").frame.pixels.bytes,
            RenderFirstFrame(still + cam + "blur_samples: 1}").frame.pixels.bytes);
}

TEST(WorldTest, TheLensBlursByItsPointSpreadAndWindowsStayTheFullFramesCrop) {
  // Hovering 2 m over the pad: the frame through a σ 0.7 px lens is the perfect lens's frame
  // under a Gaussian of that σ (fitted over σ, about the image centre).
  const std::string pose = "vehicle: {initial_p_W_m: [0.3, 0.2, 2]}\n";
  const std::string cam = "camera: {noise_dn: 0, gain_walk_sigma: 0, ";
  const FirstFrame sharp = RenderFirstFrame(pose + cam + "lens_psf_sigma_px: 0}");
  const FirstFrame lens = RenderFirstFrame(pose + cam + "lens_psf_sigma_px: 0.7}");
  const int32_t W = static_cast<int32_t>(sharp.frame.width);
  auto px = [W](const io::CameraFrame& f, int32_t u, int32_t v) {
    return static_cast<double>(static_cast<uint8_t>(f.pixels.bytes[v * W + u]));
  };
  double best_sse = 1e300, best_sigma = 0;
  for (double sigma = 0.2; sigma <= 1.6; sigma += 0.02) {
    double g[9], sum = 0;
    for (int k = -4; k <= 4; ++k) sum += g[k + 4] = std::exp(-0.5 * k * k / (sigma * sigma));
    double sse = 0;
    for (int32_t v = 140; v < 340; v += 3) {
      for (int32_t u = 276; u < 476; u += 3) {
        double b = 0;
        for (int dy = -4; dy <= 4; ++dy) {
          for (int dx = -4; dx <= 4; ++dx) b += g[dx + 4] * g[dy + 4] * px(sharp.frame, u + dx, v + dy);
        }
        const double e = b / (sum * sum) - px(lens.frame, u, v);
        sse += e * e;
      }
    }
    if (sse < best_sse) best_sse = sse, best_sigma = sigma;
  }
  std::printf("lens: σ 0.70 px set, %.2f px fitted\n", best_sigma);
  EXPECT_NEAR(best_sigma, 0.7, 0.07);
  // With the lens's blur, motion blur and noise, a readout window is still the full frame's crop.
  const std::string moving = "vehicle: {initial_p_W_m: [0.3, 0.2, 2], initial_v_W_mps: [2, 1, 0]}\n";
  const std::string noisy = "camera: {noise_dn: 3, exposure_ns: 1e7, lens_psf_sigma_px: 0.9}";
  const FirstFrame full = RenderFirstFrame(moving + noisy);
  io::CameraWindow win;
  win.x0 = 200, win.y0 = 100, win.width = 120, win.height = 90;
  const FirstFrame cut = RenderFirstFrame(moving + noisy, win);
  ASSERT_EQ(cut.frame.width, 120u);
  ASSERT_EQ(cut.frame.height, 90u);
  int differ = 0;
  for (int32_t y = 0; y < 90; ++y) {
    for (int32_t x = 0; x < 120; ++x) {
      differ += cut.frame.pixels.bytes[y * 120 + x] != full.frame.pixels.bytes[(100 + y) * W + 200 + x];
    }
  }
  EXPECT_EQ(differ, 0);
}

TEST(WorldTest, SameSeedSameBytesOtherSeedOtherNoise) {
  World a, b, c("", 2);
  const uint16_t thr = ThrottleFor(4.5);
  a.Run(0, 2000, thr);
  b.Run(0, 2000, thr);
  c.Run(0, 2000, thr);
  EXPECT_EQ(a.g->StateDigest(), b.g->StateDigest());
  EXPECT_NE(a.g->StateDigest(), c.g->StateDigest());
}

TEST(WorldTest, WorldStepDoesNotAllocate) {
  World w;
  w.Run(0, 100, 0);
  testing::ScopedAllocCounter allocs;
  w.Run(100, 5000, ThrottleFor(4.5));
  EXPECT_EQ(allocs.count(), 0);
}

}  // namespace
}  // namespace roost::sim
