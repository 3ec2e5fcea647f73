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

// A short mission to a waypoint of the ring, then the return to the approach height over the
// home and the vision landing.
std::string LandingMission(double x_m, double y_m, double descent_speed_mps) {
  char b[512];
  std::snprintf(b, sizeof b,
                "mission: landing-bench\nframe: enu\ntakeoff_altitude_m: 4.0\napproach_altitude_m: 4.0\n"
                "descent_speed_mps: %.3f\n"
                "geofence: {radius_m: 30, min_altitude_m: 1.0, max_altitude_m: 20}\n"
                "waypoints:\n  - {x: %.3f, y: %.3f, z: 4, yaw_deg: 45, hover_s: 1}\n",
                descent_speed_mps, x_m, y_m);
  return b;
}

struct Ellipse2 {
  double major = 0, minor = 0;
};
// 2σ half-axes of the second moment about `centre`.
Ellipse2 TwoSigmaAbout(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& centre, double dof) {
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  for (const auto& p : pts) c += (p - centre) * (p - centre).transpose() / dof;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(c);
  return {2 * std::sqrt(std::max(0.0, es.eigenvalues()(1))), 2 * std::sqrt(std::max(0.0, es.eigenvalues()(0)))};
}

}  // namespace

void RunLandingBench(const LandingBenchOptions& lo) {
  std::vector<Eigen::Vector2d> pts;
  std::vector<double> slide_x;  // x (downwind) moved on the legs, last leg contact to motors off
  std::ofstream csv(lo.csv_path);
  csv << "seed,airframe,approach_x_m,approach_y_m,wind_mps,vision,touchdown_x_m,touchdown_y_m,miss_m,crashed,"
         "contact_x_m,contact_y_m\n";
  int vision_count = 0, crashed = 0;
  const int64_t t0 = WallClockNs();
  double sim_s = 0;
  const double wind_mps = lo.wind_mps;
  for (int i = 0; i < lo.landings; ++i) {
    const uint64_t seed = lo.seed_base + static_cast<uint64_t>(i + 1);
    SimOverrides o;
    // The ring's waypoints in turn, the first at the old bench's bearing (3, 2).
    const double bearing = std::atan2(2.0, 3.0) + 2 * M_PI * (i % lo.approaches) / lo.approaches;
    const double ax = lo.approach_radius_m * std::cos(bearing), ay = lo.approach_radius_m * std::sin(bearing);
    o.mission_text = LandingMission(ax, ay, lo.descent_speed_mps);
    o.stack_sets = {"master.sorties=1"};
    o.stack_sets.insert(o.stack_sets.end(), lo.extra_sets.begin(), lo.extra_sets.end());
    if (wind_mps > 0) {
      o.world_sets = {"vehicle.wind_mean_W_mps=[" + std::to_string(wind_mps) + ",0,0]",
                      "vehicle.gust_sigma_mps=" + std::to_string(0.3 * wind_mps)};
    }
    if (lo.airframes > 0) {
      o.airframe_seed = lo.airframe_base + static_cast<uint64_t>(i % lo.airframes);
      FlyCalibrated(lo.cache, &o);
    }
    SimSystem s = BuildSimSystem(lo.schedule, "", seed, o);
    SortieReport report(*s.world, *s.stack, s.drivers.get());
    s.system->AddTickObserver(&report);
    int64_t t = 0;
    for (; t < 300'000 && !report.finished(); ++t) s.system->Step(t);
    sim_s += t * 1e-3;
    if (report.sorties().empty()) {
      std::printf("  seed %2llu: no landing within 300 s\n", static_cast<unsigned long long>(seed));
      continue;
    }
    const Eigen::Vector2d p = report.sorties()[0].touchdown_W_m;
    pts.push_back(p);
    vision_count += report.sorties()[0].vision && !report.sorties()[0].fallback;
    crashed += report.crashed();
    std::printf("  seed %2llu%s: from (%+.1f, %+.1f), touch-down (%+.3f, %+.3f) m, miss %.3f m%s%s\n",
                static_cast<unsigned long long>(seed),
                o.airframe_seed ? (", airframe " + std::to_string(o.airframe_seed)).c_str() : "", ax, ay, p.x(), p.y(),
                p.norm(), report.sorties()[0].vision ? "" : "  [GPS fallback]", report.crashed() ? "  CRASH" : "");
    csv << seed << "," << o.airframe_seed << "," << ax << "," << ay << "," << wind_mps << ","
        << report.sorties()[0].vision << "," << p.x() << "," << p.y() << "," << p.norm() << "," << report.crashed()
        << "," << report.sorties()[0].contact_W_m.x() << "," << report.sorties()[0].contact_W_m.y() << "\n";
    slide_x.push_back(p.x() - report.sorties()[0].contact_W_m.x());
  }
  if (pts.size() < 2) return;
  double slide_mean = 0, slide_var = 0;
  for (const double d : slide_x) slide_mean += d / static_cast<double>(slide_x.size());
  for (const double d : slide_x) slide_var += (d - slide_mean) * (d - slide_mean) / static_cast<double>(slide_x.size() - 1);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p / static_cast<double>(pts.size());
  double worst = 0;
  for (const auto& p : pts) worst = std::max(worst, p.norm());
  const double n = static_cast<double>(pts.size());
  const Ellipse2 about_mean = TwoSigmaAbout(pts, mean, n - 1);
  const Ellipse2 about_pad = TwoSigmaAbout(pts, Eigen::Vector2d::Zero(), n);
  // A standard deviation from n samples: 95 % within ±1.96 / √(2(n − 1)) of itself (normal
  // approximation of its χ distribution); 25 landings give about ±28 %.
  const double ci = 1.96 / std::sqrt(2.0 * (n - 1));
  const double wall = static_cast<double>(WallClockNs() - t0) * 1e-9;
  std::printf("landings %zu (vision %d, GPS fallback %zu, crashes %d), wind %.1f m/s (gusts σ %.1f), %d approach "
              "waypoints at %.1f m%s\n",
              pts.size(), vision_count, pts.size() - vision_count, crashed, wind_mps, 0.3 * wind_mps, lo.approaches,
              lo.approach_radius_m,
              lo.airframes ? (", " + std::to_string(lo.airframes) + " drawn airframes from " +
                              std::to_string(lo.airframe_base) + ", calibrated then flown").c_str()
                           : ", the nominal airframe");
  std::printf("2σ error ellipse about the mean: major %.3f m, minor %.3f m (95 %% interval ±%.0f %%); mean offset "
              "(%+.3f, %+.3f) m; worst miss %.3f m\n",
              about_mean.major, about_mean.minor, 100 * ci, mean.x(), mean.y(), worst);
  std::printf("2σ error ellipse about the pad centre: major %.3f m, minor %.3f m\n", about_pad.major, about_pad.minor);
  std::printf("moved downwind (+x) on the legs between the last leg contact and the motors' stop: mean %+.3f m, "
              "σ %.3f m\n",
              slide_mean, std::sqrt(slide_var));
  std::printf("paper: 0.11 × 0.08 m indoor, 0.37 × 0.28 m outdoor; goal ≤ 0.05 m calm, ≤ 0.15 m gusty\n");
  std::printf("simulated %.0f s in %.1f s wall (%.0fx real time); CSV: %s\n", sim_s, wall, sim_s / wall, lo.csv_path.c_str());
}

}  // namespace roost::app
