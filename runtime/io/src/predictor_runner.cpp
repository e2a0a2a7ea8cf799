#include "confgate/io/predictor_runner.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "confgate/core/input_error.hpp"

namespace confgate::runtime {

std::string predictor_class(const std::string& name) {
  if (name == "ann") return "confgate/AnnPredictor";
  if (name == "onnx") return "confgate/OnnxPredictor";
  if (name == "pinhole") return "confgate/PinholePredictor";
  return name;
}

PluginPtr<sdk::HeadingPredictor> load_predictor(PluginLoader& loader, const std::string& name, const std::string& model,
                                                const std::vector<std::string>& settings) {
  ParameterInputs params;
  if (!model.empty()) {
    // A FIFO or device would block the load (and the process with it) until someone writes.
    std::error_code ec;
    const auto status = std::filesystem::status(model, ec);
    if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
      throw std::invalid_argument("--model " + model + " is not a regular file (a FIFO, device or directory)");
    params["model"] = ParameterInput{model, "--model"};
  }
  for (const auto& s : settings) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("--param expects key=value, got '" + s + "'");
    params[s.substr(0, eq)] = ParameterInput{s.substr(eq + 1), "--param " + s};
  }
  const std::string cls = predictor_class(name);
  try {
    return loader.create<sdk::HeadingPredictor>(cls, params);
  } catch (const PluginError& e) {
    throw std::runtime_error("predictor '" + name + "' (" + cls + "): " + e.what());
  }
}

void predict_into(sdk::HeadingPredictor& predictor, ReplayInput& input) {
  std::vector<sdk::BoxFeatures> features(input.rows.size());
  for (std::size_t i = 0; i < input.rows.size(); ++i) {
    const auto& o = input.rows[i];
    features[i] = {o.cx, o.cy, o.area, o.aspect_ratio};
  }
  std::vector<double> headings(features.size());
  try {
    predictor.predict_batch(features, headings);
  } catch (const std::exception& e) {
    throw InputError(input.file, 0, "", std::string("the predictor threw while predicting the rows: ") + e.what());
  }
  for (std::size_t i = 0; i < headings.size(); ++i) {
    // A row the gate will reject anyway keeps its NaN: garbage in gives no verdict on the predictor.
    if (!check_sample_content(sample_of_row(input, i), SampleLimits{}, std::numeric_limits<double>::quiet_NaN()).ok())
      continue;
    if (!std::isfinite(headings[i]))
      throw InputError(input.file, input.line_of_row[i], "", "the predictor returned no finite heading for this row");
    input.rows[i].theta_hat = headings[i];
  }
  input.has_theta_hat = true;
}

}  // namespace confgate::runtime
