// Reading one plugin's section ({plugin: CLASS, param: value, ...}) from
// YAML: shared by gate configs and experiments so both accept the same keys.
#pragma once

#include <filesystem>
#include <string>

#include <yaml-cpp/yaml.h>

#include "confgate/core/gate_config.hpp"

namespace confgate::core {

/// Throws InputError naming file, line and key_path.
PluginConfig read_plugin_config(const std::filesystem::path& file, const std::string& id, const std::string& key_path,
                                const YAML::Node& node);

}  // namespace confgate::core
