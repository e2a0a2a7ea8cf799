// Shared by the node's stages (internal): clocks, stamps, report helpers, and
// the guarded predictor call.
#pragma once

#include <chrono>

#include <cmath>
#include <exception>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "builtin_interfaces/msg/Time.h"
#include "confgate/core/gate_core.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/core/paths.hpp"
#include "confgate/core/stamp.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/io/predictor_runner.hpp"
#include "confgate/node/node_config.hpp"
#include "confgate/sdk/heading_predictor.hpp"

namespace confgate::node::detail {

using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

inline double wall_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
inline double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
/// This host's clock in whole nanoseconds, for stamps (never through a double).
inline std::int64_t wall_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}
/// Writes an integer stamp exactly; one outside ROS 2's int32 seconds (or
/// none) gets this host's clock instead.
inline void set_stamp_ns(builtin_interfaces::msg::Time& t, std::int64_t ns) {
  std::optional<core::RosTime> ros = core::ros_from_stamp(ns);
  if (!ros) ros = core::ros_from_stamp(wall_now_ns());
  t.sec(ros ? ros->sec : 0);
  t.nanosec(ros ? ros->nanosec : 0);
}
inline std::int64_t stamp_ns(const builtin_interfaces::msg::Time& t) {
  return core::stamp_from_ros(t.sec(), t.nanosec());
}
/// Seconds for arithmetic (latency, age); never written back into a stamp.
inline double seconds(const builtin_interfaces::msg::Time& t) { return t.sec() + t.nanosec() * 1e-9; }
/// A report value: finite numbers as numbers, NaN/Inf as null.
inline nlohmann::ordered_json num(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json();
}
inline nlohmann::ordered_json list(const std::vector<double>& v) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (double x : v) out.push_back(num(x));
  return out;
}

inline core::PluginPtr<sdk::HeadingPredictor> make_predictor(core::PluginLoader& loader, const PredictorSpec& p) {
  const std::string model =
      p.model == "default" ? (core::data_directory() / "models" / "default_ann.yml").string() : p.model;
  return io::load_predictor(loader, p.name, model, p.params);
}

using core::guarded_predict;

}  // namespace confgate::node::detail
