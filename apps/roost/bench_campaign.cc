// `roost bench campaign`: the paper's long-duration experiments in the simulator (10.6 h with 48
// sorties; 11 h with 16), without recording: simulated hours, sorties, landings off the pad,
// and wall time per simulated hour on one core, with the wall time split by what the vehicle
// was doing (landing with the camera streaming, flying otherwise, resting on the charger), so the
// cost is seen where it is spent. Goal: ≥ 300× real time.
#include <cinttypes>
#include <cstdio>
#include <string>
#include <vector>

#include "apps/roost/commands.h"
#include "apps/roost/sortie_report.h"
#include "apps/roost/system_setup.h"
#include "modules/autonomy/core/master.h"
#include "modules/autonomy/msgs.h"
#include "runtime/wall_clock.h"

namespace roost::app {

void RunCampaignBench(double hours, const std::string& mission_file, const std::vector<std::string>& sets,
                      int threads) {
  SimOverrides o;
  o.mission_file = mission_file;
  o.stack_sets = {"master.campaign_s=" + std::to_string(hours * 3600.0)};
  o.stack_sets.insert(o.stack_sets.end(), sets.begin(), sets.end());
  SimSystem s = BuildSimSystem("schedules/roost_stack.yaml", "", 1, o, IoFacility::Mode::kInline, threads);
  SortieReport report(*s.world, *s.stack, s.drivers.get());
  s.system->AddTickObserver(&report);
  DigestChain chain;
  s.system->AddTickObserver(&chain);
  const auto* ps = s.stack->FindValue<autonomy::AutopilotStatus>("pilots.status");
  // Wall time by activity: 0 on the pad, 1 flying without the camera, 2 camera streaming.
  double wall_by[3] = {0, 0, 0};
  int64_t ticks_by[3] = {0, 0, 0};
  const int64_t max_ticks = static_cast<int64_t>((hours + 1.0) * 3600.0 * 1000.0);
  const int64_t t0 = WallClockNs();
  int64_t t = 0;
  int64_t block_t0 = t0;
  int activity = 0;
  for (; t < max_ticks && !report.finished(); ++t) {
    s.system->Step(t);
    // Timing in 50-tick blocks (one 20 Hz period) keeps the clock reads out of the figures.
    if (t % 50 == 49) {
      const int64_t now = WallClockNs();
      wall_by[activity] += static_cast<double>(now - block_t0) * 1e-9;
      ticks_by[activity] += 50;
      block_t0 = now;
      activity = ps->camera_on ? 2 : ps->airborne ? 1 : 0;
    }
  }
  const double wall = static_cast<double>(WallClockNs() - t0) * 1e-9;
  const double sim_h = t * 1e-3 / 3600.0;
  int off_pad = 0;
  for (const auto& r : report.sorties()) off_pad += !r.on_pad;
  std::printf("campaign: %.2f simulated hours, %zu sorties, %d landed off the pad, %s, final state %s\n", sim_h,
              report.sorties().size(), off_pad, report.crashed() ? "CRASHED" : "no crash",
              autonomy::MasterStateName(static_cast<autonomy::MasterState>(report.state())));
  std::printf("wall %.1f s: %.1f s per simulated hour, %.0fx real time (goal >= 300x)\n", wall, wall / sim_h,
              t * 1e-3 / wall);
  const char* names[3] = {"on the pad", "flying, camera off", "landing, camera streaming"};
  for (int i = 0; i < 3; ++i) {
    const double sim_s = ticks_by[i] * 1e-3;
    std::printf("  %-26s %8.0f s simulated  %7.1f s wall  %6.0fx\n", names[i], sim_s, wall_by[i],
                wall_by[i] > 0 ? sim_s / wall_by[i] : 0.0);
  }
  const LetStats& ls = s.stack->let_stats();
  const LetStats& lw = s.world->let_stats();
  const LetExecutor::Stats es = s.let->stats();
  std::printf("LET jobs on %d worker thread(s): %lld releases, %lld run inline (cheap), the tick thread "
              "waited at %lld deadlines (ran %lld of those jobs itself, and %lld others while it waited); "
              "%lld parts of jobs run by another thread than their job's\n",
              threads, static_cast<long long>(ls.releases + lw.releases), static_cast<long long>(es.inline_runs),
              static_cast<long long>(ls.deadline_waits + lw.deadline_waits), static_cast<long long>(es.taken_back),
              static_cast<long long>(es.helped), static_cast<long long>(es.parts_helped));
  for (const Graph* g : {s.world.get(), s.stack.get()}) {
    for (const auto& j : g->let_jobs()) {
      const LetExecutor::JobTiming jt = s.let->timing(j->exec_id);
      std::printf("  LET job %s.%s: %lld runs, mean %.1f us, max %.1f ms (deadline %d ticks); %lld on a worker, "
                  "%.1f us from release to start\n",
                  g->schedule().name.c_str(), j->name.c_str(), static_cast<long long>(jt.runs),
                  jt.runs ? static_cast<double>(jt.total_ns) / static_cast<double>(jt.runs) * 1e-3 : 0.0,
                  static_cast<double>(jt.max_ns) * 1e-6, j->deadline_ticks, static_cast<long long>(jt.worker_runs),
                  jt.worker_runs ? static_cast<double>(jt.queued_ns) / static_cast<double>(jt.worker_runs) * 1e-3 : 0.0);
    }
  }
  std::printf("output digest chain: %016" PRIx64 "\n", chain.value());
  std::printf("paper: 10.6 h with 48 sorties (full system), 11 h with 16 (recharging)\n");
  std::fputs(report.Summary().c_str(), stdout);
}

}  // namespace roost::app
