// Typed, already-validated parameters handed to a plugin's configure().
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>

namespace confgate::sdk {

/// A plugin rejects its parameters by throwing this from configure(); the
/// export macro turns it into an error message, never an exception across
/// the library boundary.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ParameterSet {
 public:
  using Value = std::variant<double, std::int64_t, bool, std::string>;

  void set(std::string name, Value value) { values_.insert_or_assign(std::move(name), std::move(value)); }
  bool contains(std::string_view name) const { return values_.find(name) != values_.end(); }

  double number(std::string_view name) const { return get<double>(name, "number"); }
  std::int64_t integer(std::string_view name) const { return get<std::int64_t>(name, "integer"); }
  bool boolean(std::string_view name) const { return get<bool>(name, "boolean"); }
  const std::string& string(std::string_view name) const { return get<std::string>(name, "string"); }

  const std::map<std::string, Value, std::less<>>& values() const { return values_; }

 private:
  template <typename T>
  const T& get(std::string_view name, const char* kind) const {
    auto it = values_.find(name);
    if (it == values_.end()) throw ConfigError("parameter '" + std::string(name) + "' is not set");
    if (const T* v = std::get_if<T>(&it->second)) return *v;
    throw ConfigError("parameter '" + std::string(name) + "' is not of kind " + kind);
  }
  std::map<std::string, Value, std::less<>> values_;
};

}  // namespace confgate::sdk
