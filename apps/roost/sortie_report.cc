#include "apps/roost/sortie_report.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <sstream>

#include <Eigen/Geometry>

#include "modules/control/msgs.h"
#include "modules/estimator/core/eskf.h"
#include "modules/estimator/msgs.h"
#include "modules/autonomy/core/autopilots.h"
#include "modules/autonomy/core/master.h"
#include "modules/sim/msgs.h"

namespace roost::app {
namespace {

using autonomy::MasterEvent;
using autonomy::MasterState;

double Rms(double sq, int64_t n) { return n > 0 ? std::sqrt(sq / static_cast<double>(n)) : 0.0; }

// Events that belong on a sortie's line: everything but the nominal flow.
bool Notable(MasterEvent e) {
  switch (e) {
    case MasterEvent::kBooted: case MasterEvent::kChargeReached: case MasterEvent::kTakeoffDone:
    case MasterEvent::kMissionDone: case MasterEvent::kLandingDone: case MasterEvent::kCampaignComplete:
      return false;
    default:
      return true;
  }
}

}  // namespace

SortieReport::SortieReport(const Graph& world, const Graph& stack, const Graph* drivers,
                           Eigen::Vector2d pad)
    : truth_(world.FindValue<sim::Truth>("vehicle.truth")),
      status_(stack.FindValue<autonomy::AutonomyStatus>("master.status")),
      pilots_(stack.FindValue<autonomy::AutopilotStatus>("pilots.status")),
      power_(world.FindValue<sim::PowerTruth>("power.power_truth")),
      nav_(stack.FindValue<estimator::NavState>("estimator.nav")),
      target_(stack.FindValue<control::AttitudeTarget>("position.target")),
      pad_(pad),
      health_(stack.FindValue<autonomy::HealthReport>("health.report")),
      faults_(world.FindValue<sim::FaultState>("faults.faults")),
      link_status_(drivers ? drivers->FindValue<io::DriverStatus>("link.driver_status") : nullptr),
      home_status_(drivers ? drivers->FindValue<io::DriverStatus>("home_store.status") : nullptr),
      vision_pad_(stack.FindValue<vision::PadEstimate>("vision.pad")) {}

std::string SortieReport::BundleHeightLine() const {
  std::string out;
  char b[64];
  for (size_t i = 0; i < height_bins_.size(); ++i) {
    const HeightBin& h = height_bins_[i];
    if (h.n < 20) continue;
    const double mean = h.sum_m / h.n;
    const double sd = std::sqrt(std::max(0.0, h.sq_m2 / h.n - mean * mean));
    std::snprintf(b, sizeof b, "%s%.1f-%.1f m %.3f", out.empty() ? "" : ", ", i * kHeightBinM, (i + 1) * kHeightBinM,
                  2 * sd);
    out += b;
  }
  return out.empty() ? "" : "bundle height error per frame against truth (paper Fig. 7), 2σ by height: " + out + " m\n";
}

int64_t SortieReport::data_lost() const {
  return (link_status_ ? link_status_->lost : 0) + (home_status_ ? home_status_->lost : 0);
}
int64_t SortieReport::driver_errors() const {
  return (link_status_ ? link_status_->errors : 0) + (home_status_ ? home_status_->errors : 0);
}

namespace {

// Exact text for doubles: %.17g round-trips through strtod.
std::string Exact(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

std::string SortieReport::SaveCarry() const {
  std::ostringstream o;
  o << "roost-sortie-carry 1\n";
  o << "totals " << Exact(max_distance_m_) << ' ' << Exact(motors_after_crash_s_) << ' ' << crashed_ << ' '
    << Exact(sq_h_) << ' ' << Exact(sq_v_) << ' ' << Exact(sq_vel_) << ' ' << Exact(sq_tilt_) << ' '
    << Exact(sq_yaw_) << ' ' << n_est_ << ' ' << Exact(sq_track_) << ' ' << n_track_ << ' ' << fired_mask_ << '\n';
  for (const FiredFault& f : fired_) o << "fault " << f.index << ' ' << Exact(f.t_s) << ' ' << f.phase << ' ' << f.sortie << '\n';
  for (const SortieRecord& r : sorties_) {
    o << "sortie " << r.sortie << ' ' << Exact(r.takeoff_s) << ' ' << Exact(r.touchdown_s) << ' '
      << Exact(r.touchdown_W_m.x()) << ' ' << Exact(r.touchdown_W_m.y()) << ' ' << Exact(r.charge_s) << ' '
      << Exact(r.soc_takeoff) << ' ' << Exact(r.soc_landing) << ' ' << r.on_pad << ' ' << r.vision << ' '
      << r.fallback << ' ' << r.emergency << ' ' << r.tag_retries << ' ' << r.relands << ' ' << r.reason << ' '
      << std::quoted(r.events) << '\n';
  }
  return o.str();
}

bool SortieReport::LoadCarry(const std::string& text, std::string* error) {
  std::istringstream in(text);
  std::string line;
  int n = 0;
  std::vector<SortieRecord> sorties;
  std::vector<FiredFault> fired;
  auto fail = [&](const std::string& why) {
    *error = "line " + std::to_string(n) + ": " + why;
    return false;
  };
  // Doubles go through strtod: a stream's >> does not read every %.17g text back (inf, nan).
  auto num = [](std::istream& s, double* v) {
    std::string tok;
    if (!(s >> tok)) return false;
    char* end = nullptr;
    *v = std::strtod(tok.c_str(), &end);
    return end && *end == '\0';
  };
  bool header = false, totals = false;
  while (std::getline(in, line)) {
    ++n;
    std::istringstream ls(line);
    std::string kind;
    ls >> kind;
    if (kind == "roost-sortie-carry") {
      int version = 0;
      if (!(ls >> version) || version != 1) return fail("unknown carry version");
      header = true;
    } else if (!header) {
      return fail("not a sortie carry (no header)");
    } else if (kind == "totals") {
      bool ok = num(ls, &max_distance_m_) && num(ls, &motors_after_crash_s_) && (ls >> crashed_) &&
                num(ls, &sq_h_) && num(ls, &sq_v_) && num(ls, &sq_vel_) && num(ls, &sq_tilt_) && num(ls, &sq_yaw_) &&
                (ls >> n_est_) && num(ls, &sq_track_) && (ls >> n_track_) && (ls >> fired_mask_);
      if (!ok) return fail("bad totals");
      totals = true;
    } else if (kind == "fault") {
      FiredFault f;
      if (!((ls >> f.index) && num(ls, &f.t_s) && (ls >> f.phase) && (ls >> f.sortie))) return fail("bad fault");
      fired.push_back(f);
    } else if (kind == "sortie") {
      SortieRecord r;
      double x = 0, y = 0;
      bool ok = (ls >> r.sortie) && num(ls, &r.takeoff_s) && num(ls, &r.touchdown_s) && num(ls, &x) && num(ls, &y) &&
                num(ls, &r.charge_s) && num(ls, &r.soc_takeoff) && num(ls, &r.soc_landing) && (ls >> r.on_pad) &&
                (ls >> r.vision) && (ls >> r.fallback) && (ls >> r.emergency) && (ls >> r.tag_retries) &&
                (ls >> r.relands) && (ls >> r.reason) && (ls >> std::quoted(r.events));
      if (!ok) return fail("bad sortie");
      r.touchdown_W_m = {x, y};
      sorties.push_back(r);
    } else if (!kind.empty()) {
      return fail("unknown record '" + kind + "'");
    }
  }
  if (!header || !totals) return fail("incomplete carry");
  sorties_ = std::move(sorties);
  fired_ = std::move(fired);
  printed_ = sorties_.size();  // the earlier process printed them
  sortie_offset_ = sorties_.empty() ? 0 : sorties_.back().sortie;
  return true;
}

bool SortieReport::finished() const {
  // Done or alert, and 5 s of it: a vehicle that the failure detector stopped in the air is
  // still falling when the master reaches alert, and its impact belongs to the outcome.
  const bool end = last_state_ == static_cast<int32_t>(MasterState::kDone) ||
                   last_state_ == static_cast<int32_t>(MasterState::kAlert);
  return end && end_since_s_ >= 0 && last_t_s_ - end_since_s_ >= 5.0;
}

std::string SortieReport::SortieLine(const SortieRecord& r) {
  char line[512];
  std::string how = r.emergency ? "emergency landing" : r.fallback ? "GPS fallback" : r.vision ? "vision" : "GPS";
  if (r.tag_retries) how += ", " + std::to_string(r.tag_retries) + " tag-loss retries";
  if (r.relands) how += ", " + std::to_string(r.relands) + " re-landings";
  if (!r.on_pad) how += ", OFF THE PAD";
  if (r.reason) how += std::string(" (") + autonomy::ReasonName(static_cast<autonomy::Reason>(r.reason)) + ")";
  char charge[64] = "charge -";
  if (r.charge_s >= 0) std::snprintf(charge, sizeof charge, "charge %5.1f min", r.charge_s / 60.0);
  std::snprintf(line, sizeof line,
                "sortie %3d  flight %5.1f min  landing %.3f m (%+.3f, %+.3f) %s  battery %3.0f%% -> %3.0f%%  %s%s%s\n",
                r.sortie, (r.touchdown_s - r.takeoff_s) / 60.0, r.touchdown_W_m.norm(), r.touchdown_W_m.x(),
                r.touchdown_W_m.y(), charge, 100 * r.soc_takeoff, 100 * r.soc_landing, how.c_str(),
                r.events.empty() ? "" : "; events: ", r.events.c_str());
  return line;
}

void SortieReport::OnTickEnd(int64_t tick, const Graph&) {
  const auto& truth = *truth_;
  const auto& st = *status_;
  const auto& ps = *pilots_;
  const auto& nav = *nav_;
  const auto& target = *target_;
  const double t = static_cast<double>(tick) * 1e-3;
  last_t_s_ = t;
  truth_z_[static_cast<size_t>(tick) & 511] = truth.p_WB_m.z();
  if (vision_pad_ && vision_pad_->frame_t_ns != 0 && vision_pad_->frame_t_ns != last_frame_t_ns_) {
    last_frame_t_ns_ = vision_pad_->frame_t_ns;
    const int64_t ft = (vision_pad_->frame_t_ns + 500'000) / 1'000'000;
    if (ft >= 0 && ft <= tick && tick - ft < 512) {
      const double h = truth_z_[static_cast<size_t>(ft) & 511];  // the pad's surface is the ground, z = 0
      const double e = vision_pad_->frame_height_m - h;
      const int64_t bin = static_cast<int64_t>(std::floor(h / kHeightBinM));
      if (bin >= 0 && bin < static_cast<int64_t>(height_bins_.size())) {
        HeightBin& hb = height_bins_[static_cast<size_t>(bin)];
        ++hb.n;
        hb.sum_m += e;
        hb.sq_m2 += e * e;
      }
    }
  }
  const int32_t s = st.state;
  char line[512];
  if (ps.airborne && !airborne_ && !sortie_open_) {
    sortie_open_ = true;
    takeoff_s_ = t;
    sortie_events_.clear();
    if (!sorties_.empty() && sorties_.back().charge_s < 0) sorties_.back().charge_s = t - sorties_.back().touchdown_s;
    PrintPending();
  }
  airborne_ = ps.airborne;
  const bool contact = truth.leg_contact[0] || truth.leg_contact[1] || truth.leg_contact[2] || truth.leg_contact[3];
  if (contact && !in_contact_ && sortie_open_) contact_W_m_ = truth.p_WB_m.head<2>() - pad_;
  in_contact_ = contact;
  if (s != last_state_) {
    const auto to = static_cast<MasterState>(s);
    const auto cause = static_cast<MasterEvent>(st.last_event);
    if (last_state_ >= 0 && Notable(cause) && sortie_open_) {
      if (!sortie_events_.empty()) sortie_events_ += ", ";
      sortie_events_ += autonomy::MasterEventName(cause);
    }
    const bool landed = to == MasterState::kCharging || to == MasterState::kPaused || to == MasterState::kDone ||
                        to == MasterState::kAlert;
    if (landed && sortie_open_ && !ps.airborne) {
      sortie_open_ = false;
      SortieRecord r;
      r.sortie = st.sortie + sortie_offset_;
      r.takeoff_s = takeoff_s_;
      r.touchdown_s = t;
      r.touchdown_W_m = truth.p_WB_m.head<2>() - pad_;
      r.contact_W_m = contact_W_m_;
      r.on_pad = power_ && power_->on_pad;
      r.vision = ps.vision_landing;
      r.fallback = ps.fallback;
      r.emergency = cause == MasterEvent::kEmergencyDone;
      r.tag_retries = ps.tag_retries;
      r.relands = ps.relands;
      r.reason = ps.landing_reason;
      r.events = sortie_events_;
      r.soc_landing = power_ ? power_->soc : 0;
      sorties_.push_back(r);
    }
    if (to == MasterState::kTakeoff && power_) soc_takeoff_pending_ = power_->soc;
    std::snprintf(line, sizeof line, "  t=%8.2f s  %-14s <- %-18s (truth %.2f %.2f %.2f m)\n", t,
                  autonomy::MasterStateName(to), last_state_ < 0 ? "start" : autonomy::MasterEventName(cause),
                  truth.p_WB_m.x(), truth.p_WB_m.y(), truth.p_WB_m.z());
    const bool off_nominal = to == MasterState::kAlert || to == MasterState::kEmergency || to == MasterState::kHold;
    if (verbose_ || off_nominal) events_ += line;
    if (landed && !sorties_.empty() && sorties_.back().touchdown_s == t) sorties_.back().soc_takeoff = soc_takeoff_pending_;
    last_state_ = s;
    const bool end = s == static_cast<int32_t>(MasterState::kDone) || s == static_cast<int32_t>(MasterState::kAlert);
    end_since_s_ = end ? t : -1.0;
    if (end) PrintPending();
  }
  if (faults_ && faults_->fired_mask != fired_mask_) {
    const uint64_t fresh = faults_->fired_mask & ~fired_mask_;
    for (int32_t i = 0; i < 64; ++i) {
      if (fresh & (uint64_t{1} << i)) fired_.push_back({i, t, faults_->phase, faults_->sortie});
    }
    fired_mask_ = faults_->fired_mask;
  }
  max_distance_m_ = std::max(max_distance_m_, (truth.p_WB_m.head<2>() - pad_).norm());
  if (crashed_) {
    double fastest = 0;
    for (double w : truth.rotor_radps) fastest = std::max(fastest, std::abs(w));
    if (fastest > 100.0) motors_after_crash_s_ += 1e-3;  // well above a stopped rotor's coast
  }
  if (truth.crashed && !crashed_) {
    crashed_ = true;
    std::snprintf(line, sizeof line, "  t=%8.2f s  CRASH: impact %.2f m/s, tilt %.2f rad\n", t,
                  truth.crash_impact_mps, truth.crash_tilt_rad);
    events_ += line;
  }
  if (ps.airborne && (nav.status == 2 || nav.status == 3)) {
    const Eigen::Vector3d e = nav.p_WB_m - truth.p_WB_m;
    sq_h_ += e.head<2>().squaredNorm();
    sq_v_ += e.z() * e.z();
    sq_vel_ += (nav.v_W_mps - truth.v_W_mps).squaredNorm();
    const Eigen::Vector3d z_est = nav.q_WB * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d z_true = truth.q_WB * Eigen::Vector3d::UnitZ();
    const double tilt = std::acos(std::clamp(z_est.dot(z_true), -1.0, 1.0));
    sq_tilt_ += tilt * tilt;
    const double dyaw = std::remainder(estimator::Yaw(nav.q_WB) - estimator::Yaw(truth.q_WB), 2 * M_PI);
    sq_yaw_ += dyaw * dyaw;
    ++n_est_;
  }
  if (s == static_cast<int32_t>(MasterState::kMission) && target.active) {
    sq_track_ += (target.p_ref_W_m - nav.p_WB_m).squaredNorm();
    ++n_track_;
  }
  if (trace_every_ > 0 && tick % trace_every_ == 0) {
    std::snprintf(line, sizeof line,
                  "  t=%8.2f %-14s truth %7.2f %7.2f %6.2f  est %7.2f %7.2f %6.2f  ref %7.2f %7.2f %6.2f"
                  "  dv %5.2f %5.2f m/s  dtilt %5.2f deg  dyaw %6.2f deg\n",
                  t, autonomy::MasterStateName(static_cast<MasterState>(s)), truth.p_WB_m.x(), truth.p_WB_m.y(),
                  truth.p_WB_m.z(), nav.p_WB_m.x(), nav.p_WB_m.y(), nav.p_WB_m.z(), target.p_ref_W_m.x(),
                  target.p_ref_W_m.y(), target.p_ref_W_m.z(), nav.v_W_mps.x() - truth.v_W_mps.x(),
                  nav.v_W_mps.y() - truth.v_W_mps.y(), std::acos(std::clamp((nav.q_WB * Eigen::Vector3d::UnitZ()).dot(truth.q_WB * Eigen::Vector3d::UnitZ()), -1.0, 1.0)) * 180.0 / M_PI,
                  std::remainder(estimator::Yaw(nav.q_WB) - estimator::Yaw(truth.q_WB), 2 * M_PI) * 180.0 / M_PI);
    events_ += line;
  }
}

void SortieReport::PrintPending() {
  for (; printed_ < sorties_.size(); ++printed_) events_ += SortieLine(sorties_[printed_]);
}

std::string SortieReport::TakeEvents() {
  std::string e;
  e.swap(events_);
  return e;
}

double SortieReport::est_horizontal_rmse_m() const { return Rms(sq_h_, n_est_); }
double SortieReport::est_vertical_rmse_m() const { return Rms(sq_v_, n_est_); }
double SortieReport::est_velocity_rmse_mps() const { return Rms(sq_vel_, n_est_); }
double SortieReport::est_tilt_rmse_rad() const { return Rms(sq_tilt_, n_est_); }
double SortieReport::est_yaw_rmse_rad() const { return Rms(sq_yaw_, n_est_); }
double SortieReport::tracking_rmse_m() const { return Rms(sq_track_, n_track_); }

std::string SortieReport::ProgressLine() const {
  char line[160];
  std::snprintf(line, sizeof line, "sortie %d, %s, battery %.0f%%", status_->sortie + sortie_offset_,
                autonomy::MasterStateName(static_cast<MasterState>(status_->state)), health_ ? 100 * health_->soc : 0.0);
  return line;
}

std::string SortieReport::SortieTable() const {
  std::string out;
  for (const SortieRecord& r : sorties_) out += SortieLine(r);
  return out;
}

namespace {
struct Ellipse {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  double major = 0, minor = 0;
};
Ellipse TwoSigma(const std::vector<SortieRecord>& rs) {
  Ellipse e;
  if (rs.empty()) return e;
  for (const auto& r : rs) e.mean += r.touchdown_W_m / static_cast<double>(rs.size());
  if (rs.size() < 2) return e;
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  for (const auto& r : rs) c += (r.touchdown_W_m - e.mean) * (r.touchdown_W_m - e.mean).transpose();
  c /= static_cast<double>(rs.size() - 1);
  const double tr = c.trace() / 2, det = c.determinant();
  const double d = std::sqrt(std::max(0.0, tr * tr - det));
  e.major = 2 * std::sqrt(std::max(0.0, tr + d));
  e.minor = 2 * std::sqrt(std::max(0.0, tr - d));
  return e;
}
}  // namespace

std::string SortieReport::Json(double sim_s, double wall_s, uint64_t seed, const std::string& digest) const {
  std::string j = "{\n";
  char b[512];
  int off_pad = 0, emergencies = 0, fallbacks = 0;
  for (const auto& r : sorties_) {
    off_pad += !r.on_pad;
    emergencies += r.emergency;
    fallbacks += r.fallback;
  }
  const Ellipse e = TwoSigma(sorties_);
  std::snprintf(b, sizeof b,
                "  \"seed\": %llu,\n  \"simulated_s\": %.3f,\n  \"wall_s\": %.3f,\n  \"speedup\": %.1f,\n"
                "  \"sorties\": %zu,\n  \"landed_off_pad\": %d,\n  \"emergency_landings\": %d,\n"
                "  \"gps_fallbacks\": %d,\n  \"crashed\": %s,\n  \"final_state\": \"%s\",\n"
                "  \"touchdown_2sigma_m\": {\"major\": %.4f, \"minor\": %.4f, \"mean_x\": %.4f, \"mean_y\": %.4f},\n"
                "  \"charge_cycles\": %d,\n  \"boots\": %d,\n  \"digest\": \"%s\",\n",
                static_cast<unsigned long long>(seed), sim_s, wall_s, sim_s / std::max(wall_s, 1e-9), sorties_.size(),
                off_pad, emergencies, fallbacks, crashed_ ? "true" : "false",
                autonomy::MasterStateName(static_cast<MasterState>(status_->state)), e.major, e.minor, e.mean.x(),
                e.mean.y(), status_->charge_cycles, boot_, digest.c_str());
  j += b;
  std::snprintf(b, sizeof b,
                "  \"alert_reason\": \"%s\",\n  \"failure_reason\": %d,\n  \"max_distance_m\": %.3f,\n"
                "  \"motors_after_crash_s\": %.3f,\n  \"data_lost\": %lld,\n  \"driver_errors\": %lld,\n"
                "  \"fence_radius_m\": %.1f,\n  \"faults_fired\": [",
                status_->state == static_cast<int32_t>(MasterState::kAlert)
                    ? autonomy::ReasonName(static_cast<autonomy::Reason>(status_->alert_reason))
                    : "",
                status_->failure_reason, max_distance_m_, motors_after_crash_s_, static_cast<long long>(data_lost()),
                static_cast<long long>(driver_errors()), pilots_->fence_radius_m);
  j += b;
  for (size_t i = 0; i < fired_.size(); ++i) {
    std::snprintf(b, sizeof b, "%s{\"index\": %d, \"t_s\": %.3f, \"phase\": \"%s\", \"sortie\": %d}", i ? ", " : "",
                  fired_[i].index, fired_[i].t_s, sim::PhaseNames()[fired_[i].phase].c_str(), fired_[i].sortie);
    j += b;
  }
  j += "],\n  \"bundle_height_error\": [";
  bool first_bin = true;
  for (size_t i = 0; i < height_bins_.size(); ++i) {
    const HeightBin& h = height_bins_[i];
    if (h.n == 0) continue;
    std::snprintf(b, sizeof b, "%s{\"from_m\": %.1f, \"n\": %lld, \"sum_m\": %.6g, \"sum_sq_m2\": %.6g}",
                  first_bin ? "" : ", ", i * kHeightBinM, static_cast<long long>(h.n), h.sum_m, h.sq_m2);
    first_bin = false;
    j += b;
  }
  j += "],\n  \"sortie\": [\n";
  for (size_t i = 0; i < sorties_.size(); ++i) {
    const SortieRecord& r = sorties_[i];
    std::snprintf(b, sizeof b,
                  "    {\"sortie\": %d, \"takeoff_s\": %.2f, \"touchdown_s\": %.2f, \"flight_s\": %.2f, "
                  "\"touchdown_x_m\": %.4f, \"touchdown_y_m\": %.4f, \"miss_m\": %.4f, \"contact_x_m\": %.4f, "
                  "\"contact_y_m\": %.4f, \"charge_s\": %.1f, "
                  "\"soc_takeoff\": %.4f, \"soc_landing\": %.4f, \"on_pad\": %s, \"vision\": %s, "
                  "\"fallback\": %s, \"emergency\": %s, \"tag_retries\": %d, \"relands\": %d, \"events\": \"%s\"}%s\n",
                  r.sortie, r.takeoff_s, r.touchdown_s, r.touchdown_s - r.takeoff_s, r.touchdown_W_m.x(),
                  r.touchdown_W_m.y(), r.touchdown_W_m.norm(), r.contact_W_m.x(), r.contact_W_m.y(), r.charge_s, r.soc_takeoff, r.soc_landing,
                  r.on_pad ? "true" : "false", r.vision ? "true" : "false", r.fallback ? "true" : "false",
                  r.emergency ? "true" : "false", r.tag_retries, r.relands, r.events.c_str(),
                  i + 1 < sorties_.size() ? "," : "");
    j += b;
  }
  return j + "  ]\n}\n";
}

std::string SortieReport::Summary() const {
  std::string out;
  char line[512];
  double worst = 0, flight_s = 0;
  int off_pad = 0, emergencies = 0;
  for (const SortieRecord& r : sorties_) {
    worst = std::max(worst, r.touchdown_W_m.norm());
    flight_s += r.touchdown_s - r.takeoff_s;
    off_pad += !r.on_pad;
    emergencies += r.emergency;
  }
  const Ellipse e = TwoSigma(sorties_);
  std::snprintf(line, sizeof line,
                "sorties landed: %zu (%.1f min in the air), off the pad %d, emergency landings %d, worst "
                "touch-down %.2f m from the pad centre%s\n",
                sorties_.size(), flight_s / 60.0, off_pad, emergencies, worst, crashed_ ? ", CRASHED" : "");
  out += line;
  if (sorties_.size() >= 2) {
    std::snprintf(line, sizeof line, "touch-down 2σ ellipse: %.3f × %.3f m, mean (%+.3f, %+.3f) m; charge cycles %d\n",
                  e.major, e.minor, e.mean.x(), e.mean.y(), status_->charge_cycles);
    out += line;
  }
  std::snprintf(line, sizeof line, "final state: %s\n", autonomy::MasterStateName(static_cast<MasterState>(status_->state)));
  out += line;
  std::snprintf(line, sizeof line,
                "estimator vs truth (airborne RMSE): horizontal %.3f m, vertical %.3f m, velocity %.3f m/s, "
                "tilt %.3f deg, yaw %.3f deg\n",
                est_horizontal_rmse_m(), est_vertical_rmse_m(), est_velocity_rmse_mps(),
                est_tilt_rmse_rad() * 180 / M_PI, est_yaw_rmse_rad() * 180 / M_PI);
  out += line;
  std::snprintf(line, sizeof line, "tracking on the estimate (mission RMSE): %.3f m\n", tracking_rmse_m());
  out += line;
  out += BundleHeightLine();
  return out;
}

}  // namespace roost::app
