// The HIL link (issue 21): the stack and the simulated world in two processes, joined by three
// byte streams (runtime/stream_endpoint.h).
//
//   MAVLink (URL)       world → stack  HIL_SENSOR (imu, mag, baro), HIL_GPS (gps), HEARTBEAT
//                       stack → world  HIL_ACTUATOR_CONTROLS (motors), HEARTBEAT
//                       companion role (a stack output `attitude_setpoint`, a world output `fc`):
//                       stack → world  SET_ATTITUDE_TARGET, COMMAND_LONG ARM_DISARM (on change
//                                      and each second); world → stack  ATTITUDE_TARGET (fc),
//                                      HEARTBEAT with the controller's arming and failsafe
//   side stream (+1)    every other boundary value both ways, as Roost records it in its logs
//                       (the protobuf wire encoding of the reflected type): power, charger,
//                       rotors, status, payload_trigger; and for the vehicle's drivers in the
//                       stack's process, payload (thermal images) and scenario_command
//   camera stream (+2)  camera frames (world → stack), camera_control and camera_window back:
//                       752×480 mono8 frames are 360 kB, far past MAVLink's 255-byte payload.
//                       Raw frames over a local TCP socket: no shared-memory segment to clean up
//                       after a crash, and the same code carries a link between two machines.
//
// Side and camera records: u32 body length, u16 stream, i64 sender tick, then the value.
// The stack opens with a hello naming its inputs and outputs with their types; the world
// answers "ok" once each one binds to a world output or input of that name and type (the same
// rules as in one process, and never a roost.sim.* type), or with the error, which both print.
//
// The class is one end of the link, either side: an InputSource that drains what arrived into
// its graph's input boundary at each tick (where the stack's recorder logs it, so `roost replay`
// needs no socket), an OutputSink that sends what the graph emitted, and a TickObserver that
// sends the tick's HIL_SENSOR once the world's imu, mag and baro of that tick are all in.
//
// Time: a world sample's time (HIL time_usec, a side value's t_ns) is the world's clock. The
// stack maps it onto its own with one offset, fixed at the first HIL_SENSOR to the whole
// milliseconds between that sample's time and the tick it arrived at, so samples keep their
// spacing and never lie in the stack's future. GPS t_ns (arrival) is the tick it arrived at.
//
// Received values are queued per input (fixed depth) and delivered one per input per tick in
// the order they came, except the IMU's: when several HIL_SENSORs wait at one tick (a late
// wake-up of either process), they are merged into one sample, as an IMU's FIFO is read: the
// mean rate and specific force, stamped with the newest time, which the filter integrates over
// the whole interval since the previous sample. One per tick instead would keep a standing
// backlog after every burst, each one adding a millisecond of latency for the rest of the run.
// Nothing is dropped silently:
// queue overflow, MAVLink sequence gaps and rejects, malformed or unknown side records and
// refused writes are counted in the report.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "modules/mavlink/core/codec.h"
#include "runtime/graph.h"
#include "runtime/stream_endpoint.h"
#include "runtime/system.h"

namespace roost::mavlink {

enum class HilSide { kStack, kWorld };

// The stack-side driver's scale factors (what a real driver's datasheet would give).
struct HilDriverScales {
  double accel_mps2_per_count = 1e-5;
  double gyro_radps_per_count = 1e-6;
  double mag_t_per_count = 1e-10;
  double pressure_pa_per_count = 0.01;
};

struct HilLinkStats {
  ParserStats mavlink;
  uint64_t hil_sensor = 0, hil_gps = 0, hil_actuator = 0, heartbeats = 0, other_mavlink = 0;
  // Companion role: setpoints and arming commands (world side), the controller's reports (stack).
  uint64_t set_attitude_target = 0, attitude_target = 0, arm_commands = 0;
  uint64_t nonfinite = 0;           // a setpoint or report with a NaN or infinite field, dropped
  uint64_t side_records = 0, camera_records = 0;
  uint64_t malformed_records = 0;   // bad length or a value that does not decode
  uint64_t unknown_streams = 0;     // a record for a stream the hello did not name
  uint64_t queue_overflow = 0;      // a full queue: IMU samples folded, or another input's oldest dropped
  uint64_t late_samples = 0;        // stack: HIL_SENSOR delivered > 2 ms after its (mapped) time
  uint64_t imu_merged = 0;          // stack: IMU samples merged into the tick's one (see above)
  uint64_t motors_superseded = 0;   // world: commands (or setpoints) replaced by a newer one in the same tick
  uint64_t gcs_frames = 0, gcs_kills = 0, gcs_kills_unauthenticated = 0, gcs_unsupported = 0;
  uint64_t tx_refused = 0;          // writes the transmit ring refused
  uint64_t tx_after_close = 0;      // writes after the peer closed (not sent)
  int32_t max_queue_depth = 0;
  int64_t time_offset_ns = 0;       // stack: world time + offset = stack time
  bool time_offset_set = false;
};

class HilLink final : public InputSource, public OutputSink, public TickObserver {
 public:
  struct Endpoints {
    std::unique_ptr<StreamEndpoint> mavlink, side, camera;
  };
  // Opens the three streams: the world listens (`roost world serve`), the stack connects.
  // `url` is the MAVLink stream's; the side and camera streams use the next two ports.
  static Endpoints Open(const std::string& url, HilSide side, double timeout_s);

  // Binds to `graph` (the stack's or the world's). Stack side, `drivers`: the vehicle's driver
  // graph in this process (runtime/system.h). The stack inputs its outputs feed are not asked
  // of the world; its inputs that no stack output feeds are (the payload camera's images, the
  // scenario's commands) and are written into it, not into the stack's boundary. Put a
  // DriverSource in front of the link.
  HilLink(Graph* graph, HilSide side, Endpoints eps, const HilDriverScales& scales = {},
          DriverBinding* drivers = nullptr);
  // Signs every MAVLink frame sent with `key` and drops every frame received unsigned or
  // signed otherwise, replayed or far off in time (counted). `start_timestamp`: the signing
  // timestamp (10 µs units since 2015, SigningTimestamp) at tick 0, from the caller's clock;
  // the link's own advance by 100 per tick, so both ends of a pair agree within their start
  // skew. The side and camera streams are not signed: they are the simulator's wiring, the
  // part of HIL a real vehicle does not have.
  void EnableSigning(const SigningKey& key, uint64_t start_timestamp);
  // Stack side: a ground station's MAVLink link (udp://HOST:PORT, sent to; its replies come back
  // on the same socket). The stack sends HEARTBEAT at 1 Hz (armed flag from the motors) and
  // takes COMMAND_LONG MAV_CMD_COMPONENT_ARM_DISARM with param1 0, param2 21196 (forced disarm)
  // as the operator's kill switch: an io::Command kKill into the `command` input, authenticated
  // only when the frame was signed with the link's key (EnableSigning), answered by
  // COMMAND_ACK (accepted, or denied when unauthenticated: the failure detector refuses it and
  // counts it too). Other commands are answered unsupported.
  void AttachGcs(std::unique_ptr<StreamEndpoint> gcs);
  // Runs the hello over the side stream (blocking), last before the first tick: the world's
  // clock starts when it answers, the stack's when it reads the answer. Throws ConfigError
  // with the binding error.
  void Start(double timeout_s = 30.0);
  ~HilLink() override;

  void Produce(int64_t tick, InputBoundary& boundary) override;
  void OnOutput(int64_t tick, int sink, const Channel& value) override;
  void OnTickEnd(int64_t tick, const Graph& graph) override;

  // The peer closed a stream (or a socket failed).
  bool peer_closed() const;
  // Waits for what was sent to leave (shutdown).
  void Flush();
  HilLinkStats stats() const { return stats_; }
  // Several lines: packets each way, what was dropped and why, the socket counters.
  std::string Report() const;

  // World side, for latency: called with the HIL_SENSOR time sent, and with the time a received
  // HIL_ACTUATOR_CONTROLS echoes (the newest HIL_SENSOR the stack had when it computed them).
  // Observation only (the tool stamps them with the wall clock).
  void set_on_sensor_sent(void (*fn)(void*, uint64_t), void* ctx) { sensor_sent_ = {fn, ctx}; }
  void set_on_actuator_echo(void (*fn)(void*, uint64_t), void* ctx) { actuator_echo_ = {fn, ctx}; }

 private:
  enum class Route : uint8_t { kNone, kMavlink, kSide, kCamera };
  // A bounded FIFO of received values for one input of this graph.
  struct Queue {
    std::vector<std::unique_ptr<Channel>> slots;
    size_t head = 0, size = 0;
    Channel* PushSlot();           // nullptr when full
    const Channel* Front() const;
    void Pop();
    void DropBack();               // the newest slot, taken by PushSlot, given back
  };
  struct Hook {
    void (*fn)(void*, uint64_t) = nullptr;
    void* ctx = nullptr;
    void operator()(uint64_t v) const {
      if (fn) fn(ctx, v);
    }
  };
  struct RecordStream {
    StreamEndpoint* ep = nullptr;
    std::vector<uint8_t> buf;  // reassembly
    size_t have = 0;
  };

  void HandshakeStack(double timeout_s);
  void HandshakeWorld(double timeout_s);
  void DrainMavlink(int64_t tick);
  void DrainRecords(RecordStream* rs, uint64_t* counter);
  void OnFrame(const Frame& f, int64_t tick);
  void SendRecord(StreamEndpoint* ep, int stream, int64_t tick, const Channel& value);
  void SendMavlink(const uint8_t* frame, size_t n);
  void SendHeartbeat();
  void DrainGcs(int64_t tick);
  void OnGcsFrame(const Frame& f, int64_t tick);
  Channel* Slot(int input);
  void MergeImuBacklog(Queue* q);
  void Refused(const StreamEndpoint& ep);
  void ShiftTime(int input, Channel* value) const;

  Graph* graph_;
  DriverBinding* drivers_ = nullptr;
  // Inputs [0, graph inputs) are the graph's; the rest are the drivers' world-fed ones.
  int n_graph_inputs_ = 0;
  const std::string& InputName(size_t i) const;
  const MessageType& InputType(size_t i) const;
  HilSide side_;
  Endpoints eps_;
  HilDriverScales scales_;
  Parser parser_;
  SigningKey key_;
  bool signing_ = false;
  uint64_t sign_start_ = 0, last_tx_timestamp_ = 0;
  uint64_t SignTimestamp(int64_t tick);
  HilLinkStats stats_;
  uint8_t tx_seq_ = 0;
  uint8_t sysid_, compid_;

  // This graph's inputs: how each arrives, its queue, and its id on the wire (the stack's
  // index of the stream; -1 for MAVLink-carried ones).
  std::vector<Route> in_route_;
  std::vector<Queue> queues_;
  std::vector<int> wire_to_input_;   // received stream id → this graph's input (-1: none)
  // This graph's outputs: how each leaves and its id on the wire.
  std::vector<Route> out_route_;
  std::vector<int> out_wire_id_;
  std::vector<void (*)(void*, int64_t)> shift_;  // per input: adds to its t_ns, or null

  // Named inputs/outputs used by the MAVLink mapping (-1 when the graph lacks them).
  int in_imu_ = -1, in_mag_ = -1, in_baro_ = -1, in_gps_ = -1, in_motors_ = -1;
  int out_imu_ = -1, out_mag_ = -1, out_baro_ = -1, out_gps_ = -1, out_motors_ = -1;
  // Companion role: the stack's attitude_setpoint output and fc input, the world's
  // attitude_setpoint input and fc output (io::AttitudeSetpoint, io::FcStatus).
  int in_setpoint_ = -1, out_setpoint_ = -1, in_fc_ = -1, out_fc_ = -1;
  bool IsMavlinkInput(int i) const;
  bool IsMavlinkOutput(int o) const;
  void SendArm(bool armed, bool force);
  void PushSetpoint(int64_t t_ns);  // the last setpoint received, with the arming last received
  void PushFcStatus(int64_t tick);
  // Stack: the arming last commanded and when; world: the arming and setpoint last received.
  bool arm_sent_ = false, force_sent_ = false;
  int64_t arm_sent_tick_ = -1000000;
  bool setpoint_armed_ = false, setpoint_force_ = false;
  int64_t setpoint_t_ns_ = 0;
  SetAttitudeTarget last_setpoint_{};
  // Stack: the controller's last HEARTBEAT and ATTITUDE_TARGET; world: its last FcStatus.
  bool fc_armed_ = false;
  int32_t fc_failsafe_ = 0;
  AttitudeTarget last_attitude_target_{};
  bool sensor_pending_ = false;
  uint64_t last_sensor_time_us_ = 0;  // stack: newest HIL_SENSOR delivered
  int64_t last_imu_t_ns_ = -1;         // stack: its time
  int64_t last_heartbeat_tick_ = -1000000;
  int64_t tick_ = 0;

  RecordStream side_rx_, camera_rx_;
  std::unique_ptr<StreamEndpoint> gcs_;
  Parser gcs_parser_;
  uint8_t gcs_seq_ = 0;
  uint64_t gcs_counter_ = 0;
  bool armed_ = false;
  int in_command_ = -1;
  std::vector<uint8_t> tx_buf_;
  Hook sensor_sent_, actuator_echo_;
};

}  // namespace roost::mavlink
