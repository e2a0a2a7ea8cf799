// Loading a YAML config with errors that name the file, line and key: size
// bounded, duplicate keys refused, numbers checked finite and in range.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <string>

#include "confgate/core/input_error.hpp"
#include "confgate/core/text.hpp"
#include "confgate/core/yaml_alias_check.hpp"

namespace confgate::core {

/// Configs are small; anything larger is not one (and /dev/zero must not eat the memory).
inline constexpr std::size_t kMaxConfigBytes = std::size_t{4} << 20;

/// 1-based line of a node, for messages.
inline std::size_t yaml_line(const YAML::Node& node) { return static_cast<std::size_t>(node.Mark().line + 1); }

namespace detail {
// yaml-cpp keeps every entry of a mapping but looks keys up by the first:
// a repeated key would silently lose the later value.
inline void refuse_duplicate_keys(const std::filesystem::path& file, const YAML::Node& node, const std::string& where) {
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) continue;  // readers reject non-scalar keys themselves
      const std::string key = kv.first.Scalar();
      const std::string path = where.empty() ? key : where + "." + key;
      if (!seen.insert(key).second)
        throw InputError(file, yaml_line(kv.first), path,
                         "appears twice in the same mapping: the second value would be ignored; keep one");
      refuse_duplicate_keys(file, kv.second, path);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) refuse_duplicate_keys(file, item, where);
  }
}
}  // namespace detail

/// Throws InputError for a missing, oversized or non-text file, a syntax
/// error (with its line), an alias cycle or bomb (yaml_alias_check.hpp) and
/// a key repeated within one mapping.
inline YAML::Node load_yaml_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in || std::filesystem::is_directory(file))
    throw InputError(file, 0, "", "cannot open for reading (does it exist?)");
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxConfigBytes)
      throw InputError(file, 0, "",
                       "is larger than " + std::to_string(kMaxConfigBytes >> 20) + " MiB: not a config file");
  }
  if (text.find('\0') != std::string::npos) throw InputError(file, 0, "", "contains NUL bytes: not a YAML text file");
  YAML::Node root;
  try {
    check_yaml_aliases(file, text);  // before the node graph exists: cycles and bombs are refused, not walked
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(file, static_cast<std::size_t>(e.mark.line + 1), "", "YAML syntax error: " + e.msg);
  }
  detail::refuse_duplicate_keys(file, root, "");
  return root;
}

/// Runs a reader body, turning any yaml-cpp exception that escapes it (a
/// key that is not a scalar, a value of an unexpected shape) into an
/// InputError with the file and line, so every config error reads the same.
template <typename Body>
auto with_yaml_errors(const std::filesystem::path& file, Body&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const YAML::Exception& e) {
    throw InputError(file, static_cast<std::size_t>(e.mark.line + 1), "",
                     "unexpected YAML structure (" + e.msg + "); keys must be plain names");
  }
}

/// "[lo, hi] unit" or "(lo, hi] unit": the range a number key accepts, as messages and the reference give it.
inline std::string yaml_number_range(double lo, double hi, bool lo_open = false, const char* unit = "") {
  const auto b = [](double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", x);
    return std::string(text);
  };
  std::string r = std::string(lo_open ? "(" : "[") + b(lo) + ", " + b(hi) + "]";
  return *unit ? r + " " + unit : r;
}

/// A finite number in [lo, hi] (or (lo, hi] with lo_open); .inf and .nan are refused.
inline double yaml_number(const std::filesystem::path& file, const YAML::Node& n, const std::string& key, double lo,
                          double hi, bool lo_open = false, const char* unit = "") {
  double v = 0.0;
  bool ok = n.IsScalar();
  if (ok) {
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  const auto range = [&] { return yaml_number_range(lo, hi, lo_open, unit); };
  if (!ok) throw InputError(file, yaml_line(n), key, "expected a number in " + range());
  if (!std::isfinite(v) || v > hi || v < lo || (lo_open && v == lo))
    throw InputError(file, yaml_line(n), key,
                     "is " + quote_field(n.Scalar(), 40, false) + ", outside " + range() +
                         (std::isfinite(v) ? "" : " (it must be finite)"));
  return v;
}

/// An integer in [lo, hi].
inline std::int64_t yaml_integer(const std::filesystem::path& file, const YAML::Node& n, const std::string& key,
                                 std::int64_t lo, std::int64_t hi) {
  std::int64_t v = 0;
  bool ok = n.IsScalar();
  if (ok) {
    try {
      v = n.as<std::int64_t>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!ok) throw InputError(file, yaml_line(n), key, "expected an integer in " + range);
  if (v < lo || v > hi)
    throw InputError(file, yaml_line(n), key, "is " + quote_field(n.Scalar(), 40, false) + ", outside " + range);
  return v;
}

}  // namespace confgate::core
