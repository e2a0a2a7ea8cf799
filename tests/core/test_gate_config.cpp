#include "confgate/core/gate_config.hpp"
#include "confgate/presets/paper_gate.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <sstream>
#include <string>

#include "confgate/core/gate_builder.hpp"
#include "confgate/core/input_error.hpp"
#include "config_probe.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using namespace confgate::presets;
using ::testing::AllOf;
using ::testing::HasSubstr;

std::string error_of(const std::string& yaml) {
  confgate::test::TempDir dir;
  const auto file = dir.write("g.yaml", yaml);
  return confgate::test::message_of<InputError>([&] { read_gate_config_over_paper(file); });
}

TEST(GateConfig, ReadsNav2StyleConfig) {
  confgate::test::TempDir dir;
  const auto file = dir.write("g.yaml",
                              "gate:\n"
                              "  proxies: [visibility, jitter]\n"
                              "  visibility:\n"
                              "    plugin: confgate/AreaProxy\n"
                              "    tau_area: 0.03\n"
                              "  jitter:\n"
                              "    plugin: confgate/StabilityProxy\n"
                              "    window: 7\n"
                              "  hold_policy:\n"
                              "    plugin: confgate/FreezeHold\n");
  const GateConfig c = read_gate_config_over_paper(file);
  ASSERT_EQ(c.proxies.size(), 2u);
  EXPECT_EQ(c.proxies[0].id, "visibility");
  EXPECT_EQ(c.proxies[0].class_name, "confgate/AreaProxy");
  EXPECT_EQ(c.proxies[0].parameters.at("tau_area").text, "0.03");
  EXPECT_THAT(c.proxies[0].parameters.at("tau_area").where, HasSubstr("g.yaml:5"));
  EXPECT_EQ(c.proxies[1].parameters.at("window").text, "7");
  EXPECT_EQ(c.hold_policy.class_name, "confgate/FreezeHold");
  EXPECT_NO_THROW(build_engine(confgate::test::builtin_loader(), c));
}

// What the evaluation writes as gates/<id>.yaml reads back as the same gate,
// whatever the parameter texts hold.
TEST(GateConfig, AWrittenGateReadsBackTheSame) {
  GateConfig c;
  c.proxies.push_back({"visibility", "confgate/AreaProxy", {{"tau_area", {"0.0003027979417322802", ""}}}, ""});
  c.proxies.push_back(
      {"odd",
       "mylab/Odd",
       {{"name", {"a: b # \"c\"\n\x1b", ""}}, {"n", {"null", ""}}, {"neg", {"-0.5", ""}}, {"dash", {"-x", ""}}},
       ""});
  c.hold_policy = {"hold_policy", "confgate/FreezeHold", {}, ""};
  c.debounce_frames = 3;
  std::ostringstream out;
  write_gate_config(c, "written by a test\nsecond line", out);
  EXPECT_THAT(out.str(), HasSubstr("# written by a test\n# second line\ngate:\n"));
  confgate::test::TempDir dir;
  const GateConfig back = read_gate_config_over_paper(dir.write("g.yaml", out.str()));
  ASSERT_EQ(back.proxies.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.proxies[i].id, c.proxies[i].id);
    EXPECT_EQ(back.proxies[i].class_name, c.proxies[i].class_name);
    ASSERT_EQ(back.proxies[i].parameters.size(), c.proxies[i].parameters.size());
    for (const auto& [k, v] : c.proxies[i].parameters) EXPECT_EQ(back.proxies[i].parameters.at(k).text, v.text) << k;
  }
  EXPECT_EQ(back.hold_policy.class_name, "confgate/FreezeHold");
  EXPECT_EQ(back.debounce_frames, 3u);
}

TEST(GateConfig, DebounceFramesIsAGateKey) {
  confgate::test::TempDir dir;
  EXPECT_EQ(read_gate_config_over_paper(dir.write("g.yaml", "gate:\n  proxies: [area]\n")).debounce_frames,
            1u);  // the paper
  const GateConfig c =
      read_gate_config_over_paper(dir.write("g.yaml", "gate:\n  proxies: [area]\n  debounce_frames: 4\n"));
  EXPECT_EQ(c.debounce_frames, 4u);
  EXPECT_EQ(build_engine(confgate::test::builtin_loader(), c).options().debounce_frames, 4u);
  EXPECT_THAT(error_of("gate:\n  debounce_frames: 0\n"), HasSubstr("g.yaml:2: column 'gate.debounce_frames'"));
  EXPECT_THAT(error_of("gate:\n  proxies: [debounce_frames]\n"), HasSubstr("reserved"));
}

TEST(GateConfig, EmptyProxyListIsTheAlwaysGate) {
  confgate::test::TempDir dir;
  const GateConfig c = read_gate_config_over_paper(dir.write("g.yaml", "gate:\n  proxies: []\n"));
  EXPECT_TRUE(c.proxies.empty());
  EXPECT_EQ(c.hold_policy.class_name, kBlendHoldClass);
}

TEST(GateConfig, ErrorsNameFileLineAndKey) {
  EXPECT_THAT(error_of("gate:\n  proxies: [a]\n  a:\n    tau: 1\n"), HasSubstr("g.yaml:4: column 'gate.a.plugin'"));
  EXPECT_THAT(error_of("gate:\n  proxies: [a]\n  b:\n    plugin: x\n"), HasSubstr("g.yaml:3: column 'gate.b'"));
  EXPECT_THAT(error_of("gates:\n  proxies: []\n"), HasSubstr("unknown top-level key"));
  EXPECT_THAT(error_of("gate:\n  proxies: [a, a]\n"), HasSubstr("listed twice"));
  EXPECT_THAT(error_of("gate: [\n"), HasSubstr("YAML syntax error"));
  EXPECT_THAT(error_of("gate:\n  proxies: [lab]\n"), HasSubstr("listed in gate.proxies but not defined"));
  EXPECT_THAT(error_of("gate:\n  proxies: [a]\n  a:\n    plugin: confgate/AreaProxy\n    tau_area: [1, 2]\n"),
              HasSubstr("g.yaml:5: column 'gate.a.tau_area': expected a single value"));
}

TEST(GateConfig, BadParameterValueNamesFileAndLineAtBuildTime) {
  confgate::test::TempDir dir;
  const GateConfig c =
      read_gate_config_over_paper(dir.write("g.yaml",
                                            "gate:\n  proxies: [s]\n  s:\n    plugin: confgate/StabilityProxy\n"
                                            "    window: many\n"));
  try {
    build_engine(confgate::test::builtin_loader(), c);
    FAIL();
  } catch (const GateConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("g.yaml:5 (gate.s.window)"));
    EXPECT_THAT(e.what(), HasSubstr("expects an integer, got 'many'"));
  }
}

TEST(GateConfig, WhatAFileLeavesOutComesFromTheCallersDefaults) {
  confgate::test::TempDir dir;
  GateConfig defaults;
  defaults.proxies = {{"mine", "vendor/MyProxy", {{"limit", {"3", "test"}}}, "test defaults"}};
  defaults.hold_policy = {"hold_policy", "vendor/MyHold", {}, "test defaults"};
  // No proxies list: the defaults' proxies; no hold_policy: the defaults' policy.
  const GateConfig all = read_gate_config(dir.write("a.yaml", "gate:\n  debounce_frames: 2\n"), defaults);
  ASSERT_EQ(all.proxies.size(), 1u);
  EXPECT_EQ(all.proxies[0].class_name, "vendor/MyProxy");
  EXPECT_EQ(all.proxies[0].parameters.at("limit").text, "3");
  EXPECT_EQ(all.hold_policy.class_name, "vendor/MyHold");
  EXPECT_EQ(all.debounce_frames, 2u);
  // A listed id without a section is the default of that id; an unknown one is an error.
  EXPECT_EQ(read_gate_config(dir.write("b.yaml", "gate:\n  proxies: [mine]\n"), defaults).proxies[0].class_name,
            "vendor/MyProxy");
  const std::string unknown = confgate::test::message_of<InputError>(
      [&] { read_gate_config(dir.write("c.yaml", "gate:\n  proxies: [area]\n"), defaults); });
  EXPECT_THAT(unknown, HasSubstr("listed in gate.proxies but not defined"));
  // Without defaults the core knows no plugin: the policy must be named.
  const std::string no_policy = confgate::test::message_of<InputError>(
      [&] { read_gate_config(dir.write("d.yaml", "gate:\n  proxies: []\n"), GateConfig{}); });
  EXPECT_THAT(no_policy, AllOf(HasSubstr("d.yaml:2"), HasSubstr("gate.hold_policy"), HasSubstr("is missing")));
}
}  // namespace

namespace {
TEST(GateConfig, NonScalarKeysAreInputErrors) {
  // Found by fuzz_config: a mapping key that is a list.
  EXPECT_THAT(error_of("gate:\n  ? [a, b]\n  : 1\n"), HasSubstr("g.yaml:"));
  EXPECT_THAT(error_of("? {x: 1}\n: 2\n"), HasSubstr("keys must be plain names"));
}
}  // namespace

namespace {
// Aliases: a node that holds itself is refused (it crashed every reader),
// and so is an alias bomb, in well under a second either way; plain
// aliases still read.
TEST(GateConfig, AliasCyclesAndBombsAreRefusedWithTheLine) {
  EXPECT_THAT(error_of("gate:\n  proxies: &p [area, *p]\n"), AllOf(HasSubstr("g.yaml:2"), HasSubstr("a cycle")));
  EXPECT_THAT(error_of("gate: &g\n  proxies: [area]\n  again: *g\n"), HasSubstr("a cycle"));
  // 10 levels of 9 aliases each: 9^10 nodes once expanded, from about 440 bytes.
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level < 10; ++level) {
    const std::string prev = "*a" + std::to_string(level - 1);
    bomb += "a" + std::to_string(level) + ": &a" + std::to_string(level) + " [" + prev;
    for (int i = 1; i < 9; ++i) bomb += ", " + prev;
    bomb += "]\n";
  }
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THAT(error_of(bomb + "gate:\n  proxies: [area]\n"), HasSubstr("expand to more than 100000 nodes"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
  std::string deep = "gate:\n  proxies: [area]\n  x: ";
  for (int i = 0; i < 100; ++i) deep += "[";
  for (int i = 0; i < 100; ++i) deep += "]";
  EXPECT_THAT(error_of(deep + "\n"), HasSubstr("nested deeper than 64 levels"));
  // An alias that repeats a proxy's parameters reads as written out.
  confgate::test::TempDir dir;
  const GateConfig c = read_gate_config_over_paper(dir.write("alias.yaml",
                                                             "gate:\n"
                                                             "  proxies: [near, far]\n"
                                                             "  near: &area\n"
                                                             "    plugin: confgate/AreaProxy\n"
                                                             "    tau_area: 0.03\n"
                                                             "  far: *area\n"));
  ASSERT_EQ(c.proxies.size(), 2u);
  EXPECT_EQ(c.proxies[1].class_name, "confgate/AreaProxy");
  EXPECT_EQ(c.proxies[1].parameters.at("tau_area").text, "0.03");
}
TEST(GateConfig, EveryKeyOfTheReferenceIsReadByTheReader) {
  const auto keys = gate_config_keys();
  EXPECT_EQ(keys, (std::vector<std::string>{"gate", "gate.proxies", "gate.debounce_frames", "gate.hold_policy",
                                            "gate.<proxy id>"}));
  confgate::test::TempDir dir;
  EXPECT_THAT(confgate::test::keys_refused_as_unknown<InputError>(
                  keys, dir.path() / "g.yaml", [](const auto& file) { read_gate_config_over_paper(file); }),
              ::testing::IsEmpty());
}

}  // namespace
