// ROS 2 message definitions (.msg): parsed into fields, for the layout of a
// type on the wire (XCDR transcoding) and for the schema text rosbag2 stores
// in MCAP files (encoding "ros2msg").
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace confgate::ros {

enum class Primitive {
  kBool,
  kByte,
  kChar,
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat32,
  kFloat64,
  kString,
  kWString,
  kMessage,  // a nested message, named by Field::message
};

/// Bytes of one value on the wire (strings and messages: 0).
std::size_t primitive_size(Primitive p) noexcept;

struct Field {
  enum class Array { kNone, kFixed, kBounded, kUnbounded };
  std::string name;
  Primitive type = Primitive::kMessage;
  std::string message;  // "pkg/msg/Type" when type is kMessage
  Array array = Array::kNone;
  std::size_t size = 0;  // kFixed: element count; kBounded: the bound
};

struct MessageDefinition {
  std::string name;  // "pkg/msg/Type"
  std::string text;  // the .msg source as written
  std::vector<Field> fields;
};

/// Parses .msg text of the type `name` ("pkg/msg/Type"). Constants and
/// default values are accepted and not kept. Throws std::invalid_argument
/// naming the line that cannot be read.
MessageDefinition parse_message_definition(const std::string& name, std::string_view text);

/// Message definitions by name, with their dependencies.
class MessageRegistry {
 public:
  /// Every type confgate reads or writes: confgate_msgs, std_msgs/Header,
  /// builtin_interfaces/Time, vision_msgs 4.x and the geometry_msgs they use.
  static const MessageRegistry& builtin();

  /// Throws std::invalid_argument for text that does not parse.
  void add(const std::string& name, std::string_view text);
  /// Null when unknown. Accepts "pkg/msg/Type" and "pkg/Type".
  const MessageDefinition* find(std::string_view name) const;
  /// The types `name` uses, directly or not, each once, in first-use order.
  /// Throws std::out_of_range naming a type that is not registered.
  std::vector<std::string> dependencies(const std::string& name) const;
  /// The schema text rosbag2 stores with each topic (encoding "ros2msg"):
  /// the type's .msg, then every dependency under a line of 80 '=' and
  /// "MSG: pkg/Type".
  std::string ros2msg_schema(const std::string& name) const;

 private:
  std::map<std::string, MessageDefinition, std::less<>> types_;
};

/// "pkg/Type" or "pkg/msg/Type" -> "pkg/msg/Type"; anything else unchanged.
std::string full_message_name(std::string_view name);
/// "pkg/msg/Type" -> "pkg::msg::dds_::Type_", the DDS type name ROS 2 uses.
std::string dds_type_name(std::string_view name);

}  // namespace confgate::ros
