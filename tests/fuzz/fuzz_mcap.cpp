// The MCAP reader on arbitrary bytes, streaming and through the summary, and
// the bag replay input on top: each either returns or throws one of its
// documented errors (FormatError, InputError), never crashes, never hangs,
// and (scripts/fuzz.sh: -malloc_limit_mb) never allocates more than its
// bound for a chunk, however large a chunk claims to be.
#include <cstdlib>
#include <stdexcept>

#include "confgate/core/input_error.hpp"
#include "confgate/io/mcap.hpp"
#include "confgate/node/bag_input.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace mcap = confgate::io::mcap;
  const auto file = confgate::fuzz::write_input(data, size, ".mcap");
  try {
    mcap::Reader reader(file);
    std::size_t records = 0;
    while (reader.next()) ++records;
  } catch (const mcap::FormatError&) {
  }
  try {
    (void)mcap::read_summary(file);
  } catch (const mcap::FormatError&) {
  }
  try {
    confgate::node::BagInputOptions options;
    options.vision = {640, 480, "", 0.0};
    const auto input = confgate::node::read_bag_replay_input(file, options);
    if (input.rows.size() != input.theta_gt.size() || input.rows.size() != input.no_detection.size()) std::abort();
  } catch (const mcap::FormatError&) {
  } catch (const confgate::core::InputError&) {
  } catch (const std::invalid_argument&) {  // a Detection2DArray topic without an image size
  }
  return 0;
}
