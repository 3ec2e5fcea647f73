// The I/O facility's tick semantics: when a job's result is taken up is defined by ticks in the
// inline and lockstep modes whatever the job's duration, and never before its deadline in any
// mode; jobs run in order; exceptions are counted; destruction runs what is queued. Slow jobs
// are held on a latch the test opens, never timed.
#include "runtime/io_facility.h"

#include <atomic>
#include <future>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace roost {
namespace {

// A job that blocks until the test opens the latch.
struct Latch {
  std::promise<void> p;
  std::shared_future<void> f = p.get_future().share();
  void Open() { p.set_value(); }
};

TEST(IoFacility, InlineTakesTheResultUpAtTheDeadlineExactly) {
  IoFacility io(IoFacility::Mode::kInline);
  int value = 0;
  IoFacility::Ticket t = io.Post(100, 5, [&] { value = 7; });
  EXPECT_EQ(value, 7);  // ran when posted
  for (int64_t k = 100; k < 105; ++k) EXPECT_FALSE(io.Ready(&t, k)) << k;
  EXPECT_TRUE(io.Ready(&t, 105));
  EXPECT_EQ(io.stats().lockstep_waits, 0);
}

TEST(IoFacility, LockstepWaitsAtTheDeadlineForASlowJob) {
  IoFacility io(IoFacility::Mode::kLockstep);
  Latch latch;
  std::atomic<bool> ran{false};
  IoFacility::Ticket t = io.Post(0, 3, [&] {
    latch.f.wait();
    ran = true;
  });
  for (int64_t k = 0; k < 3; ++k) EXPECT_FALSE(io.Ready(&t, k));
  EXPECT_FALSE(ran);
  // The deadline: Ready waits for the job; open the latch from another thread.
  std::thread opener([&] { latch.Open(); });
  EXPECT_TRUE(io.Ready(&t, 3));
  EXPECT_TRUE(ran);
  opener.join();
  EXPECT_LE(io.stats().lockstep_waits, 1);  // 1 unless the opener won the race
}

TEST(IoFacility, LockstepAFastJobIsStillTakenUpOnlyAtItsDeadline) {
  IoFacility io(IoFacility::Mode::kLockstep);
  IoFacility::Ticket t = io.Post(10, 50, [] {});
  io.Drain();  // finished long before its deadline
  EXPECT_FALSE(io.Ready(&t, 59));
  EXPECT_TRUE(io.Ready(&t, 60));
  EXPECT_EQ(io.stats().lockstep_waits, 0);
}

TEST(IoFacility, RealtimeNeverWaitsAndCountsALateJob) {
  IoFacility io(IoFacility::Mode::kRealtime);
  Latch latch;
  IoFacility::Ticket t = io.Post(0, 2, [&] { latch.f.wait(); });
  // Past its deadline and still running: not ready, the tick goes on, counted late once.
  for (int64_t k = 0; k < 1000; ++k) EXPECT_FALSE(io.Ready(&t, k));
  EXPECT_TRUE(t.late);
  EXPECT_EQ(io.stats().late, 1);
  latch.Open();
  io.Drain();
  EXPECT_TRUE(io.Ready(&t, 1000));
  // A job done before its deadline is still taken up only at it.
  IoFacility::Ticket u = io.Post(2000, 50, [] {});
  io.Drain();
  EXPECT_FALSE(io.Ready(&u, 2049));
  EXPECT_TRUE(io.Ready(&u, 2050));
  EXPECT_FALSE(u.late);
}

TEST(IoFacility, JobsRunInTheOrderPosted) {
  for (auto mode : {IoFacility::Mode::kInline, IoFacility::Mode::kLockstep, IoFacility::Mode::kRealtime}) {
    IoFacility io(mode);
    std::vector<int> order;  // written by the I/O thread only, read after Drain
    for (int i = 0; i < 200; ++i) io.Post(i, 1, [&order, i] { order.push_back(i); });
    io.Drain();
    ASSERT_EQ(order.size(), 200u);
    for (int i = 0; i < 200; ++i) EXPECT_EQ(order[i], i);
  }
}

TEST(IoFacility, AThrowingJobIsCountedAndTheNextOneStillRuns) {
  IoFacility io(IoFacility::Mode::kLockstep);
  IoFacility::Ticket a = io.Post(0, 1, [] { throw std::runtime_error("disk on fire"); });
  bool ran = false;
  IoFacility::Ticket b = io.Post(0, 1, [&] { ran = true; });
  EXPECT_TRUE(io.Ready(&a, 1));
  EXPECT_TRUE(io.Ready(&b, 1));
  EXPECT_TRUE(ran);
  EXPECT_EQ(io.stats().exceptions, 1);
  EXPECT_EQ(io.stats().last_exception, "disk on fire");
}

TEST(IoFacility, DestructionRunsWhatIsQueued) {
  std::atomic<int> ran{0};
  {
    IoFacility io(IoFacility::Mode::kRealtime);
    for (int i = 0; i < 50; ++i) io.Post(i, 1, [&] { ++ran; });
  }
  EXPECT_EQ(ran, 50);
}

TEST(IoFacility, AnInvalidTicketIsNeverReady) {
  IoFacility io(IoFacility::Mode::kInline);
  IoFacility::Ticket none;
  EXPECT_FALSE(io.Ready(&none, 1'000'000));
}

}  // namespace
}  // namespace roost
