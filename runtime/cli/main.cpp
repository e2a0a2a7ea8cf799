// confgate: command-line front end of the runtime.
#include <dlfcn.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "confgate/core/paths.hpp"
#include "confgate/core/text.hpp"
#include "module_commands.hpp"

namespace {
using namespace confgate::cli;

// The command named on the command line: the main app has flags only, so
// its first argument that is not a flag.
std::string_view chosen_command(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (argv[i][0] != '-') return argv[i];
  return {};
}

// Loads the command's library (kept for the process's lifetime: its
// callbacks run during parse) and lets it register the command.
void add_module_command(CLI::App& app, const ModuleCommand& command) {
  const auto file = confgate::core::runtime_library_directory() / command.library;
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle)
    throw std::runtime_error(std::string("the '") + command.name + "' command lives in " + file.string() +
                             ", which did not load (" + dlerror() + "); rebuild or reinstall confgate");
  const auto entry = reinterpret_cast<ModuleEntry>(dlsym(handle, kModuleEntrySymbol));
  if (!entry)
    throw std::runtime_error(file.string() + " does not export " + kModuleEntrySymbol +
                             ": it is from another confgate version; rebuild or reinstall confgate");
  if (!entry(app, command.name))
    throw std::runtime_error(file.string() + " has no '" + command.name +
                             "' command: it is from another confgate version; rebuild or reinstall confgate");
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"confgate: confidence-gated heading command issuance for UAV-UGV systems"};
  app.require_subcommand(1);
  app.set_version_flag("--version", CONFGATE_VERSION);
  try {
    add_replay_command(app);
    add_plugins_command(app);
    add_sim_command(app);
    add_predict_command(app);
    add_dataset_command(app);
    add_bag_command(app);
    const std::string_view chosen = chosen_command(argc, argv);
    for (const auto& command : kModuleCommands) {
      if (chosen == command.name) {
        add_module_command(app, command);
      } else {
        // Listed by --help; never run (its name would have loaded it above).
        app.add_subcommand(command.name, command.description)->allow_extras()->callback([name = command.name] {
          throw std::logic_error(std::string("'") + name + "' was not loaded");
        });
      }
    }
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    // Configuration and input errors end here: one clear line, non-zero exit.
    // Printable, as a message may quote a file's or a path's bytes.
    std::fprintf(stderr, "confgate: error: %s\n", confgate::core::printable(e.what()).c_str());
    return 2;
  }
  return 0;
}
