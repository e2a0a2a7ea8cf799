// Importer for the DUT drone-view vehicle tracks (Yang et al., IEEE IV 2019).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace confgate::runtime {

struct DutClipSummary {
  std::string clip;
  std::size_t rows = 0;
  std::size_t vehicles = 0;
  std::size_t heading_from_corners = 0;  // rows without an EKF heading: taken from the box corners
  std::size_t skipped = 0;               // degenerate boxes or repeated frames
};

/// For every trajectories/<clip>_traj_veh.csv (with frames.csv for the frame
/// size and fps, and trajectories_filtered/ for the EKF heading) writes
/// OUT_DIR/<clip>.csv in the replay layout: stream (vehicle id), frame, stamp,
/// cx, cy, area, aspect_ratio, theta_gt [deg, image axes, y down]. Throws
/// InputError naming file and line.
std::vector<DutClipSummary> import_dut(const std::filesystem::path& dut_dir, const std::filesystem::path& out_dir);

}  // namespace confgate::runtime
