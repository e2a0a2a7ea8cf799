// confgate: command-line front end of the runtime.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"confgate: confidence-gated heading command issuance for UAV-UGV systems"};
  app.require_subcommand(1);
  app.set_version_flag("--version", CONFGATE_VERSION);
  confgate::cli::add_replay_command(app);
  confgate::cli::add_plugins_command(app);
  confgate::cli::add_sim_command(app);
  confgate::cli::add_train_command(app);
  confgate::cli::add_predict_command(app);
  confgate::cli::add_dataset_command(app);
  confgate::cli::add_eval_command(app);
  confgate::cli::add_node_command(app);
  confgate::cli::add_demo_command(app);
  confgate::cli::add_security_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    // Configuration and input errors end here: one clear line, non-zero exit.
    std::fprintf(stderr, "confgate: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
