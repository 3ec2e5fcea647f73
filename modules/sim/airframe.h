// Airframe tolerances (issue 18): how far one built vehicle sits from its CAD values. The world's
// true parameters are drawn per airframe (its own seed, apart from the run seed: the same
// airframe flies many runs) around the nominal ones of the world schedule, over the ranges of
// facts.md "Airframe tolerances". The stack is given the nominal values only; what it knows of
// this airframe it must learn (roost calibrate) or estimate online.
//
// Drawn, uniform over ± the range unless noted (facts.md allows uniform or Gaussian):
//   imu      gyro and accelerometer scale factors ±1 % per axis, the axes ±1° from the body
//   vehicle  mass ±5 %, principal inertia ±10 % per axis, thrust coefficient ±5 % (one for all
//            four rotors: the world has one), motor time constants ±20 %
//   mag      installed hard iron 10–100 µT per axis, random sign (replaces the nominal); soft
//            iron ±5 % scale and ±5 % symmetric off-diagonal; mount ±3° per axis
//   gps      antenna position ±2 cm per axis
//   baro     static port position ±2 cm per axis
//   camera   focal length ±3 %, principal point ±15 px, lens distortion k1 ±0.0125 (5 % of the
//            nominal), k2 ±0.006 (10 %), p1 and p2 ±0.0003 (facts.md gives no range), mount ±3°
//            and ±5 mm per axis,
//            camera–IMU time offset 5–30 ms with per-frame jitter σ 1–3 ms; printed tags
//            Gaussian σ 1.5 mm, 0.5° yaw, print scale 0.25 % (half the range)
// Not drawn (the world does not model them yet): cross-axis sensitivity, the motor-current
// field on the magnetometer, the prop-wash pressure offset, per-rotor
// constants, the centre of gravity. The IMU's turn-on biases are drawn per power-on from the
// run seed (modules/sim/core/sensors.h), not per airframe.
#pragma once

#include <cstdint>
#include <string>

#include "runtime/schedule.h"

namespace roost::sim {

// Draws airframe `airframe_seed` (≠ 0) into the world schedule: each sim module's parameters
// (the schedule's values, else the module's defaults) with this airframe's errors, written
// back as the instance's parameters. Returns what was drawn as YAML ("instance: {key: value}"),
// for truth.yaml and the run's summary. Throws ConfigError naming `where` on a schedule whose
// parameters do not load.
std::string ApplyAirframe(Schedule* world, uint64_t airframe_seed, const std::string& where);

}  // namespace roost::sim
