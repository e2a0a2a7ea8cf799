#include "gate_stage.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "confgate/runtime/features.hpp"
#include "confgate/runtime/gate_builder.hpp"
#include "confgate/runtime/gate_config.hpp"

namespace confgate::node {
using namespace detail;
using confgate_msgs::msg::Detection;
using confgate_msgs::msg::DetectionPubSubType;
using confgate_msgs::msg::GateStatus;
using confgate_msgs::msg::GateStatusPubSubType;
using confgate_msgs::msg::HeadingCommand;
using confgate_msgs::msg::HeadingCommandPubSubType;

namespace {
constexpr double kOfferedCommandDeadline = 0.5;  // [s]
constexpr std::uint8_t kHealthOk = 0, kHealthStale = 1, kHealthError = 2;

enum Reason : std::size_t {
  kNonFinite, kArea, kCentre, kFuture, kSequence, kBackwards, kNoPrediction, kBusy, kReasonCount
};
constexpr const char* kReasonKeys[kReasonCount] = {"non_finite_or_bad_box", "area_out_of_range", "centre_far_outside",
                                                   "timestamp_from_future", "sequence_repeated_or_back",
                                                   "timestamp_backwards", "no_prediction", "gate_busy"};

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}
}  // namespace

struct Gate::Stream {
  std::string ns;
  // Engine side: the worker, and the status thread when it gets the lock.
  std::mutex mutex;
  std::optional<runtime::DecisionEngine> engine;
  runtime::PluginPtr<sdk::HeadingPredictor> predictor;
  std::unique_ptr<dds::Writer<HeadingCommand, HeadingCommandPubSubType>> commands;
  std::unique_ptr<dds::Writer<GateStatus, GateStatusPubSubType>> status;
  Clock::time_point last_detection = Clock::now();
  bool seen = false, has_command = false;
  std::atomic<bool> stale{true};
  double last_prediction = kNaN, last_stamp = 0.0;
  std::uint64_t received = 0, stale_commands = 0, restarts = 0, first_sequence = 0, skipped = 0;
  std::uint64_t predictor_faults = 0, fault_frames = 0, rejected_commands = 0;
  std::array<std::uint64_t, kReasonCount> rejected_by{};
  std::vector<double> stale_events, resume_events;
  std::string last_error, predictor_error;
  runtime::MetricsAccumulator metrics;  // against the simulator's ground truth, when sent
  HeadingCommand command;
  // Read by the status thread even while the worker is stuck in a plugin.
  std::atomic<std::uint64_t> executed{0}, held{0}, rejected{0}, stale_periods{0}, last_sequence{0};
  std::atomic<std::uint64_t> faults_seen{0}, busy_rejected{0};  // fault frames + predictor faults, for health
  std::atomic<double> last_command{kNaN};
  std::atomic<std::uint32_t> last_hold_count{0};
  // DDS thread -> worker.
  std::mutex queue_mutex;
  std::condition_variable queue_cv;
  std::array<Detection, 32> queue;
  std::size_t head = 0, count = 0;
  bool quit = false;
  std::thread worker;
  std::atomic<std::int64_t> busy_since_ns{0};  // 0 = idle
  std::atomic<std::uint64_t> busy_sequence{0};
  std::atomic<bool> abandoned{false};  // shutdown left the worker inside a plugin
  // Status thread only.
  bool hung = false;
  std::uint64_t hangs = 0, timeout_commands = 0, faults_at_last_tick = 0;
  std::string hang_error;
  std::vector<double> hang_events, unhang_events;
  Clock::time_point last_watchdog_hold;
  HeadingCommand watchdog_command;
  // Last: destroyed first, so no callback runs into a half-destroyed stream.
  std::unique_ptr<dds::Reader<Detection, DetectionPubSubType>> detections;
};

Gate::Gate(const GateStage& s, runtime::PluginLoader& loader, dds::Participant& p, bool camera_in_process) : stage_(s) {
  const runtime::GateConfig config =
      s.config.empty() ? runtime::default_gate_config() : runtime::read_gate_config(s.config);
  // Offered (writer) deadlines must not exceed requested (reader) ones: the
  // gate writes commands at least every status period even when the stream
  // is stale, so it can offer 0.5 s; every confgate reader requests >= 0.5 s.
  const dds::QosTiming sensor{std::max(0.5, s.stale_timeout_s), 1.0}, reliable{kOfferedCommandDeadline, 1.0, kCommandHistory};
  if (s.status_period_s > kOfferedCommandDeadline)
    throw std::invalid_argument("node.gate.status_period_s must be <= 0.5 s (the command deadline the gate offers)");
  for (const auto& ns : s.namespaces) {
    auto st = std::make_unique<Stream>();
    st->ns = ns;
    st->engine.emplace(runtime::build_engine(loader, config));
    if (s.predictor) st->predictor = make_predictor(loader, *s.predictor);
    st->commands = std::make_unique<dds::Writer<HeadingCommand, HeadingCommandPubSubType>>(
        p, dds::ros_topic(ns, "heading_command"), dds::QosKind::kReliable, reliable);
    st->status = std::make_unique<dds::Writer<GateStatus, GateStatusPubSubType>>(
        p, dds::ros_topic(ns, "gate_status"), dds::QosKind::kReliable, reliable);
    Stream* raw = st.get();
    for (std::size_t i = 0; i < raw->engine->proxy_count(); ++i)
      raw->command.proxy_names().push_back(raw->engine->proxy(i).id);
    raw->command.stream_id(ns);
    raw->command.policy(raw->engine->policy_class());
    raw->watchdog_command = raw->command;
    // auto: inline only when nothing else can stall: one namespace, and no
    // camera in this process (its writes would run the plugins on its thread).
    const bool threaded =
        s.isolation == "thread" || (s.isolation == "auto" && (s.namespaces.size() > 1 || camera_in_process));
    if (threaded) raw->worker = std::thread([this, raw] { work(*raw); });
    st->detections = std::make_unique<dds::Reader<Detection, DetectionPubSubType>>(
        p, dds::ros_topic(ns, "detections"), dds::QosKind::kSensor, sensor, [this, raw, threaded](const Detection& d) {
          if (threaded) enqueue(*raw, d);
          else gate_one(*raw, d);
        });
    streams_.push_back(std::move(st));
  }
}

// A frame in progress gets its budget to finish; past that it counts as hung.
bool Gate::finishes_within_budget(Stream& s) const {
  const auto deadline = Clock::now() + std::chrono::duration<double, std::milli>(stage_.plugin_budget_ms);
  while (s.busy_since_ns.load() != 0 && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return s.busy_since_ns.load() == 0;
}

bool Gate::stuck_on_dds_thread() {
  for (auto& s : streams_) {
    if (s->worker.joinable()) continue;  // thread isolation: the destructor copes
    if (!finishes_within_budget(*s)) return true;
  }
  return false;
}

Gate::~Gate() {
  for (auto& s : streams_) s->detections.reset();
  for (auto& s : streams_) {
    {
      std::lock_guard lock(s->queue_mutex);
      s->quit = true;
    }
    s->queue_cv.notify_one();
  }
  for (auto& s : streams_) {
    if (!finishes_within_budget(*s)) {
      // Stuck in a plugin: joining would never return. Leave the thread and
      // its stream (leaked on purpose) to the end of the process.
      s->abandoned = true;
      s->worker.detach();
      (void)s.release();
    } else if (s->worker.joinable()) {
      s->worker.join();
    }
  }
}

// DDS thread: copy into the stream's queue and return; never runs a plugin.
void Gate::enqueue(Stream& s, const Detection& d) noexcept {
  {
    std::lock_guard lock(s.queue_mutex);
    if (s.count == s.queue.size()) {
      ++s.rejected;  // the worker is far behind (a slow or hung plugin)
      ++s.busy_rejected;
      return;
    }
    s.queue[(s.head + s.count) % s.queue.size()] = d;  // strings reuse their capacity
    ++s.count;
  }
  s.queue_cv.notify_one();
}

void Gate::work(Stream& s) {
  Detection current;
  for (;;) {
    {
      std::unique_lock lock(s.queue_mutex);
      s.queue_cv.wait(lock, [&] { return s.quit || s.count > 0; });
      if (s.count == 0) return;  // quit, and nothing left
      current = s.queue[s.head];
      s.head = (s.head + 1) % s.queue.size();
      --s.count;
    }
    gate_one(s, current);
  }
}

void Gate::gate_one(Stream& s, const Detection& d) noexcept {
  std::lock_guard lock(s.mutex);
  s.busy_sequence = d.sequence_number();
  s.busy_since_ns = now_ns();
  try {
    process(s, d);
  } catch (...) {
    s.last_error = "internal error while gating a detection";  // never expected; never fatal
  }
  s.busy_since_ns = 0;
}

void Gate::process(Stream& s, const Detection& d) {
  ++s.received;
  const auto reject = [&](Reason reason, std::string why) {
    ++s.rejected;
    ++s.rejected_by[reason];
    s.last_error = std::move(why);
    // The gate HOLDs: the UGV gets the policy's command towards the last good prediction.
    if (s.has_command && std::isfinite(s.last_prediction)) {
      builtin_interfaces::msg::Time now;
      set_stamp(now, wall_now());
      publish(s, s.engine->hold(s.last_prediction), now, s.last_sequence, s.last_prediction, kRejectedTag);
      ++s.rejected_commands;
    }
  };
  if (!(std::isfinite(d.cx()) && std::isfinite(d.cy()) && std::isfinite(d.aspect_ratio()) && d.aspect_ratio() > 0))
    return reject(kNonFinite, "non-finite features or non-positive aspect ratio");
  if (!(d.area() > 0.0 && d.area() <= 1.0)) return reject(kArea, "area outside (0, 1]");
  if (!runtime::centre_plausible(d.cx(), d.cy()))
    return reject(kCentre, "box centre far outside the image (cx, cy must lie in [-0.5, 1.5])");
  const double stamp = seconds(d.header().stamp());
  if (stamp > wall_now() + stage_.max_clock_skew_s)
    return reject(kFuture, "timestamp from the future (more than node.gate.max_clock_skew_s ahead: clocks out of sync?)");
  // A stale stream accepts any sequence number and stamp: its source may have
  // restarted (counting from 1 again), and that must resume without a restart here.
  const bool stale = !s.seen || since(s.last_detection) > stage_.stale_timeout_s;
  const std::uint64_t last = s.last_sequence;
  if (s.seen && !stale && d.sequence_number() <= last) return reject(kSequence, "sequence number repeated or going back");
  if (s.seen && !stale && stamp < s.last_stamp) return reject(kBackwards, "timestamp going backwards");
  if (s.seen && stale && d.sequence_number() <= last) ++s.restarts;
  if (s.seen && !stale && d.sequence_number() > last + 1) s.skipped += d.sequence_number() - last - 1;
  double prediction = d.prediction();
  if (!std::isfinite(prediction)) {
    if (!s.predictor) return reject(kNoPrediction, "detection carries no prediction and the gate has no predictor");
    prediction = guarded_predict(*s.predictor, {d.cx(), d.cy(), d.area(), d.aspect_ratio()}, &s.predictor_error);
    if (!std::isfinite(prediction)) {
      ++s.predictor_faults;
      ++s.faults_seen;
      s.last_error = s.predictor_error.empty() ? "predictor returned no finite heading: frame held" : s.predictor_error;
    }
  }
  sdk::Observation o;
  o.frame = static_cast<std::int64_t>(d.sequence_number());
  o.cx = d.cx();
  o.cy = d.cy();
  o.area = d.area();
  o.aspect_ratio = d.aspect_ratio();
  o.theta_hat = prediction;
  o.stamp = stamp;
  o.score = d.score();
  if (s.seen && s.stale) s.resume_events.push_back(wall_now());
  if (!s.seen) s.first_sequence = d.sequence_number();
  s.seen = true;
  s.stale = false;
  s.last_detection = Clock::now();
  s.last_sequence = d.sequence_number();
  s.last_stamp = stamp;
  // No prediction and no command yet: nothing to hold, so nothing to issue.
  if (!std::isfinite(prediction) && !s.has_command) return;
  const runtime::Decision decision = s.engine->step(o);  // a NaN prediction holds the last command
  if (decision.fault != runtime::PluginFault::kNone) {
    ++s.fault_frames;
    ++s.faults_seen;
    s.last_error = s.engine->last_fault();
  }
  if (std::isfinite(prediction)) s.last_prediction = prediction;
  publish(s, decision, d.header().stamp(), d.sequence_number(), std::isfinite(prediction) ? prediction : s.last_prediction);
  if (std::isfinite(prediction))
    s.metrics.add(prediction, d.ground_truth(), decision.command, decision.action == runtime::Action::kExecute);
}

void Gate::publish(Stream& s, const runtime::Decision& decision, const builtin_interfaces::msg::Time& stamp,
                   std::uint64_t sequence, double prediction, const char* tag) {
  if (s.abandoned) return;  // shutdown went on without this worker: its writers are gone
  HeadingCommand& c = s.command;
  c.header().stamp(stamp);
  c.header().frame_id(s.ns + "/base_link");
  c.sequence_number(sequence);
  c.heading(decision.command);
  c.prediction(prediction);
  c.action(decision.action == runtime::Action::kExecute ? 0 : 1);
  c.hold_count(decision.hold_count);
  c.proxy_values().resize(s.engine->proxy_count());
  std::string failed;
  const auto verdicts = s.engine->verdicts();
  for (std::size_t i = 0; i < s.engine->proxy_count(); ++i) {
    c.proxy_values()[i] = verdicts[i].value;
    if (decision.failed_mask & (1u << i)) failed += (failed.empty() ? "" : "|") + s.engine->proxy(i).id;
  }
  if (tag) failed = tag;
  c.failed_proxy(failed);
  (decision.action == runtime::Action::kExecute ? s.executed : s.held) += 1;
  s.has_command = true;
  s.last_command = decision.command;
  s.last_hold_count = decision.hold_count;
  s.commands->write(c);
}

// Status thread, while the worker is stuck in a plugin: repeat the last
// command (freeze) so the UGV is neither left without commands nor steered.
void Gate::watchdog_hold(Stream& s) {
  const double command = s.last_command;
  if (!std::isfinite(command)) return;
  HeadingCommand& c = s.watchdog_command;
  set_stamp(c.header().stamp(), wall_now());
  c.header().frame_id(s.ns + "/base_link");
  c.sequence_number(s.last_sequence);
  c.heading(command);
  c.prediction(command);
  c.action(1);
  c.hold_count(s.last_hold_count + static_cast<std::uint32_t>(++s.timeout_commands));
  c.proxy_values().clear();
  c.failed_proxy(kTimeoutTag);
  ++s.held;
  s.commands->write(c);
}

void Gate::watch() {
  for (auto& sp : streams_) {
    Stream& s = *sp;
    const std::int64_t busy = s.busy_since_ns;
    const double busy_ms = busy ? static_cast<double>(now_ns() - busy) * 1e-6 : 0.0;
    if (busy && busy_ms > stage_.plugin_budget_ms) {
      if (!s.hung) {
        s.hung = true;
        ++s.hangs;
        s.hang_events.push_back(wall_now());
        s.hang_error = "a plugin did not return within node.gate.plugin_budget_ms = " +
                       runtime::format_double(stage_.plugin_budget_ms) + " ms on detection " +
                       std::to_string(s.busy_sequence.load()) + ": the gate repeats the last command until it returns";
        s.last_watchdog_hold = Clock::now() - std::chrono::hours(1);
      }
      // The first freeze HOLD goes out at once, then one per status period.
      if (since(s.last_watchdog_hold) >= stage_.status_period_s) {
        watchdog_hold(s);
        s.last_watchdog_hold = Clock::now();
      }
    } else if (s.hung && busy == 0) {
      s.hung = false;
      s.unhang_events.push_back(wall_now());
    }
  }
}

void Gate::tick() {
  watch();
  for (auto& sp : streams_) {
    Stream& s = *sp;
    GateStatus st;
    set_stamp(st.header().stamp(), wall_now());
    st.header().frame_id(s.ns + "/gate");
    st.stream_id(s.ns);
    if (s.hung) {
      st.health(kHealthError);
      st.last_error(s.hang_error);
    } else {
      std::unique_lock lock(s.mutex, std::try_to_lock);
      if (lock.owns_lock()) {
        const bool stale_now = !s.seen || since(s.last_detection) > stage_.stale_timeout_s;
        if (stale_now) {
          if (s.seen && !s.stale) s.stale_events.push_back(wall_now());
          s.stale = true;
          ++s.stale_periods;
          if (s.has_command && std::isfinite(s.last_prediction)) {
            const runtime::Decision d = s.engine->hold(s.last_prediction);
            builtin_interfaces::msg::Time now;
            set_stamp(now, wall_now());
            publish(s, d, now, s.last_sequence, s.last_prediction, kStaleTag);
            ++s.stale_commands;
          }
        }
        st.last_error(s.last_error);
      }
      const std::uint64_t faults = s.faults_seen;
      st.health(faults != s.faults_at_last_tick ? kHealthError : (s.stale ? kHealthStale : kHealthOk));
      s.faults_at_last_tick = faults;
    }
    st.executed(s.executed);
    st.held(s.held);
    st.rejected(s.rejected);
    st.stale(s.stale_periods);
    s.status->write(st);
  }
}

void Gate::drain(double timeout_s) {
  const auto sec = static_cast<std::int32_t>(timeout_s);
  const eprosima::fastrtps::Duration_t t{sec, static_cast<std::uint32_t>((timeout_s - sec) * 1e9)};
  for (auto& s : streams_) {
    s->commands->get().wait_for_acknowledgments(t);
    s->status->get().wait_for_acknowledgments(t);
  }
}

std::string Gate::report() {
  std::ostringstream o;
  o << "[";
  for (std::size_t i = 0; i < streams_.size(); ++i) {
    Stream& s = *streams_[i];
    // A worker stuck in a plugin holds the stream: wait a little, then report
    // what is readable without the lock.
    std::unique_lock lock(s.mutex, std::defer_lock);
    for (int tries = 0; tries < 50 && !lock.try_lock(); ++tries) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    o << (i ? ", " : "") << "{\"namespace\": \"" << escaped(s.ns) << "\", \"executed\": " << s.executed
      << ", \"held\": " << s.held << ", \"rejected\": " << s.rejected << ", \"stale_periods\": " << s.stale_periods
      << ", \"plugin_hangs\": " << s.hangs << ", \"timeout_commands\": " << s.timeout_commands
      << ", \"hang_events\": " << list(s.hang_events) << ", \"unhang_events\": " << list(s.unhang_events)
      << ", \"hung_at_exit\": " << (lock.owns_lock() ? "false" : "true");
    if (lock.owns_lock()) {
      const auto m = s.metrics.result();
      const runtime::FaultCounts& f = s.engine->faults();
      o << ", \"received\": " << s.received << ", \"rejected_by_reason\": {";
      for (std::size_t r = 0; r < kReasonCount; ++r)
        o << (r ? ", " : "") << "\"" << kReasonKeys[r] << "\": "
          << (r == kBusy ? s.busy_rejected.load() : s.rejected_by[r]);
      o << "}, \"rejected_commands\": " << s.rejected_commands << ", \"skipped_sequences\": " << s.skipped
        << ", \"plugin_faults\": {\"proxy_threw\": " << f.proxy_threw << ", \"proxy_non_finite\": "
        << f.proxy_non_finite << ", \"policy_threw\": " << f.policy_threw << ", \"policy_non_finite\": "
        << f.policy_non_finite << ", \"predictor\": " << s.predictor_faults << ", \"frames\": " << s.fault_frames
        << "}, \"stale_commands\": " << s.stale_commands << ", \"source_restarts\": " << s.restarts
        << ", \"first_sequence\": " << s.first_sequence << ", \"stale_events\": " << list(s.stale_events)
        << ", \"resume_events\": " << list(s.resume_events)
        << ", \"exec_frac\": " << num(m.exec_frac.value_or(kNaN)) << ", \"mae_issued\": "
        << num(m.mae_issued.value_or(kNaN)) << ", \"mae_pred\": " << num(m.mae_pred.value_or(kNaN))
        << ", \"last_error\": \"" << escaped(s.last_error) << "\"";
    }
    o << "}";
  }
  return o.str() + "]";
}

}  // namespace confgate::node
