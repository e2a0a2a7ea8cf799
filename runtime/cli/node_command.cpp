// confgate node --config node.yaml
#include <csignal>
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "confgate/node/node.hpp"
#include "confgate/node/node_config.hpp"

namespace confgate::cli {
namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }
}  // namespace

void add_node_command(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("node", "Run one DDS node (camera, gate and/or consumer stages) from a YAML file");
  cmd->add_option("--config", *file, "node YAML (see runtime/node/include/confgate/node/node_config.hpp)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_flag("-q,--quiet", *quiet, "do not print the report");
  cmd->callback([file, quiet] {
    const node::NodeConfig config = node::read_node_config(*file);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const std::string report = node::run_node(config, g_stop);
    if (!*quiet) std::printf("%s\n", report.c_str());
  });
}

}  // namespace confgate::cli
