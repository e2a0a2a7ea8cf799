// Turns a GateConfig into a running DecisionEngine through the loader.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "confgate/core/decision_engine.hpp"
#include "confgate/core/gate_config.hpp"
#include "confgate/core/loader.hpp"

namespace confgate::core {

/// A plugin error with the config context (which id, which file) prepended.
class GateConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A proxy created alone (outside an engine), with the same error context
/// as build_engine's. Throws GateConfigError.
PluginPtr<sdk::ReliabilityProxy> build_proxy(PluginLoader& loader, const PluginConfig& proxy);

/// The class description of a configured plugin. Throws GateConfigError.
ClassDescription describe_plugin(PluginLoader& loader, const PluginConfig& plugin);

/// Fresh plugin instances: one engine per stream. Throws GateConfigError.
DecisionEngine build_engine(PluginLoader& loader, const GateConfig& config);

/// The parameters a plugin will run with: the config's values, else defaults.
std::vector<std::pair<std::string, std::string>> resolved_parameters(PluginLoader& loader, const PluginConfig& plugin);

/// One line per plugin, e.g. "area: confgate/AreaProxy tau_area=0.025583".
std::string describe_gate(PluginLoader& loader, const GateConfig& config);

}  // namespace confgate::core
