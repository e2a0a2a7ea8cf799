#include "consumer_stage.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "confgate/node/wire_constants.hpp"
#include "confgate/sdk/angles.hpp"
#include "gate_stage.hpp"

namespace confgate::node {
using namespace detail;
using confgate_msgs::msg::HeadingCommand;
using core::Action;
using core::Reason;

namespace {
dds::QosTiming command_timing(const ConsumerStage& s) {
  dds::QosTiming t{std::max(0.5, s.deadline_s * 2), 1.0, kCommandHistory};
  t.exclusive_ownership = s.exclusive_ownership;
  return t;
}
}  // namespace

Consumer::Consumer(const ConsumerStage& s, dds::Participant& p, dds::Xcdr2Participant* xcdr2)
    : stage_(s),
      participant_(p),
      reader_(p, dds::ros_topic(s.ns, "heading_command"), dds::QosKind::kReliable, command_timing(s),
              [this](const HeadingCommand& c) { on_command(c); }) {
  latencies_.reserve(1 << 20);
  safe_events_.reserve(1024);
  recovery_events_.reserve(1024);
  if (!s.command_log.empty()) log_.reserve(1 << 20);  // never grows on the DDS thread
  if (xcdr2)
    xcdr2_reader_ = std::make_unique<
        dds::LazyXcdr2ReaderOf<confgate_msgs::msg::HeadingCommand, confgate_msgs::msg::HeadingCommandPubSubType>>(
        p, *xcdr2, dds::ros_topic(s.ns, "heading_command"), true, kCommandHistory,
        [this](const HeadingCommand& c) { on_command(c); });
}

// The XCDR2 reader first: its callback uses members declared after it.
Consumer::~Consumer() { xcdr2_reader_.reset(); }

void Consumer::enter_safe(SafeCause cause) {
  if (safe_) return;
  safe_ = true;  // keep_heading: yaw rate zero; stop: speed zero as well
  ++safe_entries_;
  ++safe_entries_by_cause_[static_cast<std::size_t>(cause)];
  if (safe_events_.size() < safe_events_.capacity()) safe_events_.push_back(wall_now());
}

void Consumer::on_command(const HeadingCommand& c) {
  std::lock_guard lock(mutex_);
  ++received_;
  const double arrived = wall_now(), latency_ms = (arrived - seconds(c.header().stamp())) * 1e3;
  const double h = c.heading();
  const bool has_heading = std::isfinite(h) && h >= -180.0 && h < 180.0;
  const bool known = wire::known_action(c.action()) && wire::known_reason(c.reason());
  const Action action = wire::to_action(c.action());
  const Reason reason = wire::to_reason(c.reason());
  // A heading is required except where the gate says there is none to apply.
  // A number further ahead than any gap the gate could leave is forged or
  // corrupt: never applied, and the sequence (and the lost count) stay put.
  const bool plausible = !have_sequence_ || c.sequence_number() <= last_sequence_ ||
                         c.sequence_number() - last_sequence_ <= kMaxSequenceJump;
  const bool valid = plausible && known &&
                     (has_heading || (std::isnan(h) && (action == Action::kSafe || reason == Reason::kNoCommandYet)));
  const bool new_sample = !have_sequence_ || c.sequence_number() > last_sequence_;
  if (valid && new_sample) {
    ++fresh_;
    if (have_sequence_ && c.sequence_number() > last_sequence_ + 1)
      lost_ += c.sequence_number() - last_sequence_ - 1;  // <= kMaxSequenceJump
    if (!have_sequence_) first_sequence_ = c.sequence_number();
    last_sequence_ = c.sequence_number();
    have_sequence_ = true;
    if (latencies_.size() < latencies_.capacity()) latencies_.push_back(latency_ms);
  }
  if (!valid) {
    ++invalid_;  // never applied, never resets the deadline
  } else {
    ++by_reason_[static_cast<std::size_t>(reason)];
    if (action == Action::kSafe) {
      ++safe_commands_;
      enter_safe(SafeCause::kGateSafe);
    } else if (has_heading && core::built_on_fresh_perception(action, reason)) {
      heading_ = h;
      last_fresh_ = Clock::now();
      fresh_seen_ = true;
      if (safe_) {
        safe_ = false;
        ++recoveries_;
        if (recovery_events_.size() < recovery_events_.capacity()) recovery_events_.push_back(arrived);
      }
    } else if (has_heading && !safe_) {
      heading_ = h;  // a freeze hold repeats the last command: harmless, and never a revival
    }
  }
  if (log_.size() < log_.capacity())
    log_.push_back({arrived, h, latency_ms, yaw_, c.sequence_number(), c.hold_count(), c.action(), c.reason(),
                    new_sample, valid, safe_});
}

// Two gates on one command topic both steer the vehicle (unless ownership is
// exclusive): worth a WARN with the GUID, once per writer.
void Consumer::check_command_writers() {
  const std::size_t matched = reader_.matched_writer_count();
  if (matched < 2) {  // the common case: no strings built
    std::lock_guard lock(mutex_);
    max_command_writers_ = std::max(max_command_writers_, matched);
    return;
  }
  const std::vector<std::string> guids = reader_.matched_writer_guids();
  std::lock_guard lock(mutex_);
  max_command_writers_ = std::max(max_command_writers_, guids.size());
  for (std::size_t i = 1; i < guids.size(); ++i) {
    if (std::find(extra_writer_guids_.begin(), extra_writer_guids_.end(), guids[i]) != extra_writer_guids_.end())
      continue;
    extra_writer_guids_.push_back(guids[i]);
    std::fprintf(stderr, "confgate node: WARN: %zu writers on %s (first %s, now also %s)%s\n", guids.size(),
                 dds::ros_topic(stage_.ns, "heading_command").c_str(), guids[0].c_str(), guids[i].c_str(),
                 stage_.exclusive_ownership ? ": the strongest live one owns the topic" : ": both steer this vehicle");
  }
}

void Consumer::tick() {
  check_command_writers();
  if (xcdr2_reader_) xcdr2_reader_->open_when_needed();
  std::lock_guard lock(mutex_);
  if (fresh_seen_ && !safe_ && since(last_fresh_) > stage_.deadline_s) enter_safe(SafeCause::kDeadline);
  // The simulated vehicle: yaw turns towards the commanded heading at up to
  // max_yaw_rate, along the shorter arc; in safe mode it does not turn.
  const auto now = Clock::now();
  const double dt = std::chrono::duration<double>(now - last_tick_).count();
  last_tick_ = now;
  if (safe_) safe_seconds_ += dt;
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
  io::OutputFile w(stage_.command_log);
  w.stream() << "wall_time,sequence,heading,action,reason,hold_count,source,latency_ms,yaw,valid,safe\n";
  for (const auto& c : log_) {
    const bool known = wire::known_action(c.action) && wire::known_reason(c.reason);
    const Reason r = wire::to_reason(c.reason);
    // source: what the command answers (a new detection, or nothing new).
    const char* source = !c.new_sample ? (r == Reason::kStale           ? "stale"
                                          : r == Reason::kRejectedInput ? "rejected"
                                          : r == Reason::kPluginTimeout ? "plugin_timeout"
                                                                        : "repeat")
                                       : "detection";
    w.stream() << core::format_double(c.wall_time) << "," << c.sequence << "," << num(c.heading) << ","
               << (known ? core::action_name(wire::to_action(c.action)) : "UNKNOWN") << ","
               << (known ? core::reason_name(r) : "UNKNOWN") << "," << c.hold_count << "," << source << ","
               << num(c.latency_ms) << "," << num(c.yaw) << "," << (c.valid ? 1 : 0) << "," << (c.safe ? 1 : 0) << "\n";
  }
  w.commit();
}

nlohmann::ordered_json Consumer::report() {
  std::lock_guard lock(mutex_);
  std::vector<double> l = latencies_;
  std::sort(l.begin(), l.end());
  const auto pct = [&](double q) {
    return l.empty() ? kNaN : l[std::min(l.size() - 1, static_cast<std::size_t>(q * static_cast<double>(l.size())))];
  };
  nlohmann::ordered_json by_reason = nlohmann::ordered_json::object();
  for (std::size_t r = 0; r < by_reason_.size(); ++r)
    by_reason[core::reason_name(static_cast<Reason>(r))] = by_reason_[r];
  nlohmann::ordered_json o;
  o["namespace"] = stage_.ns;
  o["received"] = received_;
  o["fresh"] = fresh_;
  o["lost"] = lost_;
  o["first_sequence"] = first_sequence_;
  o["latency_ms"] = {{"p50", num(pct(0.5))}, {"p99", num(pct(0.99))}, {"max", num(l.empty() ? kNaN : l.back())}};
  o["safe_behaviour"] = stage_.stop_when_safe ? "stop" : "keep_heading";
  o["safe_entries"] = safe_entries_;
  o["safe_entries_by_cause"] = {{"deadline", safe_entries_by_cause_[0]}, {"gate_safe", safe_entries_by_cause_[1]}};
  o["safe_at_exit"] = safe_;
  o["safe_seconds"] = num(safe_seconds_);
  o["safe_commands"] = safe_commands_;
  o["recoveries"] = recoveries_;
  o["command_writers"] = reader_.distinct_writers();
  o["matched_command_writers"] = reader_.matched_writer_count();
  o["max_command_writers"] = max_command_writers_;
  o["extra_command_writer_guids"] = extra_writer_guids_;
  o["lost_on_topic"] = reader_.sequence_gaps();
  o["invalid_commands"] = invalid_;
  o["commands_by_reason"] = by_reason;
  o["last_heading"] = num(heading_);
  o["yaw"] = num(yaw_);
  o["mean_yaw_tracking_error"] =
      num(tracking_samples_ ? tracking_error_sum_ / static_cast<double>(tracking_samples_) : kNaN);
  o["safe_events"] = list(safe_events_);
  o["recovery_events"] = list(recovery_events_);
  const std::string topic = dds::ros_topic(stage_.ns, "heading_command");
  o["dds_diagnostics"] = {{"count", participant_.diagnostics().count(topic)},
                          {"last", participant_.diagnostics().last({topic})}};
  o["last_error"] = participant_.diagnostics().last({topic});
  return o;
}

}  // namespace confgate::node
