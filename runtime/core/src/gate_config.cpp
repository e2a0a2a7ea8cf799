#include "confgate/core/gate_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <ostream>
#include <set>
#include <stdexcept>

#include "confgate/core/config_table.hpp"
#include "confgate/core/input_error.hpp"
#include "confgate/core/plugin_config_yaml.hpp"
#include "confgate/core/yaml_file.hpp"

namespace confgate::core {
namespace fs = std::filesystem;

namespace {

PluginConfig builtin(const char* id, const char* class_name) {
  return PluginConfig{id, class_name, {}, "built-in default"};
}

}  // namespace

PluginConfig read_plugin_config(const fs::path& file, const std::string& id, const std::string& key_path,
                                const YAML::Node& node) {
  if (!node.IsMap())
    throw InputError(file, yaml_line(node), key_path,
                     "expected a mapping with 'plugin: <class name>' and the plugin's parameters");
  PluginConfig plugin;
  plugin.id = id;
  plugin.where = file.string() + ":" + std::to_string(yaml_line(node));
  for (const auto& item : node) {
    const std::string key = item.first.as<std::string>();
    const YAML::Node& value = item.second;
    const std::string full_key = key_path + "." + key;
    if (!value.IsScalar())
      throw InputError(file, yaml_line(value), full_key, "expected a single value (number, integer, boolean or text)");
    if (key == "plugin") {
      plugin.class_name = value.Scalar();
    } else {
      plugin.parameters[key] = ParameterInput{
          value.Scalar(), file.string() + ":" + std::to_string(yaml_line(value)) + " (" + full_key + ")"};
    }
  }
  if (plugin.class_name.empty())
    throw InputError(file, yaml_line(node), key_path + ".plugin",
                     "is missing: name the plugin class, e.g. plugin: vendor/MyProxy (see `confgate plugins list`)");
  return plugin;
}

namespace {

// A YAML scalar: plain when YAML reads it back as the same text, else double-quoted.
std::string yaml_scalar(const std::string& text) {
  static const char* const kSafe = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./+-";
  const bool numeric = !text.empty() && text.find_first_not_of("0123456789.-+eE") == std::string::npos;
  const bool plain = !text.empty() && text.find_first_not_of(kSafe) == std::string::npos &&
                     (numeric || (text.front() != '-' && text.front() != '.')) && text != "null" && text != "Null" &&
                     text != "NULL";
  if (plain) return text;
  std::string out = "\"";
  for (const unsigned char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      out += b;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

void write_plugin(const PluginConfig& p, std::ostream& out) {
  out << "  " << p.id << ":\n    plugin: " << yaml_scalar(p.class_name) << "\n";
  for (const auto& [name, value] : p.parameters) out << "    " << name << ": " << yaml_scalar(value.text) << "\n";
}

}  // namespace

void write_gate_config(const GateConfig& config, const std::string& comment, std::ostream& out) {
  std::size_t start = 0;
  while (start < comment.size()) {
    const std::size_t end = std::min(comment.find('\n', start), comment.size());
    out << "# " << comment.substr(start, end - start) << "\n";
    start = end + 1;
  }
  out << "gate:\n  proxies: [";
  for (std::size_t i = 0; i < config.proxies.size(); ++i) out << (i ? ", " : "") << config.proxies[i].id;
  out << "]\n";
  for (const auto& p : config.proxies) write_plugin(p, out);
  PluginConfig policy = config.hold_policy;
  policy.id = "hold_policy";
  write_plugin(policy, out);
  out << "  debounce_frames: " << config.debounce_frames << "\n";
}

namespace {

// What the reader builds: the config, the ids gate.proxies lists and their sections.
struct GateReading {
  GateConfig config;
  const GateConfig* defaults = nullptr;
  std::vector<std::string> ids;
  std::map<std::string, YAML::Node> sections;
  YAML::Node list;
};
using Section = ConfigSection<GateReading>;

Section gate_section() {
  Section s;
  s.begin = [](GateReading& r, const ConfigValue&) {
    r.config.hold_policy = r.defaults->hold_policy;
    for (const auto& p : r.defaults->proxies) r.ids.push_back(p.id);
  };
  s.keys = {
      custom_key<GateReading>(
          "proxies", "list of text", "proxy ids, each once",
          "the proxies that must all pass for EXECUTE; each id is a section below (or a default's id); default: "
          "area, stability",
          [](GateReading& r, const ConfigValue& v) {
            r.list = v.node;
            if (!v.node.IsSequence()) v.fail("expected a list of proxy ids, e.g. [area, stability]");
            r.ids.clear();
            for (const auto& id : v.node) {
              if (!id.IsScalar()) v.fail_at(id, v.key, "each entry must be a proxy id");
              if (std::find(r.ids.begin(), r.ids.end(), id.Scalar()) != r.ids.end())
                v.fail_at(id, v.key, "proxy id '" + id.Scalar() + "' is listed twice");
              if (id.Scalar() == "proxies" || id.Scalar() == "hold_policy" || id.Scalar() == "debounce_frames")
                v.fail_at(id, v.key, "'" + id.Scalar() + "' is reserved and cannot be a proxy id");
              r.ids.push_back(id.Scalar());
            }
          }),
      custom_key<GateReading>(
          "debounce_frames", "integer", "[1, " + std::to_string(kMaxDebounceFrames) + "]",
          "consecutive passing frames needed before EXECUTE (1: the paper)",
          [](GateReading& r, const ConfigValue& v) {
            r.config.debounce_frames = static_cast<std::uint32_t>(v.integer(1, kMaxDebounceFrames));
          },
          [](const GateReading& r) { return std::to_string(r.config.debounce_frames); }),
      custom_key<GateReading>("hold_policy", "mapping", "{plugin: CLASS, PARAMETER: VALUE, ...}",
                              "what is issued on HOLD (`confgate plugins list`); default: the paper's bounded blend",
                              [](GateReading& r, const ConfigValue& v) {
                                r.config.hold_policy = read_plugin_config(v.file, "hold_policy", v.key, v.node);
                              }),
  };
  s.other = custom_key<GateReading>(
      "<proxy id>", "mapping", "{plugin: CLASS, PARAMETER: VALUE, ...}",
      "a proxy listed in gate.proxies: its class and parameters (`confgate plugins describe CLASS`)",
      [](GateReading& r, const ConfigValue& v) {
        if (std::find(r.ids.begin(), r.ids.end(), v.name) == r.ids.end()) {
          std::string listed;
          for (const auto& id : r.ids) listed += (listed.empty() ? "" : ", ") + id;
          throw InputError(v.file, v.key_line, v.key,
                           "is not a proxy id listed in gate.proxies (listed: " + (listed.empty() ? "none" : listed) +
                               ") nor 'hold_policy' or 'debounce_frames'");
        }
        r.sections[v.name] = v.node;
      });
  s.finish = [](GateReading& r, const ConfigValue& v) {
    for (const auto& id : r.ids) {
      const auto section = r.sections.find(id);
      if (section == r.sections.end()) {
        // Listing a default's id without a section means that default.
        const auto d = std::find_if(r.defaults->proxies.begin(), r.defaults->proxies.end(),
                                    [&](const PluginConfig& p) { return p.id == id; });
        if (d != r.defaults->proxies.end()) {
          r.config.proxies.push_back(*d);
          continue;
        }
        throw InputError(
            v.file, yaml_line(r.list), "gate." + id,
            "is listed in gate.proxies but not defined; add a section 'gate." + id + ": {plugin: <class name>, ...}'");
      }
      r.config.proxies.push_back(read_plugin_config(v.file, id, "gate." + id, section->second));
    }
    if (r.config.hold_policy.class_name.empty())
      v.fail_at(v.node, "gate.hold_policy",
                "is missing: add 'hold_policy: {plugin: <class name>, ...}' (see `confgate plugins list`)");
  };
  return s;
}

const Section& gate_file() {
  static const Section root = [] {
    Section s;
    s.keys = {section_key<GateReading>("gate", "one gate: its proxies and HOLD policy", gate_section(),
                                       [](GateReading&, const ConfigValue& v) { v.fail("expected a mapping"); })};
    return s;
  }();
  return root;
}

}  // namespace

GateConfig read_gate_config(const fs::path& file, const GateConfig& defaults) {
  return with_yaml_errors(file, [&]() -> GateConfig {
    const YAML::Node root = load_yaml_file(file);
    if (!root.IsMap()) throw InputError(file, 1, "", "expected a mapping with a top-level 'gate' key");
    for (const auto& item : root) {
      const std::string key = item.first.as<std::string>();
      if (key != "gate") throw InputError(file, yaml_line(item.first), key, "unknown top-level key; expected 'gate'");
    }
    if (!root["gate"]) throw InputError(file, 1, "gate", "is missing");
    GateReading reading;
    reading.defaults = &defaults;
    read_config_section(reading, gate_file(), file, root, "");
    return reading.config;
  });
}

void write_gate_config_reference(const GateConfig& defaults, std::ostream& out) {
  GateReading reading;
  reading.defaults = &defaults;
  reading.config = defaults;
  write_config_reference(gate_file(), reading, out);
}

std::vector<std::string> gate_config_keys() {
  std::vector<std::string> keys;
  list_config_keys(gate_file(), "", keys);
  return keys;
}

void select_hold_policy(GateConfig& config, const std::string& class_name) {
  if (config.hold_policy.class_name == class_name) return;
  config.hold_policy = builtin("hold_policy", class_name.c_str());
}

void override_parameter(GateConfig& config, const std::string& class_name, const std::string& key,
                        const std::string& value, const std::string& flag) {
  bool applied = false;
  const auto apply = [&](PluginConfig& p) {
    if (p.class_name != class_name) return;
    p.parameters[key] = ParameterInput{value, flag};
    applied = true;
  };
  for (auto& p : config.proxies) apply(p);
  apply(config.hold_policy);
  if (!applied)
    throw std::invalid_argument(flag + " sets " + key + " of " + class_name +
                                ", which this gate does not use (check --gate / --policy or the config)");
}

}  // namespace confgate::core
