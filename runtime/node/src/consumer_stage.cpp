#include "consumer_stage.hpp"

#include <algorithm>
#include <sstream>

#include "confgate/sdk/angles.hpp"
#include "gate_stage.hpp"

namespace confgate::node {
using namespace detail;
using confgate_msgs::msg::HeadingCommand;

Consumer::Consumer(const ConsumerStage& s, dds::Participant& p)
    : stage_(s),
      reader_(p, dds::ros_topic(s.ns, "heading_command"), dds::QosKind::kReliable,
              {std::max(0.5, s.deadline_s * 2), 1.0, kCommandHistory},
              [this](const HeadingCommand& c) { on_command(c); }) {
  latencies_.reserve(1 << 20);
  if (!s.command_log.empty()) log_.reserve(1 << 20);  // never grows on the DDS thread
}

void Consumer::on_command(const HeadingCommand& c) {
  std::lock_guard lock(mutex_);
  ++received_;
  const double arrived = wall_now(), latency_ms = (arrived - seconds(c.header().stamp())) * 1e3;
  if (!repeats_sequence(c.failed_proxy())) {
    ++fresh_;
    if (have_sequence_ && c.sequence_number() > last_sequence_ + 1) lost_ += c.sequence_number() - last_sequence_ - 1;
    if (!have_sequence_) first_sequence_ = c.sequence_number();
    if (!have_sequence_ || c.sequence_number() > last_sequence_) last_sequence_ = c.sequence_number();
    have_sequence_ = true;
    if (latencies_.size() < latencies_.capacity()) latencies_.push_back(latency_ms);
  }
  if (log_.size() < log_.capacity()) {
    const std::string& f = c.failed_proxy();
    const char tag = f == kStaleTag ? 's' : f == kRejectedTag ? 'r' : f == kTimeoutTag ? 't' : 'f';
    log_.push_back({arrived, c.heading(), latency_ms, yaw_, c.sequence_number(),
                    c.hold_count(), c.action(), tag});
  }
  if (std::isfinite(c.heading())) heading_ = c.heading();
  else ++non_finite_;  // never applied; a confgate gate never sends one
  last_command_ = Clock::now();
  if (safe_) {
    safe_ = false;
    ++recoveries_;
    recovery_events_.push_back(wall_now());
  }
}

void Consumer::tick() {
  std::lock_guard lock(mutex_);
  if (received_ > 0 && !safe_ && since(last_command_) > stage_.deadline_s) {
    safe_ = true;  // safe behaviour: keep the last heading, yaw rate zero
    ++safe_entries_;
    safe_events_.push_back(wall_now());
  }
  // The simulated vehicle: yaw turns towards the commanded heading at up to
  // max_yaw_rate, along the shorter arc; in safe mode it does not turn.
  const auto now = Clock::now();
  const double dt = std::chrono::duration<double>(now - last_tick_).count();
  last_tick_ = now;
  if (!std::isfinite(heading_)) return;
  if (!std::isfinite(yaw_)) yaw_ = heading_;
  if (!safe_) {
    const double step = stage_.max_yaw_rate_deg_s * dt;
    yaw_ = sdk::wrap_deg(yaw_ + std::clamp(sdk::wrap_deg(heading_ - yaw_), -step, step));
  }
  tracking_error_sum_ += std::fabs(sdk::wrap_deg(heading_ - yaw_));
  ++tracking_samples_;
}

void Consumer::write_command_log() {
  if (stage_.command_log.empty()) return;
  std::lock_guard lock(mutex_);
  runtime::AtomicFileWriter w(stage_.command_log);
  w.stream() << "wall_time,sequence,heading,action,hold_count,source,latency_ms,yaw\n";
  for (const auto& c : log_) {
    const char* source = c.tag == 's' ? "stale" : c.tag == 'r' ? "rejected" : c.tag == 't' ? "plugin_timeout" : "detection";
    w.stream() << runtime::format_double(c.wall_time) << "," << c.sequence << "," << num(c.heading) << ","
               << (c.action == 0 ? "EXECUTE" : "HOLD") << "," << c.hold_count << "," << source << ","
               << num(c.latency_ms) << "," << num(c.yaw) << "\n";
  }
  w.commit();
}

std::string Consumer::report() {
  std::lock_guard lock(mutex_);
  std::vector<double> l = latencies_;
  std::sort(l.begin(), l.end());
  const auto pct = [&](double q) {
    return l.empty() ? kNaN : l[std::min(l.size() - 1, static_cast<std::size_t>(q * static_cast<double>(l.size())))];
  };
  std::ostringstream o;
  o << "{\"namespace\": \"" << escaped(stage_.ns) << "\", \"received\": " << received_ << ", \"fresh\": " << fresh_
    << ", \"lost\": " << lost_ << ", \"first_sequence\": " << first_sequence_ << ", \"latency_ms\": {\"p50\": "
    << num(pct(0.5)) << ", \"p99\": " << num(pct(0.99)) << ", \"max\": " << num(l.empty() ? kNaN : l.back())
    << "}, \"safe_entries\": " << safe_entries_ << ", \"recoveries\": " << recoveries_
    << ", \"deadline_misses\": " << reader_.deadline_misses() << ", \"command_writers\": " << reader_.distinct_writers()
    << ", \"lost_on_topic\": " << reader_.sequence_gaps() << ", \"non_finite_commands\": " << non_finite_
    << ", \"last_heading\": " << num(heading_) << ", \"yaw\": " << num(yaw_) << ", \"mean_yaw_tracking_error\": "
    << num(tracking_samples_ ? tracking_error_sum_ / static_cast<double>(tracking_samples_) : kNaN)
    << ", \"safe_events\": " << list(safe_events_) << ", \"recovery_events\": " << list(recovery_events_) << "}";
  return o.str();
}

}  // namespace confgate::node
