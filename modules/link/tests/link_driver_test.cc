// link.onboard in a graph on the runtime's I/O facility: a base station that holds the
// connection open and never answers does not hold the driver's step (real-time mode), and the
// session's result is taken up at the tick the facility defines (lockstep and inline modes: its
// deadline exactly). The stalled peer is held on a flag the test releases, never timed.
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "modules/autonomy/core/master.h"
#include "modules/autonomy/msgs.h"
#include "modules/link/onboard_module.h"
#include "modules/link/session.h"
#include "modules/link/stores.h"
#include "runtime/graph.h"
#include "runtime/io_facility.h"

namespace roost::link {
namespace {

std::string Temp(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("roost_link_driver_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::filesystem::remove(p);
  return p.string();
}

std::string KeyFile() {
  const std::string path = Temp("key");
  WriteNewKeyFile(path);
  return path;
}

// The driver alone: its inputs from the boundary, its outputs as sinks.
std::unique_ptr<Graph> DriverGraph(IoFacility* io, const std::string& store, const std::string& key, int port) {
  static ModuleRegistry reg = [] {
    ModuleRegistry r;
    RegisterModules(&r);
    return r;
  }();
  const std::string text = R"(schedule: link_driver
groups:
  - {rate_hz: 1000, phase: 0}
  - {rate_hz: 20, phase: 0}
inputs:
  - {name: trigger, type: roost.io.PayloadTrigger}
  - {name: image, type: roost.io.ThermalImage}
  - {name: status, type: roost.autonomy.AutonomyStatus}
  - {name: scenario_command, type: roost.io.Command}
outputs:
  - {name: command, from: link.command}
  - {name: driver_status, from: link.driver_status}
instances:
  - name: link
    module: link.onboard
    rate_hz: 20
    params: {path: ")" + store + R"(", key_file: ")" + key + R"(", port: )" + std::to_string(port) +
                           R"(, timeout_ms: 60000, session_deadline_ms: 1000, downlink_period_s: 3600}
connections:
  - {from: input.trigger, to: link.trigger}
  - {from: input.image, to: link.image}
  - {from: input.status, to: link.status}
  - {from: input.scenario_command, to: link.scenario_command}
)";
  return Graph::Build(ParseSchedule(text, "link_driver.yaml"), reg, 1, io);
}

struct StalledBase {
  int port = 0;
  int fd = -1;
  std::atomic<bool> release{false};
  std::atomic<bool> accepted{false};
  std::thread t;
  StalledBase() {
    fd = OpenListener(0, &port);
    t = std::thread([this] {
      const int conn = ::accept(fd, nullptr, nullptr);
      accepted = true;
      while (!release.load()) ::usleep(1000);  // holds the connection, says nothing
      if (conn >= 0) ::close(conn);            // the vehicle's session ends on the close
    });
  }
  ~StalledBase() {
    release = true;
    ::shutdown(fd, SHUT_RDWR);
    t.join();
    ::close(fd);
  }
};

const io::DriverStatus& Status(const Graph& g) {
  return *static_cast<const io::DriverStatus*>(g.output_channel(g.OutputIndex("driver_status")).data());
}

void StepCharging(Graph* g, int64_t tick) {
  autonomy::AutonomyStatus st;
  st.state = static_cast<int32_t>(autonomy::MasterState::kCharging);
  g->BeginTick(tick);
  g->WriteInput(g->InputIndex("status"), &st, tick);
  g->Step(tick);
}

TEST(LinkDriver, AStalledBaseDoesNotHoldTheTickInRealTime) {
  IoFacility io(IoFacility::Mode::kRealtime);
  StalledBase base;
  auto g = DriverGraph(&io, Temp("rt.db"), KeyFile(), base.port);
  // The first step opens a session; the base accepts and then says nothing for as long as the
  // test holds it. The driver keeps stepping meanwhile.
  int64_t t = 0;
  for (; t < 5000; ++t) StepCharging(g.get(), t);
  EXPECT_EQ(io.stats().jobs, 1);
  EXPECT_EQ(Status(*g).operations, 0) << "the session cannot have ended: the base still holds it";
  EXPECT_GE(io.stats().late, 1) << "past its 1050-tick deadline and still running";
  base.release = true;
  io.Drain();
  StepCharging(g.get(), t);  // taken up at the first step after it finished
  ++t;
  for (; t % 50 != 0; ++t) StepCharging(g.get(), t);
  StepCharging(g.get(), t);
  EXPECT_EQ(Status(*g).operations, 1);
}

TEST(LinkDriver, LockstepTakesTheSessionUpAtItsDeadlineWhateverItTook) {
  for (auto mode : {IoFacility::Mode::kInline, IoFacility::Mode::kLockstep}) {
    IoFacility io(mode);
    // No base at all: the connection is refused at once, the session fails fast, and still its
    // result is taken up only at release + deadline (1000 ms + one step).
    int port = 0;
    const int fd = OpenListener(0, &port);
    ::close(fd);
    auto g = DriverGraph(&io, Temp("ls.db"), KeyFile(), port);
    int64_t taken_up = -1;
    for (int64_t t = 0; t < 3000 && taken_up < 0; ++t) {
      StepCharging(g.get(), t);
      if (Status(*g).operations > 0) taken_up = t;
    }
    EXPECT_EQ(taken_up, 1050) << "mode " << static_cast<int>(mode);
    EXPECT_EQ(Status(*g).errors, 0) << "a refused connection is a failed session, not a store error";
  }
}

}  // namespace
}  // namespace roost::link
