// A fixed pool of worker threads serving many lanes (a gate's namespaces).
//
// - Each lane has a bounded FIFO of jobs. A lane is run by at most one
//   worker at a time, so its jobs keep their order; lanes take turns one job
//   at a time, so a busy lane cannot starve the others.
// - A job that does not return (a hung plugin) holds its worker, never its
//   lane's neighbours: replace_stuck() retires that worker and starts a
//   spare, so the other lanes keep their share of the cores. The retired
//   worker exits when its job returns. At most one thread per lane beyond
//   the pool's size, the worst case of a thread per lane.
// - push() and the workers' loop never allocate or throw: the queues and
//   the ready list are sized at construction.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace confgate::node {

/// Threads for a pool of `requested` (0 = one per core).
inline std::size_t pool_size(std::size_t requested) noexcept {
  if (requested > 0) return requested;
  return std::max<std::size_t>(1, std::thread::hardware_concurrency());
}

template <typename Job>
class WorkerPool {
 public:
  /// Runs on a worker thread, one job at a time per lane; must not throw.
  using Handler = std::function<void(std::size_t lane, const Job& job)>;

  /// Throws std::invalid_argument on zero lanes, capacity or workers, and
  /// std::system_error when a thread cannot start.
  WorkerPool(std::size_t lanes, std::size_t capacity, std::size_t workers, Handler handler)
      : handler_(std::move(handler)), lanes_(lanes), ready_(lanes), workers_wanted_(workers) {
    if (lanes == 0 || capacity == 0 || workers == 0)
      throw std::invalid_argument("a worker pool needs at least one lane, one queue slot and one worker");
    for (auto& lane : lanes_) lane.jobs.resize(capacity);
    workers_.reserve(workers + lanes);  // every spare replace_stuck() may start: no reallocation under the lock
    std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < workers; ++i) start_worker();
  }
  ~WorkerPool() { stop(std::chrono::seconds(1)); }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Queues a job on its lane; false when the lane's queue is full (the
  /// lane's jobs are far behind: a slow or hung job) or the pool stopped.
  bool push(std::size_t lane, const Job& job) noexcept {
    {
      std::lock_guard lock(mutex_);
      Lane& l = lanes_[lane];
      if (quit_ || l.count == l.jobs.size()) return false;
      l.jobs[(l.head + l.count) % l.jobs.size()] = job;
      ++l.count;
      if (l.scheduled) return true;  // queued or running: its worker comes back for this one
      l.scheduled = true;
      push_ready(lane);
    }
    ready_cv_.notify_one();
    return true;
  }

  /// Workers inside one job for longer than `budget` are retired and each
  /// replaced by a spare. Returns the number of spares started.
  std::size_t replace_stuck(std::chrono::nanoseconds budget) noexcept {
    const std::int64_t now = now_ns();
    std::size_t started = 0;
    std::lock_guard lock(mutex_);
    reap_exited();  // retired workers whose job returned: their slots take new spares
    for (std::size_t i = 0; i < workers_.size(); ++i) {
      Worker& w = *workers_[i];
      const std::int64_t busy = w.busy_since_ns.load();
      if (w.exited || w.retired || busy == 0 || now - busy <= budget.count()) continue;
      if (workers_.size() == workers_.capacity()) break;  // one spare per lane already
      try {
        start_worker();
      } catch (...) {  // no thread to spare: the stuck worker stays counted
        break;
      }
      workers_[i]->retired = true;  // start_worker() may not reallocate: reserved
      ++started;
    }
    return started;
  }

  /// Runs what is queued, then ends the workers. Returns false when a worker
  /// is still inside a job `budget` after it began: that thread is detached,
  /// and the pool (which it touches when its job returns) must then be left
  /// alive by the caller until that thread has ended, or to the process's end.
  bool stop(std::chrono::nanoseconds budget) noexcept {
    {
      std::lock_guard lock(mutex_);
      if (stopped_) return stuck_at_stop_ == 0;
      quit_ = true;
    }
    ready_cv_.notify_all();
    for (;;) {
      std::unique_lock lock(mutex_);
      std::size_t running = 0, stuck = 0;
      const std::int64_t now = now_ns();
      for (const auto& w : workers_) {
        if (w->exited) continue;
        ++running;
        const std::int64_t busy = w->busy_since_ns.load();
        if (busy != 0 && now - busy > budget.count()) ++stuck;
      }
      if (running == stuck) {
        stopped_ = true;
        stuck_at_stop_ = stuck;
        std::vector<std::unique_ptr<Worker>> workers = std::move(workers_);
        workers_.clear();
        lock.unlock();
        for (auto& w : workers) {
          if (w->exited) {
            w->thread.join();
          } else {
            w->thread.detach();
            abandoned_.push_back(std::move(w));  // the thread still uses its state
          }
        }
        return stuck == 0;
      }
      exit_cv_.wait_for(lock, std::chrono::milliseconds(1));
    }
  }

  /// Threads started and not yet ended (workers plus spares).
  std::size_t threads() const {
    std::lock_guard lock(mutex_);
    return static_cast<std::size_t>(
        std::count_if(workers_.begin(), workers_.end(), [](const auto& w) { return !w->exited; }));
  }
  std::size_t size() const noexcept { return workers_wanted_; }
  /// Jobs queued on a lane and not yet started.
  std::size_t queued(std::size_t lane) const {
    std::lock_guard lock(mutex_);
    return lanes_[lane].count;
  }

 private:
  struct Lane {
    std::vector<Job> jobs;
    std::size_t head = 0, count = 0;
    bool scheduled = false;  // in the ready list, or being run by a worker
  };
  struct Worker {
    std::thread thread;
    std::atomic<std::int64_t> busy_since_ns{0};  // 0 = between jobs
    bool retired = false;                        // replaced while stuck: exits after its job
    bool exited = false;
  };

  static std::int64_t now_ns() noexcept {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  // Caller holds mutex_.
  void start_worker() {
    auto w = std::make_unique<Worker>();
    Worker* raw = w.get();
    workers_.push_back(std::move(w));
    try {
      raw->thread = std::thread([this, raw] { run(*raw); });
    } catch (...) {
      workers_.pop_back();
      throw;
    }
  }
  // Caller holds mutex_. An exited worker set `exited` under it and touches
  // nothing after releasing it, so joining here cannot wait on the lock.
  void reap_exited() noexcept {
    for (auto it = workers_.begin(); it != workers_.end();) {
      if ((*it)->exited) {
        (*it)->thread.join();
        it = workers_.erase(it);
      } else {
        ++it;
      }
    }
  }
  // Caller holds mutex_; a lane is in the list at most once, so it never overflows.
  void push_ready(std::size_t lane) noexcept {
    ready_[(ready_head_ + ready_count_) % ready_.size()] = lane;
    ++ready_count_;
  }

  void run(Worker& w) noexcept {
    std::unique_lock lock(mutex_);
    for (;;) {
      ready_cv_.wait(lock, [&] { return quit_ || ready_count_ > 0; });
      if (ready_count_ == 0) break;  // quit, and nothing left to run
      const std::size_t lane = ready_[ready_head_];
      ready_head_ = (ready_head_ + 1) % ready_.size();
      --ready_count_;
      Lane& l = lanes_[lane];
      const Job job = l.jobs[l.head];
      l.head = (l.head + 1) % l.jobs.size();
      --l.count;
      w.busy_since_ns = now_ns();
      lock.unlock();
      handler_(lane, job);
      lock.lock();
      w.busy_since_ns = 0;
      if (stopped_) break;  // stop() gave up on this worker: run nothing more for an owner that is gone
      if (l.count > 0) {
        push_ready(lane);  // to the back: the other lanes' turn first
        ready_cv_.notify_one();
      } else {
        l.scheduled = false;
      }
      if (w.retired) break;  // a spare took this worker's place meanwhile
    }
    w.exited = true;
    exit_cv_.notify_all();
  }

  Handler handler_;
  mutable std::mutex mutex_;
  std::condition_variable ready_cv_, exit_cv_;
  std::vector<Lane> lanes_;
  std::vector<std::size_t> ready_;  // lanes with queued jobs, in turn order
  std::size_t ready_head_ = 0, ready_count_ = 0;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::vector<std::unique_ptr<Worker>> abandoned_;  // detached by stop(), still inside a job
  std::size_t workers_wanted_;
  bool quit_ = false, stopped_ = false;
  std::size_t stuck_at_stop_ = 0;
};

}  // namespace confgate::node
