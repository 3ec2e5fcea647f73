#include "modules/mavlink/hil_link.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "modules/io/msgs.h"
#include "modules/mavlink/core/hil.h"
#include "runtime/config_error.h"

namespace roost::mavlink {
namespace {

constexpr uint16_t kHelloStream = 0xFFFF;
constexpr size_t kRecordHeader = 4 + 2 + 8;
constexpr size_t kMaxRecord = size_t{4} << 20;  // a frame of the largest sensor, and room
constexpr uint8_t kStackSysid = 1, kWorldSysid = 10;
constexpr uint8_t kCompAutopilot = 1, kCompSimulator = 1;
constexpr int64_t kTickNs = 1'000'000;
constexpr double kGpsSpeedAccuracyMps = 0.1;  // a u-blox class figure (facts.md); HIL_GPS has none

template <class T>
void ShiftT(void* v, int64_t d) {
  static_cast<T*>(v)->t_ns += d;
}

// Types whose t_ns is a sample time on the world's clock (mapped onto the stack's).
void (*ShiftFor(std::string_view type))(void*, int64_t) {
  if (type == io::ImuSample::kTypeName) return &ShiftT<io::ImuSample>;
  if (type == io::MagSample::kTypeName) return &ShiftT<io::MagSample>;
  if (type == io::BaroSample::kTypeName) return &ShiftT<io::BaroSample>;
  if (type == io::CameraFrame::kTypeName) return &ShiftT<io::CameraFrame>;
  if (type == io::ChargerStatus::kTypeName) return &ShiftT<io::ChargerStatus>;
  if (type == io::PowerSample::kTypeName) return &ShiftT<io::PowerSample>;
  if (type == io::MotorFeedback::kTypeName) return &ShiftT<io::MotorFeedback>;
  if (type == io::Command::kTypeName) return &ShiftT<io::Command>;
  if (type == io::ThermalImage::kTypeName) return &ShiftT<io::ThermalImage>;
  return nullptr;
}

bool IsCameraStream(const std::string& name) {
  return name == "camera" || name == "camera_control" || name == "camera_window";
}

int32_t Counts(double v, double scale) {
  const double c = std::nearbyint(v / scale);
  return static_cast<int32_t>(std::clamp(c, -2147483648.0, 2147483647.0));
}

void PutU32(uint8_t* p, uint32_t v) { std::memcpy(p, &v, 4); }
uint32_t GetU32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

// Blocking read of one whole record off a stream (the hello, before the first tick); what
// follows it stays in the stream for the tick loop.
std::string ReadHelloRecord(StreamEndpoint* ep, double timeout_s) {
  uint8_t hdr[kRecordHeader];
  if (!ep->WaitReadable(kRecordHeader, timeout_s)) {
    throw ConfigError(ep->url().text + (ep->stats().closed ? ": the peer closed during the hello"
                                                           : ": no hello within " + std::to_string(timeout_s) + " s"));
  }
  ep->Read(hdr, kRecordHeader);
  const uint32_t len = GetU32(hdr);
  uint16_t stream;
  std::memcpy(&stream, hdr + 4, 2);
  if (stream != kHelloStream || len > (1u << 20) || len < 10) {
    throw ConfigError(ep->url().text + ": the peer's first record is not a Roost HIL hello");
  }
  std::string text(len - 10, '\0');
  if (!ep->WaitReadable(text.size(), timeout_s)) throw ConfigError(ep->url().text + ": the hello was cut short");
  ep->Read(reinterpret_cast<uint8_t*>(text.data()), text.size());
  return text;
}

void WriteHelloRecord(StreamEndpoint* ep, const std::string& text) {
  std::vector<uint8_t> rec(kRecordHeader + text.size());
  PutU32(rec.data(), static_cast<uint32_t>(text.size() + 10));
  const uint16_t s = kHelloStream;
  std::memcpy(rec.data() + 4, &s, 2);
  std::memset(rec.data() + 6, 0, 8);
  std::memcpy(rec.data() + kRecordHeader, text.data(), text.size());
  if (!ep->Write(rec.data(), rec.size())) throw ConfigError(ep->url().text + ": cannot send the hello");
}

}  // namespace

// ---- queues -------------------------------------------------------------------------------------

Channel* HilLink::Queue::PushSlot() {
  if (size == slots.size()) return nullptr;
  Channel* c = slots[(head + size) % slots.size()].get();
  ++size;
  return c;
}
const Channel* HilLink::Queue::Front() const { return size ? slots[head].get() : nullptr; }
void HilLink::Queue::DropBack() { --size; }
void HilLink::Queue::Pop() {
  head = (head + 1) % slots.size();
  --size;
}

// ---- opening ------------------------------------------------------------------------------------

HilLink::Endpoints HilLink::Open(const std::string& url, HilSide side, double timeout_s) {
  const StreamUrl mav = ParseStreamUrl(url);
  StreamUrl tcp = mav;
  tcp.udp = false;  // records need a stream, and a frame exceeds a datagram
  const StreamUrl side_url = WithPort(tcp, mav.port + 1), cam_url = WithPort(tcp, mav.port + 2);
  const StreamEndpoint::Role role =
      side == HilSide::kWorld ? StreamEndpoint::Role::kListen : StreamEndpoint::Role::kConnect;
  StreamEndpoint::Options o;
  o.open_timeout_s = timeout_s;
  Endpoints e;
  // The side stream first: a UDP MAVLink listener learns its peer from the first datagram.
  e.side = StreamEndpoint::Open(side_url, role, o);
  StreamEndpoint::Options co = o;
  co.rx_bytes = co.tx_bytes = size_t{8} << 20;  // a dozen full frames
  e.camera = StreamEndpoint::Open(cam_url, role, co);
  e.mavlink = StreamEndpoint::Open(mav, role, o);
  return e;
}

HilLink::HilLink(Graph* graph, HilSide side, Endpoints eps, const HilDriverScales& scales,
                 DriverBinding* drivers)
    : graph_(graph),
      drivers_(drivers),
      n_graph_inputs_(static_cast<int>(graph->input_names().size())),
      side_(side),
      eps_(std::move(eps)),
      scales_(scales),
      sysid_(side == HilSide::kStack ? kStackSysid : kWorldSysid),
      compid_(side == HilSide::kStack ? kCompAutopilot : kCompSimulator) {
  if (drivers_ && side_ != HilSide::kStack) {
    throw ConfigError("the vehicle's drivers belong to the stack's side of a HIL link");
  }
  const auto& outs = graph_->output_names();
  const size_t n_in =
      static_cast<size_t>(n_graph_inputs_) + (drivers_ ? drivers_->world_fed().size() : 0);
  in_route_.assign(n_in, Route::kNone);
  out_route_.assign(outs.size(), Route::kNone);
  out_wire_id_.assign(outs.size(), -1);
  shift_.assign(n_in, nullptr);
  queues_.resize(n_in);
  for (size_t i = 0; i < n_in; ++i) {
    const MessageType& t = InputType(i);
    const size_t depth = InputName(i) == "camera" ? 4 : 32;
    for (size_t k = 0; k < depth; ++k) queues_[i].slots.push_back(t.make_channel());
    if (side_ == HilSide::kStack) shift_[i] = ShiftFor(t.name);
  }
  auto in_index = [&](const char* n) { return graph_->InputIndex(n); };
  auto out_index = [&](const char* n) { return graph_->OutputIndex(n); };
  if (side_ == HilSide::kStack) {
    in_imu_ = in_index("imu");
    in_mag_ = in_index("mag");
    in_baro_ = in_index("baro");
    in_gps_ = in_index("gps");
    out_motors_ = out_index("motors");
    out_setpoint_ = out_index("attitude_setpoint");
    in_fc_ = in_index("fc");
  } else {
    out_imu_ = out_index("imu");
    out_mag_ = out_index("mag");
    out_baro_ = out_index("baro");
    out_gps_ = out_index("gps");
    in_motors_ = in_index("motors");
    in_setpoint_ = in_index("attitude_setpoint");
    out_fc_ = out_index("fc");
  }
  // The MAVLink mapping reads these by name: a stream of that name and another type is an error.
  auto check = [&](int idx, bool input, std::string_view want) {
    if (idx < 0) return;
    const std::string_view have = input ? graph_->input_channel_type(idx).name : graph_->output_channel(idx).type().name;
    if (have != want) {
      throw ConfigError(graph_->schedule().file + ": " + (input ? "input '" : "output '") +
                        (input ? graph_->input_names() : graph_->output_names())[static_cast<size_t>(idx)] + "' is " +
                        std::string(have) + "; the HIL link carries that name as " + std::string(want));
    }
  };
  check(in_imu_, true, io::ImuSample::kTypeName);
  check(in_mag_, true, io::MagSample::kTypeName);
  check(in_baro_, true, io::BaroSample::kTypeName);
  check(in_gps_, true, io::GpsFix::kTypeName);
  check(in_motors_, true, io::MotorCommand::kTypeName);
  check(in_setpoint_, true, io::AttitudeSetpoint::kTypeName);
  check(in_fc_, true, io::FcStatus::kTypeName);
  check(out_imu_, false, io::ImuSample::kTypeName);
  check(out_mag_, false, io::MagSample::kTypeName);
  check(out_baro_, false, io::BaroSample::kTypeName);
  check(out_gps_, false, io::GpsFix::kTypeName);
  check(out_motors_, false, io::MotorCommand::kTypeName);
  check(out_setpoint_, false, io::AttitudeSetpoint::kTypeName);
  check(out_fc_, false, io::FcStatus::kTypeName);
  side_rx_ = {eps_.side.get(), std::vector<uint8_t>(kMaxRecord + 65536), 0};
  camera_rx_ = {eps_.camera.get(), std::vector<uint8_t>(kMaxRecord + 65536), 0};
  tx_buf_.resize(kMaxRecord);
}

const std::string& HilLink::InputName(size_t i) const {
  const size_t n = static_cast<size_t>(n_graph_inputs_);
  if (i < n) return graph_->input_names()[i];
  return drivers_->drivers().input_names()[static_cast<size_t>(drivers_->world_fed()[i - n])];
}

const MessageType& HilLink::InputType(size_t i) const {
  const size_t n = static_cast<size_t>(n_graph_inputs_);
  if (i < n) return graph_->input_channel_type(static_cast<int>(i));
  return drivers_->drivers().input_channel_type(drivers_->world_fed()[i - n]);
}

void HilLink::EnableSigning(const SigningKey& key, uint64_t start_timestamp) {
  key_ = key;
  signing_ = true;
  sign_start_ = start_timestamp;
  Parser::Options po;
  po.key = &key_;
  po.require_signed = true;
  parser_ = Parser(po);
}

uint64_t HilLink::SignTimestamp(int64_t tick) {
  // Strictly increasing per stream, as the receiver's replay protection requires.
  uint64_t t = sign_start_ + static_cast<uint64_t>(std::max<int64_t>(tick, 0)) * 100;
  if (t <= last_tx_timestamp_) t = last_tx_timestamp_ + 1;
  last_tx_timestamp_ = t;
  return t;
}

void HilLink::AttachGcs(std::unique_ptr<StreamEndpoint> gcs) {
  if (side_ != HilSide::kStack) throw ConfigError("a ground station link belongs to the stack's side");
  in_command_ = graph_->InputIndex("command");
  if (in_command_ < 0) throw ConfigError(graph_->schedule().file + ": no 'command' input for the ground station's kill switch");
  gcs_ = std::move(gcs);
  Parser::Options po;
  if (signing_) po.key = &key_;  // verified when signed; unsigned frames pass, unauthenticated
  gcs_parser_ = Parser(po);
}

void HilLink::DrainGcs(int64_t tick) {
  uint8_t buf[2048];
  const uint64_t now = signing_ ? sign_start_ + static_cast<uint64_t>(std::max<int64_t>(tick + 1, 0)) * 100 : 0;
  for (;;) {
    const size_t n = gcs_->Read(buf, sizeof buf);
    if (n == 0) break;
    gcs_parser_.Feed(buf, n, now, [&](const Frame& f) { OnGcsFrame(f, tick); });
  }
}

void HilLink::OnGcsFrame(const Frame& f, int64_t tick) {
  ++stats_.gcs_frames;
  if (f.header.msgid != CommandLong::kId) return;  // heartbeats and the rest: seen, counted
  CommandLong m;
  f.Decode(&m);
  if (m.target_system != 0 && m.target_system != sysid_) return;  // another vehicle's
  CommandAck ack;
  ack.command = m.command;
  ack.target_system = f.header.sysid;
  ack.target_component = f.header.compid;
  constexpr uint16_t kArmDisarm = 400;
  const bool kill = m.command == kArmDisarm && m.param1 == 0.0f && m.param2 == 21196.0f;
  if (!kill) {
    ++stats_.gcs_unsupported;
    ack.result = 3;  // MAV_RESULT_UNSUPPORTED
  } else {
    const bool authenticated = signing_ && f.is_signed;
    ++stats_.gcs_kills;
    if (!authenticated) ++stats_.gcs_kills_unauthenticated;
    ack.result = authenticated ? 0 : 2;  // MAV_RESULT_ACCEPTED, _DENIED
    if (Channel* c = Slot(in_command_)) {
      auto& cmd = *static_cast<io::Command*>(c->mutable_data());
      cmd.t_ns = tick * kTickNs;
      cmd.counter = (uint64_t{1} << 40) + ++gcs_counter_;  // apart from the world's counters
      cmd.kind = static_cast<int32_t>(io::CommandKind::kKill);
      cmd.authenticated = authenticated;
      cmd.payload.clear();
    }
  }
  uint8_t frame[kMaxFrame];
  const size_t n = Pack(ack, gcs_seq_++, sysid_, compid_, frame, signing_ ? &key_ : nullptr,
                        signing_ ? SignTimestamp(tick) : 0);
  if (!gcs_->Write(frame, n)) Refused(*gcs_);
}

void HilLink::Start(double timeout_s) {
  if (side_ == HilSide::kStack) {
    HandshakeStack(timeout_s);
  } else {
    HandshakeWorld(timeout_s);
  }
}

HilLink::~HilLink() = default;

bool HilLink::IsMavlinkInput(int i) const {
  return i >= 0 && (i == in_imu_ || i == in_mag_ || i == in_baro_ || i == in_gps_ || i == in_motors_ ||
                    i == in_setpoint_ || i == in_fc_);
}

bool HilLink::IsMavlinkOutput(int o) const {
  return o >= 0 && (o == out_imu_ || o == out_mag_ || o == out_baro_ || o == out_gps_ || o == out_motors_ ||
                    o == out_setpoint_ || o == out_fc_);
}

void HilLink::HandshakeStack(double timeout_s) {
  const auto& outs = graph_->output_names();
  std::string hello = "roost-hil 1\n";
  wire_to_input_.clear();
  for (size_t i = 0; i < queues_.size(); ++i) {
    // What the vehicle's own drivers give the stack is not the world's to send.
    const bool local =
        static_cast<int>(i) < n_graph_inputs_ && drivers_ && drivers_->Feeds(static_cast<int>(i));
    if (local) continue;
    hello += "in " + InputName(i) + " " + std::string(InputType(i).name) + "\n";
    in_route_[i] = IsMavlinkInput(static_cast<int>(i)) ? Route::kMavlink
                   : IsCameraStream(InputName(i))      ? Route::kCamera
                                                       : Route::kSide;
    wire_to_input_.push_back(static_cast<int>(i));  // wire ids count the hello's "in" lines
  }
  for (size_t o = 0; o < outs.size(); ++o) {
    hello += "out " + outs[o] + " " + std::string(graph_->output_channel(static_cast<int>(o)).type().name) + "\n";
    out_route_[o] = IsMavlinkOutput(static_cast<int>(o)) ? Route::kMavlink
                    : IsCameraStream(outs[o])                ? Route::kCamera
                                                             : Route::kSide;
    out_wire_id_[o] = static_cast<int>(o);
  }
  WriteHelloRecord(eps_.side.get(), hello);
  const std::string reply = ReadHelloRecord(eps_.side.get(), timeout_s);
  if (reply != "ok") throw ConfigError(eps_.side->url().text + ": the world refused the link: " + reply);
}

void HilLink::HandshakeWorld(double timeout_s) {
  const std::string hello = ReadHelloRecord(eps_.side.get(), timeout_s);
  std::vector<std::string> lines;
  for (size_t a = 0; a < hello.size();) {
    size_t b = hello.find('\n', a);
    if (b == std::string::npos) b = hello.size();
    lines.push_back(hello.substr(a, b - a));
    a = b + 1;
  }
  std::string error;
  if (lines.empty() || lines[0] != "roost-hil 1") error = "not a roost-hil 1 hello";
  const std::string wfile = graph_->schedule().file;
  int n_in = 0, n_out = 0;
  std::vector<bool> world_input_bound(graph_->input_names().size(), false);
  for (size_t l = 1; l < lines.size() && error.empty(); ++l) {
    if (lines[l].empty()) continue;
    const size_t s1 = lines[l].find(' '), s2 = lines[l].rfind(' ');
    if (s1 == std::string::npos || s2 == s1) {
      error = "bad hello line '" + lines[l] + "'";
      break;
    }
    const std::string dir = lines[l].substr(0, s1), name = lines[l].substr(s1 + 1, s2 - s1 - 1),
                      type = lines[l].substr(s2 + 1);
    if (dir == "in") {
      // A stack input: the world output of that name feeds it.
      const int wire = n_in++;
      if (type.rfind("roost.sim.", 0) == 0) {
        error = "stack input '" + name + "' is " + type + ": the stack never sees the simulator's truth";
        break;
      }
      const int o = graph_->OutputIndex(name);
      if (o < 0) {
        error = "stack input '" + name + "': world schedule " + wfile + " has no output of that name";
        break;
      }
      const std::string have(graph_->output_channel(o).type().name);
      if (have != type) {
        error = "stack input '" + name + "' is " + type + " but world output '" + name + "' in " + wfile + " is " + have;
        break;
      }
      out_wire_id_[o] = wire;
      out_route_[o] = IsMavlinkOutput(o) ? Route::kMavlink : IsCameraStream(name) ? Route::kCamera : Route::kSide;
    } else if (dir == "out") {
      const int wire = n_out++;
      wire_to_input_.resize(static_cast<size_t>(n_out), -1);
      const int i = graph_->InputIndex(name);
      if (i < 0) continue;  // the world does not use it
      const std::string want(graph_->input_channel_type(i).name);
      if (want != type) {
        error = "world input '" + name + "' in " + wfile + " is " + want + " but stack output '" + name + "' is " + type;
        break;
      }
      wire_to_input_[wire] = i;
      world_input_bound[i] = true;
      in_route_[i] = IsMavlinkInput(i) ? Route::kMavlink : IsCameraStream(name) ? Route::kCamera : Route::kSide;
    } else {
      error = "bad hello line '" + lines[l] + "'";
    }
  }
  for (size_t i = 0; i < world_input_bound.size() && error.empty(); ++i) {
    if (!world_input_bound[i]) {
      error = "world input '" + graph_->input_names()[i] + "' in " + wfile + ": the stack has no output of that name";
    }
  }
  WriteHelloRecord(eps_.side.get(), error.empty() ? "ok" : error);
  if (!error.empty()) {
    eps_.side->Flush(1.0);
    throw ConfigError(eps_.side->url().text + ": refused the stack's hello: " + error);
  }
}

// ---- receiving ----------------------------------------------------------------------------------

Channel* HilLink::Slot(int input) {
  Queue& q = queues_[static_cast<size_t>(input)];
  if (q.size == q.slots.size()) {
    // Full: the tick thread stalled for as many ticks as the queue is deep (the machine, not the
    // link). The IMU's samples fold into one, as a FIFO read late would give them, so the
    // filter integrates over the gap; other streams give up their oldest value (counted).
    ++stats_.queue_overflow;
    if (side_ == HilSide::kStack && input == in_imu_) {
      MergeImuBacklog(&q);
    } else {
      q.Pop();
    }
  }
  Channel* c = q.PushSlot();
  stats_.max_queue_depth = std::max(stats_.max_queue_depth, static_cast<int32_t>(q.size));
  return c;
}

void HilLink::ShiftTime(int input, Channel* value) const {
  if (shift_[static_cast<size_t>(input)] && stats_.time_offset_set) {
    shift_[static_cast<size_t>(input)](value->mutable_data(), stats_.time_offset_ns);
  }
}

void HilLink::Produce(int64_t tick, InputBoundary& boundary) {
  tick_ = tick;
  DrainMavlink(tick);
  DrainRecords(&side_rx_, &stats_.side_records);
  DrainRecords(&camera_rx_, &stats_.camera_records);
  if (gcs_) DrainGcs(tick);
  for (size_t i = 0; i < queues_.size(); ++i) {
    Queue& q = queues_[i];
    if (q.Front() == nullptr) continue;
    if (side_ == HilSide::kWorld && (static_cast<int>(i) == in_motors_ || static_cast<int>(i) == in_setpoint_)) {
      // Actuator commands (and setpoints) supersede each other: the newest one drives the rotors.
      while (q.size > 1) {
        q.Pop();
        ++stats_.motors_superseded;
      }
    }
    if (side_ == HilSide::kStack && static_cast<int>(i) == in_imu_) {
      MergeImuBacklog(&q);
      const auto& s = *static_cast<const io::ImuSample*>(q.Front()->data());
      if (s.t_ns < tick * kTickNs - 2 * kTickNs) ++stats_.late_samples;
      last_sensor_time_us_ = static_cast<uint64_t>(s.t_ns - stats_.time_offset_ns) / 1000;
      last_imu_t_ns_ = s.t_ns;
    }
    if (static_cast<int>(i) < n_graph_inputs_) {
      boundary.Deliver(tick, static_cast<int>(i), q.Front()->data());
    } else {
      const int d = drivers_->world_fed()[i - static_cast<size_t>(n_graph_inputs_)];
      drivers_->drivers().WriteInput(d, q.Front()->data(), tick);
    }
    q.Pop();
  }
  if (tick - last_heartbeat_tick_ >= 1000) {
    last_heartbeat_tick_ = tick;
    SendHeartbeat();
  }
}

void HilLink::MergeImuBacklog(Queue* q) {
  if (q->size < 2) return;
  // Weighted by each sample's interval, so the merged one integrates to what they did.
  const auto* first = static_cast<const io::ImuSample*>(q->Front()->data());
  int64_t prev_t = last_imu_t_ns_ >= 0 ? last_imu_t_ns_ : first->t_ns - kTickNs;
  std::array<double, 3> a{}, w{};
  double span = 0;
  io::ImuSample merged = *first;
  while (q->size > 0) {
    const auto& s = *static_cast<const io::ImuSample*>(q->Front()->data());
    const double dt = static_cast<double>(std::max<int64_t>(s.t_ns - prev_t, 1));
    for (int k = 0; k < 3; ++k) {
      a[k] += s.accel_counts[k] * s.accel_scale * dt;
      w[k] += s.gyro_counts[k] * s.gyro_scale * dt;
    }
    span += dt;
    prev_t = s.t_ns;
    merged.t_ns = s.t_ns;
    merged.temperature_cdeg = s.temperature_cdeg;
    ++stats_.imu_merged;
    q->Pop();
  }
  --stats_.imu_merged;  // the one delivered is not counted as merged away
  for (int k = 0; k < 3; ++k) {
    merged.accel_counts[k] = Counts(a[k] / span, merged.accel_scale);
    merged.gyro_counts[k] = Counts(w[k] / span, merged.gyro_scale);
  }
  Channel* c = q->PushSlot();
  *static_cast<io::ImuSample*>(c->mutable_data()) = merged;
}

void HilLink::DrainMavlink(int64_t tick) {
  uint8_t buf[4096];
  for (;;) {
    const size_t n = eps_.mavlink->Read(buf, sizeof buf);
    if (n == 0) break;
    // The local signing clock, a tick ahead: a peer that started a little later is not "future".
    const uint64_t now = signing_ ? sign_start_ + static_cast<uint64_t>(std::max<int64_t>(tick + 1, 0)) * 100 : 0;
    parser_.Feed(buf, n, now, [&](const Frame& f) { OnFrame(f, tick); });
  }
  stats_.mavlink = parser_.stats();
}

void HilLink::OnFrame(const Frame& f, int64_t tick) {
  switch (f.header.msgid) {
    case Heartbeat::kId: {
      ++stats_.heartbeats;
      if (side_ == HilSide::kStack && in_fc_ >= 0) {
        // The controller's arming and failsafe (custom_mode), news the moment they change.
        Heartbeat h;
        f.Decode(&h);
        const bool armed = (h.base_mode & 128) != 0;
        const int32_t failsafe = static_cast<int32_t>(std::min<uint32_t>(h.custom_mode, 2));
        if (armed != fc_armed_ || failsafe != fc_failsafe_) {
          fc_armed_ = armed;
          fc_failsafe_ = failsafe;
          PushFcStatus(tick);
        }
      }
      return;
    }
    case SetAttitudeTarget::kId: {
      if (side_ != HilSide::kWorld || in_setpoint_ < 0) break;
      ++stats_.set_attitude_target;
      SetAttitudeTarget m;
      f.Decode(&m);
      bool finite = std::isfinite(m.thrust) && std::isfinite(m.body_roll_rate) && std::isfinite(m.body_pitch_rate) &&
                    std::isfinite(m.body_yaw_rate);
      for (float v : m.q) finite = finite && std::isfinite(v);
      if (!finite) {
        ++stats_.nonfinite;
        return;
      }
      actuator_echo_(uint64_t{m.time_boot_ms} * 1000);
      last_setpoint_ = m;
      setpoint_t_ns_ = tick * kTickNs;
      PushSetpoint(setpoint_t_ns_);
      return;
    }
    case CommandLong::kId: {
      if (side_ != HilSide::kWorld || in_setpoint_ < 0) break;
      CommandLong m;
      f.Decode(&m);
      constexpr uint16_t kArmDisarm = 400;
      CommandAck ack;
      ack.command = m.command;
      ack.target_system = f.header.sysid;
      ack.target_component = f.header.compid;
      if (m.command != kArmDisarm || (m.target_system != 0 && m.target_system != sysid_)) {
        ack.result = 3;  // MAV_RESULT_UNSUPPORTED
        ++stats_.other_mavlink;
      } else {
        ++stats_.arm_commands;
        const bool armed = m.param1 == 1.0f, force = m.param2 == 21196.0f;
        ack.result = 0;
        if (armed != setpoint_armed_ || force != setpoint_force_) {
          setpoint_armed_ = armed;
          setpoint_force_ = force;
          // The arming reaches the controller at once, with the setpoint it last had (its age
          // unchanged: an arming is not a setpoint).
          PushSetpoint(setpoint_t_ns_);
        }
      }
      uint8_t frame[kMaxFrame];
      SendMavlink(frame, Pack(ack, tx_seq_++, sysid_, compid_, frame, signing_ ? &key_ : nullptr,
                              signing_ ? SignTimestamp(tick) : 0));
      return;
    }
    case AttitudeTarget::kId: {
      if (side_ != HilSide::kStack || in_fc_ < 0) break;
      ++stats_.attitude_target;
      AttitudeTarget m;
      f.Decode(&m);
      bool finite = std::isfinite(m.thrust);
      for (float v : m.q) finite = finite && std::isfinite(v);
      if (!finite) {
        ++stats_.nonfinite;
        return;
      }
      last_attitude_target_ = m;
      PushFcStatus(tick);
      return;
    }
    case CommandAck::kId:
      if (side_ != HilSide::kStack) break;
      return;  // the controller's answer to an arming: its HEARTBEAT tells what it did
    case HilSensor::kId: {
      if (side_ != HilSide::kStack) break;
      ++stats_.hil_sensor;
      HilSensor m;
      f.Decode(&m);
      const SensorReading r = FromHilSensor(m);
      const int64_t t_world_ns = static_cast<int64_t>(r.time_us) * 1000;
      if (!stats_.time_offset_set) {
        // Whole milliseconds, rounded down: the first sample lands on its arrival tick.
        const int64_t d = tick * kTickNs - t_world_ns;
        stats_.time_offset_ns = (d >= 0 ? d / kTickNs : (d - kTickNs + 1) / kTickNs) * kTickNs;
        stats_.time_offset_set = true;
      }
      const int64_t t_ns = t_world_ns + stats_.time_offset_ns;
      const int32_t temp_cdeg = static_cast<int32_t>(std::nearbyint(r.temperature_c * 100.0));
      if (r.imu && in_imu_ >= 0) {
        if (Channel* c = Slot(in_imu_)) {
          auto& s = *static_cast<io::ImuSample*>(c->mutable_data());
          s.t_ns = t_ns;
          s.accel_scale = scales_.accel_mps2_per_count;
          s.gyro_scale = scales_.gyro_radps_per_count;
          for (int k = 0; k < 3; ++k) {
            s.accel_counts[k] = Counts(r.specific_force_FLU_mps2[k], s.accel_scale);
            s.gyro_counts[k] = Counts(r.omega_FLU_radps[k], s.gyro_scale);
          }
          s.temperature_cdeg = temp_cdeg;
        }
      }
      if (r.mag && in_mag_ >= 0) {
        if (Channel* c = Slot(in_mag_)) {
          auto& s = *static_cast<io::MagSample*>(c->mutable_data());
          s.t_ns = t_ns;
          s.scale = scales_.mag_t_per_count;
          for (int k = 0; k < 3; ++k) s.field_counts[k] = Counts(r.mag_FLU_ut[k] * 1e-6, s.scale);
        }
      }
      if (r.baro && in_baro_ >= 0) {
        if (Channel* c = Slot(in_baro_)) {
          auto& s = *static_cast<io::BaroSample*>(c->mutable_data());
          s.t_ns = t_ns;
          s.pressure_scale = scales_.pressure_pa_per_count;
          s.pressure_counts = Counts(r.pressure_pa, s.pressure_scale);
          s.temperature_cdeg = temp_cdeg;
        }
      }
      return;
    }
    case HilGps::kId: {
      if (side_ != HilSide::kStack || in_gps_ < 0) break;
      ++stats_.hil_gps;
      HilGps m;
      f.Decode(&m);
      if (Channel* c = Slot(in_gps_)) {
        auto& g = *static_cast<io::GpsFix*>(c->mutable_data());
        g.t_ns = tick * kTickNs;  // arrival, on the stack's clock
        g.fix_t_ns = static_cast<int64_t>(m.time_usec) * 1000 + stats_.time_offset_ns;
        g.lat_e7 = m.lat;
        g.lon_e7 = m.lon;
        g.alt_mm = m.alt;
        g.vel_ned_mm_s = {m.vn * 10, m.ve * 10, m.vd * 10};
        g.h_acc_mm = m.eph == 65535 ? 99'990u : m.eph * 10u;
        g.v_acc_mm = m.epv == 65535 ? 99'990u : m.epv * 10u;
        g.s_acc_mm_s = static_cast<uint32_t>(kGpsSpeedAccuracyMps * 1000.0);
        g.fix_type = m.fix_type >= 3 ? 3u : m.fix_type == 2 ? 2u : 0u;
        g.satellites = m.satellites_visible == 255 ? 0u : m.satellites_visible;
      }
      return;
    }
    case HilActuatorControls::kId: {
      if (side_ != HilSide::kWorld || in_motors_ < 0) break;
      ++stats_.hil_actuator;
      HilActuatorControls m;
      f.Decode(&m);
      actuator_echo_(m.time_usec);
      if (Channel* c = Slot(in_motors_)) {
        auto& cmd = *static_cast<io::MotorCommand*>(c->mutable_data());
        cmd.t_ns = tick * kTickNs;
        for (int k = 0; k < 4; ++k) {
          const double u = std::clamp(static_cast<double>(m.controls[static_cast<size_t>(k)]), 0.0, 1.0);
          cmd.throttle[static_cast<size_t>(k)] = static_cast<uint16_t>(std::nearbyint(u * 65535.0));
        }
      }
      return;
    }
    default:
      break;
  }
  ++stats_.other_mavlink;
}

void HilLink::PushSetpoint(int64_t t_ns) {
  Channel* c = Slot(in_setpoint_);
  if (c == nullptr) return;
  auto& sp = *static_cast<io::AttitudeSetpoint*>(c->mutable_data());
  const SetAttitudeTarget& m = last_setpoint_;
  sp.t_ns = t_ns;
  sp.armed = setpoint_armed_;
  sp.force = setpoint_force_;
  sp.q_WB = EnuFluFromMavQuat(m.q);
  sp.omega_ff_B_radps = FrdFromFlu(Eigen::Vector3d(m.body_roll_rate, m.body_pitch_rate, m.body_yaw_rate));
  sp.thrust = std::clamp(static_cast<double>(m.thrust), 0.0, 1.0);
}

void HilLink::PushFcStatus(int64_t tick) {
  Channel* c = Slot(in_fc_);
  if (c == nullptr) return;
  auto& st = *static_cast<io::FcStatus*>(c->mutable_data());
  const AttitudeTarget& m = last_attitude_target_;
  st.t_ns = tick * kTickNs;  // arrival, on the stack's clock
  st.armed = fc_armed_;
  st.failsafe = fc_failsafe_;
  st.thrust = std::clamp(static_cast<double>(m.thrust), 0.0, 1.0);
  st.q_target_WB = EnuFluFromMavQuat(m.q);
}

void HilLink::SendArm(bool armed, bool force) {
  CommandLong c;
  c.target_system = kWorldSysid;  // the flight controller (the world process stands in for it)
  c.target_component = kCompAutopilot;
  c.command = 400;  // MAV_CMD_COMPONENT_ARM_DISARM
  c.param1 = armed ? 1.0f : 0.0f;
  c.param2 = force ? 21196.0f : 0.0f;
  uint8_t frame[kMaxFrame];
  SendMavlink(frame, Pack(c, tx_seq_++, sysid_, compid_, frame, signing_ ? &key_ : nullptr,
                          signing_ ? SignTimestamp(tick_) : 0));
  arm_sent_ = armed;
  force_sent_ = force;
  arm_sent_tick_ = tick_;
}

void HilLink::DrainRecords(RecordStream* rs, uint64_t* counter) {
  for (;;) {
    const size_t room = rs->buf.size() - rs->have;
    const size_t n = room ? rs->ep->Read(rs->buf.data() + rs->have, room) : 0;
    rs->have += n;
    size_t at = 0;
    while (rs->have - at >= kRecordHeader) {
      const uint8_t* p = rs->buf.data() + at;
      const uint32_t len = GetU32(p);
      if (len < 10 || len > kMaxRecord - 4) {
        // The stream lost its framing: nothing after this can be trusted; drop what is here.
        ++stats_.malformed_records;
        at = rs->have;
        break;
      }
      if (rs->have - at < 4 + len) break;
      uint16_t wire;
      std::memcpy(&wire, p + 4, 2);
      at += 4 + len;
      if (wire == kHelloStream) continue;
      ++*counter;
      const int input = wire < wire_to_input_.size() ? wire_to_input_[wire] : -1;
      if (input < 0) {
        if (wire >= wire_to_input_.size()) ++stats_.unknown_streams;
        continue;  // a stream this graph does not read (named in the hello, so not an error)
      }
      Channel* c = Slot(input);
      if (c == nullptr) continue;
      const std::string_view body(reinterpret_cast<const char*>(p) + kRecordHeader, len - 10);
      if (!c->type().decode(body, c->mutable_data())) {
        ++stats_.malformed_records;
        queues_[static_cast<size_t>(input)].DropBack();  // give the slot back
        continue;
      }
      ShiftTime(input, c);
    }
    if (at > 0) {
      std::memmove(rs->buf.data(), rs->buf.data() + at, rs->have - at);
      rs->have -= at;
    }
    if (n == 0) break;
  }
}

// ---- sending ------------------------------------------------------------------------------------

void HilLink::Refused(const StreamEndpoint& ep) {
  if (ep.stats().closed) {
    ++stats_.tx_after_close;
  } else {
    ++stats_.tx_refused;
  }
}

void HilLink::SendMavlink(const uint8_t* frame, size_t n) {
  if (!eps_.mavlink->Write(frame, n)) Refused(*eps_.mavlink);
}

void HilLink::SendHeartbeat() {
  Heartbeat h;
  h.type = side_ == HilSide::kStack ? 2 : 0;  // MAV_TYPE_QUADROTOR, MAV_TYPE_GENERIC
  h.autopilot = side_ == HilSide::kStack ? 0 : 8;  // MAV_AUTOPILOT_GENERIC, _INVALID
  h.system_status = 4;                              // MAV_STATE_ACTIVE
  h.mavlink_version = 3;
  if (side_ == HilSide::kWorld && out_fc_ >= 0) {
    // The flight controller's: armed, and its failsafe in custom_mode (1 landing, 2 landed).
    h.type = 2;
    h.autopilot = 0;
    h.base_mode = fc_armed_ ? 128 : 0;
    h.custom_mode = static_cast<uint32_t>(fc_failsafe_);
    h.system_status = fc_failsafe_ == 1 ? 5 : fc_armed_ ? 4 : 3;  // MAV_STATE_CRITICAL, _ACTIVE, _STANDBY
  }
  uint8_t frame[kMaxFrame];
  SendMavlink(frame, Pack(h, tx_seq_++, sysid_, compid_, frame, signing_ ? &key_ : nullptr, signing_ ? SignTimestamp(tick_) : 0));
  if (gcs_) {
    h.base_mode = armed_ ? 128 : 0;  // MAV_MODE_FLAG_SAFETY_ARMED
    h.system_status = armed_ ? 4 : 3;  // MAV_STATE_ACTIVE, _STANDBY
    const size_t n = Pack(h, gcs_seq_++, sysid_, compid_, frame, signing_ ? &key_ : nullptr,
                          signing_ ? SignTimestamp(tick_) : 0);
    if (!gcs_->Write(frame, n)) Refused(*gcs_);
  }
}

void HilLink::SendRecord(StreamEndpoint* ep, int stream, int64_t tick, const Channel& value) {
  const size_t n = value.type().encode_fixed(value.data(), reinterpret_cast<char*>(tx_buf_.data()) + kRecordHeader,
                                             tx_buf_.size() - kRecordHeader);
  if (n == 0 && value.type().encoded_size(value.data()) != 0) {
    ++stats_.tx_refused;  // larger than a record may be
    return;
  }
  PutU32(tx_buf_.data(), static_cast<uint32_t>(n + 10));
  const uint16_t s = static_cast<uint16_t>(stream);
  std::memcpy(tx_buf_.data() + 4, &s, 2);
  std::memcpy(tx_buf_.data() + 6, &tick, 8);
  if (!ep->Write(tx_buf_.data(), kRecordHeader + n)) Refused(*ep);
}

void HilLink::OnOutput(int64_t tick, int sink, const Channel& value) {
  const Route r = out_route_[static_cast<size_t>(sink)];
  if (r == Route::kNone || out_wire_id_[static_cast<size_t>(sink)] < 0) return;
  if (r == Route::kSide || r == Route::kCamera) {
    SendRecord(r == Route::kSide ? eps_.side.get() : eps_.camera.get(), out_wire_id_[static_cast<size_t>(sink)], tick,
               value);
    return;
  }
  if (side_ == HilSide::kStack && sink == out_motors_) {
    const auto& cmd = *static_cast<const io::MotorCommand*>(value.data());
    HilActuatorControls m;
    m.time_usec = last_sensor_time_us_;
    bool armed = false;
    for (size_t k = 0; k < 4; ++k) {
      m.controls[k] = static_cast<float>(cmd.throttle[k] / 65535.0);
      armed |= cmd.throttle[k] != 0;
    }
    m.mode = armed ? 128 : 0;  // MAV_MODE_FLAG_SAFETY_ARMED
    armed_ = armed;
    uint8_t frame[kMaxFrame];
    SendMavlink(frame, Pack(m, tx_seq_++, sysid_, compid_, frame, signing_ ? &key_ : nullptr, signing_ ? SignTimestamp(tick_) : 0));
    return;
  }
  if (side_ == HilSide::kStack && sink == out_setpoint_) {
    const auto& sp = *static_cast<const io::AttitudeSetpoint*>(value.data());
    armed_ = sp.armed;
    // The arming when it changes, and again each second while it stands (a lost command, on
    // UDP, is not a lost vehicle; the controller takes a repeat as what it already has).
    if (sp.armed != arm_sent_ || sp.force != force_sent_ || tick - arm_sent_tick_ >= 1000) SendArm(sp.armed, sp.force);
    SetAttitudeTarget m;
    m.time_boot_ms = static_cast<uint32_t>(last_sensor_time_us_ / 1000);  // the sensor data it was computed from
    m.target_system = kWorldSysid;
    m.target_component = kCompAutopilot;
    m.q = MavQuatFromEnuFlu(sp.q_WB);
    const Eigen::Vector3d w = FrdFromFlu(sp.omega_ff_B_radps);
    m.body_roll_rate = static_cast<float>(w.x());
    m.body_pitch_rate = static_cast<float>(w.y());
    m.body_yaw_rate = static_cast<float>(w.z());
    m.thrust = static_cast<float>(sp.thrust);
    uint8_t frame[kMaxFrame];
    SendMavlink(frame, Pack(m, tx_seq_++, sysid_, compid_, frame, signing_ ? &key_ : nullptr, signing_ ? SignTimestamp(tick_) : 0));
    return;
  }
  if (side_ == HilSide::kWorld && sink == out_fc_) {
    const auto& st = *static_cast<const io::FcStatus*>(value.data());
    AttitudeTarget m;
    m.time_boot_ms = static_cast<uint32_t>(st.t_ns / 1'000'000);
    m.type_mask = 7;  // body rates not given
    m.q = MavQuatFromEnuFlu(st.q_target_WB);
    m.thrust = static_cast<float>(st.thrust);
    uint8_t frame[kMaxFrame];
    SendMavlink(frame, Pack(m, tx_seq_++, sysid_, compid_, frame, signing_ ? &key_ : nullptr, signing_ ? SignTimestamp(tick_) : 0));
    if (st.armed != fc_armed_ || st.failsafe != fc_failsafe_) {
      fc_armed_ = st.armed;
      fc_failsafe_ = st.failsafe;
      SendHeartbeat();  // the companion hears an arming or a failsafe at once, not within a second
      last_heartbeat_tick_ = tick;
    }
    return;
  }
  if (side_ == HilSide::kWorld) {
    if (sink == out_gps_) {
      const auto& g = *static_cast<const io::GpsFix*>(value.data());
      HilGps m;
      m.time_usec = static_cast<uint64_t>(g.fix_t_ns / 1000);
      m.fix_type = static_cast<uint8_t>(g.fix_type >= 3 ? 3 : g.fix_type == 2 ? 2 : 1);
      m.lat = g.lat_e7;
      m.lon = g.lon_e7;
      m.alt = g.alt_mm;  // the world's height (it has no geoid): the stack reads it as it was sent
      m.eph = static_cast<uint16_t>(std::min<uint32_t>(g.h_acc_mm / 10, 65534));
      m.epv = static_cast<uint16_t>(std::min<uint32_t>(g.v_acc_mm / 10, 65534));
      auto cms = [](int32_t mm_s) {
        return static_cast<int16_t>(std::clamp<int32_t>((mm_s >= 0 ? mm_s + 5 : mm_s - 5) / 10, -32767, 32767));
      };
      m.vn = cms(g.vel_ned_mm_s[0]);
      m.ve = cms(g.vel_ned_mm_s[1]);
      m.vd = cms(g.vel_ned_mm_s[2]);
      const double ground = std::sqrt(double(m.vn) * m.vn + double(m.ve) * m.ve);
      m.vel = static_cast<uint16_t>(std::min(ground, 65534.0));
      m.cog = 65535;  // not needed by the stack (it has the velocity)
      m.satellites_visible = static_cast<uint8_t>(std::min<uint32_t>(g.satellites, 254));
      uint8_t frame[kMaxFrame];
      SendMavlink(frame, Pack(m, tx_seq_++, sysid_, compid_, frame, signing_ ? &key_ : nullptr, signing_ ? SignTimestamp(tick_) : 0));
      return;
    }
    if (sink == out_imu_ || sink == out_mag_ || sink == out_baro_) sensor_pending_ = true;
  }
}

void HilLink::OnTickEnd(int64_t tick, const Graph& /*graph*/) {
  if (side_ != HilSide::kWorld || !sensor_pending_) return;
  sensor_pending_ = false;
  SensorReading r;
  r.imu = r.mag = r.baro = false;
  if (out_imu_ >= 0) {
    const Channel& ch = graph_->output_channel(out_imu_);
    const auto& s = *static_cast<const io::ImuSample*>(ch.data());
    r.imu = ch.last_write_tick() == tick;
    r.time_us = static_cast<uint64_t>(s.t_ns / 1000);
    for (int k = 0; k < 3; ++k) {
      r.specific_force_FLU_mps2[k] = s.accel_counts[k] * s.accel_scale;
      r.omega_FLU_radps[k] = s.gyro_counts[k] * s.gyro_scale;
    }
    r.temperature_c = s.temperature_cdeg * 0.01;
  }
  if (out_mag_ >= 0) {
    const Channel& ch = graph_->output_channel(out_mag_);
    const auto& s = *static_cast<const io::MagSample*>(ch.data());
    r.mag = ch.last_write_tick() == tick;
    for (int k = 0; k < 3; ++k) r.mag_FLU_ut[k] = s.field_counts[k] * s.scale * 1e6;
  }
  if (out_baro_ >= 0) {
    const Channel& ch = graph_->output_channel(out_baro_);
    const auto& s = *static_cast<const io::BaroSample*>(ch.data());
    r.baro = ch.last_write_tick() == tick;
    r.pressure_pa = s.pressure_counts * s.pressure_scale;
    if (!r.imu) r.temperature_c = s.temperature_cdeg * 0.01;
  }
  const HilSensor m = ToHilSensor(r);
  uint8_t frame[kMaxFrame];
  SendMavlink(frame, Pack(m, tx_seq_++, sysid_, compid_, frame, signing_ ? &key_ : nullptr, signing_ ? SignTimestamp(tick_) : 0));
  sensor_sent_(m.time_usec);
}

bool HilLink::peer_closed() const {
  return eps_.mavlink->stats().closed || eps_.side->stats().closed || eps_.camera->stats().closed;
}

void HilLink::Flush() {
  for (StreamEndpoint* e : {eps_.mavlink.get(), eps_.side.get(), eps_.camera.get()}) e->Flush(2.0);
}

std::string HilLink::Report() const {
  const HilLinkStats& s = stats_;
  const ParserStats& p = s.mavlink;
  char line[640];
  std::string out;
  std::snprintf(line, sizeof line,
                "HIL link (%s side): MAVLink in: %llu HIL_SENSOR, %llu HIL_GPS, %llu HIL_ACTUATOR_CONTROLS, %llu "
                "HEARTBEAT, %llu other; lost (sequence gaps) %llu, CRC errors %llu, bytes skipped %llu, unknown %llu; "
                "%s: unsigned dropped %llu, bad signatures %llu, replayed %llu\n",
                side_ == HilSide::kStack ? "stack" : "world", (unsigned long long)s.hil_sensor,
                (unsigned long long)s.hil_gps, (unsigned long long)s.hil_actuator, (unsigned long long)s.heartbeats,
                (unsigned long long)s.other_mavlink, (unsigned long long)p.seq_gaps, (unsigned long long)p.crc_errors,
                (unsigned long long)p.bytes_skipped, (unsigned long long)p.unknown_msgid,
                signing_ ? "signed" : "unsigned", (unsigned long long)p.unsigned_rejected,
                (unsigned long long)p.bad_signature, (unsigned long long)p.replayed);
  out += line;
  if (in_setpoint_ >= 0 || in_fc_ >= 0) {
    std::snprintf(line, sizeof line,
                  "  companion role: SET_ATTITUDE_TARGET in %llu, arming commands in %llu, ATTITUDE_TARGET in %llu, "
                  "non-finite dropped %llu\n",
                  (unsigned long long)s.set_attitude_target, (unsigned long long)s.arm_commands,
                  (unsigned long long)s.attitude_target, (unsigned long long)s.nonfinite);
    out += line;
  }
  std::snprintf(line, sizeof line,
                "  side records in %llu, camera records in %llu; malformed %llu, unknown stream %llu, queue overflow "
                "%llu (deepest queue %d), late samples %llu, IMU samples merged %llu, motor commands superseded %llu, sends refused %llu (and %llu "
                "after the peer closed)",
                (unsigned long long)s.side_records, (unsigned long long)s.camera_records,
                (unsigned long long)s.malformed_records, (unsigned long long)s.unknown_streams,
                (unsigned long long)s.queue_overflow, s.max_queue_depth, (unsigned long long)s.late_samples,
                (unsigned long long)s.imu_merged, (unsigned long long)s.motors_superseded,
                (unsigned long long)s.tx_refused,
                (unsigned long long)s.tx_after_close);
  out += line;
  if (side_ == HilSide::kStack && s.time_offset_set) {
    std::snprintf(line, sizeof line, "; world clock + %.3f s = stack clock", s.time_offset_ns * 1e-9);
    out += line;
  }
  out += "\n";
  if (gcs_) {
    const ParserStats& g = gcs_parser_.stats();
    std::snprintf(line, sizeof line,
                  "  ground station %s: %llu frames in, kill commands %llu (%llu unauthenticated, denied), "
                  "unsupported %llu; CRC errors %llu, bad signatures %llu, replayed %llu\n",
                  gcs_->url().text.c_str(), (unsigned long long)s.gcs_frames, (unsigned long long)s.gcs_kills,
                  (unsigned long long)s.gcs_kills_unauthenticated, (unsigned long long)s.gcs_unsupported,
                  (unsigned long long)g.crc_errors, (unsigned long long)g.bad_signature,
                  (unsigned long long)g.replayed);
    out += line;
  }
  for (const StreamEndpoint* e : {eps_.mavlink.get(), eps_.side.get(), eps_.camera.get()}) {
    const StreamEndpoint::Stats t = e->stats();
    std::snprintf(line, sizeof line,
                  "  %s: %llu B in, %llu B out (%llu messages), send ring full %llu, receive drops %llu, reader "
                  "stalls %llu%s%s\n",
                  e->url().text.c_str(), (unsigned long long)t.rx_bytes, (unsigned long long)t.tx_bytes,
                  (unsigned long long)t.tx_messages, (unsigned long long)t.tx_dropped,
                  (unsigned long long)t.rx_dropped, (unsigned long long)t.rx_stalls, t.closed ? ", closed: " : "",
                  t.closed ? t.error.c_str() : "");
    out += line;
  }
  return out;
}

}  // namespace roost::mavlink
