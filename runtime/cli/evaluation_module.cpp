// libconfgate_cli_evaluation.so: the commands that need OpenCV and the
// evaluation harness (module_commands.hpp).
#include "commands.hpp"
#include "module_commands.hpp"

namespace {
using namespace confgate::cli;
constexpr CommandRegistration kCommands[] = {{"eval", add_eval_command}, {"train", add_train_command}};
}  // namespace

CONFGATE_CLI_MODULE_EXPORT bool confgate_cli_module_v1(CLI::App& app, const char* name) {
  return add_listed_command(app, name, kCommands);
}
