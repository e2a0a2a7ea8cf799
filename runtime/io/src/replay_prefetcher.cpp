#include "confgate/io/replay_prefetcher.hpp"

#include <utility>

namespace confgate::runtime {

ReplayPrefetcher::ReplayPrefetcher(ReplayInputReader& reader, std::size_t chunk_rows)
    : reader_(reader), chunk_rows_(chunk_rows), thread_([this] { loop(); }) {}

ReplayPrefetcher::~ReplayPrefetcher() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void ReplayPrefetcher::loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return wanted_ || stopping_; });
    if (stopping_) return;
    wanted_ = false;
    lock.unlock();
    bool more = false;
    std::exception_ptr error;
    try {
      more = reader_.next(ahead_, chunk_rows_);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    more_ = more;
    error_ = error;
    ready_ = true;
    changed_.notify_all();
  }
}

bool ReplayPrefetcher::next(ReplayInput& chunk) {
  std::unique_lock lock(mutex_);
  if (finished_) {  // after the end or an error: nothing more, whoever asks
    chunk.rows.clear();
    chunk.theta_gt.clear();
    chunk.stream_of_row.clear();
    chunk.line_of_row.clear();
    chunk.no_detection.clear();
    return false;
  }
  changed_.wait(lock, [&] { return ready_; });
  ready_ = false;
  if (error_) {
    finished_ = true;
    std::rethrow_exception(std::exchange(error_, nullptr));
  }
  std::swap(chunk, ahead_);
  if (more_) {
    wanted_ = true;  // the read after this one
    changed_.notify_all();
  } else {
    finished_ = true;
  }
  return more_;
}

}  // namespace confgate::runtime
