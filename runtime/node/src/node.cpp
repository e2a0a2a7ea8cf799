#include "confgate/node/node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "builtin_interfaces/msg/Time.h"
#include "confgate/dds/endpoints.hpp"
#include "confgate/dds/participant.hpp"
#include "confgate/runtime/csv.hpp"
#include "confgate/runtime/decision_engine.hpp"
#include "confgate/runtime/features.hpp"
#include "confgate/runtime/gate_builder.hpp"
#include "confgate/runtime/gate_config.hpp"
#include "confgate/runtime/loader.hpp"
#include "confgate/runtime/metrics.hpp"
#include "confgate/runtime/paths.hpp"
#include "confgate/runtime/predictor_runner.hpp"
#include "confgate/sdk/angles.hpp"
#include "confgate/sdk/detection_source.hpp"
#include "confgate_msgs/msg/DetectionPubSubTypes.h"
#include "confgate_msgs/msg/GateStatusPubSubTypes.h"
#include "confgate_msgs/msg/HeadingCommandPubSubTypes.h"

namespace confgate::node {
namespace {

using confgate_msgs::msg::Detection;
using confgate_msgs::msg::DetectionPubSubType;
using confgate_msgs::msg::GateStatus;
using confgate_msgs::msg::GateStatusPubSubType;
using confgate_msgs::msg::HeadingCommand;
using confgate_msgs::msg::HeadingCommandPubSubType;
using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kOfferedCommandDeadline = 0.5;  // [s]
// Commands are kept 100 deep on both ends (3 s at 30 Hz): on a lossy link a
// sample waits in history until repaired instead of being overwritten.
constexpr int kCommandHistory = 100;

double wall_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
void set_stamp(builtin_interfaces::msg::Time& t, double s) {
  const double whole = std::floor(s);
  t.sec(static_cast<std::int32_t>(whole));
  t.nanosec(static_cast<std::uint32_t>((s - whole) * 1e9));
}
double seconds(const builtin_interfaces::msg::Time& t) { return t.sec() + t.nanosec() * 1e-9; }
std::string num(double v) { return std::isfinite(v) ? runtime::format_double(v) : std::string("null"); }
std::string list(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + num(v[i]);
  return out + "]";
}

runtime::PluginPtr<sdk::HeadingPredictor> make_predictor(runtime::PluginLoader& loader, const PredictorSpec& p) {
  const std::string model =
      p.model == "default" ? (runtime::data_directory() / "models" / "default_ann.yml").string() : p.model;
  return runtime::load_predictor(loader, p.name, model, p.params);
}

// ---------------------------------------------------------------- camera
class Camera {
 public:
  Camera(const CameraStage& s, runtime::PluginLoader& loader, dds::Participant& p)
      : stage_(s), writer_(p, dds::ros_topic(s.ns, "detections"), dds::QosKind::kSensor, timing(s)) {
    try {
      source_ = loader.create<sdk::DetectionSource>(s.source, s.source_params);
    } catch (const runtime::PluginError& e) {
      throw std::runtime_error("camera source " + s.source + ": " + e.what());
    }
    if (s.predictor) predictor_ = make_predictor(loader, *s.predictor);
  }
  // Offers 0.5 s (readers request >= 0.5 s); slower cameras offer 5 frame periods.
  static dds::QosTiming timing(const CameraStage& s) { return {std::max(0.5, 5.0 / s.rate_hz), 1.0}; }

  // Blocks until a reader has matched, the wait budget is spent, or stop.
  void wait_for_subscribers(const std::atomic<bool>& stop) {
    const auto begin = Clock::now();
    eprosima::fastdds::dds::PublicationMatchedStatus matched;
    while (!stop && since(begin) < stage_.wait_for_subscribers_s) {
      writer_.get().get_publication_matched_status(matched);
      if (matched.current_count > 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    waited_s_ = since(begin);
  }

  // The duration counts from the first frame, after the subscriber wait.
  void run(const std::atomic<bool>& stop, double duration_s) {
    if (stage_.wait_for_subscribers_s > 0) wait_for_subscribers(stop);
    const auto period = std::chrono::duration<double>(1.0 / stage_.rate_hz);
    auto next = Clock::now();
    const auto start = Clock::now();
    Detection msg;
    msg.stream_id(stage_.ns);
    while (!stop && (duration_s <= 0 || since(start) < duration_s)) {
      sdk::Detection d;
      const auto status = source_->next(d);
      if (status == sdk::SourceStatus::kEnd) break;
      if (status == sdk::SourceStatus::kError) {
        error_ = source_->error_message();
        break;
      }
      if (runtime::has_box(d)) {
        const sdk::BoxFeatures f = runtime::features_of(d);
        set_stamp(msg.header().stamp(), wall_now());
        msg.header().frame_id(stage_.ns + "/camera");
        msg.sequence_number(++sequence_);
        msg.cx(f.cx);
        msg.cy(f.cy);
        msg.area(f.area);
        msg.aspect_ratio(f.aspect_ratio);
        msg.score(d.score);
        msg.image_width(static_cast<std::uint32_t>(d.image_width));
        msg.image_height(static_cast<std::uint32_t>(d.image_height));
        msg.prediction(predictor_ ? predictor_->predict(f) : kNaN);
        msg.ground_truth(d.theta_gt);
        if (writer_.write(msg)) ++published_;
      } else {
        ++no_box_;
      }
      next += std::chrono::duration_cast<Clock::duration>(period);
      std::this_thread::sleep_until(next);
    }
  }
  std::string report() const {
    std::ostringstream o;
    o << "{\"namespace\": \"" << stage_.ns << "\", \"published\": " << published_ << ", \"no_box\": " << no_box_
      << ", \"waited_for_subscribers_s\": " << runtime::format_double(waited_s_) << ", \"error\": \"" << error_
      << "\"}";
    return o.str();
  }

 private:
  CameraStage stage_;
  dds::Writer<Detection, DetectionPubSubType> writer_;
  runtime::PluginPtr<sdk::DetectionSource> source_;
  runtime::PluginPtr<sdk::HeadingPredictor> predictor_;
  std::uint64_t sequence_ = 0, published_ = 0, no_box_ = 0;
  double waited_s_ = 0.0;
  std::string error_;
};

// ---------------------------------------------------------------- gate
struct Stream {
  std::string ns;
  std::mutex mutex;
  std::optional<runtime::DecisionEngine> engine;
  runtime::PluginPtr<sdk::HeadingPredictor> predictor;
  std::unique_ptr<dds::Writer<HeadingCommand, HeadingCommandPubSubType>> commands;
  std::unique_ptr<dds::Writer<GateStatus, GateStatusPubSubType>> status;
  std::unique_ptr<dds::Reader<Detection, DetectionPubSubType>> detections;
  Clock::time_point last_detection = Clock::now();
  bool seen = false, stale = true;
  double last_prediction = kNaN, last_stamp = 0.0;
  std::uint64_t last_sequence = 0, received = 0, executed = 0, held = 0, rejected = 0, stale_periods = 0;
  std::uint64_t stale_commands = 0, restarts = 0, first_sequence = 0;
  std::vector<double> stale_events, resume_events;  // wall-clock times of the transitions
  std::string last_error;
  runtime::MetricsAccumulator metrics;  // against the simulator's ground truth, when sent
  HeadingCommand command;
};

class Gate {
 public:
  Gate(const GateStage& s, runtime::PluginLoader& loader, dds::Participant& p) : stage_(s) {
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
      st->detections = std::make_unique<dds::Reader<Detection, DetectionPubSubType>>(
          p, dds::ros_topic(ns, "detections"), dds::QosKind::kSensor, sensor,
          [this, raw](const Detection& d) { on_detection(*raw, d); });
      streams_.push_back(std::move(st));
    }
  }

  // DDS thread. Never throws (Reader catches anyway), never issues NaN.
  void on_detection(Stream& s, const Detection& d) {
    std::lock_guard lock(s.mutex);
    ++s.received;
    const auto reject = [&](const std::string& why) {
      ++s.rejected;
      s.last_error = why;
    };
    if (!(std::isfinite(d.cx()) && std::isfinite(d.cy()) && std::isfinite(d.aspect_ratio()) && d.aspect_ratio() > 0))
      return reject("non-finite features or non-positive aspect ratio");
    if (!(d.area() > 0.0 && d.area() <= 1.0)) return reject("area outside (0, 1]");
    // A stale stream accepts any sequence number: its source may have
    // restarted (counting from 1 again), and that must resume without a restart here.
    const bool stale = !s.seen || since(s.last_detection) > stage_.stale_timeout_s;
    if (s.seen && !stale && d.sequence_number() <= s.last_sequence)
      return reject("sequence number repeated or going back");
    if (s.seen && stale && d.sequence_number() <= s.last_sequence) ++s.restarts;
    double prediction = d.prediction();
    if (!std::isfinite(prediction)) {
      if (!s.predictor) return reject("detection carries no prediction and the gate has no predictor");
      prediction = s.predictor->predict({d.cx(), d.cy(), d.area(), d.aspect_ratio()});
      if (!std::isfinite(prediction)) return reject("predictor returned no finite heading");
    }
    sdk::Observation o;
    o.frame = static_cast<std::int64_t>(d.sequence_number());
    o.cx = d.cx();
    o.cy = d.cy();
    o.area = d.area();
    o.aspect_ratio = d.aspect_ratio();
    o.theta_hat = prediction;
    o.stamp = seconds(d.header().stamp());
    o.score = d.score();
    const runtime::Decision decision = s.engine->step(o);
    if (s.seen && s.stale) s.resume_events.push_back(wall_now());
    if (!s.seen) s.first_sequence = d.sequence_number();
    s.seen = true;
    s.stale = false;
    s.last_detection = Clock::now();
    s.last_sequence = d.sequence_number();
    s.last_prediction = prediction;
    s.last_stamp = o.stamp;
    publish(s, decision, d.header().stamp(), d.sequence_number(), prediction);
    s.metrics.add(prediction, d.ground_truth(), decision.command, decision.action == runtime::Action::kExecute);
  }

  void publish(Stream& s, const runtime::Decision& decision, const builtin_interfaces::msg::Time& stamp,
               std::uint64_t sequence, double prediction) {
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
    if (decision.failed_mask & (1u << 31)) failed = "stale";
    c.failed_proxy(failed);
    (decision.action == runtime::Action::kExecute ? s.executed : s.held) += 1;
    s.commands->write(c);
  }

  // Status thread: staleness, HOLD on a stale stream, GateStatus.
  void tick() {
    for (auto& sp : streams_) {
      Stream& s = *sp;
      std::lock_guard lock(s.mutex);
      const bool stale_now = !s.seen || since(s.last_detection) > stage_.stale_timeout_s;
      if (stale_now) {
        if (s.seen && !s.stale) s.stale_events.push_back(wall_now());
        s.stale = true;
        ++s.stale_periods;
        if (std::isfinite(s.last_prediction)) {
          const runtime::Decision d = s.engine->hold(s.last_prediction);
          builtin_interfaces::msg::Time now;
          set_stamp(now, wall_now());
          publish(s, d, now, s.last_sequence, s.last_prediction);
          ++s.stale_commands;
        }
      }
      GateStatus st;
      set_stamp(st.header().stamp(), wall_now());
      st.header().frame_id(s.ns + "/gate");
      st.stream_id(s.ns);
      st.health(s.stale ? 1 : 0);
      st.executed(s.executed);
      st.held(s.held);
      st.rejected(s.rejected);
      st.stale(s.stale_periods);
      st.last_error(s.last_error);
      s.status->write(st);
    }
  }
  double status_period() const { return stage_.status_period_s; }

  // At shutdown: give readers up to timeout_s to acknowledge the last
  // commands, so a lossy link still gets them repaired before the writer goes.
  void drain(double timeout_s) {
    for (auto& s : streams_) {
      const auto sec = static_cast<std::int32_t>(timeout_s);
      const eprosima::fastrtps::Duration_t t{sec, static_cast<std::uint32_t>((timeout_s - sec) * 1e9)};
      s->commands->get().wait_for_acknowledgments(t);
      s->status->get().wait_for_acknowledgments(t);
    }
  }

  std::string report() {
    std::ostringstream o;
    o << "[";
    for (std::size_t i = 0; i < streams_.size(); ++i) {
      Stream& s = *streams_[i];
      std::lock_guard lock(s.mutex);
      const auto m = s.metrics.result();
      o << (i ? ", " : "") << "{\"namespace\": \"" << s.ns << "\", \"received\": " << s.received
        << ", \"executed\": " << s.executed << ", \"held\": " << s.held << ", \"rejected\": " << s.rejected
        << ", \"stale_periods\": " << s.stale_periods << ", \"stale_commands\": " << s.stale_commands
        << ", \"source_restarts\": " << s.restarts << ", \"first_sequence\": " << s.first_sequence << ", \"stale_events\": " << list(s.stale_events)
        << ", \"resume_events\": " << list(s.resume_events)
        << ", \"exec_frac\": " << num(m.exec_frac.value_or(kNaN)) << ", \"mae_issued\": "
        << num(m.mae_issued.value_or(kNaN)) << ", \"mae_pred\": " << num(m.mae_pred.value_or(kNaN))
        << ", \"last_error\": \"" << s.last_error << "\"}";
    }
    return o.str() + "]";
  }

 private:
  GateStage stage_;
  std::vector<std::unique_ptr<Stream>> streams_;
};

// ---------------------------------------------------------------- consumer
class Consumer {
 public:
  Consumer(const ConsumerStage& s, dds::Participant& p)
      : stage_(s),
        reader_(p, dds::ros_topic(s.ns, "heading_command"), dds::QosKind::kReliable,
                {std::max(0.5, s.deadline_s * 2), 1.0, kCommandHistory},
                [this](const HeadingCommand& c) { on_command(c); }) {
    latencies_.reserve(1 << 20);
  }

  void on_command(const HeadingCommand& c) {
    std::lock_guard lock(mutex_);
    ++received_;
    if (c.failed_proxy() != "stale") {  // stale HOLDs repeat the last sequence number on purpose
      ++fresh_;
      if (have_sequence_ && c.sequence_number() > last_sequence_ + 1) lost_ += c.sequence_number() - last_sequence_ - 1;
      if (!have_sequence_) first_sequence_ = c.sequence_number();
      if (!have_sequence_ || c.sequence_number() > last_sequence_) last_sequence_ = c.sequence_number();
      have_sequence_ = true;
      if (latencies_.size() < latencies_.capacity()) latencies_.push_back((wall_now() - seconds(c.header().stamp())) * 1e3);
    }
    heading_ = std::isfinite(c.heading()) ? c.heading() : heading_;  // never apply a non-finite command
    last_command_ = Clock::now();
    if (safe_) {
      safe_ = false;
      ++recoveries_;
      recovery_events_.push_back(wall_now());
    }
  }

  void tick() {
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

  std::string report() {
    std::lock_guard lock(mutex_);
    std::vector<double> l = latencies_;
    std::sort(l.begin(), l.end());
    const auto pct = [&](double q) { return l.empty() ? kNaN : l[std::min(l.size() - 1, static_cast<std::size_t>(q * static_cast<double>(l.size())))]; };
    std::ostringstream o;
    o << "{\"namespace\": \"" << stage_.ns << "\", \"received\": " << received_ << ", \"fresh\": " << fresh_
      << ", \"lost\": " << lost_ << ", \"first_sequence\": " << first_sequence_
      << ", \"latency_ms\": {\"p50\": " << num(pct(0.5)) << ", \"p99\": " << num(pct(0.99)) << ", \"max\": "
      << num(l.empty() ? kNaN : l.back()) << "}, \"safe_entries\": " << safe_entries_ << ", \"recoveries\": "
      << recoveries_ << ", \"deadline_misses\": " << reader_.deadline_misses()
      << ", \"command_writers\": " << reader_.distinct_writers() << ", \"lost_on_topic\": " << reader_.sequence_gaps() << ", \"last_heading\": " << num(heading_)
      << ", \"yaw\": " << num(yaw_) << ", \"mean_yaw_tracking_error\": "
      << num(tracking_samples_ ? tracking_error_sum_ / static_cast<double>(tracking_samples_) : kNaN)
      << ", \"safe_events\": " << list(safe_events_) << ", \"recovery_events\": " << list(recovery_events_) << "}";
    return o.str();
  }

 private:
  ConsumerStage stage_;
  std::mutex mutex_;
  dds::Reader<HeadingCommand, HeadingCommandPubSubType> reader_;
  std::vector<double> latencies_;
  std::uint64_t received_ = 0, fresh_ = 0, lost_ = 0, first_sequence_ = 0, last_sequence_ = 0, safe_entries_ = 0, recoveries_ = 0;
  bool have_sequence_ = false, safe_ = false;
  double heading_ = kNaN, yaw_ = kNaN;
  double tracking_error_sum_ = 0.0;
  std::vector<double> safe_events_, recovery_events_;
  std::uint64_t tracking_samples_ = 0;
  Clock::time_point last_command_ = Clock::now(), last_tick_ = Clock::now();
};

}  // namespace

std::string run_node(const NodeConfig& config, const std::atomic<bool>& stop) {
  runtime::PluginLoader loader(runtime::PluginLoader::default_search_path());
  dds::Participant participant(config.name, config.dds);
  std::unique_ptr<Gate> gate;
  std::unique_ptr<Consumer> consumer;
  std::unique_ptr<Camera> camera;
  if (config.gate) gate = std::make_unique<Gate>(*config.gate, loader, participant);
  if (config.consumer) consumer = std::make_unique<Consumer>(*config.consumer, participant);
  if (config.camera) camera = std::make_unique<Camera>(*config.camera, loader, participant);

  const auto start = Clock::now();
  std::thread camera_thread;
  std::atomic<bool> camera_running{camera != nullptr};
  if (camera)
    camera_thread = std::thread([&] {
      camera->run(stop, config.duration_s);
      camera_running = false;
    });
  const double tick = gate ? std::min(gate->status_period(), 0.05) : 0.05;
  auto next_status = Clock::now();
  // A camera that waited for subscribers streams for its full duration after that.
  while (!stop && (config.duration_s <= 0 || since(start) < config.duration_s || camera_running)) {
    std::this_thread::sleep_for(std::chrono::duration<double>(tick));
    if (consumer) consumer->tick();
    if (gate && Clock::now() >= next_status) {
      gate->tick();
      next_status += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(gate->status_period()));
    }
  }
  if (camera_thread.joinable()) camera_thread.join();
  if (gate) gate->drain(1.0);

  std::ostringstream o;
  o << "{\"node\": \"" << config.name << "\", \"seconds\": " << runtime::format_double(since(start));
  if (camera) o << ", \"camera\": " << camera->report();
  if (gate) o << ", \"gate\": " << gate->report();
  if (consumer) o << ", \"consumer\": " << consumer->report();
  if (const dds::ImpairmentCounters* c = participant.impairment_counters())
    o << ", \"impairment\": {\"sent\": " << c->sent << ", \"send_dropped\": " << c->send_dropped
      << ", \"received\": " << c->received << ", \"receive_dropped\": " << c->receive_dropped
      << ", \"reordered\": " << c->reordered << "}";
  o << "}";
  const std::string report = o.str();
  if (!config.report.empty()) {
    runtime::AtomicFileWriter w(config.report);
    w.stream() << report << "\n";
    w.commit();
  }
  return report;
}

}  // namespace confgate::node
