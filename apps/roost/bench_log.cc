// roost bench log: log write throughput, bytes per flight hour (without and with camera frames),
// and replay speed against simulation speed of the same flight. Figures, not assertions.
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "apps/roost/commands.h"
#include "apps/roost/system_setup.h"
#include "logs/mcap.h"
#include "logs/recorder.h"
#include "modules/io/msgs.h"
#include "modules/registry.h"
#include "modules/sim/core/random.h"
#include "modules/sim/core/camera.h"
#include "modules/sim/core/vehicle.h"
#include "replay/replay.h"
#include "runtime/wall_clock.h"

namespace roost::app {
namespace {

namespace fs = std::filesystem;

double Seconds(int64_t t0) { return static_cast<double>(WallClockNs() - t0) * 1e-9; }

// 1. The MCAP writer alone, 100-byte messages (the figure MCAP's own writer is quoted at).
void WriterThroughput(const std::string& dir) {
  logs::McapWriter w;
  std::string err;
  const std::string path = dir + "/writer.mcap";
  w.Open(path, &err);
  const uint16_t s = w.AddSchema("bench", "protobuf", "");
  const uint16_t c = w.AddChannel(s, "/bench", "protobuf", {});
  sim::Rng rng(1);
  std::string payload(100, '\0');
  const int n = 2'000'000;
  const int64_t t0 = WallClockNs();
  for (int i = 0; i < n; ++i) {
    // Sensor-like payload: slowly varying bytes plus noise, so compression is not trivial.
    for (size_t k = 0; k < payload.size(); k += 8) {
      const uint64_t r = rng.NextU64();
      payload[k] = static_cast<char>(i >> 4);
      payload[k + 1] = static_cast<char>(r & 0x0f);
    }
    w.WriteMessage(c, i, static_cast<uint64_t>(i) * 1'000'000, static_cast<uint64_t>(i) * 1'000'000,
                   payload.data(), payload.size());
  }
  w.Close(&err);
  const double dt = Seconds(t0);
  std::printf("mcap writer, 100 B messages: %.0f MB/s of payload, %.2f M messages/s, file %.1f MB "
              "for %.1f MB of payload\n",
              n * 100.0 / dt / 1e6, n / dt / 1e6, fs::file_size(path) / 1e6, n * 100.0 / 1e6);
}

// 2 and 3. The hover1d flight: bytes per flight hour, simulation and replay speed.
void FlightFigures(const std::string& dir, double seconds) {
  const int64_t ticks = static_cast<int64_t>(seconds * 1000);
  double sim_plain_s = 0, sim_log_s = 0;
  {
    SimSystem s = BuildSimSystem("schedules/hover1d_stack.yaml", "", 1);
    const int64_t t0 = WallClockNs();
    RunLockstep(*s.system, 0, ticks);
    sim_plain_s = Seconds(t0);
  }
  logs::RecorderStats st;
  const std::string run = dir + "/flight";
  {
    SimSystem s = BuildSimSystem("schedules/hover1d_stack.yaml", "", 1);
    logs::RecorderOptions o;
    o.dir = run;
    logs::Recorder rec(*s.system, MakeLogMeta(s, 1, "bench"), o);
    std::string err;
    rec.Start(0, &err);
    const int64_t t0 = WallClockNs();
    RunLockstep(*s.system, 0, ticks);
    st = rec.Finish();
    sim_log_s = Seconds(t0);
  }
  std::string err;
  const int64_t t0 = WallClockNs();
  const auto r = replay::Replay(replay::LogFilesOf(run, &err), AllModules(), {});
  const double replay_s = Seconds(t0);
  std::printf("hover1d flight, %.0f s simulated:\n", seconds);
  std::printf("  log without frames: %.2f MB = %.1f MB per flight hour (%" PRIu64
              " MCAP messages, %lld dropped)\n",
              st.bytes / 1e6, st.bytes / 1e6 * 3600 / seconds, st.messages,
              static_cast<long long>(st.dropped));
  std::printf("  simulation without log %.3f s (%.0fx real time), with log %.3f s (%.0fx)\n",
              sim_plain_s, seconds / sim_plain_s, sim_log_s, seconds / sim_log_s);
  std::printf("  replay %.3f s (%.0fx real time), %s; replay / simulation-with-log speed %.2f\n",
              replay_s, seconds / replay_s, r.bit_exact ? "bit-exact" : "NOT bit-exact",
              sim_log_s / replay_s);
}

// Camera frames: 752x480 mono8 at 20 Hz, textured ground with 2-DN sensor noise, as the
// downward camera streams them during approach and landing.
struct Frames final : InputSource {
  sim::Rng rng{7};
  io::CameraFrame frame;
  Frames() {
    frame.width = 752;
    frame.height = 480;
    frame.pixels.bytes.resize(752 * 480);
  }
  void Produce(int64_t tick, InputBoundary& b) override {
    if (tick % 50 != 0) return;
    const double shift = tick * 0.002;  // the ground moves under the camera
    for (uint32_t y = 0; y < frame.height; ++y) {
      for (uint32_t x = 0; x < frame.width; ++x) {
        const double g = 110 + 40 * std::sin((x + shift * 40) * 0.05) * std::cos(y * 0.037) +
                         20 * std::sin((x * 0.011 + y * 0.023) * 3.0);
        const double v = g + rng.Normal(2.0);
        frame.pixels.bytes[y * frame.width + x] =
            static_cast<char>(static_cast<uint8_t>(std::clamp(v, 0.0, 255.0)));
      }
    }
    frame.t_ns = tick * 1'000'000;
    b.Deliver(tick, 0, &frame);
  }
};

class FrameSink final : public Module {
 public:
  explicit FrameSink(ModuleInit& init) { init.Declare("frame", &in_); }
  void Step(const TickContext&) override {}

 private:
  Input<io::CameraFrame> in_;
};

void FrameFigures(const std::string& dir, double seconds) {
  ModuleRegistry reg;
  reg.Add({"bench.frame_sink", "", &Make<FrameSink>});
  auto g = Graph::Build(ParseSchedule(R"(
schedule: camera
inputs: [{name: camera, type: roost.io.CameraFrame}]
instances: [{name: vision, module: bench.frame_sink, rate_hz: 20}]
connections: [{from: input.camera, to: vision.frame}]
)",
                                      "bench-camera.yaml"),
                        reg);
  Frames src;
  System sys(g.get(), &src);
  logs::RecorderOptions o;
  o.dir = dir + "/frames";
  logs::Recorder rec(sys, logs::LogMeta{}, o);
  std::string err;
  rec.Start(0, &err);
  const int64_t t0 = WallClockNs();
  RunLockstep(sys, 0, static_cast<int64_t>(seconds * 1000));
  const logs::RecorderStats st = rec.Finish();
  const double dt = Seconds(t0);
  std::printf("camera frames only (752x480 mono8, 20 Hz, %.0f s): %.1f MB = %.0f MB per hour of "
              "streaming (raw %.0f MB per hour), %lld dropped, %.2f s wall\n",
              seconds, st.bytes / 1e6, st.bytes / 1e6 * 3600 / seconds,
              752.0 * 480 * 20 * 3600 / 1e6, static_cast<long long>(st.dropped), dt);
}

}  // namespace

void RunWorldBench() {
  auto g = Graph::Build(LoadScheduleFile("schedules/world_6dof.yaml"), AllModules(), 1);
  const int motors = g->InputIndex("motors");
  io::MotorCommand m;
  m.throttle = {48000, 48000, 48000, 48000};
  const int64_t n = 200'000;
  int64_t t0 = WallClockNs();
  for (int64_t t = 0; t < n; ++t) {
    g->BeginTick(t);
    g->WriteInput(motors, &m, t);
    g->Step(t);
  }
  const double per_tick = static_cast<double>(WallClockNs() - t0) / n;
  // Baseline in the same run: the rigid-body step alone (RK4 with contact), no sensors.
  sim::VehicleParams vp;
  sim::VehicleState vs;
  vs.body.p_WB_m = {0, 0, 10};
  sim::VehicleInputs vin;
  vin.rotor_cmd_radps = {620, 620, 620, 620};
  t0 = WallClockNs();
  for (int64_t t = 0; t < n; ++t) sim::StepVehicle(vp, 1e-3, vin, &vs);
  const double body = static_cast<double>(WallClockNs() - t0) / n;
  // One downward-camera frame at 2 m over the pad (the renderer alone; construction excluded).
  sim::CameraModel cm;
  sim::GroundRenderer renderer(cm, sim::PadScene{}, 1);
  std::vector<uint8_t> frame(cm.width * cm.height);
  const Eigen::Matrix3d R_WC = cm.R_BC;
  // Best of 10 batches of 20 frames: this machine's timing is noisy (a shared VM).
  double best_ms = 1e9, sum_ms = 0;
  for (int batch = 0; batch < 10; ++batch) {
    t0 = WallClockNs();
    for (int f = 0; f < 20; ++f) {
      renderer.Render({0.001 * f, 0.4, 2.0}, R_WC, 2.0, 1.0, f, frame.data());
    }
    const double ms = static_cast<double>(WallClockNs() - t0) / 20 * 1e-6;
    best_ms = std::min(best_ms, ms);
    sum_ms += ms;
  }
  std::printf("downward camera 752x480, one frame at 2 m: best %.2f ms, mean %.2f ms (target <= 3 ms)\n",
              best_ms, sum_ms / 10);
  std::printf("world_6dof, one 1 kHz tick (vehicle, IMU, GPS, power; baro and mag at their rates): "
              "%.0f ns per tick\n  of which the rigid body (RK4, 4 rotors, 4 legs): %.0f ns\n",
              per_tick, body);
}

void RunLogBench(double seconds) {
  const std::string dir = (fs::temp_directory_path() / "roost_bench_log").string();
  fs::remove_all(dir);
  fs::create_directories(dir);
  WriterThroughput(dir);
  FlightFigures(dir, seconds);
  FrameFigures(dir, 30);
  fs::remove_all(dir);
}

}  // namespace roost::app
