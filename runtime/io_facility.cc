#include "runtime/io_facility.h"

#include <exception>

namespace roost {

IoFacility::IoFacility(Mode mode) : mode_(mode) {
  if (mode_ != Mode::kInline) thread_ = std::thread([this] { Loop(); });
}

IoFacility::~IoFacility() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  work_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void IoFacility::Run(uint64_t id, Job& job) {
  try {
    job();
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mu_);
    ++stats_.exceptions;
    stats_.last_exception = e.what();
  } catch (...) {
    std::lock_guard<std::mutex> lock(mu_);
    ++stats_.exceptions;
    stats_.last_exception = "a non-standard exception";
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    done_.store(id, std::memory_order_release);
  }
  done_cv_.notify_all();
}

void IoFacility::Loop() {
  for (;;) {
    std::pair<uint64_t, Job> item;
    {
      std::unique_lock<std::mutex> lock(mu_);
      work_cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, and everything posted has run
      item = std::move(queue_.front());
      queue_.pop_front();
    }
    Run(item.first, item.second);
  }
}

IoFacility::Ticket IoFacility::Post(int64_t tick, int64_t deadline_ticks, Job job) {
  Ticket t;
  t.id = ++next_id_;
  t.due_tick = tick + (deadline_ticks < 1 ? 1 : deadline_ticks);
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++stats_.jobs;
    if (mode_ != Mode::kInline) queue_.emplace_back(t.id, std::move(job));
  }
  if (mode_ == Mode::kInline) {
    Run(t.id, job);
  } else {
    work_cv_.notify_one();
  }
  return t;
}

bool IoFacility::Ready(Ticket* t, int64_t tick) {
  if (!t->valid() || tick < t->due_tick) return false;
  if (Finished(t->id)) return true;
  if (mode_ == Mode::kRealtime) {
    if (!t->late) {
      t->late = true;
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.late;
    }
    return false;
  }
  std::unique_lock<std::mutex> lock(mu_);
  ++stats_.lockstep_waits;
  done_cv_.wait(lock, [&] { return Finished(t->id); });
  return true;
}

void IoFacility::Drain() {
  const uint64_t last = next_id_;
  std::unique_lock<std::mutex> lock(mu_);
  done_cv_.wait(lock, [&] { return Finished(last); });
}

IoFacility::Stats IoFacility::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

}  // namespace roost
