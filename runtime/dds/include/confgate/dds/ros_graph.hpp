// Presence in the ROS 2 graph: rmw implementations publish each
// participant's nodes and their endpoints' GIDs as
// rmw_dds_common/msg/ParticipantEntitiesInfo on the topic
// ros_discovery_info; `ros2 node list` and `ros2 node info` read it. confgate
// does the same, so its node shows up there with its publishers and
// subscriptions.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "confgate/dds/participant.hpp"

namespace eprosima::fastdds::dds {
class DataWriter;
}

namespace confgate::dds {

/// rmw_dds_common's Gid is char[24] up to Humble and char[16] from Iron on:
/// the two do not read each other, so the distribution is a setting.
std::size_t gid_size_for_distro(const std::string& distro);

/// A valid ROS 2 node name from any text ("UAV-1 gate" -> "UAV_1_gate").
std::string ros_node_name(const std::string& name);

struct GraphNode {
  std::string node_namespace = "/";
  std::string node_name;
  std::vector<std::array<std::uint8_t, 16>> readers, writers;
};

/// The message, serialized (XCDR1 little endian, encapsulation first).
std::vector<std::uint8_t> serialize_participant_entities_info(const std::array<std::uint8_t, 16>& participant,
                                                              const std::vector<GraphNode>& nodes,
                                                              std::size_t gid_size);

class RosGraph {
 public:
  /// Creates the ros_discovery_info writer (reliable, transient local, keep
  /// last 1, as rmw_dds_common's). Throws std::runtime_error if DDS refuses.
  RosGraph(Participant& p, std::string node_name, std::size_t gid_size);
  ~RosGraph();
  RosGraph(const RosGraph&) = delete;
  RosGraph& operator=(const RosGraph&) = delete;
  /// Publishes the node with every endpoint the participant has now.
  void publish();

 private:
  Participant& participant_;
  std::string node_name_;
  std::size_t gid_size_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

}  // namespace confgate::dds
