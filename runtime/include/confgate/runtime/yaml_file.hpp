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

/// Runs a reader body, turning any yaml-cpp exception that escapes it (a
/// key that is not a scalar, a value of an unexpected shape) into an
/// InputError with the file and line, so every config error reads the same.
template <typename Body>
auto with_yaml_errors(const std::filesystem::path& file, Body&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const YAML::Exception& e) {
    throw InputError(file, static_cast<std::size_t>(e.mark.line + 1), "",
                     "unexpected YAML structure (" + e.msg + "); keys must be plain names");
  }
}

/// 1-based line of a node, for messages.
inline std::size_t yaml_line(const YAML::Node& node) { return static_cast<std::size_t>(node.Mark().line + 1); }

}  // namespace confgate::runtime
