// Reads the next chunk of a replay CSV on a thread of its own while the
// caller decides the current one, so parsing and deciding overlap on two
// cores. Chunks, their order and every error are those of the reader alone.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>

#include "confgate/io/replay_input.hpp"

namespace confgate::runtime {

class ReplayPrefetcher {
 public:
  /// Starts reading the first chunk at once.
  ReplayPrefetcher(ReplayInputReader& reader, std::size_t chunk_rows);
  ~ReplayPrefetcher();
  ReplayPrefetcher(const ReplayPrefetcher&) = delete;
  ReplayPrefetcher& operator=(const ReplayPrefetcher&) = delete;

  /// As ReplayInputReader::next: the chunk read ahead is swapped into
  /// `chunk` and the read after it begins. Rethrows the reader's error
  /// (InputError) for the chunk it arose in.
  bool next(ReplayInput& chunk);

 private:
  void loop();

  ReplayInputReader& reader_;
  std::size_t chunk_rows_;
  std::mutex mutex_;
  std::condition_variable changed_;
  ReplayInput ahead_;
  bool wanted_ = true, ready_ = false, more_ = false, stopping_ = false, finished_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: started once the state above exists
};

}  // namespace confgate::runtime
