#include "gate_stage.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "confgate/core/gate_builder.hpp"
#include "confgate/core/gate_config.hpp"
#include "confgate/node/detection_sample.hpp"
#include "confgate/node/wire_constants.hpp"
#include "confgate/presets/paper_gate.hpp"

namespace confgate::node {
using namespace detail;
using confgate_msgs::msg::Detection;
using confgate_msgs::msg::DetectionPubSubType;
using confgate_msgs::msg::GateStatus;
using confgate_msgs::msg::GateStatusPubSubType;
using confgate_msgs::msg::HeadingCommand;
using confgate_msgs::msg::HeadingCommandPubSubType;
using vision_msgs::msg::Detection2DArray;
using vision_msgs::msg::Detection2DArrayPubSubType;
namespace status_health = confgate_msgs::msg::GateStatus_Constants;

namespace {
constexpr double kOfferedCommandDeadline = 0.5;  // [s]
constexpr std::size_t kReasons = static_cast<std::size_t>(core::Reason::kCount);
constexpr std::size_t kRejections = static_cast<std::size_t>(core::SampleRejection::kCount);
// 1 s at 30 Hz: a stream further behind than that drops (and counts) detections.
constexpr std::size_t kQueuePerNamespace = 32;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}
double steady_now() { return dds::steady_seconds(); }  // the clock of discovered_at and opened_at()
core::GateClock clock_now() { return {steady_now(), wall_now()}; }
}  // namespace

struct Gate::Stream {
  std::string ns;
  // Decision side: the worker (or DDS thread), and the status thread when it gets the lock.
  std::mutex core_mutex;
  std::optional<core::GateCore> core;
  core::MetricsAccumulator metrics;  // against the simulator's ground truth, when sent
  // Publish side: every command of this stream goes out under this lock.
  std::mutex publish_mutex;
  core::Escalator escalator;
  HeadingCommand command;
  std::array<std::uint64_t, kReasons> published_by_reason{};
  std::unique_ptr<dds::Writer<HeadingCommand, HeadingCommandPubSubType>> commands;
  std::unique_ptr<dds::Writer<GateStatus, GateStatusPubSubType>> status;
  // Readable without any lock, e.g. by the status thread while a plugin hangs.
  std::atomic<std::uint64_t> executed{0}, held{0}, safe_commands{0}, stale_periods{0};
  std::atomic<std::uint64_t> core_rejected{0};                  // the core's count; + busy_rejected = all rejected
  std::atomic<std::uint64_t> faults_seen{0}, busy_rejected{0};  // fault frames + predictor faults, for health
  std::atomic<std::uint8_t> last_reason{0};
  std::atomic<bool> safe{false}, escalated{false};
  std::atomic<std::uint64_t> escalations{0};
  // Writes DDS refused (resource limits, a deleted writer): counted, reported, never silent.
  std::atomic<std::uint64_t> failed_command_writes{0}, failed_status_writes{0};
  std::size_t lane = 0;                        // in the worker pool
  std::atomic<std::int64_t> busy_since_ns{0};  // 0 = idle
  std::atomic<std::uint64_t> busy_sequence{0};
  std::atomic<bool> abandoned{false};  // shutdown left the worker inside a plugin
  // Status thread only.
  bool hung = false;
  std::uint64_t hangs = 0, timeout_commands = 0, faults_at_last_tick = 0;
  std::string hang_error, writer_warning;
  std::vector<double> hang_events, unhang_events;
  std::vector<std::string> extra_writer_guids;  // every GUID ever seen beyond the first writer
  std::size_t input_writers = 0, max_input_writers = 0;
  Clock::time_point last_watchdog_hold;
  std::string input_topic;
  std::vector<std::array<std::uint8_t, 16>> xcdr2_matched, xcdr2_reported;  // status thread only
  std::vector<std::string> topics;              // every topic of the stream, for diagnostics
  std::atomic<std::uint64_t> vision_frames{0};  // Detection2DArray messages: their sequence numbers
  // Last: destroyed first, so no callback runs into a half-destroyed stream.
  std::unique_ptr<dds::Reader<Detection, DetectionPubSubType>> detections;
  std::unique_ptr<dds::Reader<Detection2DArray, Detection2DArrayPubSubType>> vision_detections;
  // The input's reader for XCDR2-only writers (null: this node has none),
  // opened by the status thread once such a writer is discovered.
  std::unique_ptr<dds::LazyXcdr2Reader> xcdr2_input;
  std::vector<std::string> input_writer_guids() const {
    return detections ? detections->matched_writer_guids() : vision_detections->matched_writer_guids();
  }
  std::size_t input_writer_count() const {
    return detections ? detections->matched_writer_count() : vision_detections->matched_writer_count();
  }
};

namespace {
std::string shortest_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

Gate::InputFrame frame_of(const Detection& d) noexcept {
  Gate::InputFrame f;
  f.sample = sample_of_detection(d);
  return f;
}
}  // namespace

Gate::Gate(const GateStage& s, core::PluginLoader& loader, dds::Participant& p, bool camera_in_process,
           dds::Xcdr2Participant* xcdr2)
    : stage_(s), participant_(p) {
  core::GateConfig config = s.config.empty() ? presets::paper_gate() : presets::read_gate_config_over_paper(s.config);
  if (s.debounce_frames) config.debounce_frames = *s.debounce_frames;
  // Offered (writer) deadlines must not exceed requested (reader) ones: the
  // gate writes commands at least every status period even when the stream
  // is stale, so it can offer 0.5 s; every confgate reader requests >= 0.5 s.
  const dds::QosTiming sensor{std::max(0.5, s.stale_timeout_s), 1.0};
  dds::QosTiming reliable{kOfferedCommandDeadline, 1.0, kCommandHistory};
  dds::QosTiming command_qos = reliable;
  command_qos.exclusive_ownership = s.exclusive_ownership;
  command_qos.ownership_strength = s.ownership_strength;
  if (s.status_period_s > kOfferedCommandDeadline)
    throw std::invalid_argument("node.gate.status_period_s must be <= 0.5 s (the command deadline the gate offers)");
  core::GateCoreOptions options;
  options.limits.prediction_limit_deg = s.prediction_limit_deg;
  options.limits.max_clock_skew_s = s.max_clock_skew_s;
  options.limits.max_age_s = s.max_sample_age_s;
  options.limits.max_sequence_jump = s.max_sequence_jump;
  options.stale_timeout_s = s.stale_timeout_s;
  options.naming = core::FieldNaming::kDetectionMessage;
  // auto: inline only when nothing else can stall: one namespace, and no
  // camera in this process (its writes would run the plugins on its thread).
  const bool threaded =
      s.isolation == "thread" || (s.isolation == "auto" && (s.namespaces.size() > 1 || camera_in_process));
  streams_.reserve(s.namespaces.size());  // the workers index it while readers are still being made
  // Input readers in groups on ports of their own (Participant::reserve_receive_port):
  // only for more namespaces than one group, so a small gate is as before.
  std::vector<dds::Participant::ReceivePort> ports;
  const std::size_t per_port = s.namespaces_per_receive_port;
  const auto input_timing = [&](std::size_t lane) {
    dds::QosTiming t = sensor;
    if (per_port == 0 || s.namespaces.size() <= per_port) return t;
    if (lane / per_port >= ports.size()) ports.push_back(p.reserve_receive_port());
    t.unicast_port = ports[lane / per_port].port;
    t.unicast_addresses = ports[lane / per_port].addresses;
    return t;
  };
  if (threaded)
    pool_ = std::make_unique<WorkerPool<InputFrame>>(
        s.namespaces.size(), kQueuePerNamespace, std::min(pool_size(s.workers), s.namespaces.size()),
        [this](std::size_t lane, const InputFrame& f) { gate_one(*streams_[lane], f); });
  for (const auto& ns : s.namespaces) {
    auto st = std::make_unique<Stream>();
    st->ns = ns;
    st->lane = streams_.size();
    st->core.emplace(core::build_engine(loader, config), s.predictor ? make_predictor(loader, *s.predictor) : nullptr,
                     options);
    st->escalator = core::Escalator(s.escalation);
    st->commands = std::make_unique<dds::Writer<HeadingCommand, HeadingCommandPubSubType>>(
        p, dds::ros_topic(ns, "heading_command"), dds::QosKind::kReliable, command_qos);
    st->status = std::make_unique<dds::Writer<GateStatus, GateStatusPubSubType>>(p, dds::ros_topic(ns, "gate_status"),
                                                                                 dds::QosKind::kReliable, reliable);
    Stream* raw = st.get();
    const core::DecisionEngine& engine = raw->core->engine();
    for (std::size_t i = 0; i < engine.proxy_count(); ++i) raw->command.proxy_names().push_back(engine.proxy(i).id);
    raw->command.proxy_values().assign(engine.proxy_count(), kNaN);
    raw->command.stream_id(ns);
    raw->command.policy(engine.policy_class());
    raw->command.header().frame_id(ns + "/base_link");
    raw->hang_events.reserve(64);
    raw->unhang_events.reserve(64);
    const auto deliver = [this, raw, threaded](const InputFrame& f) {
      if (threaded)
        enqueue(*raw, f);
      else
        gate_one(*raw, f);
    };
    raw->topics = {dds::ros_topic(ns, "heading_command"), dds::ros_topic(ns, "gate_status")};
    if (s.input == GateStage::Input::kVisionMsgs) {
      raw->input_topic = dds::ros_topic(ns, "detections_2d");
      raw->topics.push_back(raw->input_topic);
      const VisionInput vision = s.vision;
      const auto on_frame = [raw, deliver, vision](const Detection2DArray& a) {
        InputFrame f;
        const std::uint64_t sequence = ++raw->vision_frames;
        if (!select_detection(a, vision, sequence, f.sample)) {
          f.no_detection = true;
          f.sample.sequence = sequence;
          f.sample.stamp = seconds(a.header().stamp());
          f.sample.stamp_ns = stamp_ns(a.header().stamp());
        }
        deliver(f);
      };
      st->vision_detections = std::make_unique<dds::Reader<Detection2DArray, Detection2DArrayPubSubType>>(
          p, raw->input_topic, dds::QosKind::kSensor, input_timing(raw->lane), on_frame);
      // A recording then replays with no flags (confgate replay reads these).
      if (dds::SampleTap* tap = p.tap()) {
        tap->describe(raw->input_topic, "confgate.image_width", shortest_text(vision.image_width));
        tap->describe(raw->input_topic, "confgate.image_height", shortest_text(vision.image_height));
        if (!vision.class_id.empty()) tap->describe(raw->input_topic, "confgate.class_id", vision.class_id);
        if (vision.min_score > 0)
          tap->describe(raw->input_topic, "confgate.min_score", shortest_text(vision.min_score));
      }
      if (xcdr2)
        st->xcdr2_input = std::make_unique<dds::LazyXcdr2ReaderOf<Detection2DArray, Detection2DArrayPubSubType>>(
            p, *xcdr2, raw->input_topic, false, 5, on_frame);
    } else {
      raw->input_topic = dds::ros_topic(ns, "detections");
      raw->topics.push_back(raw->input_topic);
      const auto on_detection = [deliver](const Detection& d) { deliver(frame_of(d)); };
      st->detections = std::make_unique<dds::Reader<Detection, DetectionPubSubType>>(
          p, raw->input_topic, dds::QosKind::kSensor, input_timing(raw->lane), on_detection);
      if (xcdr2)
        st->xcdr2_input = std::make_unique<dds::LazyXcdr2ReaderOf<Detection, DetectionPubSubType>>(
            p, *xcdr2, raw->input_topic, false, 5, on_detection);
    }
    streams_.push_back(std::move(st));
  }
}

std::chrono::nanoseconds Gate::plugin_budget() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double, std::milli>(stage_.plugin_budget_ms));
}

// A frame in progress gets its budget to finish; past that it counts as hung.
bool Gate::finishes_within_budget(Stream& s) const {
  const auto deadline = Clock::now() + plugin_budget();
  while (s.busy_since_ns.load() != 0 && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return s.busy_since_ns.load() == 0;
}

bool Gate::stuck_on_dds_thread() {
  if (pool_) return false;  // thread isolation: the destructor copes
  for (auto& s : streams_)
    if (!finishes_within_budget(*s)) return true;
  return false;
}

Gate::~Gate() {
  for (auto& s : streams_) {
    s->xcdr2_input.reset();
    s->detections.reset();
    s->vision_detections.reset();
  }
  if (!pool_) return;
  // The pool runs what is queued; a worker stuck in a plugin is left to the
  // end of the process, with its stream and the pool (leaked on purpose).
  if (pool_->stop(plugin_budget())) return;
  for (auto& s : streams_)
    if (s->busy_since_ns.load() != 0) {
      s->abandoned = true;
      (void)s.release();
    }
  (void)pool_.release();
}

// DDS thread: copy into the stream's queue and return; never runs a plugin.
void Gate::enqueue(Stream& s, const InputFrame& d) noexcept {
  if (!pool_->push(s.lane, d)) ++s.busy_rejected;  // the stream is far behind (a slow or hung plugin)
}

void Gate::gate_one(Stream& s, const InputFrame& f) noexcept {
  std::lock_guard core_lock(s.core_mutex);
  const core::Sample& sample = f.sample;
  s.busy_sequence = sample.sequence;
  s.busy_since_ns = now_ns();
  core::GateCore& core = *s.core;
  const core::GateClock now = clock_now();
  core::GateOutput out = f.no_detection ? core.on_no_detection(sample.sequence, sample.stamp, now, sample.stamp_ns)
                                        : core.on_sample(sample, now);  // the plugins run here
  s.core_rejected = core.counters().rejected;
  if (out.decision.fault != core::PluginFault::kNone) ++s.faults_seen;
  if (out.judged && out.decision.has_command)
    s.metrics.add(out.prediction, sample.ground_truth, out.decision.command,
                  out.decision.action == core::Action::kExecute);
  std::lock_guard publish_lock(s.publish_mutex);
  publish(s, out, now.steady, core.engine().verdicts());  // the engine is still ours: the verdicts are this frame's
  s.busy_since_ns = 0;  // under the publish lock: the watchdog sees this frame either busy or published
}

void Gate::publish(Stream& s, core::GateOutput& out, double steady,
                   std::span<const sdk::ProxyVerdict> verdicts) noexcept {
  if (s.abandoned) return;  // shutdown went on without this worker: its writers are gone
  s.escalator.apply(out, steady);
  const core::Decision& d = out.decision;
  HeadingCommand& c = s.command;
  set_stamp_ns(c.header().stamp(), out.stamp_ns);  // the detection's, bit for bit (this host's clock when none)
  c.sequence_number(out.sequence);
  c.heading(d.has_command ? d.command : kNaN);
  c.prediction(out.prediction);
  c.action(wire::action(d.action));
  c.reason(wire::reason(d.reason));
  c.hold_count(d.hold_count);
  auto& values = c.proxy_values();
  const bool judged = out.judged && verdicts.size() == values.size();
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = judged ? verdicts[i].value : kNaN;
  std::string& failed = c.failed_proxy();
  failed.clear();  // keeps its capacity: no allocation once the ids have been written once
  for (std::size_t i = 0; i < c.proxy_names().size(); ++i)
    if (d.failed_mask & (1u << i)) {
      if (!failed.empty()) failed += '|';
      failed += c.proxy_names()[i];
    }
  ++s.published_by_reason[static_cast<std::size_t>(d.reason)];
  (d.action == core::Action::kExecute ? s.executed : d.action == core::Action::kHold ? s.held : s.safe_commands) += 1;
  s.last_reason = c.reason();
  s.safe = s.escalator.safe();
  s.escalated = s.escalator.escalated();
  s.escalations = s.escalator.escalations();
  if (!s.commands->write(c)) ++s.failed_command_writes;
}

// Status thread, while the worker is stuck in a plugin: repeat the last
// command (freeze) so the UGV is neither left without commands nor steered.
void Gate::watchdog_hold(Stream& s) noexcept {
  std::lock_guard publish_lock(s.publish_mutex);
  const std::int64_t busy = s.busy_since_ns;
  if (busy == 0) return;  // the frame was published meanwhile: nothing to cover for
  const double now = steady_now();
  const double since_s = now - static_cast<double>(now_ns() - busy) * 1e-9;
  std::optional<core::GateOutput> out = s.escalator.timeout_hold(since_s);
  if (!out) return;  // nothing published yet: no command to repeat
  ++s.timeout_commands;
  publish(s, *out, now);
}

void Gate::watch() {
  // A worker stuck in one stream's plugin gets a spare, so the others go on.
  if (pool_) pool_->replace_stuck(plugin_budget());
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
                       core::format_double(stage_.plugin_budget_ms) + " ms on detection " +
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

// A second writer on the input: a second camera, a replayed bag, or an intruder.
void Gate::check_input_writers(Stream& s) {
  // Runs every tick for every stream: the GUID strings only when there is a second writer to name.
  const std::size_t matched = s.input_writer_count();
  const std::vector<std::string> guids = matched > 1 ? s.input_writer_guids() : std::vector<std::string>();
  const std::size_t writers = matched > 1 ? guids.size() : matched;
  s.input_writers = writers;
  s.max_input_writers = std::max(s.max_input_writers, writers);
  for (std::size_t i = 1; i < guids.size(); ++i) {
    if (std::find(s.extra_writer_guids.begin(), s.extra_writer_guids.end(), guids[i]) != s.extra_writer_guids.end())
      continue;
    s.extra_writer_guids.push_back(guids[i]);
    std::fprintf(
        stderr,
        "confgate node: WARN: %zu writers on %s (first %s, now also %s): detections from all are gated as one stream\n",
        guids.size(), s.input_topic.c_str(), guids[0].c_str(), guids[i].c_str());
  }
  s.writer_warning = guids.size() > 1
                         ? std::to_string(guids.size()) + " writers on " + s.input_topic + ", e.g. " + guids.back()
                         : std::string();
}

// The first XCDR2-only writer on the input opens its Cyclone reader
// (dds::LazyXcdr2Reader). One that reader has not matched within 3 s has a
// type neither of its types (final, appendable) matches (a mutable one, a
// different layout): nothing of it arrives. Say so.
void Gate::check_xcdr2_writers(Stream& s) {
  if (!s.xcdr2_input || !s.xcdr2_input->open_when_needed()) return;
  // Once matched, a writer counts as reachable (it may be gone from Cyclone's view before Fast DDS's).
  for (const auto& g : s.xcdr2_input->matched_writers())
    if (std::find(s.xcdr2_matched.begin(), s.xcdr2_matched.end(), g) == s.xcdr2_matched.end())
      s.xcdr2_matched.push_back(g);
  for (const auto& w : participant_.xcdr2_only_writers(s.input_topic)) {
    if (steady_now() - std::max(w.discovered_at, s.xcdr2_input->opened_at()) < 3.0) continue;
    if (std::find(s.xcdr2_matched.begin(), s.xcdr2_matched.end(), w.guid) != s.xcdr2_matched.end()) continue;
    if (std::find(s.xcdr2_reported.begin(), s.xcdr2_reported.end(), w.guid) != s.xcdr2_reported.end()) continue;
    s.xcdr2_reported.push_back(w.guid);  // one report per writer
    participant_.diagnostics().report(
        s.input_topic, "unreachable writer on " + s.input_topic + ": " + w.text +
                           " writes XCDR2 only with a type neither of confgate's XCDR2 readers (final, appendable) "
                           "matches (mutable, or another layout; Fast DDS 2.9 cannot announce XCDR2): configure its "
                           "writer for XCDR1, as ROS 2's rmw implementations do");
  }
}

void Gate::tick() {
  watch();
  for (auto& sp : streams_) {
    Stream& s = *sp;
    check_input_writers(s);
    check_xcdr2_writers(s);
    // Readers that take XCDR2 only (another vendor's appendable types) get a copy in XCDR2.
    s.commands->serve_xcdr2_readers();
    s.status->serve_xcdr2_readers();
    GateStatus st;
    set_stamp_ns(st.header().stamp(), wall_now_ns());
    st.header().frame_id(s.ns + "/gate");
    st.stream_id(s.ns);
    std::string error;
    bool stale = false;
    if (s.hung) {
      error = s.hang_error;
    } else {
      std::unique_lock core_lock(s.core_mutex, std::try_to_lock);
      if (core_lock.owns_lock()) {
        core::GateCore& core = *s.core;
        const core::GateClock now = clock_now();
        std::optional<core::GateOutput> out = core.on_idle(now);
        if (out) {
          ++s.stale_periods;
          std::lock_guard publish_lock(s.publish_mutex);
          publish(s, *out, now.steady);
        }
        stale = core.marked_stale() || !core.counters().accepted;
        error = core.last_error();
      }
    }
    const std::uint64_t faults = s.faults_seen;
    // Escalation with action "warn" publishes no SAFE: the status says it instead.
    const bool warn = s.input_writers > 1 || (!stage_.escalation.publish_safe && s.escalated);
    std::uint8_t health = status_health::OK;
    if (s.hung || faults != s.faults_at_last_tick)
      health = status_health::ERROR;
    else if (stale)
      health = status_health::STALE;
    else if (warn)
      health = status_health::WARN;
    s.faults_at_last_tick = faults;
    if (!s.hung && !s.writer_warning.empty()) error = s.writer_warning;
    // A peer that cannot match is the likeliest reason for a silent stream: say so.
    if (error.empty()) error = participant_.diagnostics().last(s.topics);
    st.health(health);
    st.last_error(error);
    st.executed(s.executed);
    st.held(s.held + s.safe_commands);
    st.rejected(s.core_rejected + s.busy_rejected);
    st.stale(s.stale_periods);
    st.last_reason(s.last_reason);
    st.safe(s.safe);
    st.escalations(s.escalations);
    st.input_writers(static_cast<std::uint32_t>(s.input_writers));
    if (!s.status->write(st)) ++s.failed_status_writes;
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

nlohmann::ordered_json Gate::shard_report() const {
  nlohmann::ordered_json o;
  o["index"] = stage_.shard_index;
  o["count"] = stage_.shard_count;
  o["namespaces"] = streams_.size();
  o["fleet_namespaces"] = stage_.fleet_namespaces ? stage_.fleet_namespaces : streams_.size();
  o["isolation"] = pool_ ? "thread" : "inline";
  o["workers"] = pool_ ? pool_->size() : 0;
  return o;
}

nlohmann::ordered_json Gate::report() {
  const double steady_to_wall = wall_now() - steady_now();
  const auto wall_list = [&](const std::vector<double>& steady) {
    std::vector<double> w;
    for (double t : steady) w.push_back(t + steady_to_wall);
    return list(w);
  };
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (auto& stream : streams_) {
    Stream& s = *stream;
    // A worker stuck in a plugin holds the stream: wait a little, then report
    // what is readable without the lock.
    std::unique_lock lock(s.core_mutex, std::defer_lock);
    for (int tries = 0; tries < 50 && !lock.try_lock(); ++tries)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    nlohmann::ordered_json o;
    o["namespace"] = s.ns;
    o["executed"] = s.executed.load();
    o["held"] = s.held.load();
    o["safe_commands"] = s.safe_commands.load();
    o["rejected"] = s.core_rejected + s.busy_rejected;
    o["stale_periods"] = s.stale_periods.load();
    o["failed_command_writes"] = s.failed_command_writes.load();
    o["failed_status_writes"] = s.failed_status_writes.load();
    // Exceptions caught in the input's DDS callbacks (a sample the adapter could not take).
    o["input_callback_errors"] = (s.detections ? s.detections->callback_errors() : 0) +
                                 (s.vision_detections ? s.vision_detections->callback_errors() : 0);
    o["plugin_hangs"] = s.hangs;
    o["timeout_commands"] = s.timeout_commands;
    o["hang_events"] = list(s.hang_events);
    o["unhang_events"] = list(s.unhang_events);
    o["hung_at_exit"] = !lock.owns_lock();
    o["input_writers"] = s.input_writers;
    o["max_input_writers"] = s.max_input_writers;
    o["extra_input_writer_guids"] = s.extra_writer_guids;
    o["input"] = stage_.input == GateStage::Input::kVisionMsgs ? "vision_msgs" : "confgate";
    {
      // Per input type and process (every stream of this node reading it).
      const dds::PayloadCounters& pc = stage_.input == GateStage::Input::kVisionMsgs
                                           ? dds::RosType<Detection2DArrayPubSubType>::counters()
                                           : dds::RosType<DetectionPubSubType>::counters();
      const char* problem = pc.last_problem.load();
      o["input_payloads"] = {{"xcdr1", pc.xcdr1.load()},
                             {"xcdr2", pc.xcdr2.load()},
                             {"undecodable", pc.undecodable.load()},
                             {"oversized", pc.oversized.load()},
                             {"last_problem", problem ? problem : ""}};
    }
    o["input_topic"] = s.input_topic;
    o["xcdr2_reader_open"] = s.xcdr2_input && s.xcdr2_input->is_open();
    o["xcdr2_only_samples"] = s.xcdr2_input ? s.xcdr2_input->received() : 0;
    // Commands and statuses also sent in XCDR2, to readers that take nothing else.
    o["xcdr2_writers_open"] = s.commands->serves_xcdr2_readers() || s.status->serves_xcdr2_readers();
    o["xcdr2_commands"] = s.commands->xcdr2_written();
    o["xcdr2_statuses"] = s.status->xcdr2_written();
    {
      nlohmann::ordered_json diagnostics = nlohmann::ordered_json::object();
      std::uint64_t count = 0;
      for (const auto& topic : s.topics) count += participant_.diagnostics().count(topic);
      diagnostics["count"] = count;
      diagnostics["last"] = participant_.diagnostics().last(s.topics);
      o["dds_diagnostics"] = diagnostics;
    }
    {
      std::lock_guard publish_lock(s.publish_mutex);
      nlohmann::ordered_json by_reason = nlohmann::ordered_json::object();
      for (std::size_t r = 0; r < kReasons; ++r)
        by_reason[core::reason_name(static_cast<core::Reason>(r))] = s.published_by_reason[r];
      o["commands_by_reason"] = by_reason;
      o["escalation"] = {{"after_s", num(stage_.escalation.after_s)},
                         {"action", stage_.escalation.publish_safe ? "safe" : "warn"},
                         {"resume_frames", stage_.escalation.resume_frames},
                         {"escalations", s.escalator.escalations()},
                         {"recoveries", s.escalator.recoveries()},
                         {"escalation_events", wall_list(s.escalator.escalation_times())},
                         {"recovery_events", wall_list(s.escalator.recovery_times())},
                         {"safe_at_exit", s.escalator.safe()}};
    }
    if (lock.owns_lock()) {
      const core::GateCore& core = *s.core;
      const core::GateCounters& c = core.counters();
      const auto m = s.metrics.result();
      const core::FaultCounts& f = core.engine().faults();
      o["received"] = c.received;
      nlohmann::ordered_json rejected = nlohmann::ordered_json::object();
      for (std::size_t r = 1; r < kRejections; ++r)
        rejected[core::sample_rejection_key(static_cast<core::SampleRejection>(r))] = c.rejected_by[r];
      rejected["gate_busy"] = s.busy_rejected.load();
      o["rejected_by_reason"] = rejected;
      o["skipped_sequences"] = c.skipped_sequences;
      o["plugin_faults"] = {{"proxy_threw", f.proxy_threw},    {"proxy_non_finite", f.proxy_non_finite},
                            {"policy_threw", f.policy_threw},  {"policy_non_finite", f.policy_non_finite},
                            {"predictor", c.predictor_faults}, {"frames", c.fault_frames}};
      o["stale_commands"] = c.stale_outputs;
      o["no_detection_frames"] = c.no_detection;
      o["source_restarts"] = c.source_restarts;
      o["first_sequence"] = c.first_sequence;
      o["unheard_at_start"] = c.unheard_at_start;
      o["stale_events"] = list(core.stale_events());
      o["resume_events"] = list(core.resume_events());
      o["exec_frac"] = num(m.exec_frac.value_or(kNaN));
      o["mae_issued"] = num(m.mae_issued.value_or(kNaN));
      o["mae_pred"] = num(m.mae_pred.value_or(kNaN));
      o["last_error"] = core.last_error().empty() ? participant_.diagnostics().last(s.topics) : core.last_error();
    }
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace confgate::node
