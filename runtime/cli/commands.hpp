// Subcommands of the confgate CLI; each registers itself on the app.
#pragma once

#include <CLI/CLI.hpp>

namespace confgate::cli {

void add_replay_command(CLI::App& app);
void add_plugins_command(CLI::App& app);
void add_sim_command(CLI::App& app);
void add_train_command(CLI::App& app);
void add_predict_command(CLI::App& app);
void add_dataset_command(CLI::App& app);
void add_bag_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_node_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_security_command(CLI::App& app);

}  // namespace confgate::cli
