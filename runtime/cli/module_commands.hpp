// Commands whose code lives in a library of their own, loaded only when the
// command runs: the DDS commands load Fast DDS, Cyclone DDS and OpenSSL, the
// evaluation commands OpenCV, and loading those took ~40 ms of every
// `confgate` run (--version: 48 ms with them, 11 ms without). The
// names and descriptions are here, once, so that `confgate --help` lists
// these commands without loading anything.
#pragma once

#include <CLI/CLI.hpp>

#include <cstddef>
#include <string_view>

namespace confgate::cli {

struct ModuleCommand {
  const char* name;
  const char* description;
  const char* library;  // in runtime_library_directory()
};

inline constexpr ModuleCommand kModuleCommands[] = {
    {"train", "Train the `ann` heading predictor on the calibration part of a CSV", "libconfgate_cli_evaluation.so"},
    {"eval",
     "Run the paper's experiments: calibration, clean and perturbed sweeps, every gate x policy, tables and figures",
     "libconfgate_cli_evaluation.so"},
    {"node", "Run one DDS node (camera, gate and/or consumer stages) from a YAML file", "libconfgate_cli_dds.so"},
    {"demo", "UGV, UAV camera and gate as separate processes over DDS, then a report", "libconfgate_cli_dds.so"},
    {"security", "DDS Security: keystores for authenticated, access-controlled, encrypted nodes",
     "libconfgate_cli_dds.so"},
};

inline const char* module_command_description(std::string_view name) noexcept {
  for (const auto& c : kModuleCommands)
    if (name == c.name) return c.description;
  return "";
}

/// The one entry point of a command library (versioned): registers the
/// command `name` on `app`; false when the library has no such command.
using ModuleEntry = bool (*)(CLI::App& app, const char* name);
inline constexpr const char* kModuleEntrySymbol = "confgate_cli_module_v1";

/// A command library's commands, for its entry point.
struct CommandRegistration {
  const char* name;
  void (*add)(CLI::App& app);
};
template <std::size_t N>
bool add_listed_command(CLI::App& app, const char* name, const CommandRegistration (&commands)[N]) {
  for (const auto& command : commands)
    if (std::string_view(name) == command.name) {
      command.add(app);
      return true;
    }
  return false;
}

}  // namespace confgate::cli

#define CONFGATE_CLI_MODULE_EXPORT extern "C" __attribute__((visibility("default")))
