#include "confgate/runtime/replay.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "confgate/runtime/csv.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::runtime;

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
  GateConfig config = default_gate_config();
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
            "frame,theta_hat,theta_gt,area,sigma,action,hold_count,u,stream,failed,proxy.area,proxy.stability");
  EXPECT_NE(text.find("\n1,10,10,0.1,,HOLD,1,10,a,stability,0.1,\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n2,-90,-90,0.1,0,EXECUTE,0,-90,b,,0.1,0\n"), std::string::npos) << text;
}

TEST(Replay, MetricsJsonHasThePromisedKeysAndNulls) {
  Metrics m;
  m.frames = 3;
  m.exec_frac = 0.0;
  EXPECT_EQ(metrics_json(m),
            "{\"frames\": 3, \"exec_frac\": 0, \"mae_exec\": null, \"mae_issued\": null, \"mean_jerk\": null, "
            "\"mae_pred\": null, \"rmse_pred\": null}");
}
}  // namespace
