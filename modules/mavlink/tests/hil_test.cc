// Frames and units of the HIL conversions (core/hil.h): a level vehicle at rest, a vehicle facing
// east, a GNSS velocity, and round trips through MAVLink frames.
#include "modules/mavlink/core/hil.h"

#include <gtest/gtest.h>

#include "modules/mavlink/core/codec.h"
#include "modules/math/core/rotation.h"

namespace roost::mavlink {
namespace {

TEST(Hil, LevelAtRestReadsMinusGravityInFrdZ) {
  SensorReading r;
  r.specific_force_FLU_mps2 = {0, 0, 9.80665};  // FLU: the accelerometer feels the ground push up
  r.omega_FLU_radps = {0.1, 0.2, 0.3};
  r.mag_FLU_ut = {20.0, -1.0, -43.0};
  r.pressure_pa = 95000.0;
  const HilSensor m = ToHilSensor(r);
  EXPECT_FLOAT_EQ(m.zacc, -9.80665f);  // PX4's convention for a level vehicle
  EXPECT_FLOAT_EQ(m.ygyro, -0.2f);
  EXPECT_FLOAT_EQ(m.zgyro, -0.3f);
  EXPECT_FLOAT_EQ(m.xmag, 0.20f);  // gauss
  EXPECT_FLOAT_EQ(m.zmag, 0.43f);
  EXPECT_FLOAT_EQ(m.abs_pressure, 950.0f);
  EXPECT_NEAR(m.pressure_alt, 540.0, 2.0);  // ISA: 95 kPa is about 540 m
  EXPECT_EQ(m.fields_updated, 0x1BFFu);
  const SensorReading back = FromHilSensor(m);
  EXPECT_NEAR((back.specific_force_FLU_mps2 - r.specific_force_FLU_mps2).norm(), 0, 1e-5);
  EXPECT_NEAR((back.mag_FLU_ut - r.mag_FLU_ut).norm(), 0, 1e-4);
  EXPECT_NEAR(back.pressure_pa, 95000.0, 0.01);
}

TEST(Hil, FacingEastIsYawNinetyInNed) {
  // Identity in Roost: body x (forward) along ENU x (east).
  const Eigen::Quaterniond q = QuatNedFrdFromEnuFlu(Eigen::Quaterniond::Identity());
  EXPECT_NEAR((q * Eigen::Vector3d::UnitX() - Eigen::Vector3d(0, 1, 0)).norm(), 0, 1e-15);  // forward = east
  EXPECT_NEAR((q * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-15);  // down = down
  const Eigen::Quaterniond yawed = dmath::QuatYaw(0.7) * dmath::QuatAxisAngle(0.1, Eigen::Vector3d::UnitX());
  const Eigen::Quaterniond back = QuatEnuFluFromNedFrd(QuatNedFrdFromEnuFlu(yawed));
  EXPECT_NEAR(back.angularDistance(yawed), 0, 1e-12);
  // A vector, either way round.
  const Eigen::Vector3d v_FLU(1, 2, 3);
  EXPECT_NEAR((q * FrdFromFlu(v_FLU) - NedFromEnu(Eigen::Quaterniond::Identity() * v_FLU)).norm(), 0, 1e-15);
}

TEST(Hil, GnssVelocityAndCourse) {
  GnssReading g;
  g.time_us = 123456789;
  g.fix_3d = true;
  g.lat_deg = 47.3769;
  g.lon_deg = 8.5417;
  g.alt_msl_m = 408.25;
  g.v_ENU_mps = {1.0, 2.0, 0.5};  // east, north, up
  g.h_acc_m = 0.8;
  g.v_acc_m = 1.5;
  g.satellites = 14;
  const HilGps m = ToHilGps(g);
  EXPECT_EQ(m.fix_type, 3);
  EXPECT_EQ(m.lat, 473769000);
  EXPECT_EQ(m.alt, 408250);
  EXPECT_EQ(m.vn, 200);
  EXPECT_EQ(m.ve, 100);
  EXPECT_EQ(m.vd, -50);
  EXPECT_EQ(m.vel, 224);
  EXPECT_EQ(m.cog, 2657);  // atan2(1, 2) = 26.57°
  EXPECT_EQ(m.eph, 80);
  // Through a frame and back.
  uint8_t buf[kMaxFrame];
  const size_t n = Pack(m, 0, 1, 1, buf);
  Parser p;
  HilGps got{};
  p.Feed(buf, n, 0, [&](const Frame& f) { f.Decode(&got); });
  const GnssReading back = FromHilGps(got);
  EXPECT_NEAR(back.lat_deg, g.lat_deg, 1e-7);
  EXPECT_NEAR((back.v_ENU_mps - g.v_ENU_mps).norm(), 0, 1e-9);
  EXPECT_NEAR(back.h_acc_m, 0.8, 1e-9);
  EXPECT_EQ(back.satellites, 14);
}

}  // namespace
}  // namespace roost::mavlink
