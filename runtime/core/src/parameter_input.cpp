#include "confgate/core/parameter_input.hpp"

#include "confgate/core/text.hpp"

#include <charconv>
#include <cmath>
#include <set>
#include <sstream>

#include "confgate/core/loader_errors.hpp"

namespace confgate::core {
namespace {

std::string format_bound(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

enum class NumberText { kOk, kNotANumber, kOutOfRange };

template <typename T>
NumberText parse_number(const std::string& text, T& value) {
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ptr != end || begin == end) return NumberText::kNotANumber;
  if (ec == std::errc::result_out_of_range) return NumberText::kOutOfRange;
  return ec == std::errc() ? NumberText::kOk : NumberText::kNotANumber;
}

sdk::ParameterSet::Value parse_value(const std::string& class_name, const confgate_param_spec& spec,
                                     const std::string& text, const std::string& where) {
  const auto complain = [&](const std::string& problem) -> ParameterError {
    return ParameterError((where.empty() ? std::string() : where + ": ") + "parameter '" + spec.name + "' of " +
                          class_name + " " + problem);
  };
  const auto check_range = [&](double v) {
    if (v < spec.min_value || v > spec.max_value)
      throw complain("is " + quote_field(text) + ", outside its range [" + format_bound(spec.min_value) + ", " +
                     format_bound(spec.max_value) + "]" +
                     (spec.unit && *spec.unit ? std::string(" ") + spec.unit : ""));
  };
  switch (spec.kind) {
    case CONFGATE_PARAM_NUMBER: {
      double v = 0.0;
      const NumberText read = parse_number(text, v);
      // A setting is refused rather than rounded to +-inf or 0 (as strtod
      // would): such a value in a configuration is a typo, not an intent.
      if (read == NumberText::kOutOfRange)
        throw complain("is " + quote_field(text) +
                       ", beyond what a double holds (magnitudes from about 4.9e-324 to 1.8e308, or 0)");
      if (read != NumberText::kOk || !std::isfinite(v))
        throw complain("expects a finite number, got " + quote_field(text));
      check_range(v);
      return v;
    }
    case CONFGATE_PARAM_INTEGER: {
      std::int64_t v = 0;
      const NumberText read = parse_number(text, v);
      if (read == NumberText::kOutOfRange)
        throw complain("is " + quote_field(text) + ", beyond the range of a 64-bit integer");
      if (read != NumberText::kOk) throw complain("expects an integer, got " + quote_field(text));
      check_range(static_cast<double>(v));
      return v;
    }
    case CONFGATE_PARAM_BOOLEAN: {
      if (text == "true" || text == "True" || text == "1") return true;
      if (text == "false" || text == "False" || text == "0") return false;
      throw complain("expects true or false, got " + quote_field(text));
    }
    case CONFGATE_PARAM_STRING:
      return text;
    default:
      throw complain("has an unknown kind " + std::to_string(spec.kind) + " in the plugin's descriptor");
  }
}

}  // namespace

const char* parameter_kind_name(std::uint32_t kind) noexcept {
  switch (kind) {
    case CONFGATE_PARAM_NUMBER:
      return "number";
    case CONFGATE_PARAM_INTEGER:
      return "integer";
    case CONFGATE_PARAM_BOOLEAN:
      return "boolean";
    case CONFGATE_PARAM_STRING:
      return "string";
    default:
      return "unknown";
  }
}

sdk::ParameterSet build_parameter_set(const std::string& class_name, const confgate_param_spec* specs,
                                      std::uint32_t spec_count, const ParameterInputs& inputs) {
  std::set<std::string> known;
  for (std::uint32_t i = 0; i < spec_count; ++i) known.insert(specs[i].name);
  for (const auto& [key, input] : inputs) {
    if (known.count(key) != 0) continue;
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    throw ParameterError((input.where.empty() ? std::string() : input.where + ": ") + "unknown parameter '" + key +
                         "' for " + class_name + ". Known parameters: " + (list.empty() ? "none" : list) +
                         " (see `confgate plugins describe " + class_name + "`)");
  }
  sdk::ParameterSet set;
  for (std::uint32_t i = 0; i < spec_count; ++i) {
    const confgate_param_spec& spec = specs[i];
    const auto it = inputs.find(spec.name);
    if (it != inputs.end()) {
      set.set(spec.name, parse_value(class_name, spec, it->second.text, it->second.where));
    } else {
      set.set(spec.name,
              parse_value(class_name, spec, spec.default_value ? spec.default_value : "", "default of " + class_name));
    }
  }
  return set;
}

}  // namespace confgate::core
