#include "confgate/dds/ros_graph.hpp"

#include <cstring>
#include <stdexcept>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace confgate::dds {
namespace {
using eprosima::fastrtps::rtps::SerializedPayload_t;

struct Cdr {
  std::vector<std::uint8_t> b{0x00, 0x01, 0x00, 0x00};  // CDR_LE
  void align(std::size_t n) {
    while ((b.size() - 4) % n != 0) b.push_back(0);
  }
  void u32(std::uint32_t v) {
    align(4);
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    b.insert(b.end(), s.begin(), s.end());
    b.push_back(0);
  }
  void gid(const std::array<std::uint8_t, 16>& g, std::size_t size) {
    b.insert(b.end(), g.begin(), g.end());
    b.insert(b.end(), size - 16, 0);  // Humble's 24 bytes: zero padded, as rmw does
  }
};

// The message is built by RosGraph and handed over already serialized.
struct Serialized {
  std::vector<std::uint8_t> bytes;
};

class ParticipantEntitiesInfoType : public eprosima::fastdds::dds::TopicDataType {
 public:
  ParticipantEntitiesInfoType() {
    setName("rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_");
    m_typeSize = 64 * 1024;  // payload pool hint; unbounded in principle
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    const auto& s = *static_cast<const Serialized*>(data);
    if (s.bytes.size() > payload->max_size) return false;
    std::memcpy(payload->data, s.bytes.data(), s.bytes.size());
    payload->length = static_cast<std::uint32_t>(s.bytes.size());
    payload->encapsulation = CDR_LE;
    return true;
  }
  bool deserialize(SerializedPayload_t*, void*) override { return false; }  // written, never read here
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<std::uint32_t>(static_cast<const Serialized*>(data)->bytes.size()); };
  }
  void* createData() override { return new Serialized(); }
  void deleteData(void* data) override { delete static_cast<Serialized*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

std::array<std::uint8_t, 16> gid_of(const eprosima::fastrtps::rtps::GUID_t& guid) {
  std::array<std::uint8_t, 16> g{};
  std::memcpy(g.data(), guid.guidPrefix.value, 12);
  std::memcpy(g.data() + 12, guid.entityId.value, 4);
  return g;
}
}  // namespace

std::size_t gid_size_for_distro(const std::string& distro) {
  if (distro == "humble" || distro == "galactic" || distro == "foxy") return 24;
  if (distro == "iron" || distro == "jazzy" || distro == "kilted" || distro == "rolling") return 16;
  throw std::invalid_argument("unknown ROS 2 distribution '" + distro +
                              "' (humble, iron, jazzy, kilted or rolling: it sets rmw_dds_common's GID size)");
}

std::string ros_node_name(const std::string& name) {
  std::string out;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    out += ok ? c : '_';
  }
  if (out.empty() || (out[0] >= '0' && out[0] <= '9')) out.insert(out.begin(), '_');
  return out;
}

std::vector<std::uint8_t> serialize_participant_entities_info(const std::array<std::uint8_t, 16>& participant,
                                                              const std::vector<GraphNode>& nodes,
                                                              std::size_t gid_size) {
  Cdr c;
  c.gid(participant, gid_size);
  c.u32(static_cast<std::uint32_t>(nodes.size()));
  for (const GraphNode& n : nodes) {
    c.str(n.node_namespace);
    c.str(n.node_name);
    c.u32(static_cast<std::uint32_t>(n.readers.size()));
    for (const auto& g : n.readers) c.gid(g, gid_size);
    c.u32(static_cast<std::uint32_t>(n.writers.size()));
    for (const auto& g : n.writers) c.gid(g, gid_size);
  }
  return std::move(c.b);
}

RosGraph::RosGraph(Participant& p, std::string node_name, std::size_t gid_size)
    : participant_(p), node_name_(ros_node_name(node_name)), gid_size_(gid_size) {
  auto& topic = p.topic("ros_discovery_info", eprosima::fastdds::dds::TypeSupport(new ParticipantEntitiesInfoType()));
  eprosima::fastdds::dds::DataWriterQos q = eprosima::fastdds::dds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = eprosima::fastdds::dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = eprosima::fastdds::dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  q.data_sharing().off();
  writer_ = p.publisher().create_datawriter(&topic, q);
  if (writer_ == nullptr)
    throw std::runtime_error("cannot create the ros_discovery_info writer" +
                             p.refusal_hint("ros_discovery_info", "publishing"));
}

RosGraph::~RosGraph() {
  if (writer_) participant_.publisher().delete_datawriter(writer_);
}

void RosGraph::publish() {
  GraphNode node;
  node.node_name = node_name_;
  for (const auto& e : participant_.local_endpoints())
    (e.is_reader ? node.readers : node.writers).push_back(gid_of(e.guid));
  Serialized s{serialize_participant_entities_info(gid_of(participant_.get().guid()), {node}, gid_size_)};
  writer_->write(&s);
}

}  // namespace confgate::dds
