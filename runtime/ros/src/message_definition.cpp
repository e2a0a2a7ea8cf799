#include "confgate/ros/message_definition.hpp"

#include "builtin_definitions.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <functional>
#include <stdexcept>

namespace confgate::ros {
namespace {

struct PrimitiveName {
  std::string_view name;
  Primitive type;
};
constexpr PrimitiveName kPrimitives[] = {
    {"bool", Primitive::kBool},       {"byte", Primitive::kByte},     {"char", Primitive::kChar},
    {"int8", Primitive::kInt8},       {"uint8", Primitive::kUint8},   {"int16", Primitive::kInt16},
    {"uint16", Primitive::kUint16},   {"int32", Primitive::kInt32},   {"uint32", Primitive::kUint32},
    {"int64", Primitive::kInt64},     {"uint64", Primitive::kUint64}, {"float32", Primitive::kFloat32},
    {"float64", Primitive::kFloat64}, {"string", Primitive::kString}, {"wstring", Primitive::kWString},
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool parse_size(std::string_view s, std::size_t& out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::string package_of(const std::string& name) { return name.substr(0, name.find('/')); }

}  // namespace

std::size_t primitive_size(Primitive p) noexcept {
  switch (p) {
    case Primitive::kBool:
    case Primitive::kByte:
    case Primitive::kChar:
    case Primitive::kInt8:
    case Primitive::kUint8:
      return 1;
    case Primitive::kInt16:
    case Primitive::kUint16:
      return 2;
    case Primitive::kInt32:
    case Primitive::kUint32:
    case Primitive::kFloat32:
      return 4;
    case Primitive::kInt64:
    case Primitive::kUint64:
    case Primitive::kFloat64:
      return 8;
    default:
      return 0;
  }
}

std::string full_message_name(std::string_view name) {
  const auto slash = name.find('/');
  if (slash == std::string_view::npos || name.find('/', slash + 1) != std::string_view::npos) return std::string(name);
  return std::string(name.substr(0, slash)) + "/msg/" + std::string(name.substr(slash + 1));
}

std::string dds_type_name(std::string_view name) {
  std::string full = full_message_name(name), out;
  const auto last = full.rfind('/');
  for (char c : full.substr(0, last)) out += c == '/' ? std::string("::") : std::string(1, c);
  return out + "::dds_::" + full.substr(last + 1) + "_";
}

MessageDefinition parse_message_definition(const std::string& name, std::string_view text) {
  MessageDefinition def;
  def.name = full_message_name(name);
  def.text = std::string(text);
  const std::string package = package_of(def.name);
  std::size_t line_number = 0;
  while (!text.empty()) {
    const auto end = text.find('\n');
    std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    ++line_number;
    const auto fail = [&](const std::string& why) {
      throw std::invalid_argument(def.name + " line " + std::to_string(line_number) + ": " + why + " in '" +
                                  std::string(trim(line)) + "'");
    };
    line = trim(line.substr(0, line.find('#')));
    if (line.empty()) continue;
    const auto space = line.find_first_of(" \t");
    if (space == std::string_view::npos) fail("a field needs a type and a name");
    std::string_view type = line.substr(0, space), rest = trim(line.substr(space));
    const auto name_end = rest.find_first_of(" \t=");
    const std::string_view field_name = rest.substr(0, name_end);
    if (field_name.empty() || !(std::isalpha(static_cast<unsigned char>(field_name[0]))))
      fail("a field name must start with a letter");
    if (name_end != std::string_view::npos && trim(rest.substr(name_end)).starts_with("=")) continue;  // a constant
    Field f;
    f.name = std::string(field_name);
    if (const auto open = type.find('['); open != std::string_view::npos) {
      if (type.back() != ']') fail("an array type ends with ']'");
      std::string_view inner = type.substr(open + 1, type.size() - open - 2);
      type = type.substr(0, open);
      if (inner.empty()) {
        f.array = Field::Array::kUnbounded;
      } else if (inner.starts_with("<=")) {
        f.array = Field::Array::kBounded;
        if (!parse_size(inner.substr(2), f.size)) fail("a bound is a number");
      } else {
        f.array = Field::Array::kFixed;
        if (!parse_size(inner, f.size) || f.size == 0) fail("an array size is a positive number");
      }
    }
    if (const auto bound = type.find("<="); bound != std::string_view::npos) type = type.substr(0, bound);  // string<=N
    const auto primitive = std::find_if(std::begin(kPrimitives), std::end(kPrimitives),
                                        [&](const PrimitiveName& p) { return p.name == type; });
    if (primitive != std::end(kPrimitives)) {
      f.type = primitive->type;
    } else if (type == "time" || type == "duration") {
      fail("ROS 1 types (time, duration) are not ROS 2's");
    } else {
      f.type = Primitive::kMessage;
      f.message = full_message_name(type.find('/') == std::string_view::npos ? package + "/" + std::string(type)
                                                                             : std::string(type));
    }
    def.fields.push_back(std::move(f));
  }
  return def;
}

const MessageRegistry& MessageRegistry::builtin() {
  static const MessageRegistry registry = [] {
    MessageRegistry r;
    for (const auto& [name, text] : detail::builtin_definitions()) r.add(name, text);
    return r;
  }();
  return registry;
}

void MessageRegistry::add(const std::string& name, std::string_view text) {
  MessageDefinition def = parse_message_definition(name, text);
  types_[def.name] = std::move(def);
}

const MessageDefinition* MessageRegistry::find(std::string_view name) const {
  const auto it = types_.find(full_message_name(name));
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<std::string> MessageRegistry::dependencies(const std::string& name) const {
  std::vector<std::string> out;
  std::function<void(const std::string&)> visit = [&](const std::string& type) {
    const MessageDefinition* def = find(type);
    if (def == nullptr) throw std::out_of_range("message type " + type + " is not known");
    for (const Field& f : def->fields) {
      if (f.type != Primitive::kMessage || std::find(out.begin(), out.end(), f.message) != out.end()) continue;
      out.push_back(f.message);
      visit(f.message);
    }
  };
  visit(full_message_name(name));
  return out;
}

std::string MessageRegistry::ros2msg_schema(const std::string& name) const {
  const MessageDefinition* top = find(name);
  if (top == nullptr) throw std::out_of_range("message type " + name + " is not known");
  std::string out = top->text;
  for (const std::string& dep : dependencies(name)) {
    if (!out.empty() && out.back() != '\n') out += '\n';
    out += std::string(80, '=') + "\nMSG: ";
    const std::string pkg = package_of(dep);
    out += pkg + "/" + dep.substr(dep.rfind('/') + 1) + "\n";
    out += find(dep)->text;
  }
  return out;
}

}  // namespace confgate::ros
