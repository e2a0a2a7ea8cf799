#include "confgate/io/dut_import.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include "confgate/core/features.hpp"
#include "confgate/core/input_error.hpp"
#include "confgate/core/text.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/sdk/angles.hpp"

namespace confgate::io {

using namespace confgate::core;
namespace fs = std::filesystem;

namespace {

struct ClipInfo {
  double width = 0, height = 0, fps = 0, px_per_m = 0;
};

double number(const CsvReader& r, const std::vector<std::string_view>& f, std::size_t i) {
  const auto v = parse_double(f[i]);
  if (!v || !std::isfinite(*v))
    throw InputError(r.file(), r.line(), r.header()[i], quote_field(f[i]) + " is not a finite number");
  return *v;
}

std::size_t column(const CsvReader& r, const char* name) {
  if (auto c = r.column(name)) return *c;
  throw InputError(r.file(), 1, name, "required column is missing");
}

std::map<std::string, ClipInfo> read_frames(const fs::path& file) {
  CsvReader r(file);
  const std::size_t clip = column(r, "clip"), w = column(r, "width_px"), h = column(r, "height_px"),
                    fps = column(r, "fps");
  const std::optional<std::size_t> ppm = r.column("px_per_m");
  std::map<std::string, ClipInfo> out;
  std::vector<std::string_view> f;
  while (r.next(f))
    out[std::string(f[clip])] = {number(r, f, w), number(r, f, h), number(r, f, fps),
                                 ppm ? number(r, f, *ppm) : std::numeric_limits<double>::quiet_NaN()};
  return out;
}

// Rear midpoint -> front midpoint [deg], the convention of psi_est.
double corner_heading(const std::array<double, 8>& c) noexcept {
  const double fx = (c[0] + c[2]) / 2, fy = (c[1] + c[3]) / 2, bx = (c[4] + c[6]) / 2, by = (c[5] + c[7]) / 2;
  return std::atan2(fy - by, fx - bx) * 180.0 / M_PI;
}

}  // namespace

bool dut_box(const std::array<double, 8>& c, double width, double height, DutBox& out) noexcept {
  const double x1 = std::min({c[0], c[2], c[4], c[6]}), x2 = std::max({c[0], c[2], c[4], c[6]});
  const double y1 = std::min({c[1], c[3], c[5], c[7]}), y2 = std::max({c[1], c[3], c[5], c[7]});
  if (!(x2 - x1 >= 1.0 && y2 - y1 >= 1.0)) return false;
  const double fx = (c[0] + c[2]) / 2, fy = (c[1] + c[3]) / 2, bx = (c[4] + c[6]) / 2, by = (c[5] + c[7]) / 2;
  const double length = std::hypot(fx - bx, fy - by);
  const double side = 0.5 * (std::hypot(c[0] - c[2], c[1] - c[3]) + std::hypot(c[6] - c[4], c[7] - c[5]));
  if (!(length > 0.0 && side > 0.0)) return false;
  out.cx = (x1 + x2) / (2 * width);
  out.cy = (y1 + y2) / (2 * height);
  out.area = std::min(1.0, (x2 - x1) * (y2 - y1) / (width * height));
  out.aspect_ratio = (y2 - y1) / (x2 - x1);
  // The oriented box a detector would give: its long axis (undirected) and long / short side.
  const double heading = corner_heading(c);
  out.box_angle = length >= side ? axis_deg(heading) : axis_deg(heading + 90.0);
  out.box_elongation = std::max(length, side) / std::min(length, side);
  return true;
}

std::vector<DutClip> read_dut(const fs::path& dut_dir) {
  const fs::path traj_dir = dut_dir / "trajectories";
  if (!fs::is_directory(traj_dir))
    throw InputError(dut_dir, 0, "", "has no trajectories/ folder; expected the DUT layout (see its README)");
  const auto clips = read_frames(dut_dir / "frames.csv");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(traj_dir))
    if (e.path().filename().string().ends_with("_traj_veh.csv")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(traj_dir, 0, "", "holds no *_traj_veh.csv files");

  std::vector<DutClip> out;
  for (const fs::path& file : files) {
    DutClip clip;
    const std::string name = file.filename().string();
    clip.name = name.substr(0, name.size() - std::string("_traj_veh.csv").size());
    const auto info = clips.find(clip.name);
    if (info == clips.end())
      throw InputError(dut_dir / "frames.csv", 0, "clip", "has no row for clip '" + clip.name + "'");
    clip.width = info->second.width;
    clip.height = info->second.height;
    clip.fps = info->second.fps;
    clip.px_per_m = info->second.px_per_m;

    // EKF heading (radians in image axes, y down) and speed (m/s) per (vehicle, frame).
    std::map<std::pair<std::string, long long>, std::pair<double, double>> ekf;
    const fs::path filtered = dut_dir / "trajectories_filtered" / (clip.name + "_traj_veh_filtered.csv");
    if (fs::exists(filtered)) {
      CsvReader r(filtered);
      const std::size_t id = column(r, "id"), frame = column(r, "frame"), p = column(r, "psi_est");
      const std::optional<std::size_t> v = r.column("vel_est");
      std::vector<std::string_view> f;
      while (r.next(f))
        ekf[{std::string(f[id]), std::llround(number(r, f, frame))}] = {
            number(r, f, p), v ? number(r, f, *v) : std::numeric_limits<double>::quiet_NaN()};
    }

    CsvReader r(file);
    const std::size_t id = column(r, "id"), frame = column(r, "frame");
    const char* corner_names[8] = {"x_fl", "y_fl", "x_fr", "y_fr", "x_rr", "y_rr", "x_rl", "y_rl"};
    std::size_t corners[8];
    for (int i = 0; i < 8; ++i) corners[i] = column(r, corner_names[i]);
    std::vector<std::string_view> f;
    while (r.next(f)) {
      DutVehicleFrame v;
      for (int i = 0; i < 8; ++i) v.corners[static_cast<std::size_t>(i)] = number(r, f, corners[i]);
      DutBox box;
      if (!dut_box(v.corners, clip.width, clip.height, box)) {
        ++clip.skipped;
        continue;
      }
      v.vehicle = std::string(f[id]);
      v.frame = std::llround(number(r, f, frame));
      const auto it = ekf.find({v.vehicle, v.frame});
      if (it != ekf.end()) {
        v.theta_gt = sdk::wrap_deg(it->second.first * 180.0 / M_PI);
        v.speed = it->second.second;
      } else {
        v.theta_gt = sdk::wrap_deg(corner_heading(v.corners));
        v.speed = std::numeric_limits<double>::quiet_NaN();
        v.heading_from_corners = true;
      }
      clip.frames.push_back(std::move(v));
    }
    std::stable_sort(clip.frames.begin(), clip.frames.end(), [](const DutVehicleFrame& a, const DutVehicleFrame& b) {
      return std::tie(a.vehicle, a.frame) < std::tie(b.vehicle, b.frame);
    });
    // A repeated frame would break the per-stream order.
    const auto repeated = std::unique(clip.frames.begin(), clip.frames.end(), [](const auto& a, const auto& b) {
      return a.vehicle == b.vehicle && a.frame == b.frame;
    });
    clip.skipped += static_cast<std::size_t>(clip.frames.end() - repeated);
    clip.frames.erase(repeated, clip.frames.end());
    out.push_back(std::move(clip));
  }
  return out;
}

std::vector<DutClipSummary> import_dut(const fs::path& dut_dir, const fs::path& out_dir) {
  const std::vector<DutClip> clips = read_dut(dut_dir);
  fs::create_directories(out_dir);
  std::vector<DutClipSummary> summaries;
  for (const DutClip& clip : clips) {
    DutClipSummary s;
    s.clip = clip.name;
    s.skipped = clip.skipped;
    OutputFile out(out_dir / (clip.name + ".csv"));
    out.stream() << "stream,frame,stamp,cx,cy,area,aspect_ratio,theta_gt,box_angle,box_elongation,speed_gt\n";
    std::set<std::string> vehicles;
    for (const DutVehicleFrame& v : clip.frames) {
      DutBox b;
      (void)dut_box(v.corners, clip.width, clip.height, b);  // read_dut kept only boxes that have one
      vehicles.insert(v.vehicle);
      s.heading_from_corners += v.heading_from_corners ? 1 : 0;
      out.stream() << "veh" << v.vehicle << "," << v.frame << ","
                   << format_double(static_cast<double>(v.frame) / clip.fps) << "," << format_double(b.cx) << ","
                   << format_double(b.cy) << "," << format_double(b.area) << "," << format_double(b.aspect_ratio) << ","
                   << format_double(v.theta_gt) << "," << format_double(b.box_angle) << ","
                   << format_double(b.box_elongation) << "," << format_double(v.speed) << "\n";
      ++s.rows;
    }
    out.commit();
    s.vehicles = vehicles.size();
    summaries.push_back(s);
  }
  return summaries;
}

}  // namespace confgate::io
