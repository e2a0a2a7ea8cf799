// Reads the next chunk of a replay CSV on a thread of its own while the
// caller decides the current one, so parsing and deciding overlap on two
// cores. Chunks, their order and every error are those of the reader alone.
#pragma once

#include <cstddef>
#include <memory>

#include "confgate/io/replay_input.hpp"

namespace confgate::io {

class JobThread;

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
  ReplayInputReader& reader_;
  std::size_t chunk_rows_;
  ReplayInput ahead_;
  bool more_ = false, finished_ = false;
  std::unique_ptr<JobThread> reading_;  // last: stopped before the chunk it fills goes
};

}  // namespace confgate::io
