#include <gtest/gtest.h>

#include <stdexcept>

#include "confgate/ros/message_definition.hpp"

namespace {
using namespace confgate::ros;

TEST(MessageDefinition, ParsesFieldsArraysBoundsAndSkipsConstantsAndDefaults) {
  const auto def = parse_message_definition("p/msg/T",
                                            "# comment\n"
                                            "uint8 KIND=3   # a constant\n"
                                            "float64 w 1    # a default\n"
                                            "string<=8 name\n"
                                            "int32[4] fixed\n"
                                            "Other[] many\n"
                                            "q/Thing[<=2] few\n");
  ASSERT_EQ(def.fields.size(), 5u);
  EXPECT_EQ(def.fields[0].name, "w");
  EXPECT_EQ(def.fields[0].type, Primitive::kFloat64);
  EXPECT_EQ(def.fields[1].type, Primitive::kString);
  EXPECT_EQ(def.fields[2].array, Field::Array::kFixed);
  EXPECT_EQ(def.fields[2].size, 4u);
  EXPECT_EQ(def.fields[3].message, "p/msg/Other");  // same package
  EXPECT_EQ(def.fields[3].array, Field::Array::kUnbounded);
  EXPECT_EQ(def.fields[4].message, "q/msg/Thing");
  EXPECT_EQ(def.fields[4].array, Field::Array::kBounded);
  EXPECT_EQ(def.fields[4].size, 2u);
}

TEST(MessageDefinition, ErrorsNameTheTypeAndLine) {
  try {
    parse_message_definition("p/msg/T", "int32 a\nint32[x] b\n");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("p/msg/T line 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_message_definition("p/msg/T", "time t\n"), std::invalid_argument);
}

TEST(MessageDefinition, NamesConvert) {
  EXPECT_EQ(full_message_name("std_msgs/Header"), "std_msgs/msg/Header");
  EXPECT_EQ(full_message_name("std_msgs/msg/Header"), "std_msgs/msg/Header");
  EXPECT_EQ(dds_type_name("vision_msgs/msg/Detection2DArray"), "vision_msgs::msg::dds_::Detection2DArray_");
}

TEST(MessageRegistry, BuiltinKnowsEveryTypeAndItsDependencies) {
  const auto& r = MessageRegistry::builtin();
  EXPECT_EQ(
      r.dependencies("vision_msgs/msg/Detection2DArray"),
      (std::vector<std::string>{"std_msgs/msg/Header", "builtin_interfaces/msg/Time", "vision_msgs/msg/Detection2D",
                                "vision_msgs/msg/ObjectHypothesisWithPose", "vision_msgs/msg/ObjectHypothesis",
                                "geometry_msgs/msg/PoseWithCovariance", "geometry_msgs/msg/Pose",
                                "geometry_msgs/msg/Point", "geometry_msgs/msg/Quaternion",
                                "vision_msgs/msg/BoundingBox2D", "vision_msgs/msg/Pose2D", "vision_msgs/msg/Point2D"}));
  for (const char* t :
       {"confgate_msgs/msg/Detection", "confgate_msgs/msg/HeadingCommand", "confgate_msgs/msg/GateStatus"})
    EXPECT_NE(r.find(t), nullptr) << t;
}

TEST(MessageRegistry, Ros2msgSchemaIsTheTypeThenEachDependencyUnderAnEqualsLine) {
  MessageRegistry r;
  r.add("a/msg/Top", "b/Inner x\nint8 y\n");
  r.add("b/msg/Inner", "float32 z\n");
  EXPECT_EQ(r.ros2msg_schema("a/msg/Top"),
            "b/Inner x\nint8 y\n" + std::string(80, '=') + "\nMSG: b/Inner\nfloat32 z\n");
  EXPECT_THROW(r.ros2msg_schema("a/msg/Missing"), std::out_of_range);
}

}  // namespace
