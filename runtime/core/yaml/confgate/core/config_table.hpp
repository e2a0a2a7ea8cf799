// A configuration as data: each section of a config file is a table of keys
// (name, type, range with unit, default, description, setter). One reader
// walks any table (read_config_section) and one writer prints it as the
// configuration reference (write_config_reference), so the keys a reader
// accepts and the keys the reference lists cannot differ.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "confgate/core/input_error.hpp"
#include "confgate/core/text.hpp"
#include "confgate/core/yaml_file.hpp"

namespace confgate::core {

/// One value of a config file as a setter sees it: the file, the node, the
/// mapping holding it, its full key (node.gate.stale_timeout_s) and its own
/// name (stale_timeout_s; the actual name for a section's other keys).
struct ConfigValue {
  const std::filesystem::path& file;
  const YAML::Node& node;
  const YAML::Node& parent;
  std::string key;
  std::string name;
  std::size_t key_line = 0;  // the line of the key itself (0: unknown)

  std::size_t line() const { return yaml_line(node); }
  [[noreturn]] void fail(const std::string& why) const { throw InputError(file, line(), key, why); }
  [[noreturn]] void fail_at(const YAML::Node& at, const std::string& key_of_at, const std::string& why) const {
    throw InputError(file, yaml_line(at), key_of_at, why);
  }
  double number(double lo, double hi, bool lo_open = false, const char* unit = "") const {
    return yaml_number(file, node, key, lo, hi, lo_open, unit);
  }
  std::int64_t integer(std::int64_t lo, std::int64_t hi) const { return yaml_integer(file, node, key, lo, hi); }
  /// A scalar read as T; `expected` completes "expected ...".
  template <typename T>
  T scalar(const char* expected) const {
    if (node.IsScalar()) {
      try {
        return node.as<T>();
      } catch (const YAML::Exception&) {
        fail(std::string("expected ") + expected + ", got " + quote_field(node.Scalar()));
      }
    }
    fail(std::string("expected ") + expected);
  }
  std::string text(const char* expected) const { return scalar<std::string>(expected); }
  bool boolean() const { return scalar<bool>("true or false"); }
  /// A file name, relative to the config file's folder unless absolute.
  std::filesystem::path path(const char* expected = "a file name") const {
    const std::filesystem::path p = text(expected);
    return p.is_relative() ? file.parent_path() / p : p;
  }
  /// One of `values` (listed in the message in this order).
  std::string one_of(const std::vector<std::string>& values) const {
    std::string list;
    for (const auto& v : values) list += (list.empty() ? "" : ", ") + v;
    const std::string v = text(list.c_str());
    for (const auto& allowed : values)
      if (v == allowed) return v;
    fail("is " + quote_field(v, 40, false) + "; must be one of: " + list);
  }
  /// "file:line (key)": where a plugin parameter came from, for its errors.
  std::string where() const { return file.string() + ":" + std::to_string(line()) + " (" + key + ")"; }
};

template <typename State>
struct ConfigSection;

/// One key of a section. A key has a setter (its scalar or list form), a
/// section (its mapping form) or both; `items` makes it a list of mappings,
/// each walked as that section after the setter has seen the whole list.
template <typename State>
struct ConfigKey {
  std::string name;
  std::string type;   // as the reference shows it: number, integer, boolean, text, file, list, mapping, ...
  std::string range;  // the values allowed, with the unit: "(0, 3600] s", "udp, udp+shm"
  std::string description;
  std::function<std::string(const State&)> shown_default;  // empty: no default
  std::function<void(State&, const ConfigValue&)> set;
  std::shared_ptr<const ConfigSection<State>> section;
  std::shared_ptr<const ConfigSection<State>> items;
};

/// A mapping's keys, in the order they are applied (a key may depend on one
/// before it). `begin` runs before the keys, `finish` after them (checks
/// spanning keys). `other` takes every key not listed (ids chosen by the
/// user); without it an unlisted key is an error naming the listed ones.
template <typename State>
struct ConfigSection {
  std::vector<ConfigKey<State>> keys;
  std::function<void(State&, const ConfigValue&)> begin;
  std::function<void(State&, const ConfigValue&)> finish;
  std::optional<ConfigKey<State>> other;
};

namespace detail {
inline std::string join_key(const std::string& prefix, const std::string& name) {
  return prefix.empty() ? name : prefix + "." + name;
}
inline std::string shown(double v) { return format_double(v); }
}  // namespace detail

/// Applies a mapping to `state` by `section`'s table. Throws InputError.
/// `name` is the mapping's own key (for a section's other keys, the name the user chose).
template <typename State>
void read_config_section(State& state, const ConfigSection<State>& section, const std::filesystem::path& file,
                         const YAML::Node& map, const std::string& key, const std::string& name = "") {
  if (!map.IsMap()) throw InputError(file, yaml_line(map), key, "expected a mapping");
  if (!section.other) {
    std::set<std::string> names;
    for (const auto& k : section.keys) names.insert(k.name);
    for (const auto& kv : map) {
      const std::string unknown = kv.first.as<std::string>();
      if (names.count(unknown)) continue;
      std::string list;
      for (const auto& x : names) list += (list.empty() ? "" : ", ") + x;
      throw InputError(file, yaml_line(kv.first), detail::join_key(key, unknown),
                       "unknown key; expected one of: " + list);
    }
  }
  const ConfigValue whole{file, map, map, key, name, yaml_line(map)};
  if (section.begin) section.begin(state, whole);
  const auto line_of_key = [&](const std::string& key_name) {
    for (const auto& kv : map)
      if (kv.first.as<std::string>() == key_name) return yaml_line(kv.first);
    return std::size_t{0};
  };
  const auto apply = [&](const ConfigKey<State>& k, const YAML::Node& v, const std::string& key_name) {
    const ConfigValue value{file, v, map, detail::join_key(key, key_name), key_name, line_of_key(key_name)};
    if (k.section && v.IsMap()) {
      read_config_section(state, *k.section, file, v, value.key, key_name);
      return;
    }
    if (!k.set && !k.items) value.fail("expected a mapping");
    if (k.set) k.set(state, value);
    if (k.items) {
      if (!v.IsSequence()) value.fail("expected a list");
      for (const auto& item : v) read_config_section(state, *k.items, file, item, value.key, key_name);
    }
  };
  for (const auto& k : section.keys)
    if (const YAML::Node v = map[k.name]) apply(k, v, k.name);
  if (section.other) {
    std::set<std::string> names;
    for (const auto& k : section.keys) names.insert(k.name);
    for (const auto& kv : map) {
      const std::string other = kv.first.as<std::string>();
      if (!names.count(other)) apply(*section.other, kv.second, other);
    }
  }
  if (section.finish) section.finish(state, whole);
}

/// Prints the table as Markdown rows: key, type, allowed values, default,
/// description; nested sections and list items after their key
/// (`a.b`, `a[].c`), in the order they are applied.
template <typename State>
void write_config_rows(const ConfigSection<State>& section, const State& defaults, const std::string& prefix,
                       std::ostream& out) {
  const auto cell = [](const std::string& text) {
    std::string escaped;
    for (const char c : text) escaped += c == '|' ? std::string("\\|") : std::string(1, c);
    return escaped;
  };
  const auto row = [&](const ConfigKey<State>& k, const std::string& key) {
    std::string shown_default;
    if (k.shown_default) shown_default = k.shown_default(defaults);
    out << "| `" << key << "` | " << cell(k.type) << " | " << cell(k.range) << " | "
        << (shown_default.empty() ? std::string() : "`" + cell(shown_default) + "`") << " | " << cell(k.description)
        << " |\n";
    if (k.section) write_config_rows(*k.section, defaults, key, out);
    if (k.items) write_config_rows(*k.items, defaults, key + "[]", out);
  };
  for (const auto& k : section.keys) row(k, detail::join_key(prefix, k.name));
  if (section.other) row(*section.other, detail::join_key(prefix, section.other->name));
}

template <typename State>
void write_config_reference(const ConfigSection<State>& root, const State& defaults, std::ostream& out) {
  out << "| key | type | values | default | description |\n|---|---|---|---|---|\n";
  write_config_rows(root, defaults, "", out);
}

/// Every key path of a table (as the reference prints them), for tests.
template <typename State>
void list_config_keys(const ConfigSection<State>& section, const std::string& prefix, std::vector<std::string>& out) {
  const auto add = [&](const ConfigKey<State>& k) {
    const std::string key = detail::join_key(prefix, k.name);
    out.push_back(key);
    if (k.section) list_config_keys(*k.section, key, out);
    if (k.items) list_config_keys(*k.items, key + "[]", out);
  };
  for (const auto& k : section.keys) add(k);
  if (section.other) add(*section.other);
}

// Makers for the common kinds, so a key's range is written once and both
// checked and documented. `field` maps the state to the value it sets.

inline std::string config_number_range(double lo, double hi, bool lo_open, const char* unit) {
  return yaml_number_range(lo, hi, lo_open, unit);
}

template <typename State, typename Field>
ConfigKey<State> number_key(std::string name, double lo, double hi, bool lo_open, const char* unit,
                            std::string description, Field field) {
  ConfigKey<State> k;
  k.name = std::move(name);
  k.type = "number";
  k.range = config_number_range(lo, hi, lo_open, unit);
  k.description = std::move(description);
  k.shown_default = [field](const State& s) {
    State copy = s;
    return detail::shown(field(copy));
  };
  k.set = [=](State& s, const ConfigValue& v) { field(s) = v.number(lo, hi, lo_open, unit); };
  return k;
}

template <typename State, typename Field>
ConfigKey<State> integer_key(std::string name, std::int64_t lo, std::int64_t hi, std::string description, Field field) {
  ConfigKey<State> k;
  k.name = std::move(name);
  k.type = "integer";
  k.range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  k.description = std::move(description);
  k.shown_default = [field](const State& s) {
    State copy = s;
    return std::to_string(field(copy));
  };
  k.set = [=](State& s, const ConfigValue& v) {
    using Value = std::remove_reference_t<decltype(field(s))>;
    field(s) = static_cast<Value>(v.integer(lo, hi));
  };
  return k;
}

template <typename State, typename Field>
ConfigKey<State> boolean_key(std::string name, std::string description, Field field) {
  ConfigKey<State> k;
  k.name = std::move(name);
  k.type = "boolean";
  k.range = "true, false";
  k.description = std::move(description);
  k.shown_default = [field](const State& s) {
    State copy = s;
    return std::string(field(copy) ? "true" : "false");
  };
  k.set = [=](State& s, const ConfigValue& v) { field(s) = v.boolean(); };
  return k;
}

/// Any other kind: the setter does the checking, `range` says what it accepts.
template <typename State>
ConfigKey<State> custom_key(std::string name, std::string type, std::string range, std::string description,
                            std::function<void(State&, const ConfigValue&)> set,
                            std::function<std::string(const State&)> shown_default = {}) {
  ConfigKey<State> k;
  k.name = std::move(name);
  k.type = std::move(type);
  k.range = std::move(range);
  k.description = std::move(description);
  k.set = std::move(set);
  k.shown_default = std::move(shown_default);
  return k;
}

/// A mapping walked as `section`; `set` (optional) takes its scalar form.
template <typename State>
ConfigKey<State> section_key(std::string name, std::string description, ConfigSection<State> section,
                             std::function<void(State&, const ConfigValue&)> set = {}, std::string type = "mapping") {
  ConfigKey<State> k;
  k.name = std::move(name);
  k.type = std::move(type);
  k.description = std::move(description);
  k.set = std::move(set);
  k.section = std::make_shared<const ConfigSection<State>>(std::move(section));
  return k;
}

/// A list of mappings, each walked as `item`; `set` sees the whole list first.
template <typename State>
ConfigKey<State> list_key(std::string name, std::string description, ConfigSection<State> item,
                          std::function<void(State&, const ConfigValue&)> set = {}) {
  ConfigKey<State> k;
  k.name = std::move(name);
  k.type = "list of mappings";
  k.description = std::move(description);
  k.set = std::move(set);
  k.items = std::make_shared<const ConfigSection<State>>(std::move(item));
  return k;
}

}  // namespace confgate::core
