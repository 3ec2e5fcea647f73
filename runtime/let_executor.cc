#include "runtime/let_executor.h"

#include <stdexcept>
#include <string>

namespace roost {

LetExecutor::LetExecutor(int threads) {
  for (auto& r : ring_) r.store(-1, std::memory_order_relaxed);
  for (int i = 0; i < threads; ++i) workers_.emplace_back([this] { WorkerLoop(); });
}

LetExecutor::~LetExecutor() {
  for (int i = 0; i < registered_; ++i) Wait(i);
  stop_.store(true, std::memory_order_release);
  // Wake every sleeper: they wait for head_ to change, so bump it past any value they saw.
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
  s.done.store(1, std::memory_order_relaxed);
  return registered_++;
}

void LetExecutor::Release(int id) {
  Slot& s = slots_[id];
  ++released_;
  if (workers_.empty()) {
    s.run(s.arg);
    return;
  }
  s.done.store(0, std::memory_order_relaxed);
  const uint32_t h = head_.load(std::memory_order_relaxed);
  ring_[h % kMaxJobs].store(id, std::memory_order_relaxed);
  // Release: the latched inputs, the slot and the ring entry are visible to the claiming worker.
  head_.store(h + 1, std::memory_order_release);
  head_.notify_one();
}

bool LetExecutor::Wait(int id) {
  Slot& s = slots_[id];
  if (s.done.load(std::memory_order_acquire) != 0) return false;
  ++waits_;
  // A short spin first: a job near its end is cheaper to wait for than to sleep on.
  for (int i = 0; i < 2000; ++i) {
    if (s.done.load(std::memory_order_acquire) != 0) return true;
  }
  while (s.done.load(std::memory_order_acquire) == 0) s.done.wait(0, std::memory_order_acquire);
  return true;
}

void LetExecutor::WorkerLoop() {
  for (;;) {
    const uint32_t h = head_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_acquire)) return;
    uint32_t t = tail_.load(std::memory_order_relaxed);
    if (t == h) {
      head_.wait(h, std::memory_order_acquire);
      continue;
    }
    const int id = ring_[t % kMaxJobs].load(std::memory_order_relaxed);
    if (!tail_.compare_exchange_weak(t, t + 1, std::memory_order_acq_rel)) continue;
    Slot& s = slots_[id];
    s.run(s.arg);
    s.done.store(1, std::memory_order_release);
    s.done.notify_one();
  }
}

}  // namespace roost
