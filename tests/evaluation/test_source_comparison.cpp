#include "confgate/evaluation/source_comparison.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "test_support.hpp"

namespace {
using namespace confgate::core;
using namespace confgate::evaluation;
using ::testing::HasSubstr;
using ::testing::Not;

Summary mean(double v) { return Summary{v, v, v, 1}; }

ResultRow row(const std::string& condition, double level, const std::string& gate, const std::string& policy,
              double exec, double mae, double jerk) {
  ResultRow r;
  r.condition = condition;
  r.level = level;
  r.gate = gate;
  r.policy = policy;
  r.trials = 1;
  r.exec_frac = mean(exec);
  r.mae_issued = mean(mae);
  r.mean_jerk = mean(jerk);
  r.mae_pred = mean(mae);
  return r;
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Cells are the rows' own numbers, rounded as printed (worked out by hand);
// a row one source lacks is n/a there, not a number from another source.
TEST(WriteSourceComparison, LaysTheSourcesSideBySide) {
  SourceRun a{"", "sim geometric", "a tour of its own", false, 0.0, {}};
  a.result.rows = {row("clean", 0, "always", "freeze", 1.0, 0.25, 0.125),
                   row("clean", 0, "full", "freeze", 0.5, 1.5, 0.0625),
                   row("centroid", 0.02, "full", "freeze", 0.125, 2.75, 0.5)};
  a.result.calibration_frames = 10;
  a.result.test_frames = 12;
  SourceRun b{"dut", "DUT, real", "other clips", true, 0.25, {}};
  b.result.rows = {row("clean", 0, "always", "freeze", 1.0, 57.5, 3.5)};
  confgate::test::TempDir dir;
  write_source_comparison({a, b}, dir.path());
  const std::string md = read(dir.path() / "sources.md");
  EXPECT_THAT(md, HasSubstr("| sim geometric | DUT, real |"));
  EXPECT_THAT(md, HasSubstr("| calibration / test frames | 10 / 12 | 0 / 0 |"));
  EXPECT_THAT(md, HasSubstr("| always | freeze | 100.0 · 0.250 · 0.125 | 100.0 · 57.500 · 3.500 |"));
  EXPECT_THAT(md, HasSubstr("| full | freeze | 50.0 · 1.500 · 0.062 | n/a |"));  // 0.0625 rounds to even
  EXPECT_THAT(md, HasSubstr("## Highest centroid noise (sigma 0.02)"));
  EXPECT_THAT(md, HasSubstr("| full | freeze | 12.5 · 2.750 · 0.500 | n/a |"));
  EXPECT_THAT(md, HasSubstr("from the cache in 0.2 s"));
  EXPECT_THAT(md, Not(HasSubstr("## The paper's claims")));  // no freeze and blend: no claims to check
  const std::string csv = read(dir.path() / "sources.csv");
  EXPECT_THAT(csv, HasSubstr("\nprimary,sim geometric,clean,0,always,freeze,1,1,"));
  EXPECT_THAT(csv, HasSubstr("\ndut,\"DUT, real\",clean,0,always,freeze,1,1,"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3 + 1);
}

}  // namespace
