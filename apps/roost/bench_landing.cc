// `roost bench landing`: the paper's Fig. 9 in the simulated world. Seeded sorties fly a short
// mission, return to the approach height above the GPS home and land by vision (acquire the pad,
// align, descend following the pad estimate). Touch-down points are taken from the world's truth
// against the pad centre; the summary gives the 2σ error ellipse (half-axes from the covariance
// about the mean), the mean offset and the worst miss.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "apps/roost/commands.h"
#include "apps/roost/sortie_report.h"
#include "apps/roost/system_setup.h"
#include "modules/autonomy/msgs.h"
#include "runtime/wall_clock.h"

namespace roost::app {
namespace {

constexpr char kLandingMission[] = R"(mission: landing-bench
frame: enu
takeoff_altitude_m: 4.0
approach_altitude_m: 4.0
geofence: {radius_m: 30, min_altitude_m: 1.0, max_altitude_m: 20}
waypoints:
  - {x: 3, y: 2, z: 4, yaw_deg: 45, hover_s: 1}
)";

}  // namespace

void RunLandingBench(int landings, double wind_mps, const std::string& csv_path,
                     const std::vector<std::string>& extra_sets, const std::string& schedule, uint64_t seed_base) {
  std::vector<Eigen::Vector2d> pts;
  std::ofstream csv(csv_path);
  csv << "seed,wind_mps,vision,touchdown_x_m,touchdown_y_m,miss_m,crashed\n";
  int vision_count = 0, crashed = 0;
  const int64_t t0 = WallClockNs();
  double sim_s = 0;
  for (int i = 0; i < landings; ++i) {
    SimOverrides o;
    o.mission_text = kLandingMission;
    o.stack_sets = {"master.sorties=1"};
    o.stack_sets.insert(o.stack_sets.end(), extra_sets.begin(), extra_sets.end());
    if (wind_mps > 0) {
      o.world_sets = {"vehicle.wind_mean_W_mps=[" + std::to_string(wind_mps) + ",0,0]",
                      "vehicle.gust_sigma_mps=" + std::to_string(0.3 * wind_mps)};
    }
    SimSystem s = BuildSimSystem(schedule, "", seed_base + static_cast<uint64_t>(i + 1), o);
    SortieReport report(*s.world, *s.stack);
    s.system->AddTickObserver(&report);
    int64_t t = 0;
    for (; t < 300'000 && !report.finished(); ++t) s.system->Step(t);
    sim_s += t * 1e-3;
    if (report.sorties().empty()) {
      std::printf("  seed %2llu: no landing within 300 s\n", static_cast<unsigned long long>(seed_base + i + 1));
      continue;
    }
    const Eigen::Vector2d p = report.sorties()[0].touchdown_W_m;
    pts.push_back(p);
    vision_count += report.sorties()[0].vision && !report.sorties()[0].fallback;
    crashed += report.crashed();
    std::printf("  seed %2llu: touch-down (%+.3f, %+.3f) m, miss %.3f m%s%s\n",
                static_cast<unsigned long long>(seed_base + i + 1), p.x(), p.y(), p.norm(),
                report.sorties()[0].vision ? "" : "  [GPS fallback]", report.crashed() ? "  CRASH" : "");
    csv << seed_base + i + 1 << "," << wind_mps << "," << report.sorties()[0].vision << "," << p.x() << "," << p.y() << "," << p.norm()
        << "," << report.crashed() << "\n";
  }
  if (pts.size() < 2) return;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p / static_cast<double>(pts.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  double worst = 0;
  for (const auto& p : pts) {
    cov += (p - mean) * (p - mean).transpose() / static_cast<double>(pts.size() - 1);
    worst = std::max(worst, p.norm());
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  const double major = 2 * std::sqrt(std::max(0.0, es.eigenvalues()(1)));
  const double minor = 2 * std::sqrt(std::max(0.0, es.eigenvalues()(0)));
  const double wall = static_cast<double>(WallClockNs() - t0) * 1e-9;
  std::printf("landings %zu (vision %d, GPS fallback %zu, crashes %d), wind %.1f m/s (gusts σ %.1f)\n", pts.size(),
              vision_count, pts.size() - vision_count, crashed, wind_mps, 0.3 * wind_mps);
  std::printf("2σ error ellipse: major %.3f m, minor %.3f m; mean offset (%+.3f, %+.3f) m; worst miss %.3f m\n",
              major, minor, mean.x(), mean.y(), worst);
  std::printf("paper: 0.11 × 0.08 m indoor, 0.37 × 0.28 m outdoor; goal ≤ 0.05 m calm, ≤ 0.15 m gusty\n");
  std::printf("simulated %.0f s in %.1f s wall (%.0fx real time); CSV: %s\n", sim_s, wall, sim_s / wall, csv_path.c_str());
}

}  // namespace roost::app
