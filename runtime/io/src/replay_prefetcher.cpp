#include "confgate/io/replay_prefetcher.hpp"

#include <utility>

#include "job_thread.hpp"

namespace confgate::io {

ReplayPrefetcher::ReplayPrefetcher(ReplayInputReader& reader, std::size_t chunk_rows)
    : reader_(reader),
      chunk_rows_(chunk_rows),
      reading_(std::make_unique<JobThread>([this] { more_ = reader_.next(ahead_, chunk_rows_); })) {
  reading_->request();
}

ReplayPrefetcher::~ReplayPrefetcher() = default;

bool ReplayPrefetcher::next(ReplayInput& chunk) {
  if (finished_) {  // after the end or an error: nothing more, whoever asks
    chunk.rows.clear();
    chunk.theta_gt.clear();
    chunk.stream_of_row.clear();
    chunk.line_of_row.clear();
    chunk.stamp_ns.clear();
    chunk.no_detection.clear();
    chunk.no_heading.clear();
    return false;
  }
  try {
    reading_->wait();
  } catch (...) {
    finished_ = true;
    throw;
  }
  std::swap(chunk, ahead_);
  const bool more = more_;  // read before the next request: that read sets more_ again
  if (more)
    reading_->request();  // the read after this one
  else
    finished_ = true;
  return more;
}

}  // namespace confgate::io
