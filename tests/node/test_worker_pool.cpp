#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "confgate/node/worker_pool.hpp"

namespace {
using confgate::node::WorkerPool;
using namespace std::chrono_literals;

struct Job {
  int value = 0;
};

// A job that waits until opened: a plugin that hangs for as long as the test says.
class Latch {
 public:
  void wait() {
    std::unique_lock lock(m_);
    entered_ = true;
    cv_.notify_all();
    cv_.wait(lock, [this] { return open_; });
  }
  void wait_entered() {
    std::unique_lock lock(m_);
    cv_.wait(lock, [this] { return entered_; });
  }
  void open() {
    std::lock_guard lock(m_);
    open_ = true;
    cv_.notify_all();
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool entered_ = false, open_ = false;
};

template <typename Predicate>
bool eventually(Predicate p, std::chrono::milliseconds within = 5s) {
  const auto end = std::chrono::steady_clock::now() + within;
  while (!p()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

TEST(WorkerPool, EachLaneKeepsItsOrderAndNeverRunsTwiceAtOnce) {
  constexpr std::size_t kLanes = 50, kJobs = 200;
  std::array<std::vector<int>, kLanes> seen;
  std::array<std::atomic<int>, kLanes> inside{};
  std::atomic<int> overlaps{0};
  WorkerPool<Job> pool(kLanes, 8, 4, [&](std::size_t lane, const Job& j) {
    if (inside[lane].fetch_add(1) != 0) ++overlaps;
    seen[lane].push_back(j.value);  // unsynchronised on purpose: one worker per lane at a time
    inside[lane].fetch_sub(1);
  });
  for (int i = 0; i < static_cast<int>(kJobs); ++i)
    for (std::size_t lane = 0; lane < kLanes; ++lane)
      while (!pool.push(lane, Job{i})) std::this_thread::yield();  // full: the workers catch up
  ASSERT_TRUE(pool.stop(1s));
  EXPECT_EQ(overlaps.load(), 0);
  for (const auto& s : seen) {
    ASSERT_EQ(s.size(), kJobs);
    for (std::size_t i = 0; i < kJobs; ++i) ASSERT_EQ(s[i], static_cast<int>(i));
  }
}

TEST(WorkerPool, LanesTakeTurnsSoABusyLaneCannotStarveTheOthers) {
  Latch first;
  std::mutex m;
  std::vector<std::size_t> order;
  WorkerPool<Job> pool(2, 32, 1, [&](std::size_t lane, const Job& j) {
    if (lane == 0 && j.value == 0) first.wait();
    std::lock_guard lock(m);
    order.push_back(lane);
  });
  ASSERT_TRUE(pool.push(0, Job{0}));
  first.wait_entered();
  for (int i = 1; i < 32; ++i) ASSERT_TRUE(pool.push(0, Job{i}));
  ASSERT_TRUE(pool.push(1, Job{0}));  // behind 31 jobs of lane 0
  first.open();
  ASSERT_TRUE(pool.stop(1s));
  ASSERT_EQ(order.size(), 33u);
  EXPECT_EQ(order[0], 0u);
  EXPECT_EQ(order[1], 1u);  // lane 1's turn comes right after the job that was running
}

TEST(WorkerPool, AFullLaneRefusesAndTheOthersStillQueue) {
  Latch hang;
  std::atomic<int> ran{0};
  WorkerPool<Job> pool(2, 4, 2, [&](std::size_t lane, const Job& j) {
    if (lane == 0 && j.value == 0) hang.wait();
    ++ran;
  });
  ASSERT_TRUE(pool.push(0, Job{0}));
  hang.wait_entered();
  for (int i = 1; i <= 4; ++i) EXPECT_TRUE(pool.push(0, Job{i}));
  EXPECT_FALSE(pool.push(0, Job{5}));  // 4 queued behind the hung one: refused, the caller counts it
  EXPECT_EQ(pool.queued(0), 4u);
  for (int i = 0; i < 10; ++i)
    while (!pool.push(1, Job{i})) std::this_thread::yield();
  EXPECT_TRUE(eventually([&] { return ran.load() == 10; }));  // lane 1 ran on the other worker
  hang.open();
  ASSERT_TRUE(pool.stop(1s));
  EXPECT_EQ(ran.load(), 15);
}

TEST(WorkerPool, AStuckWorkerIsReplacedSoOtherLanesGoOnAndRetiresWhenItReturns) {
  Latch hang;
  std::atomic<int> lane1{0};
  WorkerPool<Job> pool(2, 8, 1, [&](std::size_t lane, const Job&) {
    if (lane == 0)
      hang.wait();
    else
      ++lane1;
  });
  ASSERT_TRUE(pool.push(0, Job{}));
  hang.wait_entered();
  ASSERT_TRUE(pool.push(1, Job{}));
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(lane1.load(), 0);             // the only worker is stuck in lane 0
  EXPECT_EQ(pool.replace_stuck(1h), 0u);  // within its budget: not stuck yet
  EXPECT_EQ(pool.replace_stuck(10ms), 1u);
  EXPECT_EQ(pool.replace_stuck(10ms), 0u);  // already replaced
  EXPECT_TRUE(eventually([&] { return lane1.load() == 1; }));
  EXPECT_EQ(pool.threads(), 2u);
  hang.open();
  EXPECT_TRUE(eventually([&] { return pool.threads() == 1; }));  // the retired worker ended
  ASSERT_TRUE(pool.push(1, Job{}));
  EXPECT_TRUE(eventually([&] { return lane1.load() == 2; }));
  EXPECT_TRUE(pool.stop(1s));
}

TEST(WorkerPool, EveryHangGetsASpareHoweverManyCameBefore) {
  // One worker, two lanes: at most one spare at a time. Retired workers that
  // ended give their slot back, so the fifth hang is covered as the first was.
  std::atomic<int> lane1{0};
  std::mutex m;
  std::condition_variable cv;
  int released = 0;
  WorkerPool<Job> pool(2, 8, 1, [&](std::size_t lane, const Job& j) {
    if (lane == 1) {
      ++lane1;
      return;
    }
    std::unique_lock lock(m);
    cv.wait(lock, [&] { return released > j.value; });
  });
  for (int hang = 0; hang < 5; ++hang) {
    SCOPED_TRACE(hang);
    ASSERT_TRUE(pool.push(0, Job{hang}));
    std::this_thread::sleep_for(20ms);
    EXPECT_EQ(pool.replace_stuck(5ms), 1u);
    ASSERT_TRUE(pool.push(1, Job{}));
    EXPECT_TRUE(eventually([&] { return lane1.load() == hang + 1; }));  // the spare serves lane 1
    {
      std::lock_guard lock(m);
      ++released;
    }
    cv.notify_all();
    EXPECT_TRUE(eventually([&] { return pool.threads() == 1; }));
  }
  EXPECT_TRUE(pool.stop(1s));
}

TEST(WorkerPool, StopRunsWhatIsQueuedAndReportsAWorkerThatNeverReturns) {
  auto hang = std::make_shared<Latch>();
  std::atomic<int> ran{0};
  auto* pool = new WorkerPool<Job>(2, 8, 2, [hang, &ran](std::size_t lane, const Job&) {
    if (lane == 0) hang->wait();
    ++ran;
  });
  ASSERT_TRUE(pool->push(0, Job{}));
  hang->wait_entered();
  ASSERT_TRUE(pool->push(0, Job{1}));  // queued behind the hung job
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(pool->push(1, Job{i}));
  EXPECT_FALSE(pool->stop(20ms));
  EXPECT_EQ(ran.load(), 8);            // lane 1's queue ran before the pool ended
  EXPECT_FALSE(pool->push(1, Job{}));  // stopped
  hang->open();                        // the detached worker returns into the pool, still alive
  EXPECT_TRUE(eventually([&] { return ran.load() == 9; }));
  std::this_thread::sleep_for(50ms);  // let it leave run() before the pool goes
  EXPECT_EQ(ran.load(), 9);           // ...without running lane 0's queued job for an owner that gave up
  delete pool;
}

TEST(WorkerPool, RefusesAnEmptyConfiguration) {
  const auto noop = [](std::size_t, const Job&) {};
  EXPECT_THROW(WorkerPool<Job>(0, 8, 1, noop), std::invalid_argument);
  EXPECT_THROW(WorkerPool<Job>(1, 0, 1, noop), std::invalid_argument);
  EXPECT_THROW(WorkerPool<Job>(1, 8, 0, noop), std::invalid_argument);
  EXPECT_GE(confgate::node::pool_size(0), 1u);
  EXPECT_EQ(confgate::node::pool_size(3), 3u);
}

}  // namespace
