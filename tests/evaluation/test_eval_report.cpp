#include "confgate/evaluation/eval_report.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace {
using namespace confgate::core;
using namespace confgate::evaluation;
using ::testing::AllOf;
using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Not;

ExperimentResult result_with(TrainingOverlap t) {
  ExperimentResult r;
  r.training = std::move(t);
  r.calibration_frames = 100;
  r.test_frames = 100;
  r.gates = {"always", "area"};
  r.gate_proxies = {{"always", {}}, {"area", {"area"}}};
  return r;
}

// The claim that the policies never change the gate's decisions is checked
// on the frame-by-frame actions, so it fails when a gate's actions differ.
TEST(PaperClaims, PoliciesThatChangeActionsFailTheIdenticalDecisionsClaim) {
  ExperimentResult r;
  r.policies = {"freeze", "blend"};
  r.gates = {"full"};
  const auto identical = [&] {
    for (const auto& c : check_paper_claims(r))
      if (c.claim.rfind("Under identical gate decisions", 0) == 0) return std::make_pair(c.holds, c.evidence);
    return std::make_pair(false, std::string("no such claim"));
  };
  EXPECT_TRUE(identical().first) << identical().second;
  r.policy_dependent_gates = {"full"};
  EXPECT_FALSE(identical().first);
  EXPECT_EQ(identical().second, "actions differ between policies for gate(s) full");
}

TEST(ProtocolFindings, SaysWhereThePredictorsTrainingDataStands) {
  EXPECT_THAT(protocol_findings(result_with({})), Contains(HasSubstr("theta_hat comes from the data")));
  TrainingOverlap pinhole;
  pinhole.predictor = "pinhole";
  EXPECT_THAT(protocol_findings(result_with(pinhole)), Contains(HasSubstr("`pinhole` has no model file")));
  TrainingOverlap unknown{false, "onnx", "m.onnx", "", 0, 0, 0};
  EXPECT_THAT(protocol_findings(result_with(unknown)), Contains(HasSubstr("records no training data")));
  TrainingOverlap disjoint{true, "ann", "m.yml", "train.csv", 500, 0, 0};
  EXPECT_THAT(protocol_findings(result_with(disjoint)),
              AllOf(Contains(HasSubstr("disjoint from this data")), Not(Contains(HasSubstr("WARNING")))));
  TrainingOverlap in_sample{true, "ann", "m.yml", "eval.csv", 100, 100, 3};
  EXPECT_THAT(protocol_findings(result_with(in_sample)),
              Contains(AllOf(HasSubstr("**WARNING"), HasSubstr("100 of 100 calibration rows"),
                             HasSubstr("3 of 100 test rows"))));
}

TEST(ProtocolFindings, FlagsInactiveProxiesAndIdenticalGates) {
  ExperimentResult r = result_with({});
  r.activity = {{"area", 100, 100, 0}};
  r.identical_gates = {{"always", "area"}};
  const auto f = protocol_findings(r);
  EXPECT_THAT(f, Contains(AllOf(HasSubstr("**Inactive proxy**: `area`"), HasSubstr("in Area-only"))));
  EXPECT_THAT(f, Contains(HasSubstr("**Identical decisions**: Always-execute = Area-only")));
  r.activity = {{"area", 100, 100, 1}};  // one failure: active
  r.identical_gates.clear();
  EXPECT_THAT(protocol_findings(r), Not(Contains(HasSubstr("**"))));
}
}  // namespace
