// Loading a YAML file with errors that name the file and line.
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "confgate/runtime/input_error.hpp"

namespace confgate::runtime {

/// Throws InputError for a missing file or a syntax error (with its line).
inline YAML::Node load_yaml_file(const std::filesystem::path& file) {
  try {
    return YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw InputError(file, 0, "", "cannot open for reading (does it exist?)");
  } catch (const YAML::ParserException& e) {
    throw InputError(file, static_cast<std::size_t>(e.mark.line + 1), "", "YAML syntax error: " + e.msg);
  }
}

/// 1-based line of a node, for messages.
inline std::size_t yaml_line(const YAML::Node& node) { return static_cast<std::size_t>(node.Mark().line + 1); }

}  // namespace confgate::runtime
