// The indoor-arena simulator: a hovering UAV camera, a UGV on a scripted path,
// ground truth = bearing from UAV to UGV (a VICON stand-in), and a documented
// detector model with scripted degradations.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "confgate/sdk/detection_source.hpp"
#include "confgate/vision/camera_model.hpp"
#include "confgate/vision/scenario.hpp"
#include "confgate/vision/ugv_model.hpp"

namespace confgate::vision {

struct SimConfig {
  std::string scenario = "tour";
  std::int64_t frames = 12000;
  std::uint64_t seed = 1;
  double fps = 30.0;
  double ugv_speed = 0.15;  // [m/s]
  double uav_drift = 0.01;  // hover drift amplitude [m]
  CameraModel camera;       // nominal pose; drift moves it
  UgvSize ugv;
  // Detector model (geometric mode): every box edge moves by N(0, edge_noise^2) px.
  double edge_noise_px = 0.5;
  bool degradations = true;            // scripted episodes below
  double jitter_noise_px = 3.0;        // edge noise during jitter bursts
  double jitter_per_minute = 3.0;      // bursts of 10-30 frames
  double occlusion_per_minute = 1.5;   // 15-45 frames, 20-50% of the box hidden from one side
  double leave_per_minute = 0.5;       // 60-120 frame detours that take the UGV out of the image and back
  double dropout_probability = 0.003;  // per frame, no box at all
};

struct SimFrame {
  sdk::Detection detection;
  CameraModel camera;  // pose of this frame (with drift)
  UgvPose ugv;
  Projection projection;   // of the UGV, before detector noise
  double occlusion = 0.0;  // hidden fraction of the box
  int occlusion_side = 0;  // 0 left, 1 right, 2 top, 3 bottom
  bool jitter = false;
  double detour = 0.0;  // lateral displacement of a leave-the-frame episode [m]
};

class Simulator {
 public:
  /// Throws std::invalid_argument on a bad scenario or configuration.
  explicit Simulator(SimConfig config);
  /// Next frame, false after config.frames frames. The detection is the
  /// geometric one (projected box + noise model); vision mode replaces it
  /// with what the pixel detector finds.
  bool next(SimFrame& out);
  /// Frame `frame` with the UGV at `pose` instead of the scenario's (closed
  /// loop: the vehicle steers itself): drift, episodes (a detour displaces
  /// the given pose) and the detector model as in next(). Any frame number,
  /// in any order; each call draws the same random numbers as next().
  void observe(std::int64_t frame, const UgvPose& pose, SimFrame& out);
  /// The same with the camera's nominal position moved to `camera_position`
  /// (a UAV that flies; its yaw, tilt and intrinsics stay), drift added.
  void observe(std::int64_t frame, const UgvPose& pose, const cv::Vec3d& camera_position, SimFrame& out);
  const SimConfig& config() const noexcept { return config_; }
  const Scenario& scenario() const noexcept { return scenario_; }

 private:
  struct Episode {
    std::int64_t start, length;
    int kind;  // 0 jitter, 1 occlusion, 2 leave the frame
    int side;
    double fraction;
  };
  SimConfig config_;
  Scenario scenario_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  std::uniform_real_distribution<double> unit_uniform_{0.0, 1.0};
  std::vector<Episode> episodes_;
  std::int64_t frame_ = 0;
  double drift_phase_[3] = {0, 0, 0};
};

}  // namespace confgate::vision
