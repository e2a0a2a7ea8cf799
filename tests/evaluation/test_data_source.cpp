#include "confgate/evaluation/data_source.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include "confgate/evaluation/training_record.hpp"
#include "confgate/io/replay_input.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using namespace confgate::io;
using namespace confgate::evaluation;

// Sets an environment variable for one scope, then restores it.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    value ? setenv(name, value, 1) : unsetenv(name);
  }
  ~ScopedEnv() { old_.empty() ? unsetenv(name_) : setenv(name_, old_.c_str(), 1); }

 private:
  const char* name_;
  std::string old_;
};

TEST(DutTrainingClips, EverySecondClipOfEachLocationTrains) {
  const std::vector<std::string> clips{"intersection_01", "intersection_02", "intersection_03", "intersection_04",
                                       "intersection_05", "roundabout_01",   "roundabout_02",   "solo"};
  EXPECT_EQ(dut_training_clips(clips),
            (std::vector<std::string>{"intersection_02", "intersection_04", "roundabout_02"}));
  EXPECT_TRUE(dut_training_clips({"only_01"}).empty());  // a lone clip is evaluated, never trained on
}

TEST(DefaultCacheDirectory, FollowsXdgThenHome) {
  {
    ScopedEnv xdg("XDG_CACHE_HOME", "/x/cache");
    EXPECT_EQ(default_cache_directory(), std::filesystem::path("/x/cache/confgate/eval"));
  }
  ScopedEnv xdg("XDG_CACHE_HOME", nullptr);
  ScopedEnv home("HOME", "/home/someone");
  EXPECT_EQ(default_cache_directory(), std::filesystem::path("/home/someone/.cache/confgate/eval"));
}

// On the real DUT tracks: the two files split the dataset by clip with no
// row lost, the model records exactly the training file's rows, and a second
// call reuses the cache entry.
TEST(PrepareDutSource, SplitsByClipRecordsTrainingRowsAndCaches) {
  const auto dut = confgate::test::shared_dir() / "datasets" / "dut";
  confgate::test::TempDir cache;
  const PreparedSource first = prepare_dut_source(dut, 5, cache.path());
  EXPECT_FALSE(first.from_cache);
  const ReplayInput training = read_replay_input(first.training, {.require_theta_hat = false});
  const ReplayInput data = read_replay_input(first.data, {.require_theta_hat = false});
  EXPECT_EQ(training.rows.size() + data.rows.size(), 16581u);  // every vehicle-frame of the 23 clips
  const auto clips = [](const ReplayInput& in) {
    std::set<std::string> out;
    for (const auto& s : in.streams) out.insert(s.substr(0, s.find('/')));
    return out;
  };
  const auto trained = clips(training), evaluated = clips(data);
  EXPECT_EQ(trained.size() + evaluated.size(), 23u);
  for (const auto& c : trained) EXPECT_EQ(evaluated.count(c), 0u) << c;
  const TrainingRecord record = read_training_record(first.model);
  ASSERT_TRUE(record.known);
  EXPECT_EQ(record.rows, training.rows.size());
  std::vector<std::size_t> every(data.rows.size());
  for (std::size_t r = 0; r < every.size(); ++r) every[r] = r;
  EXPECT_EQ(overlapping_rows(record, data, every), 0u);

  const PreparedSource second = prepare_dut_source(dut, 5, cache.path());
  EXPECT_TRUE(second.from_cache);
  EXPECT_EQ(second.data, first.data);
  // A cached file changed since (a poisoned data.csv, same size) is never served: the entry is made again.
  std::string original;
  {
    std::ifstream in(first.data, std::ios::binary);
    original.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::string poisoned = original;
  poisoned[poisoned.size() / 2] = poisoned[poisoned.size() / 2] == '1' ? '2' : '1';
  std::ofstream(first.data, std::ios::binary) << poisoned;
  const PreparedSource remade = prepare_dut_source(dut, 5, cache.path());
  EXPECT_FALSE(remade.from_cache);
  std::ifstream in(remade.data, std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), original);
  const PreparedSource other = prepare_dut_source(dut, 6, cache.path());  // another fit: another entry
  EXPECT_FALSE(other.from_cache);
  EXPECT_NE(other.model, first.model);
}

TEST(PrepareDutSource, AMissingFolderSaysWhatToGive) {
  confgate::test::TempDir cache;
  try {
    prepare_dut_source(cache.path() / "nowhere", 5, cache.path());
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("frames.csv and trajectories/"), std::string::npos) << e.what();
  }
}

}  // namespace
