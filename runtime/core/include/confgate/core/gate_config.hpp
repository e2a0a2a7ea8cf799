// Which plugins make up a gate, Nav2 style:
//   gate:
//     proxies: [area, stability]          # ids, evaluated in this order
//     area:      {plugin: confgate/AreaProxy, tau_area: 0.025583}
//     stability: {plugin: confgate/StabilityProxy, window: 5, tau_sigma: 0.256323}
//     hold_policy: {plugin: confgate/BoundedBlendHold, alpha: 0.1, rho: 0.3, max_hold: 15}
//     debounce_frames: 1                  # passing frames in a row before EXECUTE resumes after a HOLD
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "confgate/core/parameter_input.hpp"

namespace confgate::core {

struct PluginConfig {
  std::string id;          // proxy id ("hold_policy" for the policy)
  std::string class_name;  // plugin: value
  ParameterInputs parameters;
  std::string where;  // "file:line" of its definition, or "built-in default"
};

struct GateConfig {
  std::vector<PluginConfig> proxies;
  PluginConfig hold_policy;
  std::uint32_t debounce_frames = 1;  // 1 = the paper: the first passing frame executes
};

/// Largest debounce_frames accepted in configs (a day at 30 Hz; beyond, a typo).
inline constexpr std::int64_t kMaxDebounceFrames = 2592000;

/// Reads the YAML file; throws InputError naming file, line and key.
/// `defaults` fills what the file leaves out: without `gate.proxies`, its
/// proxies; an id listed without a section, its proxy of that id; without
/// `hold_policy`, its policy (empty defaults: each must be given).
GateConfig read_gate_config(const std::filesystem::path& file, const GateConfig& defaults);

/// The gate config's keys as a Markdown table (the configuration reference); `defaults` as the caller's.
void write_gate_config_reference(const GateConfig& defaults, std::ostream& out);
/// Every key path the reader accepts (`<proxy id>` for the user's proxy sections).
std::vector<std::string> gate_config_keys();

/// Writes `config` as a gate YAML that read_gate_config() reads back to the
/// same proxies, parameters, policy and debounce; `comment` (lines, may be
/// empty) goes first, each line as a YAML comment.
void write_gate_config(const GateConfig& config, const std::string& comment, std::ostream& out);

/// Replaces the hold policy (parameters kept when the class is unchanged).
void select_hold_policy(GateConfig& config, const std::string& class_name);

/// Sets a parameter on every configured plugin of class_name. Throws
/// std::invalid_argument naming `flag` when the gate has no such plugin.
void override_parameter(GateConfig& config, const std::string& class_name, const std::string& key,
                        const std::string& value, const std::string& flag);

}  // namespace confgate::core
