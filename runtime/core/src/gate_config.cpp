#include "confgate/core/gate_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <ostream>
#include <set>
#include <stdexcept>

#include "confgate/core/input_error.hpp"
#include "confgate/core/plugin_config_yaml.hpp"
#include "confgate/core/yaml_file.hpp"

namespace confgate::runtime {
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

GateConfig read_gate_config(const fs::path& file, const GateConfig& defaults) {
  return with_yaml_errors(file, [&]() -> GateConfig {
    const YAML::Node root = load_yaml_file(file);
    if (!root.IsMap()) throw InputError(file, 1, "", "expected a mapping with a top-level 'gate' key");
    for (const auto& item : root) {
      const std::string key = item.first.as<std::string>();
      if (key != "gate") throw InputError(file, yaml_line(item.first), key, "unknown top-level key; expected 'gate'");
    }
    const YAML::Node gate = root["gate"];
    if (!gate) throw InputError(file, 1, "gate", "is missing");
    if (!gate.IsMap()) throw InputError(file, yaml_line(gate), "gate", "expected a mapping");

    GateConfig config;
    config.hold_policy = defaults.hold_policy;
    std::vector<std::string> ids;
    const YAML::Node list = gate["proxies"];
    if (list) {
      if (!list.IsSequence())
        throw InputError(file, yaml_line(list), "gate.proxies", "expected a list of proxy ids, e.g. [area, stability]");
      for (const auto& id : list) {
        if (!id.IsScalar()) throw InputError(file, yaml_line(id), "gate.proxies", "each entry must be a proxy id");
        if (std::find(ids.begin(), ids.end(), id.Scalar()) != ids.end())
          throw InputError(file, yaml_line(id), "gate.proxies", "proxy id '" + id.Scalar() + "' is listed twice");
        if (id.Scalar() == "proxies" || id.Scalar() == "hold_policy" || id.Scalar() == "debounce_frames")
          throw InputError(file, yaml_line(id), "gate.proxies",
                           "'" + id.Scalar() + "' is reserved and cannot be a proxy id");
        ids.push_back(id.Scalar());
      }
    } else {
      for (const auto& p : defaults.proxies) ids.push_back(p.id);
    }

    std::set<std::string> defined;
    for (const auto& item : gate) {
      const std::string key = item.first.as<std::string>();
      if (key == "proxies") continue;
      if (key == "debounce_frames") {
        config.debounce_frames =
            static_cast<std::uint32_t>(yaml_integer(file, item.second, "gate.debounce_frames", 1, kMaxDebounceFrames));
        continue;
      }
      if (key == "hold_policy") {
        config.hold_policy = read_plugin_config(file, "hold_policy", "gate.hold_policy", item.second);
        continue;
      }
      if (std::find(ids.begin(), ids.end(), key) == ids.end()) {
        std::string listed;
        for (const auto& id : ids) listed += (listed.empty() ? "" : ", ") + id;
        throw InputError(file, yaml_line(item.first), "gate." + key,
                         "is not a proxy id listed in gate.proxies (listed: " + (listed.empty() ? "none" : listed) +
                             ") nor 'hold_policy' or 'debounce_frames'");
      }
      defined.insert(key);
    }
    for (const auto& id : ids) {
      if (defined.count(id) == 0) {
        // Listing a default's id without a section means that default.
        const auto d = std::find_if(defaults.proxies.begin(), defaults.proxies.end(),
                                    [&](const PluginConfig& p) { return p.id == id; });
        if (d != defaults.proxies.end()) {
          config.proxies.push_back(*d);
          continue;
        }
        throw InputError(
            file, yaml_line(list), "gate." + id,
            "is listed in gate.proxies but not defined; add a section 'gate." + id + ": {plugin: <class name>, ...}'");
      }
      config.proxies.push_back(read_plugin_config(file, id, "gate." + id, gate[id]));
    }
    if (config.hold_policy.class_name.empty())
      throw InputError(file, yaml_line(gate), "gate.hold_policy",
                       "is missing: add 'hold_policy: {plugin: <class name>, ...}' (see `confgate plugins list`)");
    return config;
  });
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

}  // namespace confgate::runtime
