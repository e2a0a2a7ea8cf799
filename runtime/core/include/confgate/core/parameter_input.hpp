// User-supplied plugin parameters before validation: text plus where it came
// from, so an error can point at the file and key.
#pragma once

#include <map>
#include <string>

#include "confgate/sdk/abi.hpp"
#include "confgate/sdk/parameters.hpp"

namespace confgate::core {

struct ParameterInput {
  std::string text;   // the value as written (YAML scalar or CLI flag)
  std::string where;  // e.g. "gate.yaml:12:5 (gate.stability.window)"
};

using ParameterInputs = std::map<std::string, ParameterInput>;

/// Validates inputs against a plugin's declared parameters and fills in the
/// defaults. Throws ParameterError on an unknown key (listing the known
/// ones), an unparsable value, or a value out of range.
sdk::ParameterSet build_parameter_set(const std::string& class_name, const confgate_param_spec* specs,
                                      std::uint32_t spec_count, const ParameterInputs& inputs);

/// "number", "integer", ... for messages and `plugins describe`.
const char* parameter_kind_name(std::uint32_t kind) noexcept;

}  // namespace confgate::core
