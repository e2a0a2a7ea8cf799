// The three YAML readers (gate, experiment, node) on arbitrary bytes: a clear
// InputError (or a plugin-parameter error later), never a crash.
#include "confgate/core/gate_config.hpp"
#include "confgate/core/input_error.hpp"
#include "confgate/evaluation/experiment.hpp"
#include "confgate/node/node_config.hpp"
#include "confgate/presets/paper_gate.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = confgate::fuzz::write_input(data, size, ".yaml");
  try {
    confgate::presets::read_gate_config_over_paper(file);
  } catch (const confgate::core::InputError&) {
  }
  try {
    confgate::evaluation::read_experiment_config(file);
  } catch (const confgate::core::InputError&) {
  }
  try {
    confgate::node::read_node_config(file);
  } catch (const confgate::core::InputError&) {
  }
  return 0;
}
