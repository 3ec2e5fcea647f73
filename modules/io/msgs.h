// Messages that cross the stack's input boundary from the vehicle's hardware (or the simulator
// standing in for it), and the actuator values that leave it. Each is defined once here and as
// the hardware delivers it: integer counts plus scale, so logs stay small and the simulator has
// to quantise honestly. Schemas: logs/proto/roost/io.proto (generated).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "runtime/reflect.h"

namespace roost::io {

struct ImuSample {
  int64_t t_ns = 0;
  std::array<int32_t, 3> accel_counts{};
  std::array<int32_t, 3> gyro_counts{};
  double accel_scale = 0.0;
  double gyro_scale = 0.0;
  int32_t temperature_cdeg = 0;
  static constexpr std::string_view kTypeName = "roost.io.ImuSample";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns", .doc = "sample time"});
    v(2, "accel_counts", s.accel_counts, {.unit = "count", .doc = "specific force, IMU frame x y z"});
    v(3, "gyro_counts", s.gyro_counts, {.unit = "count", .doc = "angular rate, IMU frame x y z"});
    v(4, "accel_scale", s.accel_scale, {.unit = "m/s^2/count"});
    v(5, "gyro_scale", s.gyro_scale, {.unit = "rad/s/count"});
    v(6, "temperature_cdeg", s.temperature_cdeg, {.unit = "0.01 degC"});
  }
};

struct GpsFix {
  int64_t t_ns = 0;            // when the message arrived (latency included)
  int64_t fix_t_ns = 0;        // when the position was valid
  int32_t lat_e7 = 0;
  int32_t lon_e7 = 0;
  int32_t alt_mm = 0;
  std::array<int32_t, 3> vel_ned_mm_s{};
  uint32_t h_acc_mm = 0;
  uint32_t v_acc_mm = 0;
  uint32_t s_acc_mm_s = 0;
  uint32_t fix_type = 0;
  uint32_t satellites = 0;
  static constexpr std::string_view kTypeName = "roost.io.GpsFix";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns", .doc = "arrival time"});
    v(2, "fix_t_ns", s.fix_t_ns, {.unit = "ns", .doc = "validity time of the solution"});
    v(3, "lat_e7", s.lat_e7, {.unit = "1e-7 deg", .doc = "WGS84 latitude"});
    v(4, "lon_e7", s.lon_e7, {.unit = "1e-7 deg", .doc = "WGS84 longitude"});
    v(5, "alt_mm", s.alt_mm, {.unit = "mm", .doc = "height above the WGS84 ellipsoid"});
    v(6, "vel_ned_mm_s", s.vel_ned_mm_s, {.unit = "mm/s", .doc = "velocity north east down"});
    v(7, "h_acc_mm", s.h_acc_mm, {.unit = "mm", .doc = "reported horizontal accuracy"});
    v(8, "v_acc_mm", s.v_acc_mm, {.unit = "mm"});
    v(9, "s_acc_mm_s", s.s_acc_mm_s, {.unit = "mm/s"});
    v(10, "fix_type", s.fix_type, {.doc = "0 none, 2 2D, 3 3D"});
    v(11, "satellites", s.satellites, {.unit = "count"});
  }
};

struct BaroSample {
  int64_t t_ns = 0;
  int32_t pressure_counts = 0;
  double pressure_scale = 0.0;
  int32_t temperature_cdeg = 0;
  static constexpr std::string_view kTypeName = "roost.io.BaroSample";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "pressure_counts", s.pressure_counts, {.unit = "count", .doc = "static pressure"});
    v(3, "pressure_scale", s.pressure_scale, {.unit = "Pa/count"});
    v(4, "temperature_cdeg", s.temperature_cdeg, {.unit = "0.01 degC"});
  }
};

struct MagSample {
  int64_t t_ns = 0;
  std::array<int32_t, 3> field_counts{};
  double scale = 0.0;
  static constexpr std::string_view kTypeName = "roost.io.MagSample";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "field_counts", s.field_counts, {.unit = "count", .doc = "magnetic field, sensor frame"});
    v(3, "scale", s.scale, {.unit = "T/count"});
  }
};

// A downward camera frame, mono8, stored losslessly (the log's zstd chunks compress it). A
// sensor reading out a window (CameraWindow) delivers only that window: width × height pixels
// whose top-left is (x0, y0) on the full sensor.
struct CameraFrame {
  int64_t t_ns = 0;
  int64_t exposure_ns = 0;
  uint32_t width = 0;
  uint32_t height = 0;
  Blob pixels;
  uint32_t x0 = 0;
  uint32_t y0 = 0;
  static constexpr std::string_view kTypeName = "roost.io.CameraFrame";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns", .doc = "mid-exposure time"});
    v(2, "exposure_ns", s.exposure_ns, {.unit = "ns"});
    v(3, "width", s.width, {.unit = "px"});
    v(4, "height", s.height, {.unit = "px"});
    v(5, "pixels", s.pixels, {.doc = "mono8, row-major, width*height bytes"});
    v(6, "x0", s.x0, {.unit = "px", .doc = "readout window's left column on the sensor"});
    v(7, "y0", s.y0, {.unit = "px", .doc = "readout window's top row on the sensor"});
  }
};

// Leaves the stack through an output sink: the readout window (area of interest) the downward
// camera should deliver from its next frame on, as global-shutter sensors of this class (MT9V034)
// do through their window registers. width or height 0: the full frame. Reading out only where
// the pad is expected cuts readout, transfer and the log; vision asks for the full frame again
// whenever it is not tracking.
struct CameraWindow {
  int64_t t_ns = 0;
  uint32_t x0 = 0, y0 = 0, width = 0, height = 0;
  static constexpr std::string_view kTypeName = "roost.io.CameraWindow";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "x0", s.x0, {.unit = "px"});
    v(3, "y0", s.y0, {.unit = "px"});
    v(4, "width", s.width, {.unit = "px", .doc = "0: full frame"});
    v(5, "height", s.height, {.unit = "px", .doc = "0: full frame"});
  }
};

// Leaves the stack through an output sink: asks the downward camera to stream (approach and
// landing) or to stop, so logs carry frames only while they are used.
struct CameraControl {
  int64_t t_ns = 0;
  bool stream = false;
  static constexpr std::string_view kTypeName = "roost.io.CameraControl";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "stream", s.stream, {.doc = "true: deliver frames at the camera rate"});
  }
};

// Asks the payload (thermal) camera for one image, e.g. at a mission waypoint.
struct PayloadTrigger {
  int64_t t_ns = 0;
  uint32_t capture_id = 0;  // increments per request
  int32_t sortie = 0;       // metadata the store keeps with the image
  int32_t waypoint = -1;
  Eigen::Vector3d p_WB_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  static constexpr std::string_view kTypeName = "roost.io.PayloadTrigger";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "capture_id", s.capture_id, {.doc = "a new value requests a capture"});
    v(3, "sortie", s.sortie, {.doc = "1-based sortie of the campaign"});
    v(4, "waypoint", s.waypoint, {.doc = "mission waypoint index reached"});
    v(5, "p_WB_m", s.p_WB_m, {.unit = "m", .doc = "estimated position at the trigger, site ENU"});
    v(6, "q_WB", s.q_WB, {.doc = "estimated attitude at the trigger"});
  }
};

// One stored capture: the image with its metadata, as the onboard store keeps it and the link
// carries it to the base (record_id is the onboard store's id, unique per vehicle).
struct PayloadRecord {
  uint64_t record_id = 0;
  uint32_t vehicle_id = 0;
  int64_t t_ns = 0;
  uint32_t capture_id = 0;
  int32_t sortie = 0;
  int32_t waypoint = -1;
  Eigen::Vector3d p_WB_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  uint32_t width = 0;
  uint32_t height = 0;
  Blob pixels;
  static constexpr std::string_view kTypeName = "roost.io.PayloadRecord";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "record_id", s.record_id);
    v(2, "vehicle_id", s.vehicle_id);
    v(3, "t_ns", s.t_ns, {.unit = "ns", .doc = "capture time"});
    v(4, "capture_id", s.capture_id);
    v(5, "sortie", s.sortie);
    v(6, "waypoint", s.waypoint);
    v(7, "p_WB_m", s.p_WB_m, {.unit = "m"});
    v(8, "q_WB", s.q_WB);
    v(9, "width", s.width, {.unit = "px"});
    v(10, "height", s.height, {.unit = "px"});
    v(11, "pixels", s.pixels, {.unit = "0.01 K", .doc = "uint16 little-endian, row-major"});
  }
};

// A radiometric thermal image as a Lepton-class core delivers it.
struct ThermalImage {
  int64_t t_ns = 0;
  uint32_t capture_id = 0;
  uint32_t width = 0;
  uint32_t height = 0;
  Blob pixels;
  static constexpr std::string_view kTypeName = "roost.io.ThermalImage";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "capture_id", s.capture_id);
    v(3, "width", s.width, {.unit = "px"});
    v(4, "height", s.height, {.unit = "px"});
    v(5, "pixels", s.pixels, {.unit = "0.01 K", .doc = "uint16 little-endian, row-major"});
  }
};

struct ChargerStatus {
  int64_t t_ns = 0;
  int32_t state = 0;
  bool contact = false;
  int32_t voltage_mv = 0;
  int32_t current_ma = 0;
  static constexpr std::string_view kTypeName = "roost.io.ChargerStatus";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "state", s.state, {.doc = "0 idle, 1 contact without current, 2 CC, 3 CV, 4 done, 5 fault"});
    v(3, "contact", s.contact, {.doc = "pad sees the legs' contacts"});
    v(4, "voltage_mv", s.voltage_mv, {.unit = "mV"});
    v(5, "current_ma", s.current_ma, {.unit = "mA", .doc = "into the pack"});
  }
};

// The power module's voltage and current sense (INA-class), as the battery monitor reads it.
struct PowerSample {
  int64_t t_ns = 0;
  int32_t voltage_mv = 0;
  int32_t current_ma = 0;
  static constexpr std::string_view kTypeName = "roost.io.PowerSample";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "voltage_mv", s.voltage_mv, {.unit = "mV", .doc = "pack terminal voltage"});
    v(3, "current_ma", s.current_ma, {.unit = "mA", .doc = "out of the pack, + discharging"});
  }
};

struct MotorFeedback {
  int64_t t_ns = 0;
  std::array<int32_t, 4> rpm{};
  static constexpr std::string_view kTypeName = "roost.io.MotorFeedback";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "rpm", s.rpm, {.unit = "rev/min", .doc = "measured rotor speeds, motor order"});
  }
};

struct MotorCommand {
  int64_t t_ns = 0;
  std::array<uint16_t, 4> throttle{};
  static constexpr std::string_view kTypeName = "roost.io.MotorCommand";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "throttle", s.throttle, {.unit = "1/65535", .doc = "per motor, 0 stopped"});
  }
};

// The companion role (issue 21): what the stack sends a flight controller that closes the
// attitude loop itself (MAVLink SET_ATTITUDE_TARGET, and COMMAND_LONG ARM_DISARM when `armed`
// changes). Frames W site ENU, B body FLU; the link converts to NED/FRD.
struct AttitudeSetpoint {
  int64_t t_ns = 0;
  bool armed = false;
  bool force = false;  // disarm in flight too (the failure detector's cut, the kill switch)
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_ff_B_radps = Eigen::Vector3d::Zero();
  double thrust = 0.0;  // collective, normalised to the vehicle's maximum (0..1); 0 while armed: idle
  static constexpr std::string_view kTypeName = "roost.io.AttitudeSetpoint";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "armed", s.armed);
    v(3, "force", s.force, {.doc = "a forced disarm (MAV_CMD_COMPONENT_ARM_DISARM param2 21196)"});
    v(4, "q_WB", s.q_WB, {.doc = "desired attitude, body FLU to site ENU"});
    v(5, "omega_ff_B_radps", s.omega_ff_B_radps, {.unit = "rad/s", .doc = "body-rate feed-forward"});
    v(6, "thrust", s.thrust, {.unit = "1", .doc = "collective thrust / maximum thrust"});
  }
};

// The flight controller's report to its companion (MAVLink ATTITUDE_TARGET at 50 Hz: the target
// it flies and the thrust it applies; HEARTBEAT: armed, and its failsafe as the system status).
enum class FcFailsafe : int32_t { kNone = 0, kLanding = 1, kLanded = 2 };
struct FcStatus {
  int64_t t_ns = 0;
  bool armed = false;
  int32_t failsafe = 0;  // FcFailsafe: 1 setpoints lost, landing on its own estimate; 2 landed, disarmed
  double thrust = 0.0;   // normalised, as applied
  Eigen::Quaterniond q_target_WB = Eigen::Quaterniond::Identity();
  static constexpr std::string_view kTypeName = "roost.io.FcStatus";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "armed", s.armed);
    v(3, "failsafe", s.failsafe, {.doc = "0 none, 1 companion lost: landing, 2 landed and disarmed"});
    v(4, "thrust", s.thrust, {.unit = "1", .doc = "collective thrust applied / maximum"});
    v(5, "q_target_WB", s.q_target_WB);
  }
};

// Command.kind values.
enum class CommandKind : int32_t {
  kNone = 0, kForceTakeoff = 1, kForceLand = 2, kReturnToHome = 3, kEmergencyLand = 4, kEndMission = 5,
  kNewMission = 6, kKill = 7  // kKill: stop the motors now, in flight too (the operator's kill switch)
};

// A command from the operator or the base station, after the link layer checked it. A new
// counter is a new command; the autonomy engine refuses (and counts) unauthenticated ones.
struct Command {
  int64_t t_ns = 0;
  uint64_t counter = 0;
  int32_t kind = 0;
  bool authenticated = false;
  std::string payload;
  static constexpr std::string_view kTypeName = "roost.io.Command";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "counter", s.counter, {.doc = "sender's monotonic counter (replay protection)"});
    v(3, "kind", s.kind, {.doc = "1 ForceTakeoff, 2 ForceLand, 3 ReturnToHome, 4 EmergencyLand, 5 EndMission, 6 NewMission"});
    v(4, "authenticated", s.authenticated);
    v(5, "payload", s.payload, {.doc = "mission YAML for NewMission"});
  }
};

// The home position as read from the onboard database at start.
struct HomeRecord {
  int64_t t_ns = 0;
  bool valid = false;
  int32_t lat_e7 = 0;
  int32_t lon_e7 = 0;
  int32_t alt_mm = 0;
  float yaw_rad = 0.0f;
  static constexpr std::string_view kTypeName = "roost.io.HomeRecord";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "valid", s.valid);
    v(3, "lat_e7", s.lat_e7, {.unit = "1e-7 deg"});
    v(4, "lon_e7", s.lon_e7, {.unit = "1e-7 deg"});
    v(5, "alt_mm", s.alt_mm, {.unit = "mm"});
    v(6, "yaw_rad", s.yaw_rad, {.unit = "rad", .doc = "pad heading, ENU"});
  }
};

// A driver's own health (database, socket): what failed, counted, so the vehicle flies on and
// the failure is visible. Written on every change.
struct DriverStatus {
  int64_t t_ns = 0;
  int64_t operations = 0;   // writes and reads attempted
  int64_t errors = 0;       // of which failed
  int64_t lost = 0;         // records that could not be stored (data lost)
  std::string last_error;   // the newest failure, naming the file
  static constexpr std::string_view kTypeName = "roost.io.DriverStatus";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "operations", s.operations);
    v(3, "errors", s.errors);
    v(4, "lost", s.lost, {.doc = "records that could not be stored"});
    v(5, "last_error", s.last_error);
  }
};

}  // namespace roost::io
