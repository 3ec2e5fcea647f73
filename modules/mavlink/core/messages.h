// The MAVLink 2 messages Roost exchanges, written here from the official definitions
// (message_definitions/v1.0 minimal.xml and common.xml; the repository builds without them).
// Each struct lists its fields in the definition's order with the definition's type names, which
// feed CRC_EXTRA; the wire order (by element size, extensions last) is derived by the codec
// (codec.h). Units are the definition's: they are kept in the field names where MAVLink has
// them only in comments.
#pragma once

#include <array>
#include <cstdint>

namespace roost::mavlink {

// A field visitor gets: the definition's name, the definition's type name (for CRC_EXTRA),
// the member, and whether it is a MAVLink 2 extension.
#define ROOST_MAV_F(name, type) v(#name, type, s.name, false)
#define ROOST_MAV_X(name, type) v(#name, type, s.name, true)

// HEARTBEAT (0): every component, 1 Hz.
struct Heartbeat {
  static constexpr uint32_t kId = 0;
  static constexpr const char* kName = "HEARTBEAT";
  uint8_t type = 0;       // MAV_TYPE (2: quadrotor, 6: GCS, 18: onboard controller)
  uint8_t autopilot = 0;  // MAV_AUTOPILOT (8: invalid, for a non-autopilot component)
  uint8_t base_mode = 0;  // MAV_MODE_FLAG (128: armed)
  uint32_t custom_mode = 0;
  uint8_t system_status = 0;  // MAV_STATE (3: standby, 4: active, 5: critical, 6: emergency)
  uint8_t mavlink_version = 3;
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_MAV_F(type, "uint8_t");
    ROOST_MAV_F(autopilot, "uint8_t");
    ROOST_MAV_F(base_mode, "uint8_t");
    ROOST_MAV_F(custom_mode, "uint32_t");
    ROOST_MAV_F(system_status, "uint8_t");
    ROOST_MAV_F(mavlink_version, "uint8_t");  // uint8_t_mavlink_version: CRC_EXTRA uses "uint8_t"
  }
};

// COMMAND_LONG (76): the operator's kill switch is MAV_CMD_COMPONENT_ARM_DISARM (400) with
// param1 = 0 and param2 = 21196 (force).
struct CommandLong {
  static constexpr uint32_t kId = 76;
  static constexpr const char* kName = "COMMAND_LONG";
  uint8_t target_system = 0;
  uint8_t target_component = 0;
  uint16_t command = 0;
  uint8_t confirmation = 0;
  float param1 = 0, param2 = 0, param3 = 0, param4 = 0, param5 = 0, param6 = 0, param7 = 0;
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_MAV_F(target_system, "uint8_t");
    ROOST_MAV_F(target_component, "uint8_t");
    ROOST_MAV_F(command, "uint16_t");
    ROOST_MAV_F(confirmation, "uint8_t");
    ROOST_MAV_F(param1, "float");
    ROOST_MAV_F(param2, "float");
    ROOST_MAV_F(param3, "float");
    ROOST_MAV_F(param4, "float");
    ROOST_MAV_F(param5, "float");
    ROOST_MAV_F(param6, "float");
    ROOST_MAV_F(param7, "float");
  }
};

// COMMAND_ACK (77).
struct CommandAck {
  static constexpr uint32_t kId = 77;
  static constexpr const char* kName = "COMMAND_ACK";
  uint16_t command = 0;
  uint8_t result = 0;  // MAV_RESULT (0: accepted)
  uint8_t progress = 0;
  int32_t result_param2 = 0;
  uint8_t target_system = 0;
  uint8_t target_component = 0;
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_MAV_F(command, "uint16_t");
    ROOST_MAV_F(result, "uint8_t");
    ROOST_MAV_X(progress, "uint8_t");
    ROOST_MAV_X(result_param2, "int32_t");
    ROOST_MAV_X(target_system, "uint8_t");
    ROOST_MAV_X(target_component, "uint8_t");
  }
};

// SET_ATTITUDE_TARGET (82): companion → flight controller, attitude and collective thrust.
struct SetAttitudeTarget {
  static constexpr uint32_t kId = 82;
  static constexpr const char* kName = "SET_ATTITUDE_TARGET";
  uint32_t time_boot_ms = 0;
  uint8_t target_system = 0;
  uint8_t target_component = 0;
  uint8_t type_mask = 0;               // ATTITUDE_TARGET_TYPEMASK: bits of fields to ignore
  std::array<float, 4> q{1, 0, 0, 0};  // w, x, y, z; body FRD to local NED
  float body_roll_rate = 0;            // rad/s
  float body_pitch_rate = 0;
  float body_yaw_rate = 0;
  float thrust = 0;  // normalised [0, 1]
  std::array<float, 3> thrust_body{0, 0, 0};
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_MAV_F(time_boot_ms, "uint32_t");
    ROOST_MAV_F(target_system, "uint8_t");
    ROOST_MAV_F(target_component, "uint8_t");
    ROOST_MAV_F(type_mask, "uint8_t");
    ROOST_MAV_F(q, "float");
    ROOST_MAV_F(body_roll_rate, "float");
    ROOST_MAV_F(body_pitch_rate, "float");
    ROOST_MAV_F(body_yaw_rate, "float");
    ROOST_MAV_F(thrust, "float");
    ROOST_MAV_X(thrust_body, "float");
  }
};

// ATTITUDE_TARGET (83): flight controller → companion, what it is tracking.
struct AttitudeTarget {
  static constexpr uint32_t kId = 83;
  static constexpr const char* kName = "ATTITUDE_TARGET";
  uint32_t time_boot_ms = 0;
  uint8_t type_mask = 0;
  std::array<float, 4> q{1, 0, 0, 0};
  float body_roll_rate = 0;
  float body_pitch_rate = 0;
  float body_yaw_rate = 0;
  float thrust = 0;
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_MAV_F(time_boot_ms, "uint32_t");
    ROOST_MAV_F(type_mask, "uint8_t");
    ROOST_MAV_F(q, "float");
    ROOST_MAV_F(body_roll_rate, "float");
    ROOST_MAV_F(body_pitch_rate, "float");
    ROOST_MAV_F(body_yaw_rate, "float");
    ROOST_MAV_F(thrust, "float");
  }
};

// SET_POSITION_TARGET_LOCAL_NED (84).
struct SetPositionTargetLocalNed {
  static constexpr uint32_t kId = 84;
  static constexpr const char* kName = "SET_POSITION_TARGET_LOCAL_NED";
  uint32_t time_boot_ms = 0;
  uint8_t target_system = 0;
  uint8_t target_component = 0;
  uint8_t coordinate_frame = 1;     // MAV_FRAME_LOCAL_NED
  uint16_t type_mask = 0;           // POSITION_TARGET_TYPEMASK
  float x = 0, y = 0, z = 0;        // m, NED
  float vx = 0, vy = 0, vz = 0;     // m/s
  float afx = 0, afy = 0, afz = 0;  // m/s²
  float yaw = 0;                    // rad
  float yaw_rate = 0;               // rad/s
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_MAV_F(time_boot_ms, "uint32_t");
    ROOST_MAV_F(target_system, "uint8_t");
    ROOST_MAV_F(target_component, "uint8_t");
    ROOST_MAV_F(coordinate_frame, "uint8_t");
    ROOST_MAV_F(type_mask, "uint16_t");
    ROOST_MAV_F(x, "float");
    ROOST_MAV_F(y, "float");
    ROOST_MAV_F(z, "float");
    ROOST_MAV_F(vx, "float");
    ROOST_MAV_F(vy, "float");
    ROOST_MAV_F(vz, "float");
    ROOST_MAV_F(afx, "float");
    ROOST_MAV_F(afy, "float");
    ROOST_MAV_F(afz, "float");
    ROOST_MAV_F(yaw, "float");
    ROOST_MAV_F(yaw_rate, "float");
  }
};

// HIL_ACTUATOR_CONTROLS (93): the vehicle's actuator outputs to a HIL simulator.
struct HilActuatorControls {
  static constexpr uint32_t kId = 93;
  static constexpr const char* kName = "HIL_ACTUATOR_CONTROLS";
  uint64_t time_usec = 0;
  std::array<float, 16> controls{};  // normalised; motors 0..1
  uint8_t mode = 0;                  // MAV_MODE_FLAG
  uint64_t flags = 0;                // HIL_ACTUATOR_CONTROLS_FLAGS (1: lockstep)
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_MAV_F(time_usec, "uint64_t");
    ROOST_MAV_F(controls, "float");
    ROOST_MAV_F(mode, "uint8_t");
    ROOST_MAV_F(flags, "uint64_t");
  }
};

// HIL_SENSOR (107): IMU, magnetometer and pressure from a HIL simulator.
struct HilSensor {
  static constexpr uint32_t kId = 107;
  static constexpr const char* kName = "HIL_SENSOR";
  uint64_t time_usec = 0;
  float xacc = 0, yacc = 0, zacc = 0;     // m/s², body FRD
  float xgyro = 0, ygyro = 0, zgyro = 0;  // rad/s
  float xmag = 0, ymag = 0, zmag = 0;     // gauss
  float abs_pressure = 0;                 // hPa
  float diff_pressure = 0;                // hPa
  float pressure_alt = 0;
  float temperature = 0;        // °C
  uint32_t fields_updated = 0;  // HIL_SENSOR_UPDATED_FLAGS
  uint8_t id = 0;
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_MAV_F(time_usec, "uint64_t");
    ROOST_MAV_F(xacc, "float");
    ROOST_MAV_F(yacc, "float");
    ROOST_MAV_F(zacc, "float");
    ROOST_MAV_F(xgyro, "float");
    ROOST_MAV_F(ygyro, "float");
    ROOST_MAV_F(zgyro, "float");
    ROOST_MAV_F(xmag, "float");
    ROOST_MAV_F(ymag, "float");
    ROOST_MAV_F(zmag, "float");
    ROOST_MAV_F(abs_pressure, "float");
    ROOST_MAV_F(diff_pressure, "float");
    ROOST_MAV_F(pressure_alt, "float");
    ROOST_MAV_F(temperature, "float");
    ROOST_MAV_F(fields_updated, "uint32_t");
    ROOST_MAV_X(id, "uint8_t");
  }
};

// HIL_GPS (113).
struct HilGps {
  static constexpr uint32_t kId = 113;
  static constexpr const char* kName = "HIL_GPS";
  uint64_t time_usec = 0;
  uint8_t fix_type = 0;  // 3: 3D fix
  int32_t lat = 0;       // degE7
  int32_t lon = 0;       // degE7
  int32_t alt = 0;       // mm, MSL
  uint16_t eph = 65535;  // HDOP × 100
  uint16_t epv = 65535;
  uint16_t vel = 65535;            // cm/s
  int16_t vn = 0, ve = 0, vd = 0;  // cm/s
  uint16_t cog = 65535;            // cdeg
  uint8_t satellites_visible = 255;
  uint8_t id = 0;
  uint16_t yaw = 0;  // cdeg; 0 = unknown
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_MAV_F(time_usec, "uint64_t");
    ROOST_MAV_F(fix_type, "uint8_t");
    ROOST_MAV_F(lat, "int32_t");
    ROOST_MAV_F(lon, "int32_t");
    ROOST_MAV_F(alt, "int32_t");
    ROOST_MAV_F(eph, "uint16_t");
    ROOST_MAV_F(epv, "uint16_t");
    ROOST_MAV_F(vel, "uint16_t");
    ROOST_MAV_F(vn, "int16_t");
    ROOST_MAV_F(ve, "int16_t");
    ROOST_MAV_F(vd, "int16_t");
    ROOST_MAV_F(cog, "uint16_t");
    ROOST_MAV_F(satellites_visible, "uint8_t");
    ROOST_MAV_X(id, "uint8_t");
    ROOST_MAV_X(yaw, "uint16_t");
  }
};

// HIL_STATE_QUATERNION (115): the simulator's truth. Goes to the world's truth log only.
struct HilStateQuaternion {
  static constexpr uint32_t kId = 115;
  static constexpr const char* kName = "HIL_STATE_QUATERNION";
  uint64_t time_usec = 0;
  std::array<float, 4> attitude_quaternion{1, 0, 0, 0};  // w, x, y, z
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;     // rad/s
  int32_t lat = 0, lon = 0, alt = 0;                     // degE7, degE7, mm
  int16_t vx = 0, vy = 0, vz = 0;                        // cm/s
  uint16_t ind_airspeed = 0, true_airspeed = 0;          // cm/s
  int16_t xacc = 0, yacc = 0, zacc = 0;                  // mG
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_MAV_F(time_usec, "uint64_t");
    ROOST_MAV_F(attitude_quaternion, "float");
    ROOST_MAV_F(rollspeed, "float");
    ROOST_MAV_F(pitchspeed, "float");
    ROOST_MAV_F(yawspeed, "float");
    ROOST_MAV_F(lat, "int32_t");
    ROOST_MAV_F(lon, "int32_t");
    ROOST_MAV_F(alt, "int32_t");
    ROOST_MAV_F(vx, "int16_t");
    ROOST_MAV_F(vy, "int16_t");
    ROOST_MAV_F(vz, "int16_t");
    ROOST_MAV_F(ind_airspeed, "uint16_t");
    ROOST_MAV_F(true_airspeed, "uint16_t");
    ROOST_MAV_F(xacc, "int16_t");
    ROOST_MAV_F(yacc, "int16_t");
    ROOST_MAV_F(zacc, "int16_t");
  }
};

#undef ROOST_MAV_F
#undef ROOST_MAV_X

}  // namespace roost::mavlink
