#include "confgate/dds/keystore.hpp"

#include <gtest/gtest.h>

#include <regex>
#include <stdexcept>

namespace confgate::dds {
namespace {

std::string section(const std::string& xml, const std::string& tag) {
  std::smatch m;
  if (!std::regex_search(xml, m, std::regex("<" + tag + ">([\\s\\S]*?)</" + tag + ">"))) return "";
  return m[1];
}

TEST(Keystore, ParsesNameAndRoles) {
  const KeystoreIdentity id = parse_identity("uav7:camera+consumer");
  EXPECT_EQ(id.name, "uav7");
  ASSERT_EQ(id.roles.size(), 2u);
  EXPECT_EQ(id.roles[0], Role::kCamera);
  EXPECT_EQ(id.roles[1], Role::kConsumer);
  EXPECT_EQ(roles_name(id.roles), "camera+consumer");
}

TEST(Keystore, RejectsBadIdentities) {
  EXPECT_THROW(parse_identity("gate"), std::invalid_argument);        // no role
  EXPECT_THROW(parse_identity("gate:pilot"), std::invalid_argument);  // unknown role
  EXPECT_THROW(parse_identity("../x:gate"), std::invalid_argument);   // not a directory name
  EXPECT_THROW(parse_identity(":gate"), std::invalid_argument);
  try {
    parse_role("pilot");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("camera, gate, consumer or monitor"), std::string::npos);
  }
}

TEST(Keystore, GatePermissionsAllowExactlyItsTopics) {
  const std::string xml = permissions_xml({"gate", {Role::kGate}}, {}, 1'800'000'000);
  const std::string pub = section(xml, "publish"), sub = section(xml, "subscribe");
  EXPECT_NE(pub.find("<topic>rt/*/heading_command</topic>"), std::string::npos);
  EXPECT_NE(pub.find("<topic>rt/*/gate_status</topic>"), std::string::npos);
  EXPECT_EQ(pub.find("detections"), std::string::npos);
  EXPECT_NE(sub.find("<topic>rt/*/detections</topic>"), std::string::npos);
  EXPECT_EQ(sub.find("heading_command"), std::string::npos);
  EXPECT_NE(xml.find("<subject_name>CN=gate</subject_name>"), std::string::npos);
  EXPECT_NE(xml.find("<default>DENY</default>"), std::string::npos);
  // 1'800'000'000 s = 2027-01-15T08:00:00Z; valid from a day before, for 365 days.
  EXPECT_NE(xml.find("<not_before>2027-01-14T08:00:00</not_before>"), std::string::npos);
  EXPECT_NE(xml.find("<not_after>2028-01-15T08:00:00</not_after>"), std::string::npos);
}

TEST(Keystore, ConsumerPublishesNothingAndRolesUnite) {
  const std::string consumer = permissions_xml({"ugv", {Role::kConsumer}}, {}, 1'800'000'000);
  EXPECT_EQ(section(consumer, "publish"), "");
  EXPECT_NE(section(consumer, "subscribe").find("rt/*/heading_command"), std::string::npos);
  const std::string both =
      permissions_xml({"pinger", {Role::kCamera, Role::kConsumer, Role::kMonitor}}, {}, 1'800'000'000);
  EXPECT_NE(section(both, "publish").find("rt/*/detections"), std::string::npos);
  const std::string sub = section(both, "subscribe");
  // heading_command comes from consumer and monitor; listed once.
  EXPECT_EQ(std::regex_search(sub, std::regex("heading_command[\\s\\S]*heading_command")), false);
  EXPECT_NE(sub.find("rt/*/detections"), std::string::npos);
}

TEST(Keystore, GovernanceRefusesStrangersAndEncrypts) {
  KeystoreOptions o;
  o.domain_min = 3;
  o.domain_max = 7;
  const std::string g = governance_xml(o);
  EXPECT_NE(g.find("<min>3</min><max>7</max>"), std::string::npos);
  EXPECT_NE(g.find("<allow_unauthenticated_participants>false</allow_unauthenticated_participants>"),
            std::string::npos);
  EXPECT_NE(g.find("<enable_join_access_control>true</enable_join_access_control>"), std::string::npos);
  EXPECT_NE(g.find("<data_protection_kind>ENCRYPT</data_protection_kind>"), std::string::npos);
  EXPECT_NE(g.find("<enable_write_access_control>true</enable_write_access_control>"), std::string::npos);
}

TEST(Keystore, RejectsBadOptionsBeforeTouchingDisk) {
  KeystoreOptions o;
  o.validity_days = 0;
  EXPECT_THROW(create_keystore("/nonexistent/never", {{"g", {Role::kGate}}}, o), std::invalid_argument);
  o.validity_days = 1;
  o.domain_min = 9;
  o.domain_max = 3;
  EXPECT_THROW(create_keystore("/nonexistent/never", {{"g", {Role::kGate}}}, o), std::invalid_argument);
}

}  // namespace
}  // namespace confgate::dds
