// DetectionSource over the simulator, geometric or vision mode.
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "confgate/sdk/detection_source.hpp"
#include "confgate/sdk/export.hpp"
#include "confgate/vision/detector.hpp"
#include "confgate/vision/renderer.hpp"
#include "confgate/vision/simulator.hpp"

namespace confgate::sources {

class SimulatedCamera final : public sdk::DetectionSource {
 public:
  void configure(const sdk::ParameterSet& p) override {
    vision::SimConfig c;
    c.scenario = p.string("scenario");
    c.frames = p.integer("frames");
    c.seed = static_cast<std::uint64_t>(p.integer("seed"));
    c.fps = p.number("fps");
    c.ugv_speed = p.number("ugv_speed");
    c.uav_drift = p.number("uav_drift");
    c.edge_noise_px = p.number("edge_noise_px");
    c.degradations = p.boolean("degradations");
    c.camera.fx = c.camera.fy = p.number("focal_px");
    c.camera.width = c.camera.height = static_cast<int>(p.integer("image_size"));
    c.camera.cx = c.camera.cy = c.camera.width / 2.0;
    c.camera.yaw_deg = p.number("camera_yaw_deg");
    c.camera.pitch_deg = p.number("camera_pitch_deg");
    c.camera.position[2] = p.number("camera_height");
    const std::string& mode = p.string("mode");
    if (mode != "geometric" && mode != "vision")
      throw sdk::ConfigError("mode must be 'geometric' or 'vision', got '" + mode + "'");
    try {
      simulator_.emplace(c);
    } catch (const std::invalid_argument& e) {
      throw sdk::ConfigError(e.what());
    }
    if (mode == "vision") {
      vision::RenderConfig r;
      r.noise_sigma = p.number("noise_sigma");
      r.blur_sigma = p.number("blur_sigma");
      r.seed = c.seed;
      renderer_ = std::make_unique<vision::Renderer>(c.camera, c, r);
      detector_ = std::make_unique<vision::ColorBlobDetector>();
    }
  }

  sdk::SourceStatus next(sdk::Detection& out) noexcept override {
    try {
      if (!simulator_->next(frame_)) return sdk::SourceStatus::kEnd;
      out = frame_.detection;
      if (renderer_) {
        image_ = &renderer_->render(frame_);
        vision::apply(detector_->detect(*image_), out);
      }
      return sdk::SourceStatus::kFrame;
    } catch (const std::exception& e) {  // OpenCV reports failures as exceptions
      error_ = e.what();
      return sdk::SourceStatus::kError;
    }
  }

  const char* error_message() const noexcept override { return error_.c_str(); }

  bool image(sdk::ImageView& out) const noexcept override {
    if (image_ == nullptr) return false;
    out = vision::view_of(*image_);
    return true;
  }

 private:
  std::optional<vision::Simulator> simulator_;
  std::unique_ptr<vision::Renderer> renderer_;
  std::unique_ptr<vision::ColorBlobDetector> detector_;
  vision::SimFrame frame_;
  const cv::Mat* image_ = nullptr;
  std::string error_;
};

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
const confgate_param_spec kParams[] = {
    {"scenario", CONFGATE_PARAM_STRING, "tour", "",
     "UGV path: loop, figure8, stop_and_go, approach_retreat, or tour (each in turn, 50 s apiece, repeating)", -kInf,
     kInf, CONFGATE_ROLE_PLAIN},
    {"mode", CONFGATE_PARAM_STRING, "geometric", "",
     "geometric (projected box + noise model) or vision (rendered frames + colour detector)", -kInf, kInf,
     CONFGATE_ROLE_PLAIN},
    {"frames", CONFGATE_PARAM_INTEGER, "12000", "frames", "Length of the sequence", 0, 1e12, CONFGATE_ROLE_PLAIN},
    {"seed", CONFGATE_PARAM_INTEGER, "1", "", "Seed of every random choice; same seed, same sequence", 0, 9.2e18,
     CONFGATE_ROLE_PLAIN},
    {"fps", CONFGATE_PARAM_NUMBER, "30", "Hz", "Camera frame rate", 1, 1000, CONFGATE_ROLE_PLAIN},
    {"ugv_speed", CONFGATE_PARAM_NUMBER, "0.15", "m/s", "UGV speed along its path", 0.001, 10, CONFGATE_ROLE_PLAIN},
    {"uav_drift", CONFGATE_PARAM_NUMBER, "0.01", "m", "Amplitude of the hovering UAV's slow drift", 0, 2,
     CONFGATE_ROLE_PLAIN},
    {"edge_noise_px", CONFGATE_PARAM_NUMBER, "0.5", "px", "Detector noise: std of each box edge (geometric mode)", 0,
     100, CONFGATE_ROLE_PLAIN},
    {"degradations", CONFGATE_PARAM_BOOLEAN, "true", "",
     "Scripted jitter bursts, occlusions and dropouts (distance changes and leaving the frame come from the path)",
     -kInf, kInf, CONFGATE_ROLE_PLAIN},
    {"focal_px", CONFGATE_PARAM_NUMBER, "500", "px", "Focal length fx = fy", 10, 1e5, CONFGATE_ROLE_PLAIN},
    {"image_size", CONFGATE_PARAM_INTEGER, "640", "px", "Square image side", 32, 8192, CONFGATE_ROLE_PLAIN},
    {"camera_yaw_deg", CONFGATE_PARAM_NUMBER, "90", "deg", "World heading of the camera's optical axis", -360, 360,
     CONFGATE_ROLE_PLAIN},
    {"camera_pitch_deg", CONFGATE_PARAM_NUMBER, "25", "deg", "Downward tilt of the camera", 0, 89, CONFGATE_ROLE_PLAIN},
    {"camera_height", CONFGATE_PARAM_NUMBER, "1.2", "m", "Camera height above the floor", 0.1, 100,
     CONFGATE_ROLE_PLAIN},
    {"noise_sigma", CONFGATE_PARAM_NUMBER, "4", "grey levels", "Sensor noise of rendered frames (vision mode)", 0, 100,
     CONFGATE_ROLE_PLAIN},
    {"blur_sigma", CONFGATE_PARAM_NUMBER, "0.8", "px", "Blur of rendered frames (vision mode), 0 = none", 0, 10,
     CONFGATE_ROLE_PLAIN},
};
}  // namespace

}  // namespace confgate::sources

CONFGATE_EXPORT_PLUGIN(confgate::sources::SimulatedCamera, confgate::sdk::DetectionSource, "confgate/SimulatedCamera",
                       "Simulated UAV camera over a UGV arena (geometric or rendered).", confgate::sources::kParams)
