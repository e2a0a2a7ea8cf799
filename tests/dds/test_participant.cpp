// What a participant's discovery check reports about remote endpoints.
#include "confgate/dds/participant.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "confgate/dds/endpoints.hpp"
#include "confgate/dds/xcdr2_reader.hpp"
#include "confgate_msgs/msg/DetectionPubSubTypes.h"

namespace confgate::dds {
namespace {
using confgate_msgs::msg::Detection;
using confgate_msgs::msg::DetectionPubSubType;

constexpr const char* kDetectionType = "confgate_msgs::msg::dds_::Detection_";

DdsSettings loopback() {
  DdsSettings s;
  s.domain = 180 + static_cast<int>(getpid() % 10);
  s.transport = "udp";
  s.interfaces = {"127.0.0.1"};
  return s;
}

// A gate in another process reads each input topic twice: Fast DDS for
// XCDR1, its Cyclone participant for XCDR2-only writers. Our XCDR1 writer not
// matching the second reader is by design; a stock XCDR2-only reader not
// matching it is a real problem and must still be named.
TEST(ParticipantDiscovery, AnotherNodesXcdr2ReaderIsNoProblemAStockOneIs) {
  const DdsSettings settings = loopback();
  Participant camera("camera-node", settings);
  Writer<Detection, DetectionPubSubType> to_gate(camera, "rt/cam1/detections", QosKind::kSensor, QosTiming{});
  Writer<Detection, DetectionPubSubType> to_stock(camera, "rt/cam2/detections", QosKind::kSensor, QosTiming{});

  Xcdr2Participant other_gate("other-gate", settings);  // announces kXcdr2CompanionUserData
  const dds_entity_t companion_reader = create_xcdr2_reader(
      other_gate, "rt/cam1/detections", dds::xcdr2_descriptors(kDetectionType)[0], false, 5, nullptr);
  // A stock Cyclone participant in the same (already created) domain: no mark.
  const dds_entity_t stock = dds_create_participant(static_cast<dds_domainid_t>(settings.domain), nullptr, nullptr);
  ASSERT_GT(stock, 0);
  const dds_entity_t stock_topic =
      dds_create_topic(stock, confgate_cyclone_type(kDetectionType), "rt/cam2/detections", nullptr, nullptr);
  dds_qos_t* q = dds_create_qos();
  const dds_data_representation_id_t xcdr2_only[1] = {DDS_DATA_REPRESENTATION_XCDR2};
  dds_qset_data_representation(q, 1, xcdr2_only);
  const dds_entity_t stock_reader = dds_create_reader(stock, stock_topic, q, nullptr);
  dds_delete_qos(q);
  ASSERT_GT(stock_reader, 0);

  // Evidence that the check has run for both readers, without a sleep:
  // Fast DDS 2.9 matches our XCDR1 writers with XCDR2-only readers (the
  // reason node readers for XCDR2 open only when needed, LazyXcdr2Reader),
  // and it tells the participant listener of a reader before it matches it;
  // Cyclone's readers refuse our writers; the stock one was reported.
  const auto refused = [](dds_entity_t reader) {
    dds_requested_incompatible_qos_status_t st{};
    dds_get_requested_incompatible_qos_status(reader, &st);
    return st.total_count > 0;
  };
  const auto matched = [](Writer<Detection, DetectionPubSubType>& w) {
    eprosima::fastdds::dds::PublicationMatchedStatus st;
    w.get().get_publication_matched_status(st);
    return st.current_count;
  };
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while ((!refused(companion_reader) || !refused(stock_reader) || matched(to_gate) == 0 ||
          camera.diagnostics().count("rt/cam2/detections") == 0) &&
         std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(refused(companion_reader));
  EXPECT_TRUE(refused(stock_reader));
  EXPECT_EQ(matched(to_gate), 1);  // the companion reader, discovered by the camera's participant
  EXPECT_EQ(camera.diagnostics().count("rt/cam2/detections"), 1u);
  EXPECT_NE(camera.diagnostics()
                .last({"rt/cam2/detections"})
                .find("requests more than our writer offers (policy "
                      "DATA_REPRESENTATION); Fast DDS 2.9 matches them regardless and sends, but the peer drops"),
            std::string::npos);
  EXPECT_EQ(camera.diagnostics().count("rt/cam1/detections"), 0u) << camera.diagnostics().last({"rt/cam1/detections"});
  dds_delete(stock);
}

}  // namespace
}  // namespace confgate::dds
