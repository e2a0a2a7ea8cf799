// libconfgate_cli_dds.so: the commands that need DDS (module_commands.hpp).
#include "commands.hpp"
#include "module_commands.hpp"

namespace {
using namespace confgate::cli;
constexpr CommandRegistration kCommands[] = {
    {"node", add_node_command}, {"demo", add_demo_command}, {"security", add_security_command}};
}  // namespace

CONFGATE_CLI_MODULE_EXPORT bool confgate_cli_module_v1(CLI::App& app, const char* name) {
  return add_listed_command(app, name, kCommands);
}
