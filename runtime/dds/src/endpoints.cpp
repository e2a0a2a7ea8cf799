#include "confgate/dds/endpoints.hpp"
#include "duration.hpp"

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
  q.deadline().period = duration(t.deadline_s);
  q.liveliness().kind = AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = duration(t.liveliness_lease_s);
  q.ownership().kind = t.exclusive_ownership ? EXCLUSIVE_OWNERSHIP_QOS : SHARED_OWNERSHIP_QOS;
}
}  // namespace

DataWriterQos writer_qos(QosKind kind, const QosTiming& timing) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  apply(q, kind, timing);
  q.liveliness().announcement_period = duration(timing.liveliness_lease_s / 3.0);
  // Fast DDS heartbeats every 3 s by default: a lost sample would wait that
  // long for repair and could fall out of a keep-last history meanwhile.
  if (kind == QosKind::kReliable) q.reliable_writer_qos().times.heartbeatPeriod = duration(0.05);
  // Unbounded strings keep data sharing off by itself; say so explicitly.
  q.data_sharing().off();
  q.ownership_strength().value = static_cast<std::uint32_t>(timing.ownership_strength);
  return q;
}

DataReaderQos reader_qos(QosKind kind, const QosTiming& timing) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  apply(q, kind, timing);
  q.data_sharing().off();
  return q;
}

}  // namespace confgate::dds
