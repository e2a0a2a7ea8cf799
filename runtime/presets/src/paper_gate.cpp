#include "confgate/presets/paper_gate.hpp"

#include <stdexcept>
#include <system_error>

#include "confgate/core/paths.hpp"

namespace confgate::presets {

using namespace confgate::core;
namespace fs = std::filesystem;

fs::path paper_gate_file() {
  const fs::path dir = data_directory();
  return dir.empty() ? fs::path{} : dir / "presets" / "paper_gate.yaml";
}

GateConfig paper_gate() {
  // Read once: a node or a test asks for it many times, the file never changes under a run.
  static const GateConfig preset = [] {
    const fs::path file = paper_gate_file();
    std::error_code ec;
    if (file.empty() || !fs::is_regular_file(file, ec))
      throw std::runtime_error(
          "the paper's gate preset is missing (expected share/confgate/presets/paper_gate.yaml beside the runtime "
          "library): rebuild or reinstall confgate, or give a gate config that names every plugin");
    return read_gate_config(file, GateConfig{});
  }();
  return preset;
}

GateConfig read_gate_config_over_paper(const fs::path& file) { return read_gate_config(file, paper_gate()); }

std::optional<GateVariant> parse_gate_variant(std::string_view name) noexcept {
  if (name == "always") return GateVariant::kAlways;
  if (name == "area") return GateVariant::kArea;
  if (name == "stability") return GateVariant::kStability;
  if (name == "full") return GateVariant::kFull;
  return std::nullopt;
}

void select_gate_variant(GateConfig& config, GateVariant variant) {
  const GateConfig preset = paper_gate();
  const auto keep_or_preset = [&](const char* class_name) {
    for (const auto& p : config.proxies)
      if (p.class_name == class_name) return p;
    for (const auto& p : preset.proxies)
      if (p.class_name == class_name) return p;
    return PluginConfig{
        class_name == std::string(kAreaProxyClass) ? "area" : "stability", class_name, {}, "built-in default"};
  };
  std::vector<PluginConfig> proxies;
  if (variant == GateVariant::kArea || variant == GateVariant::kFull)
    proxies.push_back(keep_or_preset(kAreaProxyClass));
  if (variant == GateVariant::kStability || variant == GateVariant::kFull)
    proxies.push_back(keep_or_preset(kStabilityProxyClass));
  config.proxies = std::move(proxies);
}

std::size_t sigma_column(const std::vector<std::string>& proxy_classes) noexcept {
  for (std::size_t i = 0; i < proxy_classes.size(); ++i)
    if (proxy_classes[i] == kStabilityProxyClass) return i;
  return proxy_classes.size();
}

}  // namespace confgate::presets
