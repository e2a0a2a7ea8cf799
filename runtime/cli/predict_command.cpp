// confgate predict DATA.csv --predictor NAME [--model FILE] --out OUT.csv:
// the input with a theta_hat column added (or replaced).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/io/output_file.hpp"
#include "confgate/io/predictor_runner.hpp"
#include "confgate/io/replay_input.hpp"
#include "confgate/sdk/angles.hpp"

namespace confgate::cli {
namespace {

struct PredictOptions {
  std::string input, out, predictor, model;
  std::vector<std::string> params;
  bool quiet = false;
};

std::string field(std::string_view text) {
  if (text.find_first_of(",\"") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

void run(const PredictOptions& o) {
  const io::NamedPath inputs[] = {{"the input", o.input}, {"--model", o.model}};
  const io::NamedPath outputs[] = {{"--out", o.out}};
  io::check_distinct_paths(inputs, outputs);
  io::ReplayInput input = io::read_replay_input(o.input, {.require_theta_hat = false});
  core::PluginLoader loader(core::PluginLoader::default_search_path());
  io::StreamPredictors predictors(io::predictor_factory(loader, o.predictor, o.model, o.params));
  predictors.predict_into(input);

  // Copy every input column through, then theta_hat.
  io::CsvReader reader(o.input);
  const auto replaced = reader.column("theta_hat");
  io::OutputFile writer(o.out);
  auto& out = writer.stream();
  bool first = true;
  for (std::size_t i = 0; i < reader.header().size(); ++i) {
    if (replaced && *replaced == i) continue;
    out << (first ? "" : ",") << field(reader.header()[i]);
    first = false;
  }
  // Predictors that say how sure they are get a column for it.
  bool with_sigma = false;
  for (const auto& r : input.rows) with_sigma = with_sigma || std::isfinite(r.heading_sigma);
  out << ",theta_hat" << (with_sigma ? ",heading_sigma" : "") << "\n";
  std::vector<std::string_view> fields;
  std::size_t row = 0;
  while (reader.next(fields)) {
    first = true;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (replaced && *replaced == i) continue;
      out << (first ? "" : ",") << field(fields[i]);
      first = false;
    }
    out << "," << core::format_double(input.rows[row].theta_hat);
    if (with_sigma) out << "," << core::format_double(input.rows[row].heading_sigma);
    out << "\n";
    ++row;
  }
  writer.commit();
  if (o.quiet) return;
  std::printf("confgate predict: %zu frames with %s -> %s\n", input.rows.size(),
              io::predictor_class(o.predictor).c_str(), o.out.c_str());
  if (input.has_ground_truth) {
    double e = 0, s = 0;
    std::size_t known = 0;
    for (std::size_t r = 0; r < input.rows.size(); ++r) {
      if (!std::isfinite(input.rows[r].theta_hat)) continue;  // the predictor could not know
      const double x = sdk::angular_error_deg(input.theta_gt[r], input.rows[r].theta_hat);
      e += x;
      s += x * x;
      ++known;
    }
    const double n = static_cast<double>(known);
    if (known < input.rows.size())
      std::printf("  %zu of %zu frames have a heading (the predictor cannot know the others)\n", known,
                  input.rows.size());
    if (known > 0) std::printf("  against theta_gt: MAE %.4f deg, RMSE %.4f deg\n", e / n, std::sqrt(s / n));
  }
}

}  // namespace

void add_predict_command(CLI::App& app) {
  auto o = std::make_shared<PredictOptions>();
  CLI::App* cmd = app.add_subcommand("predict", "Add a theta_hat column predicted from the box features");
  cmd->add_option("input", o->input, "CSV with cx,cy,area,aspect_ratio (frame, ...)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--predictor", o->predictor, "ann, onnx, pinhole, motion, oriented, fusion or a plugin class name")
      ->required();
  cmd->add_option("--model", o->model, "model file (ann: from `confgate train`; onnx: .onnx)");
  cmd->add_option("--param", o->params, "key=value for the predictor plugin");
  cmd->add_option("--out", o->out, "output CSV")->required();
  cmd->add_flag("-q,--quiet", o->quiet, "print nothing on success");
  cmd->callback([o] { run(*o); });
}

}  // namespace confgate::cli
