// confgate dataset import-dut DUT_DIR --out OUT_DIR
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "confgate/io/dut_import.hpp"

namespace confgate::cli {

void add_dataset_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("dataset", "Import public datasets into the replay CSV layout");
  cmd->require_subcommand(1);
  auto dir = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  CLI::App* dut =
      cmd->add_subcommand("import-dut", "DUT drone-view vehicle tracks: one CSV per clip, one stream per vehicle");
  dut->add_option("dut_dir", *dir, "folder with frames.csv, trajectories/ and trajectories_filtered/")
      ->required()
      ->check(CLI::ExistingDirectory);
  dut->add_option("--out", *out, "output folder")->required();
  dut->callback([dir, out] {
    // Importing into the source folder would overwrite or mix with the DUT files.
    std::error_code ec;
    if (std::filesystem::weakly_canonical(*out, ec) == std::filesystem::weakly_canonical(*dir, ec))
      throw std::invalid_argument("--out " + *out + " is the DUT folder itself: choose another output folder");
    const auto clips = io::import_dut(*dir, *out);
    std::size_t rows = 0;
    std::printf("%-18s %7s %9s %8s %8s\n", "clip", "rows", "vehicles", "corners", "skipped");
    for (const auto& c : clips) {
      std::printf("%-18s %7zu %9zu %8zu %8zu\n", c.clip.c_str(), c.rows, c.vehicles, c.heading_from_corners, c.skipped);
      rows += c.rows;
    }
    std::printf("%zu clips, %zu vehicle-frames -> %s\n", clips.size(), rows, out->c_str());
  });
}

}  // namespace confgate::cli
