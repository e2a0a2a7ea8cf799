#include "confgate/io/replay.hpp"
#include "confgate/presets/paper_gate.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "confgate/io/csv.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using namespace confgate::presets;
using namespace confgate::io;

std::string slurp(const std::filesystem::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Replay, StreamsKeepSeparateState) {
  confgate::test::TempDir dir;
  // Interleaved streams: each stream's window starts empty, so the first
  // frame of each is not ready.
  const auto file = dir.write("in.csv",
                              "stream,frame,cx,cy,area,aspect_ratio,theta_hat,theta_gt\n"
                              "a,1,0.5,0.5,0.1,1,10,10\n"
                              "b,1,0.5,0.5,0.1,1,-90,-90\n"
                              "a,2,0.5,0.5,0.1,1,10,10\n"
                              "b,2,0.5,0.5,0.1,1,-90,-90\n");
  const auto input = read_replay_input(file);
  GateConfig config = paper_gate();
  override_parameter(config, kStabilityProxyClass, "window", "2", "test");
  const auto out = run_replay(input, confgate::test::builtin_loader(), config);
  ASSERT_EQ(out.decisions.size(), 4u);
  EXPECT_EQ(out.decisions[0].action, Action::kHold);
  EXPECT_EQ(out.decisions[1].action, Action::kHold);
  EXPECT_EQ(out.decisions[2].action, Action::kExecute);
  EXPECT_EQ(out.decisions[3].action, Action::kExecute);
  EXPECT_DOUBLE_EQ(out.decisions[3].command, -90.0);
  EXPECT_DOUBLE_EQ(*out.metrics.exec_frac, 0.5);
  ASSERT_EQ(out.stream_metrics.size(), 2u);
  EXPECT_DOUBLE_EQ(*out.metrics.mae_issued, 0.0);

  const auto decisions = dir.path() / "d.csv";
  write_decisions_csv(decisions, input, out);
  const std::string text = slurp(decisions);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "frame,theta_hat,theta_gt,area,sigma,action,hold_count,u,stream,failed,reason,rejection,proxy.area,proxy."
            "stability");
  EXPECT_NE(text.find("\n1,10,10,0.1,,HOLD,1,10,a,stability,NOT_READY,,0.1,\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n2,-90,-90,0.1,0,EXECUTE,0,-90,b,,EXECUTED,,0.1,0\n"), std::string::npos) << text;
}

ReplayInput lenient(const std::filesystem::path& file) {
  ReplayInputOptions o;
  o.validate_samples = false;
  return read_replay_input(file, o);
}

// Issue 9, finding 1: huge predictions overflowed the stability proxy's
// differences into NaN, read as "perfectly stable": frames 5-7 EXECUTEd,
// the command jumping about 220 deg. They are rejected input now: HOLD with
// the last command repeated (freeze), and never judged.
TEST(Replay, HugePredictionsAreRejectedNeverExecuted) {
  confgate::test::TempDir dir;
  std::string body = "frame,cx,cy,area,aspect_ratio,theta_hat\n";
  const char* theta[] = {"10", "10", "10", "1e308", "-1e308", "1e308", "-1e308"};
  for (int f = 0; f < 7; ++f) body += std::to_string(f + 1) + ",0.5,0.5,0.1,1," + theta[f] + "\n";
  const auto input = lenient(dir.write("in.csv", body));
  GateConfig config = paper_gate();
  select_gate_variant(config, GateVariant::kStability);
  select_hold_policy(config, kFreezeHoldClass);
  const auto out = run_replay(input, confgate::test::builtin_loader(), config);
  for (std::size_t r = 0; r < 7; ++r) {
    EXPECT_EQ(out.decisions[r].action, Action::kHold) << r;
    EXPECT_DOUBLE_EQ(out.decisions[r].command, 10.0) << r;  // u_1 = p_1, then freeze
    EXPECT_EQ(out.decisions[r].hold_count, r + 1) << r;
  }
  for (std::size_t r = 0; r < 3; ++r) EXPECT_EQ(out.decisions[r].reason, Reason::kNotReady) << r;
  for (std::size_t r = 3; r < 7; ++r) {
    EXPECT_EQ(out.decisions[r].reason, Reason::kRejectedInput) << r;
    EXPECT_EQ(out.rejection_of_row[r], SampleRejection::kPredictionRange) << r;
    EXPECT_TRUE(std::isnan(out.proxy_values[r])) << r;  // not judged: no sigma at all
  }
  EXPECT_EQ(out.rejected, 4u);
  EXPECT_EQ(out.metrics.frames, 3u);
}

// Issue 9, finding 2: a stream whose first sample is rejected wrote
// "HOLD, u = 0". There is no command until the first valid prediction.
TEST(Replay, NoHeadingBeforeTheFirstValidPrediction) {
  confgate::test::TempDir dir;
  const auto input = lenient(dir.write("in.csv",
                                       "frame,cx,cy,area,aspect_ratio,theta_hat,theta_gt\n"
                                       "1,0.5,0.5,0.1,1,nan,40\n"
                                       "2,0.5,0.5,7,1,40,40\n"
                                       "3,0.5,0.5,0.1,1,40,40\n"
                                       "4,0.5,0.5,0.1,1,50,40\n"));
  const auto out = run_replay(input, confgate::test::builtin_loader(), paper_gate());
  for (std::size_t r = 0; r < 2; ++r) {
    EXPECT_EQ(out.decisions[r].action, Action::kHold);
    EXPECT_EQ(out.decisions[r].reason, Reason::kNoCommandYet);
    EXPECT_FALSE(out.decisions[r].has_command);
    EXPECT_TRUE(std::isnan(out.decisions[r].command));
  }
  EXPECT_EQ(out.rejection_of_row[0], SampleRejection::kNonFinite);
  EXPECT_EQ(out.rejection_of_row[1], SampleRejection::kArea);
  // u_1 = p_1 at the first valid prediction (the stability window is not full: HOLD).
  EXPECT_EQ(out.decisions[2].reason, Reason::kNotReady);
  EXPECT_DOUBLE_EQ(out.decisions[2].command, 40.0);
  EXPECT_EQ(out.decisions[2].hold_count, 3u);
  // Bounded blend from there: 40 + 0.1 * (50 - 40) = 41.
  EXPECT_DOUBLE_EQ(out.decisions[3].command, 41.0);
  const auto decisions = dir.path() / "d.csv";
  write_decisions_csv(decisions, input, out);
  const std::string text = slurp(decisions);
  EXPECT_NE(text.find("\n1,,40,0.1,,HOLD,1,,,,NO_COMMAND_YET,non_finite,,\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n2,40,40,7,,HOLD,2,,,,NO_COMMAND_YET,area_out_of_range,,\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n3,40,40,0.1,,HOLD,3,40,,stability,NOT_READY,,0.1,\n"), std::string::npos) << text;
  // Rows without a command are not scored.
  EXPECT_EQ(out.metrics.frames, 2u);
}

// Each bad sample is rejected with its reason, as a gate node rejects it;
// good rows around it go on; gaps in frame numbers are counted.
TEST(Replay, BadSamplesAreRejectedByReasonAndTheStreamGoesOn) {
  confgate::test::TempDir dir;
  const auto input = lenient(dir.write("in.csv",
                                       "frame,cx,cy,area,aspect_ratio,theta_hat,theta_gt\n"
                                       "1,0.5,0.5,0.1,1,10,10\n"     // ok
                                       "2,0.5,0.5,0,1,10,10\n"       // area 0
                                       "3,0.5,0.5,0.1,1,inf,10\n"    // theta_hat Inf
                                       "3,0.5,0.5,0.1,1,12,10\n"     // ok (frame 3 was rejected, so this one increases)
                                       "3,0.5,0.5,0.1,1,12,10\n"     // frame repeated
                                       "4,2.0,0.5,0.1,1,12,10\n"     // cx far outside
                                       "5,0.5,0.5,0.1,0,12,10\n"     // zero-height box
                                       "9,0.5,0.5,0.1,1,13,10\n"));  // ok; frames 6..8 never in the file
  const auto out = run_replay(input, confgate::test::builtin_loader(), paper_gate());
  using R = SampleRejection;
  EXPECT_EQ(out.rejection_of_row, (std::vector<R>{R::kNone, R::kArea, R::kNonFinite, R::kNone, R::kSequenceOrder,
                                                  R::kCentre, R::kAspectRatio, R::kNone}));
  EXPECT_EQ(out.rejected, 5u);
  // Skipped: the numbers no row carried. Rejected rows were read, so the
  // gap 1 -> 3 skips nothing (2 was rejected) and 3 -> 9 skips 6, 7 and 8.
  EXPECT_EQ(out.skipped_frames, 3u);
  // Rejected rows repeat the last command: 10, then bounded blend 10 + 0.1 * (12 - 10) on the valid frame 3.
  const double expected[] = {10, 10, 10, 10.2, 10.2, 10.2, 10.2, 10.2 + 0.1 * (13 - 10.2)};
  for (std::size_t r = 0; r < 8; ++r) {
    EXPECT_NEAR(out.decisions[r].command, expected[r], 1e-12) << r;
    EXPECT_EQ(out.decisions[r].hold_count, r + 1) << r;
    EXPECT_EQ(out.decisions[r].reason, out.rejection_of_row[r] == R::kNone ? Reason::kNotReady : Reason::kRejectedInput)
        << r;
  }
  ASSERT_EQ(out.first_rejections.size(), 5u);
  EXPECT_EQ(out.first_rejections[0].line, 3u);
  EXPECT_EQ(out.first_rejections[0].detail,
            "area: 0 is outside (0, 1]: area is the box area divided by the image area");
}

TEST(Replay, MetricsJsonHasThePromisedKeysAndNulls) {
  Metrics m;
  m.frames = 3;
  m.exec_frac = 0.0;
  const auto j = nlohmann::json::parse(metrics_json(m));
  EXPECT_EQ(j.size(), 7u);
  EXPECT_EQ(j.at("frames"), 3);
  EXPECT_EQ(j.at("exec_frac"), 0.0);
  for (const char* key : {"mae_exec", "mae_issued", "mean_jerk", "mae_pred", "rmse_pred"})
    EXPECT_TRUE(j.at(key).is_null()) << key;
  m.mae_exec = 0.1;
  EXPECT_EQ(nlohmann::json::parse(metrics_json(m)).at("mae_exec"), 0.1);  // round trip of the double
}
}  // namespace

namespace {
using namespace confgate::core;
using namespace confgate::presets;
using namespace confgate::io;

// Streaming changes nothing: chunk after chunk (7 rows, so chunks split
// streams, runs of holds and rejected rows) gives the bytes and the metrics
// of the whole file at once, with rejections and gaps, over three streams
// whose gates appear at different chunks.
TEST(ReplayRunner, ChunksGiveTheBytesAndMetricsOfTheWholeFile) {
  confgate::test::TempDir dir;
  std::string csv = "stream,frame,cx,cy,area,aspect_ratio,theta_hat,theta_gt\n";
  for (int i = 0; i < 200; ++i) {
    const char* stream = i < 40 ? "a" : (i % 3 == 0 ? "b" : (i % 3 == 1 ? "a" : "c,quoted"));
    const double area = i % 17 == 0 ? 0.0 : 0.02 + 0.001 * (i % 9);  // area 0: rejected
    const double heading = 10.0 + 3.0 * std::sin(i * 0.7) + (i % 11 == 0 ? 25.0 : 0.0);
    csv += (std::string(stream).find(',') != std::string::npos ? "\"c,quoted\"" : std::string(stream)) + "," +
           std::to_string(i + (i % 13 == 0 ? 2 : 0)) + ",0.5,0.5," + std::to_string(area) + ",1.2," +
           std::to_string(heading) + ",11\n";
  }
  const auto file = dir.write("in.csv", csv);
  ReplayInputOptions lenient;
  lenient.validate_samples = false;
  const ReplayInput whole = read_replay_input(file, lenient);
  auto& loader = confgate::test::builtin_loader();
  const ReplayOutcome once = run_replay(whole, loader, paper_gate());
  write_decisions_csv(dir.path() / "whole.csv", whole, once);

  ReplayInputReader reader(file, lenient);
  ReplayInput chunk;
  ASSERT_TRUE(reader.next(chunk, 7));
  ReplayRunner runner(loader, paper_gate(), {}, chunk.has_ground_truth);
  DecisionsWriter writer(dir.path() / "chunked.csv", runner.proxy_ids(), runner.proxy_classes());
  ReplayRows rows;
  std::size_t chunks = 0;
  do {
    runner.run(chunk, rows);
    writer.write(chunk, rows);
    ++chunks;
  } while (reader.next(chunk, 7));
  writer.commit();
  EXPECT_EQ(chunks, 29u);  // ceil(200 / 7)
  EXPECT_EQ(reader.rows_read(), 200u);
  EXPECT_EQ(chunk.streams, (std::vector<std::string>{"a", "c,quoted", "b"}));  // by first appearance
  EXPECT_EQ(slurp(dir.path() / "chunked.csv"), slurp(dir.path() / "whole.csv"));
  const ReplaySummary s = runner.summary();
  EXPECT_GT(once.rejected, 0u);
  EXPECT_EQ(s.rejected, once.rejected);
  EXPECT_EQ(s.rejected_by_reason, once.rejected_by_reason);
  EXPECT_EQ(s.skipped_frames, once.skipped_frames);
  EXPECT_EQ(s.rows, 200u);
  EXPECT_EQ(metrics_json(s.metrics), metrics_json(once.metrics));
  ASSERT_EQ(s.stream_metrics.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_EQ(metrics_json(s.stream_metrics[i]), metrics_json(once.stream_metrics[i]));
}

}  // namespace
