// The paper's composition as a shipped preset (share/confgate/presets/
// paper_gate.yaml), so the core names no plugin: the classes of its two
// proxies and two policies, its four gate variants, and the replay's sigma
// column (the stability proxy's value).
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "confgate/core/gate_config.hpp"

namespace confgate::presets {

inline constexpr const char* kAreaProxyClass = "confgate/AreaProxy";
inline constexpr const char* kStabilityProxyClass = "confgate/StabilityProxy";
inline constexpr const char* kFreezeHoldClass = "confgate/FreezeHold";
inline constexpr const char* kBlendHoldClass = "confgate/BoundedBlendHold";

/// share/confgate/presets/paper_gate.yaml beside the runtime library.
std::filesystem::path paper_gate_file();

/// The paper's gate: full gate (area + stability) with the plugins' defaults
/// (the paper's thresholds) and bounded blend. Throws std::runtime_error
/// saying how to fix it when the preset is missing.
core::GateConfig paper_gate();

/// A gate YAML, the paper's gate filling what it leaves out (see
/// read_gate_config): what `confgate replay --config` and a gate node read.
core::GateConfig read_gate_config_over_paper(const std::filesystem::path& file);

/// The paper's four gates.
enum class GateVariant { kAlways, kArea, kStability, kFull };
std::optional<GateVariant> parse_gate_variant(std::string_view name) noexcept;

/// Replaces the proxy list by the variant's proxies, keeping the parameters
/// of an area or stability proxy already configured.
void select_gate_variant(core::GateConfig& config, GateVariant variant);

/// The index of the first stability proxy among a gate's proxy classes (its
/// value fills the replay's sigma column), or classes.size() without one.
std::size_t sigma_column(const std::vector<std::string>& proxy_classes) noexcept;

}  // namespace confgate::presets
