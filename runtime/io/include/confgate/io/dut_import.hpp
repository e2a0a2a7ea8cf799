// Importer for the DUT drone-view vehicle tracks (Yang et al., IEEE IV 2019).
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace confgate::io {

/// One vehicle in one frame: its oriented box's corners [px] (front-left,
/// front-right, rear-right, rear-left; x, y each), the EKF heading [deg,
/// image axes, y down] and speed [m/s, NaN without the EKF].
struct DutVehicleFrame {
  std::string vehicle;
  long long frame = 0;
  std::array<double, 8> corners{};
  double theta_gt = 0.0, speed = 0.0;
  bool heading_from_corners = false;  // no EKF row: the heading is the corners'
};

struct DutClip {
  std::string name;
  double width = 0, height = 0, fps = 0, px_per_m = 0;
  std::vector<DutVehicleFrame> frames;  // by vehicle, then frame; each (vehicle, frame) once
  std::size_t skipped = 0;              // degenerate boxes or repeated frames
};

/// The box features of a vehicle's corners in a clip's frame: the
/// axis-aligned box around them (cx, cy, area, aspect_ratio, normalised as
/// the replay layout) and the oriented box (long axis [deg, -90..90), long /
/// short side). False for a degenerate box.
struct DutBox {
  double cx = 0, cy = 0, area = 0, aspect_ratio = 0, box_angle = 0, box_elongation = 1;
};
bool dut_box(const std::array<double, 8>& corners, double width, double height, DutBox& out) noexcept;

/// Reads every trajectories/<clip>_traj_veh.csv with frames.csv (frame size,
/// px_per_m, fps) and trajectories_filtered/ (the EKF heading and speed).
/// Clips sorted by name. Throws InputError naming file and line.
std::vector<DutClip> read_dut(const std::filesystem::path& dut_dir);

struct DutClipSummary {
  std::string clip;
  std::size_t rows = 0;
  std::size_t vehicles = 0;
  std::size_t heading_from_corners = 0;  // rows without an EKF heading: taken from the box corners
  std::size_t skipped = 0;               // degenerate boxes or repeated frames
};

/// Writes OUT_DIR/<clip>.csv for every clip in the replay layout: stream
/// (vehicle id), frame, stamp, cx, cy, area, aspect_ratio (of the
/// axis-aligned box around the corners), theta_gt [deg, image axes, y down],
/// box_angle [deg, the oriented box's long axis, -90..90), box_elongation
/// (long / short side) and speed_gt [m/s, the EKF's; NaN without it].
/// Throws InputError naming file and line.
std::vector<DutClipSummary> import_dut(const std::filesystem::path& dut_dir, const std::filesystem::path& out_dir);

}  // namespace confgate::io
