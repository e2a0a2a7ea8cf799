#include "confgate/core/gate_builder.hpp"

#include "confgate/core/loader_errors.hpp"

namespace confgate::core {

namespace {
std::string context(const PluginConfig& plugin) {
  return (plugin.id == "hold_policy" ? std::string("hold policy") : "proxy '" + plugin.id + "'") + " (" +
         plugin.class_name + ", " + plugin.where + "): ";
}
}  // namespace

PluginPtr<sdk::ReliabilityProxy> build_proxy(PluginLoader& loader, const PluginConfig& proxy) {
  try {
    return loader.create<sdk::ReliabilityProxy>(proxy.class_name, proxy.parameters);
  } catch (const PluginError& e) {
    throw GateConfigError(context(proxy) + e.what());
  }
}

ClassDescription describe_plugin(PluginLoader& loader, const PluginConfig& plugin) {
  try {
    return loader.describe(plugin.class_name);
  } catch (const PluginError& e) {
    throw GateConfigError(context(plugin) + e.what());
  }
}

DecisionEngine build_engine(PluginLoader& loader, const GateConfig& config) {
  std::vector<ProxySlot> slots;
  const PluginConfig* current = nullptr;
  try {
    for (const auto& p : config.proxies) {
      current = &p;
      slots.push_back(ProxySlot{p.id, p.class_name, loader.create<sdk::ReliabilityProxy>(p.class_name, p.parameters)});
    }
    current = &config.hold_policy;
    auto policy = loader.create<sdk::HoldPolicy>(config.hold_policy.class_name, config.hold_policy.parameters);
    return DecisionEngine(std::move(slots), std::move(policy), config.hold_policy.class_name,
                          EngineOptions{config.debounce_frames});
  } catch (const PluginError& e) {
    throw GateConfigError(context(*current) + e.what());
  } catch (const std::invalid_argument& e) {
    throw GateConfigError(e.what());
  }
}

std::vector<std::pair<std::string, std::string>> resolved_parameters(PluginLoader& loader, const PluginConfig& plugin) {
  std::vector<std::pair<std::string, std::string>> out;
  try {
    const ClassDescription d = loader.describe(plugin.class_name);
    for (const auto& spec : d.parameters) {
      const auto it = plugin.parameters.find(spec.name);
      out.emplace_back(spec.name, it != plugin.parameters.end() ? it->second.text : std::string(spec.default_value));
    }
  } catch (const PluginError& e) {
    throw GateConfigError(context(plugin) + e.what());
  }
  return out;
}

std::string describe_gate(PluginLoader& loader, const GateConfig& config) {
  const auto line = [&](const PluginConfig& p) {
    std::string s = "  " + p.id + ": " + p.class_name;
    for (const auto& [k, v] : resolved_parameters(loader, p)) s += " " + k + "=" + v;
    return s + "\n";
  };
  std::string out = config.proxies.empty() ? "  (no proxy: always execute)\n" : "";
  for (const auto& p : config.proxies) out += line(p);
  out += line(config.hold_policy);
  if (config.debounce_frames != 1) out += "  debounce_frames: " + std::to_string(config.debounce_frames) + "\n";
  return out;
}

}  // namespace confgate::core
