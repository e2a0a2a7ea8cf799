#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>

#include "closed_loop_run.hpp"
#include "confgate/core/features.hpp"
#include "confgate/core/gate_builder.hpp"
#include "confgate/core/gate_core.hpp"
#include "confgate/evaluation/normal_sampler.hpp"
#include "confgate/io/predictor_runner.hpp"
#include "confgate/sdk/angles.hpp"

namespace confgate::evaluation {

using namespace confgate::core;
using namespace confgate::io;
namespace {

std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

struct TrialMetrics {
  double mae = 0, rmse = 0, p95 = 0, yaw_rate_rms = 0, reversals = 0;
  double max = 0, over_10_s = 0, over_20_s = 0;  // largest |error|; seconds more than 10 and 20 deg off
  std::optional<double> realign;                 // mean over the trial's disturbances; none if it had none
};

struct Task {
  std::size_t slot;
  int trial;
};

}  // namespace

std::size_t closed_loop_tasks(const ClosedLoopPlan& plan) {
  return plan.levels.size() * static_cast<std::size_t>(plan.settings.trials);
}

ClosedLoopResult run_closed_loop(const ClosedLoopPlan& plan, PluginLoader& loader,
                                 const std::function<void(std::size_t)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  ClosedLoopResult out;
  out.ran = true;
  const double fps = plan.sim.fps, dt = 1.0 / fps;
  const auto frames = static_cast<std::int64_t>(std::llround(plan.settings.duration_s * fps));
  out.frames_per_trial = static_cast<std::size_t>(frames);
  const std::size_t K = plan.names.size();
  std::vector<Task> tasks;
  for (std::size_t s = 0; s < plan.levels.size(); ++s)
    for (int t = 0; t < plan.settings.trials; ++t) tasks.push_back({s, t});
  std::vector<TrialMetrics> metrics(tasks.size() * K);
  out.trajectories.resize(K);

  // Workers own their predictor and one gate per composition and slot,
  // created here, outside the threads. A gate is the GateCore a node runs
  // (validation, ordering, engine, reason); the predictor runs before it,
  // as a failure model acts on its output (a flip).
  struct Worker {
    PluginPtr<sdk::HeadingPredictor> predictor;
    std::vector<GateCore> gates;  // [slot][composition]
  };
  GateCoreOptions gate_options;
  gate_options.naming = FieldNaming::kReplayCsv;
  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, tasks.size()));
  std::vector<Worker> workers(threads);
  for (auto& w : workers) {
    w.predictor = load_predictor(loader, plan.predictor, plan.model, plan.predictor_params);
    for (std::size_t s = 0; s < plan.levels.size(); ++s)
      for (std::size_t k = 0; k < K; ++k)
        w.gates.emplace_back(build_engine(loader, plan.config_of(k, s)), nullptr, gate_options);
  }
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex trajectory_mutex;
  const auto work = [&](Worker& w) {
    std::vector<double> errors;
    vision::SimFrame frame;
    for (std::size_t i; (i = next.fetch_add(1)) < tasks.size();) {
      const Task& task = tasks[i];
      const auto [condition, sd] = plan.levels[task.slot];
      // Trial t has the same start, detector noise and episodes at every
      // level (common random numbers across the sweep); the perturbation's
      // noise is the level's own.
      const std::uint64_t seed = mix(plan.seed ^ mix(0xC105EDULL + static_cast<std::uint64_t>(task.trial)));
      const std::uint64_t noise_seed = mix(seed ^ mix(task.slot + 1));
      vision::SimConfig sim = plan.sim;
      sim.seed = seed;
      // Trials start evenly along the tour, every scenario in turn.
      const std::int64_t span = std::max<std::int64_t>(1, sim.frames - frames);
      const std::int64_t first = (span * (2 * task.trial + 1)) / (2 * plan.settings.trials);
      for (std::size_t k = 0; k < K; ++k) {
        vision::Simulator simulator(sim);
        NormalSampler normal(noise_seed);  // the same perturbation for every composition
        const FailureModel* failure = task.slot < plan.failures.size() ? plan.failures[task.slot] : nullptr;
        std::optional<BurstProcess> bursts;
        if (failure) bursts.emplace(*failure, sd, fps, mix(noise_seed ^ 0xB0B5ULL));
        GateCore& gate = w.gates[task.slot * K + k];
        gate.reset();
        VehicleModel vehicle(plan.settings.vehicle, dt);
        const vision::UgvPose start_pose = simulator.scenario().ugv_at(first);
        vision::UgvPose scripted = start_pose;  // the scenario's pose at the current frame: its speed
        vehicle.reset(start_pose.x, start_pose.y,
                      vision::bearing_deg(sim.camera.position, start_pose.x, start_pose.y));  // aligned at start
        // The UAV's turns are the trial's: the same at every level and for every composition.
        FollowingUav uav(plan.settings.path, dt, mix(seed ^ 0x7A7B5ULL));
        uav.reset({sim.camera.position[0], sim.camera.position[1]}, {start_pose.x, start_pose.y}, sim.camera.yaw_deg);
        const bool keep = task.slot == plan.trajectory_slot && task.trial == 0;
        Trajectory trajectory;
        errors.clear();
        double sum = 0, sum_sq = 0, rate_sq = 0, last_sign = 0, realign_sum = 0, max_error = 0;
        std::int64_t over_10 = 0, over_20 = 0;
        int reversals = 0, realigns = 0;
        std::int64_t settled_since = -1;  // frame a disturbance ended; -1: none pending
        bool was_disturbed = false, misaligned_in_episode = false;
        double command = std::numeric_limits<double>::quiet_NaN();
        double previous_stamp = std::numeric_limits<double>::quiet_NaN();
        w.predictor->reset();  // a new run: the predictor's track starts again
        for (std::int64_t f = first; f < first + frames; ++f) {
          vision::UgvPose pose;
          pose.x = vehicle.state()(0);
          pose.y = vehicle.state()(1);
          pose.heading_deg = vehicle.yaw_deg();
          simulator.observe(f, pose, {uav.position().x(), uav.position().y(), sim.camera.position[2]}, frame);
          const sdk::Detection& d = frame.detection;
          // Noise is drawn on every frame, box or not, so compositions see the same draws.
          const double n1 = normal(), n2 = condition == 1 ? normal() : 0.0;
          const GateClock clock;  // simulated time only: the samples' stamps
          const std::uint64_t sequence = sequence_of_frame(f);
          Decision decision;
          FrameFault fault = FrameFault::kNone;
          if (d.detected) {
            const sdk::BoxFeatures b = features_of(d);
            sdk::Observation o;
            o.frame = f;
            o.stamp = static_cast<double>(f) * dt;
            o.cx = b.cx + (condition == 1 ? sd * n1 : 0.0);
            o.cy = b.cy + (condition == 1 ? sd * n2 : 0.0);
            o.area = condition == 2 ? std::clamp(b.area * (1.0 + sd * n1), 1e-12, 1.0) : b.area;
            o.aspect_ratio = b.aspect_ratio;
            o.score = d.score;
            o.box_angle = d.box_angle;
            o.box_elongation = d.box_elongation;
            if (bursts) fault = bursts->next(o);  // a distractor's or an occluded box, in place
            if (fault == FrameFault::kDropped) {
              // A missed detection: no box reaches the predictor (its dt spans the gap).
              decision = gate.on_no_detection(sequence, o.stamp, clock).decision;
            } else {
              sdk::PredictionContext context = context_of(d);
              context.box = {o.cx, o.cy, o.area, o.aspect_ratio};
              context.box_angle = o.box_angle;
              context.box_elongation = o.box_elongation;
              context.dt = o.stamp - previous_stamp;  // NaN on the first frame
              previous_stamp = o.stamp;
              // A predictor that throws is a fault of its frame (held), as in a gate: never the end of the run.
              const sdk::HeadingEstimate estimate = guarded_predict(*w.predictor, context, nullptr);
              o.theta_hat = fault == FrameFault::kFlip ? sdk::wrap_deg(estimate.heading + 180.0) : estimate.heading;
              o.heading_sigma = estimate.sigma;
              Sample sample = sample_of_observation(o);
              sample.heading_unknown = std::isnan(o.theta_hat);  // the predictor cannot know (or failed)
              decision = gate.on_sample(sample, clock).decision;
            }
          } else {
            if (bursts) fault = bursts->next_without_box();
            decision = gate.on_no_detection(sequence, static_cast<double>(f) * dt, clock).decision;
          }
          if (decision.has_command) command = decision.command;
          const double truth = d.theta_gt;
          const double error = sdk::wrap_deg(vehicle.yaw_deg() - truth);
          errors.push_back(std::fabs(error));
          sum += std::fabs(error);
          sum_sq += error * error;
          max_error = std::max(max_error, std::fabs(error));
          over_10 += std::fabs(error) > 10.0;
          over_20 += std::fabs(error) > 20.0;
          // Disturbances: an occlusion, a detour or no box. One that left the
          // vehicle misaligned (beyond realign_deg during it or at its end)
          // is timed from its end until the error is back within realign_deg.
          const bool disturbed =
              frame.occlusion > 0.0 || frame.detour != 0.0 || !d.detected || fault != FrameFault::kNone;
          const bool aligned = std::fabs(error) <= plan.settings.realign_deg;
          if (disturbed) {
            settled_since = -1;
            misaligned_in_episode = misaligned_in_episode || !aligned;
          } else if (was_disturbed && misaligned_in_episode) {
            settled_since = f;
          }
          if (!disturbed) misaligned_in_episode = false;
          if (settled_since >= 0 && aligned) {
            realign_sum += static_cast<double>(f - settled_since) * dt;
            ++realigns;
            settled_since = -1;
          }
          was_disturbed = disturbed;
          if (keep) {
            trajectory.x.push_back(pose.x);
            trajectory.y.push_back(pose.y);
            trajectory.yaw.push_back(vehicle.yaw_deg());
            trajectory.truth.push_back(truth);
            trajectory.command.push_back(command);
            trajectory.disturbed.push_back(disturbed);
          }
          // The vehicle drives on at the scenario's speed there.
          // (the scenario's pose at f + 1 is carried to the next frame, not recomputed)
          const vision::UgvPose next_pose = simulator.scenario().ugv_at(f + 1);
          vehicle.step(command, std::hypot(next_pose.x - scripted.x, next_pose.y - scripted.y) * fps);
          scripted = next_pose;
          uav.step(vehicle.state().head<2>());
          const double rate = vehicle.yaw_rate_deg_s();
          rate_sq += rate * rate;
          // A steering reversal: the turn changes direction (rates below 1 deg/s are no turn).
          if (std::fabs(rate) > 1.0) {
            const double sign = rate > 0 ? 1.0 : -1.0;
            reversals += last_sign != 0 && sign != last_sign;
            last_sign = sign;
          }
        }
        if (settled_since >= 0) {  // never re-aligned before the end: censored
          realign_sum += static_cast<double>(first + frames - settled_since) * dt;
          ++realigns;
        }
        const double n = static_cast<double>(frames);
        TrialMetrics& m = metrics[i * K + k];
        m.mae = sum / n;
        m.rmse = std::sqrt(sum_sq / n);
        const auto p95 = errors.begin() + static_cast<std::ptrdiff_t>(std::ceil(0.95 * n) - 1);
        std::nth_element(errors.begin(), p95, errors.end());
        m.p95 = *p95;
        m.yaw_rate_rms = std::sqrt(rate_sq / n);
        m.reversals = reversals;
        m.max = max_error;
        m.over_10_s = static_cast<double>(over_10) * dt;
        m.over_20_s = static_cast<double>(over_20) * dt;
        if (realigns > 0) m.realign = realign_sum / realigns;
        if (keep) {
          trajectory.gate = plan.names[k].first;
          trajectory.policy = plan.names[k].second;
          std::lock_guard lock(trajectory_mutex);
          out.trajectories[k] = std::move(trajectory);
        }
      }
      if (progress) progress(done.fetch_add(1) + 1);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work, std::ref(workers[t]));
  work(workers[0]);
  for (auto& t : pool) t.join();

  static const char* names[] = {"clean", "centroid", "area"};
  const auto condition_name = [](int condition) {
    return condition < 3 ? std::string(names[condition])
                         : std::string(failure_name(static_cast<FailureKind>(condition - 3)));
  };
  for (std::size_t s = 0; s < plan.levels.size(); ++s)
    for (std::size_t k = 0; k < K; ++k) {
      ClosedLoopRow row;
      row.condition = condition_name(plan.levels[s].first);
      row.level = plan.levels[s].second;
      row.gate = plan.names[k].first;
      row.policy = plan.names[k].second;
      std::vector<std::optional<double>> v[9];
      for (std::size_t i = 0; i < tasks.size(); ++i) {
        if (tasks[i].slot != s) continue;
        const TrialMetrics& m = metrics[i * K + k];
        v[0].push_back(m.mae);
        v[1].push_back(m.rmse);
        v[2].push_back(m.p95);
        v[3].push_back(m.yaw_rate_rms);
        v[4].push_back(m.reversals);
        v[5].push_back(m.realign);
        v[6].push_back(m.max);
        v[7].push_back(m.over_10_s);
        v[8].push_back(m.over_20_s);
        row.time_over_10_s_by_trial.push_back(m.over_10_s);
        ++row.trials;
      }
      row.align_mae = summarize(v[0]);
      row.align_rmse = summarize(v[1]);
      row.align_p95 = summarize(v[2]);
      row.yaw_rate_rms = summarize(v[3]);
      row.reversals = summarize(v[4]);
      row.realign_s = summarize(v[5]);
      row.align_max = summarize(v[6]);
      row.time_over_10_s = summarize(v[7]);
      row.time_over_20_s = summarize(v[8]);
      out.rows.push_back(row);
    }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace confgate::evaluation
