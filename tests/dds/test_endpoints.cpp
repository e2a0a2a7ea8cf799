// What confgate's writers offer: a deadline unless the participant is told not to.
#include "confgate/dds/endpoints.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "confgate/dds/participant.hpp"
#include "confgate_msgs/msg/DetectionPubSubTypes.h"

namespace confgate::dds {
namespace {
using confgate_msgs::msg::Detection;
using confgate_msgs::msg::DetectionPubSubType;
using eprosima::fastdds::dds::DataReaderQos;

DdsSettings loopback(bool offer_deadlines) {
  DdsSettings s;
  s.domain = 170 + static_cast<int>(getpid() % 10);
  s.transport = "udp";
  s.interfaces = {"127.0.0.1"};
  s.offer_deadlines = offer_deadlines;
  return s;
}

// What a reader with this QoS on the writer's topic sees: a match, or Fast
// DDS's refusal naming the policy. Either is positive evidence, so the wait
// (up to 20 s, for a loaded machine) ends as soon as one arrives.
enum class Outcome { kMatched, kIncompatibleDeadline, kIncompatibleOther, kNothing };
Outcome reader_outcome(Participant& p, const std::string& topic, const DataReaderQos& qos) {
  auto& t = p.topic(topic, eprosima::fastdds::dds::TypeSupport(new RosType<DetectionPubSubType>()));
  auto* reader = p.subscriber().create_datareader(&t, qos);
  EXPECT_NE(reader, nullptr);
  Outcome outcome = Outcome::kNothing;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (outcome == Outcome::kNothing && std::chrono::steady_clock::now() < until) {
    eprosima::fastdds::dds::SubscriptionMatchedStatus matched;
    eprosima::fastdds::dds::RequestedIncompatibleQosStatus refused;
    reader->get_subscription_matched_status(matched);
    reader->get_requested_incompatible_qos_status(refused);
    if (matched.current_count > 0)
      outcome = Outcome::kMatched;
    else if (refused.total_count > 0)
      outcome = refused.last_policy_id == eprosima::fastdds::dds::DEADLINE_QOS_POLICY_ID
                    ? Outcome::kIncompatibleDeadline
                    : Outcome::kIncompatibleOther;
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  p.subscriber().delete_datareader(reader);
  return outcome;
}

TEST(WriterQos, OffersTheTimingsDeadlineByDefault) {
  Participant p("offers", loopback(true));
  Writer<Detection, DetectionPubSubType> writer(p, "rt/offers/detections", QosKind::kSensor, QosTiming{0.5, 1.0});
  const auto period = writer.get().get_qos().deadline().period;
  EXPECT_EQ(period.seconds, 0);
  EXPECT_EQ(period.nanosec, 500000000u);
  // A reader that requests a deadline of a second matches: 0.5 s is offered.
  DataReaderQos asks = reader_qos(QosKind::kSensor, QosTiming{});
  asks.deadline().period = {1, 0};
  EXPECT_EQ(reader_outcome(p, "rt/offers/detections", asks), Outcome::kMatched);
}

TEST(WriterQos, ReliableWritersTakeTheParticipantsNackSuppression) {
  // Fast DDS's default (0) unless the participant says otherwise; only
  // reliable writers have the setting, and it stays off the wire (no QoS to match).
  EXPECT_EQ(writer_qos(QosKind::kReliable, QosTiming{}).reliable_writer_qos().times.nackSupressionDuration,
            eprosima::fastrtps::Duration_t(0, 0));
  DdsSettings settings = loopback(false);
  settings.nack_suppression_s = 0.05;
  Participant p("nack", settings);
  Writer<Detection, DetectionPubSubType> reliable(p, "rt/nack/detections", QosKind::kReliable, QosTiming{});
  const auto d = reliable.get().get_qos().reliable_writer_qos().times.nackSupressionDuration;
  EXPECT_EQ(d.seconds, 0);
  EXPECT_EQ(d.nanosec, 50000000u);
  EXPECT_EQ(reliable.get().get_qos().reliable_writer_qos().times.heartbeatPeriod,
            eprosima::fastrtps::Duration_t(0, 50000000u));
  // A stock reliable reader (rclcpp's default QoS) still matches.
  EXPECT_EQ(reader_outcome(p, "rt/nack/detections", reader_qos(QosKind::kReliable, QosTiming{})), Outcome::kMatched);
}

TEST(WriterQos, WithoutOfferedDeadlinesMatchesStockReadersOnly) {
  Participant p("no-deadlines", loopback(false));
  Writer<Detection, DetectionPubSubType> writer(p, "rt/nodeadline/detections", QosKind::kSensor, QosTiming{0.5, 1.0});
  EXPECT_EQ(writer.get().get_qos().deadline().period, eprosima::fastrtps::c_TimeInfinite);
  // Stock ROS 2 requests no deadline: it matches; a reader that requests one does not.
  EXPECT_EQ(reader_outcome(p, "rt/nodeadline/detections", reader_qos(QosKind::kSensor, QosTiming{})),
            Outcome::kMatched);
  DataReaderQos asks = reader_qos(QosKind::kSensor, QosTiming{});
  asks.deadline().period = {1, 0};
  EXPECT_EQ(reader_outcome(p, "rt/nodeadline/detections", asks), Outcome::kIncompatibleDeadline);
}

}  // namespace
}  // namespace confgate::dds

namespace {
// An open domain lets anyone send a sample: a huge one is refused before it
// is decoded (decoding nested sequences costs far more than the bytes).
template <typename PubSubType, typename T>
bool decodes(std::size_t payload_bytes, const T& sample, T& out) {
  confgate::dds::RosType<PubSubType> type;
  auto* data = const_cast<T*>(&sample);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      std::max<std::uint32_t>(type.getSerializedSizeProvider(data)(), static_cast<std::uint32_t>(payload_bytes)));
  EXPECT_TRUE(type.serialize(data, &payload));
  if (payload_bytes > payload.length) payload.length = static_cast<std::uint32_t>(payload_bytes);  // trailing bytes
  return type.deserialize(&payload, &out);
}
}  // namespace

TEST(RosType, RefusesPayloadsBeyondTheMessagesLimitBeforeDecoding) {
  using confgate_msgs::msg::Detection;
  using confgate_msgs::msg::DetectionPubSubType;
  auto& counters = confgate::dds::RosType<DetectionPubSubType>::counters();
  const auto oversized = counters.oversized.load();
  Detection d, out;
  d.cx(0.5);
  EXPECT_TRUE((decodes<DetectionPubSubType>(0, d, out)));
  EXPECT_DOUBLE_EQ(out.cx(), 0.5);
  EXPECT_EQ(counters.oversized.load(), oversized);
  EXPECT_TRUE((decodes<DetectionPubSubType>(64 << 10, d, out)));  // at the limit: still read
  EXPECT_FALSE((decodes<DetectionPubSubType>((64 << 10) + 1, d, out)));
  EXPECT_EQ(counters.oversized.load(), oversized + 1);
  EXPECT_EQ(confgate::dds::max_payload_bytes("vision_msgs/msg/Detection2DArray"), std::size_t{1} << 20);
  EXPECT_EQ(confgate::dds::max_payload_bytes("confgate_msgs/msg/HeadingCommand"), std::size_t{64} << 10);
}
