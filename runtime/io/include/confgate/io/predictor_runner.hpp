// Loading a heading predictor by short or class name and running it over a table.
#pragma once

#include <string>
#include <vector>

#include "confgate/core/loader.hpp"
#include "confgate/io/replay_input.hpp"
#include "confgate/sdk/heading_predictor.hpp"

namespace confgate::runtime {

/// "ann", "onnx", "pinhole" -> their confgate/ class; anything else is taken
/// as a class name.
std::string predictor_class(const std::string& name);

/// `model` (may be empty) becomes the "model" parameter; `settings` are
/// "key=value" strings. Throws GateConfigError-style std::runtime_error.
PluginPtr<sdk::HeadingPredictor> load_predictor(PluginLoader& loader, const std::string& name, const std::string& model,
                                                const std::vector<std::string>& settings);

/// Fills theta_hat of every row (batch). Throws InputError naming the line
/// of the first row the predictor could not handle (NaN/Inf output).
void predict_into(sdk::HeadingPredictor& predictor, ReplayInput& input);

}  // namespace confgate::runtime
