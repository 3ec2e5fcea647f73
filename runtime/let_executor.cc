#include "runtime/let_executor.h"

#include <chrono>
#include <stdexcept>
#include <string>

#include "runtime/wall_clock.h"

namespace roost {

LetExecutor::LetExecutor(int threads) {
  for (auto& r : ring_) r.store(-1, std::memory_order_relaxed);
  for (int i = 0; i < threads; ++i) workers_.emplace_back([this] { WorkerLoop(); });
}

LetExecutor::~LetExecutor() {
  for (int i = 0; i < registered_; ++i) Wait(i);
  stop_.store(true, std::memory_order_release);
  // Wake every sleeper: they wait for head_ to change. The ring is empty (every job was waited
  // for); a worker that reads the bumped head_ sees stop_ set, and RunOneQueued checks it after
  // its read of head_, so no one takes the bump for released jobs.
  head_.fetch_add(1u << 31, std::memory_order_acq_rel);
  head_.notify_all();
  for (auto& t : workers_) t.join();
}

int LetExecutor::Register(RunFn run, void* arg) {
  if (registered_ >= kMaxJobs) {
    throw std::runtime_error("LET executor: more than " + std::to_string(kMaxJobs) + " LET jobs");
  }
  Slot& s = slots_[registered_];
  s.run = run;
  s.arg = arg;
  return registered_++;
}

void LetExecutor::Release(int id) {
  Slot& s = slots_[id];
  ++released_;
  if (workers_.empty() || s.last_ns.load(std::memory_order_relaxed) < inline_below_ns_) {
    ++inline_runs_;
    s.state.store(kRunning, std::memory_order_relaxed);
    RunClaimed(s);
    return;
  }
  // Release: a worker may claim this job through a stale ring entry (one the tick thread ran
  // itself), synchronising on the state word rather than on head_; the latched inputs must be
  // visible to it either way.
  s.state.store(kQueued, std::memory_order_release);
  s.released_at_ns.store(WallClockNs(), std::memory_order_relaxed);
  const uint32_t h = head_.load(std::memory_order_relaxed);
  ring_[h % kMaxJobs].store(id, std::memory_order_relaxed);
  // Release: the latched inputs, the slot and the ring entry are visible to the claiming worker.
  head_.store(h + 1, std::memory_order_release);
  head_.notify_one();
}

bool LetExecutor::Wait(int id) {
  Slot& s = slots_[id];
  uint32_t v = s.state.load(std::memory_order_acquire);
  if (v == kIdle) return false;
  ++waits_;
  // Not started yet: cheaper to run it here than to wait for a worker to wake up.
  uint32_t queued = kQueued;
  if (v == kQueued && s.state.compare_exchange_strong(queued, kRunning, std::memory_order_acq_rel)) {
    ++taken_back_;
    RunClaimed(s);
    return true;
  }
  // Help while it runs: another queued job (released at the same tick, say) is better run here
  // than after this one.
  while (help_while_waiting_ && s.state.load(std::memory_order_acquire) != kIdle) {
    if (RunOneQueued(false)) {
      ++helped_;
    } else if (!HelpParts()) {
      break;
    }
  }
  // A short spin first: a job near its end is cheaper to wait for than to sleep on.
  for (int i = 0; i < 2000; ++i) {
    if (s.state.load(std::memory_order_acquire) == kIdle) return true;
  }
  while ((v = s.state.load(std::memory_order_acquire)) != kIdle) s.state.wait(v, std::memory_order_acquire);
  return true;
}

LetExecutor::JobTiming LetExecutor::timing(int id) const {
  const Slot& s = slots_[id];
  return {s.runs.load(std::memory_order_relaxed), s.total_ns.load(std::memory_order_relaxed),
          s.max_ns.load(std::memory_order_relaxed), s.queued_runs.load(std::memory_order_relaxed),
          s.queued_ns.load(std::memory_order_relaxed)};
}

void LetExecutor::RunClaimed(Slot& s) {
  const int64_t t0 = WallClockNs();
  if (workers_.empty()) {
    s.run(s.arg);  // inline: as if the module ran in the call order (nothing may throw; if it does, the caller sees it)
  } else {
    try {
      s.run(s.arg);
    } catch (...) {
      // Modules never throw (DESIGN.md); one that does must not take the process down from a
      // worker, nor leave the job running for ever. What it wrote before is published as usual.
      exceptions_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  int64_t t1 = WallClockNs();
  if (min_job_ns_ > 0 && t1 - t0 < min_job_ns_) {
    std::this_thread::sleep_for(std::chrono::nanoseconds(min_job_ns_ - (t1 - t0)));
    t1 = WallClockNs();
  }
  const int64_t d = t1 - t0;
  s.last_ns.store(d, std::memory_order_relaxed);
  s.runs.fetch_add(1, std::memory_order_relaxed);
  s.total_ns.fetch_add(d, std::memory_order_relaxed);
  if (d > s.max_ns.load(std::memory_order_relaxed)) s.max_ns.store(d, std::memory_order_relaxed);
  s.state.store(kIdle, std::memory_order_release);
  s.state.notify_all();
}

bool LetExecutor::RunOneQueued(bool from_worker) {
  for (;;) {
    const uint32_t h = head_.load(std::memory_order_acquire);
    // The destructor's wake-up moves head_ by 2^31 with no job behind it, after setting stop_;
    // a head_ read from that bump sees stop_ set (acquire), and must not be taken for work: a
    // worker that did walked 2^31 stale entries, then slept on a head_ that never moved again.
    if (stop_.load(std::memory_order_acquire)) return false;
    uint32_t t = tail_.load(std::memory_order_relaxed);
    if (t == h) return false;
    const int id = ring_[t % kMaxJobs].load(std::memory_order_relaxed);
    if (!tail_.compare_exchange_weak(t, t + 1, std::memory_order_acq_rel)) continue;
    Slot& s = slots_[id];
    uint32_t queued = kQueued;
    // The tick thread may have taken it back while it waited in the ring (a stale entry).
    if (!s.state.compare_exchange_strong(queued, kRunning, std::memory_order_acq_rel)) continue;
    if (from_worker) {
      s.queued_runs.fetch_add(1, std::memory_order_relaxed);
      s.queued_ns.fetch_add(WallClockNs() - s.released_at_ns.load(std::memory_order_relaxed),
                            std::memory_order_relaxed);
    }
    RunClaimed(s);
    return true;
  }
}

void LetExecutor::RunParts(int parts, PartFn fn, void* arg) const {
  bool idle = false;
  if (parts <= 1 || workers_.empty() ||
      !region_busy_.compare_exchange_strong(idle, true, std::memory_order_acquire)) {
    for (int k = 0; k < parts; ++k) fn(arg, k);
    return;
  }
  const uint32_t n = static_cast<uint32_t>(parts);
  const uint64_t gen = (region_word_.load(std::memory_order_relaxed) >> 32) + 1;
  // Closed first: a helper holding the last generation's word must fail its claim, not take a
  // part of this one with that generation's index.
  region_word_.store(gen << 32 | kClosed, std::memory_order_release);
  region_fn_.store(fn, std::memory_order_relaxed);
  region_arg_.store(arg, std::memory_order_relaxed);
  region_parts_.store(n, std::memory_order_relaxed);
  region_done_.store(0, std::memory_order_relaxed);
  region_word_.store(gen << 32, std::memory_order_release);  // open: part 0 is next
  uint64_t w = gen << 32;
  for (;;) {
    const uint32_t next = static_cast<uint32_t>(w);
    if (next >= n) break;
    if (region_word_.compare_exchange_weak(w, w + 1, std::memory_order_acq_rel, std::memory_order_relaxed)) {
      fn(arg, static_cast<int>(next));
      region_done_.fetch_add(1, std::memory_order_release);
      w = w + 1;
    }
  }
  // Every part is claimed; wait for the helpers' (short: one part each).
  while (region_done_.load(std::memory_order_acquire) < n) std::this_thread::yield();
  region_busy_.store(false, std::memory_order_release);
}

bool LetExecutor::HelpParts() const {
  uint64_t w = region_word_.load(std::memory_order_acquire);
  for (;;) {
    const uint32_t next = static_cast<uint32_t>(w);
    if (next == kClosed) return false;
    // This generation's fields: written before its word was opened (acquire above); if a newer
    // generation has begun since, the claim below fails.
    const PartFn fn = region_fn_.load(std::memory_order_relaxed);
    void* const arg = region_arg_.load(std::memory_order_relaxed);
    if (next >= region_parts_.load(std::memory_order_relaxed)) return false;
    if (region_word_.compare_exchange_weak(w, w + 1, std::memory_order_acq_rel, std::memory_order_acquire)) {
      fn(arg, static_cast<int>(next));
      parts_helped_.fetch_add(1, std::memory_order_relaxed);
      region_done_.fetch_add(1, std::memory_order_release);
      return true;
    }
  }
}

void LetExecutor::WorkerLoop() {
  for (;;) {
    if (stop_.load(std::memory_order_acquire)) return;
    if (RunOneQueued(true) || HelpParts()) continue;
    const uint32_t h = head_.load(std::memory_order_acquire);
    if (tail_.load(std::memory_order_relaxed) != h) continue;
    const int64_t spin_ns = idle_spin_ns_.load(std::memory_order_relaxed);
    if (spin_ns > 0) {
      // Yielding, so that on a machine with as many cores as threads the tick thread still runs.
      const int64_t until = WallClockNs() + spin_ns;
      while (head_.load(std::memory_order_acquire) == h && !stop_.load(std::memory_order_acquire) &&
             WallClockNs() < until) {
        if (HelpParts()) continue;
        std::this_thread::yield();
      }
      if (head_.load(std::memory_order_acquire) != h) continue;
    }
    head_.wait(h, std::memory_order_acquire);
  }
}

}  // namespace roost
