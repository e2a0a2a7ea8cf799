#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "confgate/core/input_error.hpp"
#include "confgate/node/node_config.hpp"
#include "config_probe.hpp"

namespace {
namespace fs = std::filesystem;
using confgate::node::read_node_config;

fs::path write_config(const std::string& text) {
  const fs::path file = fs::temp_directory_path() / ("confgate_node_config_" + std::to_string(getpid()) + ".yaml");
  std::ofstream(file) << text;
  return file;
}

std::string gate_with(const std::string& extra) { return "node:\n  gate:\n    namespaces: [a, b, c, d, e]\n" + extra; }

TEST(NodeConfig, AShardGatesEveryCountthNamespaceFromItsIndex) {
  const auto config = read_node_config(write_config(gate_with("    shard: {index: 1, count: 2}\n")));
  ASSERT_TRUE(config.gate);
  EXPECT_EQ(config.gate->namespaces, (std::vector<std::string>{"b", "d"}));
  EXPECT_EQ(config.gate->shard_index, 1u);
  EXPECT_EQ(config.gate->shard_count, 2u);
  EXPECT_EQ(config.gate->fleet_namespaces, 5u);
  // The shards of one list cover it exactly once.
  std::vector<std::string> all;
  for (int i = 0; i < 3; ++i) {
    const auto c =
        read_node_config(write_config(gate_with("    shard: {index: " + std::to_string(i) + ", count: 3}\n")));
    all.insert(all.end(), c.gate->namespaces.begin(), c.gate->namespaces.end());
  }
  std::sort(all.begin(), all.end());
  EXPECT_EQ(all, (std::vector<std::string>{"a", "b", "c", "d", "e"}));
}

TEST(NodeConfig, WithoutAShardTheGateTakesTheWholeListAndItsWorkers) {
  const auto config = read_node_config(write_config(gate_with("    workers: 3\n    namespaces_per_receive_port: 8\n")));
  EXPECT_EQ(config.gate->namespaces.size(), 5u);
  EXPECT_EQ(config.gate->shard_count, 1u);
  EXPECT_EQ(config.gate->workers, 3u);
  EXPECT_EQ(config.gate->namespaces_per_receive_port, 8u);
  EXPECT_EQ(config.dds.transport, "udp");  // the measured default (confgate-bench latency)
}

TEST(NodeConfig, WritersOfferDeadlinesUnlessTurnedOff) {
  EXPECT_TRUE(read_node_config(write_config(gate_with(""))).dds.offer_deadlines);
  const auto off = read_node_config(write_config("node:\n  offer_deadlines: false\n  gate:\n    namespaces: [a]\n"));
  EXPECT_FALSE(off.dds.offer_deadlines);
  try {
    read_node_config(write_config("node:\n  offer_deadlines: sometimes\n"));
    ADD_FAILURE() << "accepted offer_deadlines: sometimes";
  } catch (const confgate::core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("node.offer_deadlines"), std::string::npos) << e.what();
  }
}

TEST(NodeConfig, NackSuppressionIsFastDdssZeroUnlessGivenWithinASecond) {
  EXPECT_EQ(read_node_config(write_config(gate_with(""))).dds.nack_suppression_s, 0.0);
  const auto set = read_node_config(write_config("node:\n  nack_suppression_s: 0.05\n  gate:\n    namespaces: [a]\n"));
  EXPECT_DOUBLE_EQ(set.dds.nack_suppression_s, 0.05);
  for (const char* bad : {"-0.01", "1.5", ".nan", "soon"}) {
    try {
      read_node_config(write_config(std::string("node:\n  nack_suppression_s: ") + bad + "\n"));
      ADD_FAILURE() << "accepted nack_suppression_s: " << bad;
    } catch (const confgate::core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("node.nack_suppression_s"), std::string::npos) << e.what();
    }
  }
}

TEST(NodeConfig, TransportIsUdpOrUdpPlusShmAndDefaultIsTheOlderSpellingOfTheLatter) {
  const auto read = [](const std::string& transport) {
    return read_node_config(write_config("node:\n  transport: " + transport + "\n  gate:\n    namespaces: [a]\n"))
        .dds.transport;
  };
  EXPECT_EQ(read("udp"), "udp");
  EXPECT_EQ(read("udp+shm"), "udp+shm");
  EXPECT_EQ(read("default"), "udp+shm");  // Fast DDS's own default, never confgate's
  try {
    read("shm");
    ADD_FAILURE() << "accepted transport: shm";
  } catch (const confgate::core::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("node.transport"), std::string::npos) << what;
    EXPECT_NE(what.find("must be udp or udp+shm"), std::string::npos) << what;
    EXPECT_NE(what.find("'shm'"), std::string::npos) << what;
  }
}

TEST(NodeConfig, ABadShardIsNamed) {
  const std::pair<std::string, std::string> cases[] = {
      {"    shard: {index: 2, count: 2}\n", "node.gate.shard.index"},
      {"    shard: {index: 0, count: 6}\n", "some shard would gate nothing"},
      {"    shard: {count: 2}\n", "needs both index and count"},
      {"    shard: {index: 0, count: 0}\n", "node.gate.shard.count"},
      {"    shard: {index: 0, count: 2, of: 3}\n", "node.gate.shard"},
      {"    workers: -1\n", "node.gate.workers"},
  };
  for (const auto& [yaml, expected] : cases) {
    try {
      read_node_config(write_config(gate_with(yaml)));
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const confgate::core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

}  // namespace

namespace {
std::string error_of(const std::string& text) {
  try {
    read_node_config(write_config(text));
  } catch (const confgate::core::InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

// Exclusive ownership without DDS Security is a hijack waiting to happen:
// refused on either side unless the config accepts the risk in words.
TEST(NodeConfig, ExclusiveOwnershipWithoutSecurityNeedsTheRiskAccepted) {
  EXPECT_NE(error_of(gate_with("    command_ownership: exclusive\n"))
                .find("node.gate.command_ownership': exclusive without node.security lets any writer"),
            std::string::npos);
  EXPECT_NE(error_of("node:\n  consumer:\n    namespace: a\n    command_ownership: exclusive\n")
                .find("node.consumer.command_ownership"),
            std::string::npos);
  EXPECT_NE(error_of(gate_with("    command_ownership: exclusive\n    unsecured_ownership: yes\n"))
                .find("unsecured_ownership: accept_takeover_risk"),
            std::string::npos);
  EXPECT_NE(error_of(gate_with("    unsecured_ownership: accept_takeover_risk\n"))
                .find("only goes with command_ownership: exclusive"),
            std::string::npos);
  const auto accepted = read_node_config(
      write_config(gate_with("    command_ownership: exclusive\n    unsecured_ownership: accept_takeover_risk\n")));
  EXPECT_TRUE(accepted.gate->exclusive_ownership);
  EXPECT_FALSE(read_node_config(write_config(gate_with("    command_ownership: shared\n"))).gate->exclusive_ownership);
}

TEST(NodeConfig, MaxSequenceJumpIsAGateKey) {
  EXPECT_EQ(read_node_config(write_config(gate_with(""))).gate->max_sequence_jump, 1000000u);
  EXPECT_EQ(read_node_config(write_config(gate_with("    max_sequence_jump: 50\n"))).gate->max_sequence_jump, 50u);
  EXPECT_NE(error_of(gate_with("    max_sequence_jump: 0\n")).find("node.gate.max_sequence_jump"), std::string::npos);
}
}  // namespace

namespace {
// Outputs never replace inputs, and a recording never blocks on a FIFO.
TEST(NodeConfig, TheRecordingIsANewRegularFileNeverAnInput) {
  const fs::path dir = fs::temp_directory_path() / ("confgate_record_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path model = dir / "model.yml";
  std::ofstream(model) << "not read here\n";
  EXPECT_NE(error_of("node:\n  record: " + model.string() +
                     "\n  gate:\n    namespaces: [a]\n    predictor: {name: ann, "
                     "model: " +
                     model.string() + "}\n")
                .find("node.record"),
            std::string::npos);
  EXPECT_NE(error_of("node:\n  record: " + model.string() +
                     "\n  camera:\n    predictor: {name: ann, model: " + model.string() + "}\n")
                .find("node.camera.predictor.model"),
            std::string::npos);
  const fs::path fifo = dir / "record.fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(
      error_of("node:\n  record: " + fifo.string() + "\n  gate:\n    namespaces: [a]\n").find("is not a regular file"),
      std::string::npos);
  EXPECT_NE(
      error_of("node:\n  record: " + dir.string() + "\n  gate:\n    namespaces: [a]\n").find("not a regular file"),
      std::string::npos);
  EXPECT_EQ(error_of("node:\n  record: " + (dir / "new.mcap").string() + "\n  gate:\n    namespaces: [a]\n"),
            "(accepted)");
  fs::remove_all(dir);
}

TEST(NodeConfig, ACameraPublishesDetection2DArrayWithAClassAndNoPrediction) {
  const auto c = read_node_config(write_config("node:\n  camera:\n    output: vision_msgs\n    class_id: car\n"));
  EXPECT_EQ(c.camera->output, confgate::node::CameraStage::Output::kVisionMsgs);
  EXPECT_EQ(c.camera->class_id, "car");
  EXPECT_EQ(read_node_config(write_config("node:\n  camera: {}\n")).camera->class_id, "ugv");
  EXPECT_NE(error_of("node:\n  camera:\n    class_id: car\n").find("only means something with output: vision_msgs"),
            std::string::npos);
  EXPECT_NE(error_of("node:\n  camera:\n    output: ros\n").find("expected confgate or vision_msgs"),
            std::string::npos);
  EXPECT_NE(
      error_of("node:\n  camera:\n    output: vision_msgs\n    predictor: {name: ann}\n").find("carries no prediction"),
      std::string::npos);
}
}  // namespace

namespace {
// Every key of the table the reference prints is one the reader takes: set
// to a probe value, a key is never refused as unknown (it may be refused
// for its value or for what it needs beside it).
TEST(NodeConfig, EveryKeyOfTheReferenceIsReadByTheReader) {
  const auto keys = confgate::node::node_config_keys();
  EXPECT_GT(keys.size(), 60u);
  const fs::path probe = write_config("");
  EXPECT_EQ(confgate::test::keys_refused_as_unknown<confgate::core::InputError>(
                keys, probe, [](const fs::path& file) { read_node_config(file); }),
            std::vector<std::string>{});
  // And a key not in the table is refused, naming the table's keys.
  std::string error;
  try {
    read_node_config(write_config(confgate::test::yaml_setting("node.gate.stale_timout_s", "1")));
  } catch (const confgate::core::InputError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("column 'node.gate.stale_timout_s': unknown key; expected one of: command_ownership"),
            std::string::npos)
      << error;
}
}  // namespace
