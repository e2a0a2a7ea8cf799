#include "confgate/dds/endpoints.hpp"
#include "duration.hpp"

#include <fastdds/rtps/common/Locator.h>
#include <fastrtps/utils/IPLocator.h>

#include <cmath>
#include <limits>
#include <sstream>

namespace confgate::dds {
using namespace eprosima::fastdds::dds;

namespace {
using detail::duration;

template <typename Qos>
void apply(Qos& q, QosKind kind, const QosTiming& t) {
  q.reliability().kind = kind == QosKind::kSensor ? BEST_EFFORT_RELIABILITY_QOS : RELIABLE_RELIABILITY_QOS;
  q.durability().kind = VOLATILE_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = t.history_depth > 0 ? t.history_depth : (kind == QosKind::kSensor ? 5 : 10);
  q.ownership().kind = t.exclusive_ownership ? EXCLUSIVE_OWNERSHIP_QOS : SHARED_OWNERSHIP_QOS;
  // Samples sized as they are, pooled for reuse. Fast DDS's default
  // preallocates the history at the type's bound, which for messages with
  // unbounded strings and sequences is tens of KB a sample: about 3 MB per
  // namespace of a gate, almost all of it never touched.
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
}
}  // namespace

DataWriterQos writer_qos(QosKind kind, const QosTiming& timing) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  apply(q, kind, timing);
  q.deadline().period =
      std::isfinite(timing.deadline_s) ? duration(timing.deadline_s) : eprosima::fastrtps::c_TimeInfinite;
  q.liveliness().kind = AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = duration(timing.liveliness_lease_s);
  q.liveliness().announcement_period = duration(timing.liveliness_lease_s / 3.0);
  // Fast DDS heartbeats every 3 s by default: a lost sample would wait that
  // long for repair and could fall out of a keep-last history meanwhile.
  if (kind == QosKind::kReliable) {
    q.reliable_writer_qos().times.heartbeatPeriod = duration(0.05);
    q.reliable_writer_qos().times.nackSupressionDuration = duration(timing.nack_suppression_s);
  }
  // Unbounded strings keep data sharing off by itself; say so explicitly.
  q.data_sharing().off();
  q.ownership_strength().value = static_cast<std::uint32_t>(timing.ownership_strength);
  // XCDR1, said explicitly: Fast DDS then does not match our writers with the
  // node's own XCDR2-only Cyclone readers (xcdr2_reader.hpp), which would
  // otherwise count as subscribers (wait_for_subscribers) and get data.
  q.representation().m_value = {XCDR_DATA_REPRESENTATION};
  return q;
}

DataReaderQos reader_qos(QosKind kind, const QosTiming& timing) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  apply(q, kind, timing);
  // Deadline and liveliness lease stay infinite (Fast DDS's defaults, and
  // what every stock ROS 2 writer offers): requesting less would not match.
  q.type_consistency().representation.m_value = {XCDR_DATA_REPRESENTATION, XCDR2_DATA_REPRESENTATION};
  q.type_consistency().representation.hasChanged = true;  // else discovery does not announce it
  q.data_sharing().off();
  if (timing.unicast_port != 0)
    for (const auto& address : timing.unicast_addresses) {
      eprosima::fastrtps::rtps::Locator_t l;
      l.kind = LOCATOR_KIND_UDPv4;
      eprosima::fastrtps::rtps::IPLocator::setIPv4(l, address);
      l.port = timing.unicast_port;
      q.endpoint().unicast_locator_list.push_back(l);
    }
  return q;
}

namespace {
const std::vector<DataRepresentationId_t>& representations(const DataWriterQos& q) {
  return q.representation().m_value;
}
const std::vector<DataRepresentationId_t>& representations(const DataReaderQos& q) {
  return q.type_consistency().representation.m_value;
}

template <typename Qos>
EndpointQos summary(const Qos& q) {
  EndpointQos e;
  e.reliable = q.reliability().kind == RELIABLE_RELIABILITY_QOS;
  e.durability = static_cast<int>(q.durability().kind);
  const auto secs = [](const eprosima::fastrtps::Duration_t& d) {
    return d == eprosima::fastrtps::c_TimeInfinite ? std::numeric_limits<double>::infinity()
                                                   : d.seconds + d.nanosec * 1e-9;
  };
  e.deadline_s = secs(q.deadline().period);
  e.liveliness = static_cast<int>(q.liveliness().kind);
  e.lease_s = secs(q.liveliness().lease_duration);
  e.exclusive_ownership = q.ownership().kind == EXCLUSIVE_OWNERSHIP_QOS;
  for (auto r : representations(q)) e.representations.push_back(static_cast<std::int16_t>(r));
  return e;
}
}  // namespace

EndpointQos endpoint_qos(const DataWriterQos& q) { return summary(q); }
EndpointQos endpoint_qos(const DataReaderQos& q) { return summary(q); }

const char* qos_policy_name(QosPolicyId_t id) noexcept {
  switch (id) {
    case DURABILITY_QOS_POLICY_ID:
      return "DURABILITY";
    case PRESENTATION_QOS_POLICY_ID:
      return "PRESENTATION";
    case DEADLINE_QOS_POLICY_ID:
      return "DEADLINE";
    case LATENCYBUDGET_QOS_POLICY_ID:
      return "LATENCY_BUDGET";
    case OWNERSHIP_QOS_POLICY_ID:
      return "OWNERSHIP";
    case LIVELINESS_QOS_POLICY_ID:
      return "LIVELINESS";
    case PARTITION_QOS_POLICY_ID:
      return "PARTITION";
    case RELIABILITY_QOS_POLICY_ID:
      return "RELIABILITY";
    case DESTINATIONORDER_QOS_POLICY_ID:
      return "DESTINATION_ORDER";
    case DATAREPRESENTATION_QOS_POLICY_ID:
      return "DATA_REPRESENTATION";
    case DISABLEPOSITIVEACKS_QOS_POLICY_ID:
      return "DISABLE_POSITIVE_ACKS";
    default:
      return "another policy";
  }
}

std::string guid_text(const eprosima::fastrtps::rtps::GUID_t& guid) {
  std::ostringstream o;
  o << guid;
  return o.str();
}

std::size_t max_payload_bytes(const std::string& message_name) noexcept {
  return message_name == "vision_msgs/msg/Detection2DArray" ? std::size_t{1} << 20 : std::size_t{64} << 10;
}

std::string message_name_of_dds_type(const std::string& dds_name) {
  // pkg::msg::dds_::Type_ -> pkg/msg/Type
  std::string s = dds_name;
  const std::string marker = "::dds_::";
  if (const auto at = s.find(marker); at != std::string::npos) s.erase(at, marker.size() - 2);
  if (!s.empty() && s.back() == '_') s.pop_back();
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.compare(i, 2, "::") == 0) {
      out += '/';
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

}  // namespace confgate::dds
