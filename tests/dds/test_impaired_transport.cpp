#include "confgate/dds/impaired_transport.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>

#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "confgate/dds/endpoints.hpp"
#include "confgate/dds/participant.hpp"
#include "confgate_msgs/msg/DetectionPubSubTypes.h"

namespace confgate::dds {
namespace {
using confgate_msgs::msg::Detection;
using confgate_msgs::msg::DetectionPubSubType;

DdsSettings loopback(int domain) {
  DdsSettings s;
  s.domain = domain;
  s.transport = "udp";
  s.interfaces = {"127.0.0.1"};
  return s;
}

// Sends n samples once both sides matched; returns how many arrived.
std::uint64_t send_through(QosKind kind, const LinkImpairment& impairment, int n, const ImpairmentCounters** counters,
                           std::unique_ptr<Participant>& keep) {
  // Both participants live in this process: without this, Fast DDS would hand
  // samples over in memory and never touch the transport under test.
  eprosima::fastrtps::LibrarySettingsAttributes library;
  library.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(library);
  const int domain = 190 + static_cast<int>(getpid() % 10);
  DdsSettings impaired = loopback(domain);
  impaired.impairment = impairment;
  keep = std::make_unique<Participant>("impaired", impaired);
  Participant sender("sender", loopback(domain));
  std::atomic<std::uint64_t> got{0};
  const QosTiming t{5.0, 5.0, 1000};
  Reader<Detection, DetectionPubSubType> reader(*keep, "rt/test/detections", kind, t, [&](const Detection&) { ++got; });
  Writer<Detection, DetectionPubSubType> writer(sender, "rt/test/detections", kind, t);
  eprosima::fastdds::dds::PublicationMatchedStatus m;
  // Discovery crosses the lossy link too: wait until both sides matched.
  for (int i = 0; i < 2000 && (m.current_count == 0 || reader.matched_writers() == 0); ++i) {
    writer.get().get_publication_matched_status(m);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_GT(reader.matched_writers(), 0) << "no discovery within 20 s";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  Detection d;
  for (int i = 1; i <= n; ++i) {
    d.sequence_number(static_cast<std::uint64_t>(i));
    EXPECT_TRUE(writer.write(d)) << i;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  if (kind == QosKind::kReliable) writer.get().wait_for_acknowledgments({10, 0});
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  *counters = keep->impairment_counters();
  return got.load();
}

TEST(ImpairedTransport, LosesAboutTheGivenShareOfBestEffortData) {
  std::unique_ptr<Participant> keep;
  const ImpairmentCounters* c = nullptr;
  const std::uint64_t got = send_through(QosKind::kSensor, {30.0, 0.0, 42}, 1000, &c, keep);
  ASSERT_NE(c, nullptr);
  // 1000 samples, p = 0.3: the binomial's 5 sigma band is 0.7 +- 0.073.
  EXPECT_GT(got, 620u);
  EXPECT_LT(got, 780u);
  EXPECT_GT(c->receive_dropped.load(), 0.2 * static_cast<double>(c->received.load()));
  EXPECT_EQ(c->reordered.load(), 0u);
}

TEST(ImpairedTransport, ReliableDataAllArrivesThroughLossAndReordering) {
  std::unique_ptr<Participant> keep;
  const ImpairmentCounters* c = nullptr;
  const std::uint64_t got = send_through(QosKind::kReliable, {20.0, 20.0, 7}, 500, &c, keep);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(got, 500u);
  EXPECT_GT(c->reordered.load(), 0u);
  EXPECT_GT(c->send_dropped.load(), 0u);  // the ACKNACKs it sent were lost too
}

TEST(ImpairedTransport, RejectsImpossiblePercentages) {
  DdsSettings s = loopback(231);
  s.impairment.loss_percent = 100.0;
  EXPECT_THROW(Participant("x", s), std::runtime_error);
}

}  // namespace
}  // namespace confgate::dds
