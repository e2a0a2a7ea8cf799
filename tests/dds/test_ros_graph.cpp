#include "confgate/dds/ros_graph.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace {
using namespace confgate::dds;

TEST(RosGraph, NodeNamesAreValidRosNames) {
  EXPECT_EQ(ros_node_name("uav gate-1"), "uav_gate_1");
  EXPECT_EQ(ros_node_name("7th"), "_7th");
  EXPECT_EQ(ros_node_name(""), "_");
  EXPECT_EQ(ros_node_name("gate_uav1"), "gate_uav1");
}

TEST(RosGraph, GidSizeFollowsTheDistribution) {
  EXPECT_EQ(gid_size_for_distro("humble"), 24u);
  EXPECT_EQ(gid_size_for_distro("jazzy"), 16u);
  EXPECT_THROW(gid_size_for_distro("hydro"), std::invalid_argument);
}

// Worked by hand from rmw_dds_common's .msg files, XCDR1 little endian.
TEST(RosGraph, ParticipantEntitiesInfoBytes) {
  std::array<std::uint8_t, 16> p{}, w{};
  p.fill(0xaa);
  w.fill(0xbb);
  GraphNode n;
  n.node_name = "ab";
  n.writers = {w};
  const auto jazzy = serialize_participant_entities_info(p, {n}, 16);
  // 4 encapsulation + 16 gid + 4 count + (4+2 "/\0" +2 pad) + (4+3 "ab\0" +1 pad) + 4 readers + 4 + 16
  ASSERT_EQ(jazzy.size(), 4u + 16 + 4 + 8 + 8 + 4 + 4 + 16);
  EXPECT_EQ(jazzy[1], 0x01);  // CDR_LE
  EXPECT_EQ(jazzy[4], 0xaa);  // participant gid
  EXPECT_EQ(jazzy[20], 1);    // one node
  EXPECT_EQ(jazzy[24], 2);    // "/" + NUL
  EXPECT_EQ(jazzy[28], '/');
  EXPECT_EQ(jazzy[32], 3);  // "ab" + NUL
  EXPECT_EQ(jazzy[36], 'a');
  EXPECT_EQ(jazzy[40], 0);  // no readers
  EXPECT_EQ(jazzy[44], 1);  // one writer
  EXPECT_EQ(jazzy[48], 0xbb);
  const auto humble = serialize_participant_entities_info(p, {n}, 24);
  EXPECT_EQ(humble.size(), jazzy.size() + 8 + 8);  // both gids padded to 24 bytes with zeros
  EXPECT_EQ(humble[4 + 16], 0);
}

}  // namespace
