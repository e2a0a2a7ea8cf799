// Probing a config reader with one key at a time (the configuration tables' tests).
#pragma once

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace confgate::test {

/// A YAML file setting the dotted `key` (node.gate.shard.count) to `value`.
inline std::string yaml_setting(const std::string& key, const std::string& value) {
  std::string out, indent;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = key.find('.', start);
    out += indent + key.substr(start, dot == std::string::npos ? std::string::npos : dot - start) + ":";
    if (dot == std::string::npos) break;
    out += "\n";
    indent += "  ";
    start = dot + 1;
  }
  return out + " " + value + "\n";
}

/// Keys of a config table a probe can set by name (no user-named keys, no list items).
inline bool probe_able(const std::string& key) {
  return key.find('<') == std::string::npos && key.find("[]") == std::string::npos;
}

/// For each probe-able key, `read` of a file setting it to a mapping: the
/// keys the reader refused as unknown (none when table and reader agree).
template <typename Error, typename Read>
std::vector<std::string> keys_refused_as_unknown(const std::vector<std::string>& keys,
                                                 const std::filesystem::path& file, Read read) {
  std::vector<std::string> refused;
  for (const std::string& key : keys) {
    if (!probe_able(key)) continue;
    std::ofstream(file) << yaml_setting(key, "{probe_key: 1}");
    try {
      read(file);
    } catch (const Error& e) {
      if (std::string(e.what()).find("column '" + key + "': unknown key") != std::string::npos) refused.push_back(key);
    }
  }
  return refused;
}

}  // namespace confgate::test
