// confgate plugins list | describe NAME
#include <cmath>
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/sdk/family.hpp"

namespace confgate::cli {
namespace {

void list_plugins() {
  core::PluginLoader loader(core::PluginLoader::default_search_path());
  std::printf("search path:\n");
  for (const auto& dir : loader.search_path()) std::printf("  %s\n", dir.c_str());
  std::printf("\n%-30s %-34s %s\n", "class", "interface", "manifest");
  for (const auto& c : loader.classes())
    std::printf("%-30s %-34s %s\n", c.entry.name.c_str(), c.entry.base_class_type.c_str(), c.manifest.file.c_str());
  for (const auto& d : loader.diagnostics()) std::printf("warning: %s\n", d.c_str());
}

std::string bound(double v) { return std::isinf(v) ? (v > 0 ? "inf" : "-inf") : core::format_double(v); }

void describe_plugin(const std::string& name) {
  core::PluginLoader loader(core::PluginLoader::default_search_path());
  const core::ClassDescription d = loader.describe(name);
  std::printf(
      "%s\n  family:      %s (%s)\n  type:        %s\n  library:     %s\n  manifest:    %s\n  description: %s\n",
      name.c_str(), sdk::family_label(d.family), d.info.entry.base_class_type.c_str(), d.info.entry.type.c_str(),
      d.library_file.c_str(), d.info.manifest.file.c_str(), d.description.c_str());
  if (d.parameters.empty()) {
    std::printf("  parameters:  none\n");
    return;
  }
  std::printf("  parameters:\n");
  for (const auto& p : d.parameters) {
    const bool numeric = p.kind == CONFGATE_PARAM_NUMBER || p.kind == CONFGATE_PARAM_INTEGER;
    const std::string range = numeric ? "range [" + bound(p.min_value) + ", " + bound(p.max_value) + "]" : "";
    const char* role = p.role == CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_ABOVE   ? "  [threshold: value >= it passes]"
                       : p.role == CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_BELOW ? "  [threshold: value <= it passes]"
                                                                            : "";
    std::printf("    %-12s %-8s default %-10s unit %-24s %s%s\n      %s\n", p.name, core::parameter_kind_name(p.kind),
                *p.default_value ? p.default_value : "\"\"", (p.unit && *p.unit) ? p.unit : "(dimensionless)",
                range.c_str(), role, p.description);
  }
}

}  // namespace

void add_plugins_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("plugins", "List and describe the plugins on the search path");
  cmd->require_subcommand(1);
  cmd->add_subcommand("list", "List plugin classes found on the search path")->callback(list_plugins);
  auto name = std::make_shared<std::string>();
  CLI::App* describe = cmd->add_subcommand("describe", "Show a plugin's family, library and parameters");
  describe->add_option("name", *name, "plugin class name, e.g. confgate/StabilityProxy")->required();
  describe->callback([name] { describe_plugin(*name); });
}

}  // namespace confgate::cli
