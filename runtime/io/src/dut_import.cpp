#include "confgate/io/dut_import.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "confgate/core/input_error.hpp"
#include "confgate/core/text.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/sdk/angles.hpp"

namespace confgate::runtime {
namespace fs = std::filesystem;

namespace {

struct ClipInfo {
  double width = 0, height = 0, fps = 0;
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
  std::map<std::string, ClipInfo> out;
  std::vector<std::string_view> f;
  while (r.next(f)) out[std::string(f[clip])] = {number(r, f, w), number(r, f, h), number(r, f, fps)};
  return out;
}

}  // namespace

std::vector<DutClipSummary> import_dut(const fs::path& dut_dir, const fs::path& out_dir) {
  const fs::path traj_dir = dut_dir / "trajectories";
  if (!fs::is_directory(traj_dir))
    throw InputError(dut_dir, 0, "", "has no trajectories/ folder; expected the DUT layout (see its README)");
  const auto clips = read_frames(dut_dir / "frames.csv");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(traj_dir))
    if (e.path().filename().string().ends_with("_traj_veh.csv")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(traj_dir, 0, "", "holds no *_traj_veh.csv files");
  fs::create_directories(out_dir);

  std::vector<DutClipSummary> summaries;
  for (const fs::path& file : files) {
    DutClipSummary s;
    const std::string name = file.filename().string();
    s.clip = name.substr(0, name.size() - std::string("_traj_veh.csv").size());
    const auto info = clips.find(s.clip);
    if (info == clips.end())
      throw InputError(dut_dir / "frames.csv", 0, "clip", "has no row for clip '" + s.clip + "'");

    // EKF heading per (vehicle, frame), radians in image axes (y down).
    std::map<std::pair<std::string, long long>, double> psi;
    const fs::path filtered = dut_dir / "trajectories_filtered" / (s.clip + "_traj_veh_filtered.csv");
    if (fs::exists(filtered)) {
      CsvReader r(filtered);
      const std::size_t id = column(r, "id"), frame = column(r, "frame"), p = column(r, "psi_est");
      std::vector<std::string_view> f;
      while (r.next(f)) psi[{std::string(f[id]), std::llround(number(r, f, frame))}] = number(r, f, p);
    }

    CsvReader r(file);
    const std::size_t id = column(r, "id"), frame = column(r, "frame");
    const char* corner_names[8] = {"x_fl", "y_fl", "x_fr", "y_fr", "x_rr", "y_rr", "x_rl", "y_rl"};
    std::size_t corners[8];
    for (int i = 0; i < 8; ++i) corners[i] = column(r, corner_names[i]);
    struct Row {
      std::string id;
      long long frame;
      double cx, cy, area, aspect, theta;
    };
    std::vector<Row> rows;
    std::vector<std::string_view> f;
    while (r.next(f)) {
      double c[8];
      for (int i = 0; i < 8; ++i) c[i] = number(r, f, corners[i]);
      const double x1 = std::min({c[0], c[2], c[4], c[6]}), x2 = std::max({c[0], c[2], c[4], c[6]});
      const double y1 = std::min({c[1], c[3], c[5], c[7]}), y2 = std::max({c[1], c[3], c[5], c[7]});
      const double W = info->second.width, H = info->second.height;
      if (!(x2 - x1 >= 1.0 && y2 - y1 >= 1.0)) {
        ++s.skipped;
        continue;
      }
      Row row{std::string(f[id]),
              std::llround(number(r, f, frame)),
              (x1 + x2) / (2 * W),
              (y1 + y2) / (2 * H),
              std::min(1.0, (x2 - x1) * (y2 - y1) / (W * H)),
              (y2 - y1) / (x2 - x1),
              0.0};
      const auto it = psi.find({row.id, row.frame});
      if (it != psi.end()) {
        row.theta = sdk::wrap_deg(it->second * 180.0 / M_PI);
      } else {
        // Rear midpoint -> front midpoint, the same convention as psi_est.
        const double fx = (c[0] + c[2]) / 2, fy = (c[1] + c[3]) / 2, bx = (c[4] + c[6]) / 2, by = (c[5] + c[7]) / 2;
        row.theta = sdk::wrap_deg(std::atan2(fy - by, fx - bx) * 180.0 / M_PI);
        ++s.heading_from_corners;
      }
      rows.push_back(row);
    }
    std::stable_sort(rows.begin(), rows.end(),
                     [](const Row& a, const Row& b) { return std::tie(a.id, a.frame) < std::tie(b.id, b.frame); });
    OutputFile out(out_dir / (s.clip + ".csv"));
    out.stream() << "stream,frame,stamp,cx,cy,area,aspect_ratio,theta_gt\n";
    std::set<std::string> vehicles;
    const Row* previous = nullptr;
    for (const Row& row : rows) {
      if (previous && previous->id == row.id && previous->frame == row.frame) {
        ++s.skipped;  // a repeated frame would break the per-stream order
        continue;
      }
      previous = &row;
      vehicles.insert(row.id);
      out.stream() << "veh" << row.id << "," << row.frame << ","
                   << format_double(static_cast<double>(row.frame) / info->second.fps) << "," << format_double(row.cx)
                   << "," << format_double(row.cy) << "," << format_double(row.area) << "," << format_double(row.aspect)
                   << "," << format_double(row.theta) << "\n";
      ++s.rows;
    }
    out.commit();
    s.vehicles = vehicles.size();
    summaries.push_back(s);
  }
  return summaries;
}

}  // namespace confgate::runtime
