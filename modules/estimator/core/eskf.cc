// The delayed horizon and the output predictor: IMU samples buffered, measurements queued and
// fused at their validity time, corrections carried to "now" (eskf.h, "GPS latency").
#include "modules/estimator/core/eskf_internal.h"

#include <algorithm>

namespace roost::estimator {

using Eigen::Vector3d;

namespace {

// Fuses every pending measurement whose time the horizon has reached, oldest first; the
// corrections made (updates and resets) are accumulated in *dx for the output predictor.
bool FuseDue(const EskfParams& p, EskfState* s, ErrVec* dx) {
  bool fused_any = false;
  while (s->pending_count > 0 && s->pending[0].t_ns <= s->t_ns) {
    FlushCovariance(p, s);
    const Pending m = s->pending[0];
    std::copy(s->pending.begin() + 1, s->pending.begin() + s->pending_count, s->pending.begin());
    --s->pending_count;
    const Nominal before = s->x;
    if (m.kind == kKindGps) FuseGps(p, m, s);
    if (m.kind == kKindBaro) FuseBaro(p, m, s);
    if (m.kind == kKindMag) FuseMag(p, m, s);
    if (m.kind == kKindPad) FusePad(p, m, s);
    if (m.kind == kKindFlow) FuseFlow(p, m, s);
    *dx += BoxMinus(s->x, before);
    fused_any = true;
  }
  return fused_any;
}

// Consumes the oldest buffered IMU sample at the delayed horizon.
bool ConsumeOldest(const EskfParams& p, EskfState* s, ErrVec* dx) {
  const ImuMeas m = RingAt(*s, 0);
  s->ring_head = (s->ring_head + 1) % kImuRing;
  --s->ring_count;
  const double dt = static_cast<double>(m.t_ns - s->t_ns) * 1e-9;
  if (dt > 0.0) {
    PropagateNominal(p, m, dt, &s->x);
    s->t_ns = m.t_ns;
    s->horizon_gyro_radps = m.gyro_radps;
    s->cov_acc_sum += m.accel_mps2;
    s->cov_gyro_sum += m.gyro_radps;
    if (++s->cov_n >= 5) FlushCovariance(p, s);
    s->drag_acc_sum += m.accel_mps2;
    s->drag_gyro_sum += m.gyro_radps;
    ++s->drag_n;
  }
  bool fused = false;
  if (s->drag_n >= p.drag_samples) {
    const Vector3d a = s->drag_acc_sum / s->drag_n, w = s->drag_gyro_sum / s->drag_n;
    s->drag_acc_sum.setZero();
    s->drag_gyro_sum.setZero();
    s->drag_n = 0;
    if (p.drag_fusion) {
      FlushCovariance(p, s);
      const Nominal before = s->x;
      if (FuseDrag(p, a, w, s)) {
        *dx += BoxMinus(s->x, before);
        fused = true;
      }
    }
  }
  return FuseDue(p, s, dx) || fused;
}

void SetOutputRates(const EskfParams& p, const ImuMeas& m, EskfState* s) {
  s->out_omega_I_radps = m.gyro_radps - s->out.b_g_radps;
  s->out_accel_W_mps2 = s->out.q_WI * (m.accel_mps2 - s->out.b_a_mps2) + GravityW(p);
}

// Carries a correction made at the horizon to the output predictor's "now": through the
// error-state transition over the delay (to first order what re-integrating the buffered
// samples would give, at a fraction of the cost); the other states are the filter's.
void TransferCorrection(const EskfParams& p, const ErrVec& dx, const ImuMeas& newest, EskfState* s) {
  const double D = static_cast<double>(s->out_t_ns - s->t_ns) * 1e-9;
  const Transition t = MakeTransition(p, s->x, newest.accel_mps2, newest.gyro_radps, D);
  const Vector3d dth = dx.segment<3>(kTh), dba = dx.segment<3>(kBa), dbg = dx.segment<3>(kBg);
  Nominal out = s->x;  // biases, calibrations, b_gps: as the filter has them now
  out.p_WI_m = s->out.p_WI_m + dx.segment<3>(kP) + D * dx.segment<3>(kV) + t.p_th * dth + t.p_ba * dba;
  out.v_W_mps = s->out.v_W_mps + dx.segment<3>(kV) + t.v_th * dth + t.v_ba * dba;
  out.q_WI = (s->out.q_WI * ExpQ(t.th_th * dth + t.th_bg * dbg)).normalized();
  s->out = out;
}

}  // namespace

void Repropagate(const EskfParams& p, EskfState* s) {
  s->out = s->x;
  s->out_t_ns = s->t_ns;
  for (int i = 0; i < s->ring_count; ++i) {
    const ImuMeas& m = RingAt(*s, i);
    PropagateNominal(p, m, static_cast<double>(m.t_ns - s->out_t_ns) * 1e-9, &s->out);
    s->out_t_ns = m.t_ns;
  }
}

namespace {

void PushRing(const ImuMeas& m, EskfState* s) {
  if (s->ring_count == kImuRing) {
    ++s->imu_overflow;  // the oldest sample is lost; the horizon skips it
    s->ring_head = (s->ring_head + 1) % kImuRing;
    --s->ring_count;
  }
  s->ring[(s->ring_head + s->ring_count) % kImuRing] = m;
  ++s->ring_count;
}

}  // namespace

void QueueMeasurement(const Pending& m, Sensor sensor, EskfState* s) { QueueMeasurement(m, &H(s, sensor), s); }

void QueueMeasurement(const Pending& m, SensorHealth* h, EskfState* s) {
  if (m.t_ns < s->t_ns) {
    ++h->late;  // the horizon already passed it: counted, never fused out of order
    return;
  }
  if (s->pending_count == kPendingCap) {
    ++s->pending_overflow;
    return;
  }
  // Sorted insertion: out-of-order arrivals within the delay window are fused in time order.
  int i = s->pending_count;
  while (i > 0 && s->pending[i - 1].t_ns > m.t_ns) {
    s->pending[i] = s->pending[i - 1];
    --i;
  }
  s->pending[i] = m;
  ++s->pending_count;
}

void AddImu(const EskfParams& p, const ImuMeas& raw, EskfState* s) {
  if (!Finite(raw.accel_mps2) || !Finite(raw.gyro_radps) || raw.accel_mps2.norm() > 400.0 ||
      raw.gyro_radps.norm() > 100.0) {
    ++s->imu_invalid;
    return;
  }
  // The IMU's scale factors from `roost calibrate extrinsics`, applied before anything uses the
  // sample, as PX4 applies its accelerometer calibration: the biases are then estimated on the
  // corrected readings. With none (0) the division leaves every bit as it was.
  ImuMeas m = raw;
  m.accel_mps2 = raw.accel_mps2.cwiseQuotient(Eigen::Vector3d::Ones() + p.calibration.accel_scale);
  m.gyro_radps = raw.gyro_radps.cwiseQuotient(Eigen::Vector3d::Ones() + p.calibration.gyro_scale);
  if (s->last_imu_t_ns >= 0 && m.t_ns <= s->last_imu_t_ns) {
    ++s->imu_out_of_order;
    return;
  }
  s->last_imu_t_ns = m.t_ns;
  if (s->status == Status::kUninitialised) return;  // not started, or in standby
  PushRing(m, s);
  if (s->status == Status::kInitialising) {
    // Keep only the delay window buffered: it becomes the output predictor's history.
    while (s->ring_count > 0 && RingAt(*s, 0).t_ns < m.t_ns - p.fusion_delay_ns) {
      s->ring_head = (s->ring_head + 1) % kImuRing;
      --s->ring_count;
    }
    s->win_acc_sum += m.accel_mps2;
    s->win_gyro_sum += m.gyro_radps;
    if (++s->win_n < 50) return;
    if (!Stationary(p, s->win_acc_sum / s->win_n, s->win_gyro_sum / s->win_n)) {
      ++s->init_restarts;
      RestartAveraging(m.t_ns, s);
      return;
    }
    s->init_n += s->win_n;
    s->init_acc_sum += s->win_acc_sum;
    s->init_gyro_sum += s->win_gyro_sum;
    s->win_n = 0;
    s->win_acc_sum.setZero();
    s->win_gyro_sum.setZero();
    if (m.t_ns - s->init_start_ns >= p.init_duration_ns) CompleteInit(p, m.t_ns, s);
    return;
  }
  if (!Running(*s)) return;
  bool corrected = false;
  ErrVec dx = ErrVec::Zero();
  while (s->ring_count > 0 && RingAt(*s, 0).t_ns <= m.t_ns - p.fusion_delay_ns) {
    corrected |= ConsumeOldest(p, s, &dx);
  }
  if (corrected && s->t_ns - s->out_resync_t_ns >= p.output_resync_ns) {
    // Exact resynchronisation: re-integrate the buffered samples from the corrected horizon,
    // so the first-order transfers in between cannot accumulate.
    Repropagate(p, s);
    s->out_resync_t_ns = s->t_ns;
  } else {
    PropagateNominal(p, m, static_cast<double>(m.t_ns - s->out_t_ns) * 1e-9, &s->out);
    s->out_t_ns = m.t_ns;
    if (corrected) TransferCorrection(p, dx, m, s);
  }
  SetOutputRates(p, m, s);
}
}  // namespace roost::estimator
