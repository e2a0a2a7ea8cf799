// Bearing of the ray through the box centre: (u, v) -> camera ray -> world ->
// atan2 on the ground plane. Exact for the centre pixel; the box centre is not
// exactly the UGV's centre, which is the error left for a learned model.
#include <limits>

#include "confgate/sdk/export.hpp"
#include "confgate/sdk/heading_predictor.hpp"
#include "confgate/vision/camera_model.hpp"

namespace confgate::predictors {

class PinholePredictor final : public sdk::HeadingPredictor {
 public:
  void configure(const sdk::ParameterSet& p) override {
    camera_.fx = p.number("fx");
    camera_.fy = p.number("fy");
    camera_.width = static_cast<int>(p.integer("width"));
    camera_.height = static_cast<int>(p.integer("height"));
    camera_.cx = p.number("principal_x") >= 0 ? p.number("principal_x") : camera_.width / 2.0;
    camera_.cy = p.number("principal_y") >= 0 ? p.number("principal_y") : camera_.height / 2.0;
    camera_.yaw_deg = p.number("camera_yaw_deg");
    camera_.pitch_deg = p.number("camera_pitch_deg");
  }
  sdk::HeadingEstimate predict(const sdk::PredictionContext& frame) noexcept override {
    return {camera_.bearing_of_pixel(frame.box.cx * camera_.width, frame.box.cy * camera_.height),
            std::numeric_limits<double>::quiet_NaN()};
  }

 private:
  vision::CameraModel camera_;
};

namespace {
const confgate_param_spec kParams[] = {
    {"fx", CONFGATE_PARAM_NUMBER, "500", "px", "Focal length along x", 1, 1e6, CONFGATE_ROLE_PLAIN},
    {"fy", CONFGATE_PARAM_NUMBER, "500", "px", "Focal length along y", 1, 1e6, CONFGATE_ROLE_PLAIN},
    {"width", CONFGATE_PARAM_INTEGER, "640", "px", "Image width (features are normalised by it)", 1, 1e6,
     CONFGATE_ROLE_PLAIN},
    {"height", CONFGATE_PARAM_INTEGER, "640", "px", "Image height", 1, 1e6, CONFGATE_ROLE_PLAIN},
    {"principal_x", CONFGATE_PARAM_NUMBER, "-1", "px", "Principal point x; negative = width / 2", -1, 1e6,
     CONFGATE_ROLE_PLAIN},
    {"principal_y", CONFGATE_PARAM_NUMBER, "-1", "px", "Principal point y; negative = height / 2", -1, 1e6,
     CONFGATE_ROLE_PLAIN},
    {"camera_yaw_deg", CONFGATE_PARAM_NUMBER, "90", "deg", "World heading of the optical axis", -360, 360,
     CONFGATE_ROLE_PLAIN},
    {"camera_pitch_deg", CONFGATE_PARAM_NUMBER, "25", "deg", "Downward tilt of the optical axis", -89, 89,
     CONFGATE_ROLE_PLAIN},
};
}  // namespace

}  // namespace confgate::predictors

CONFGATE_EXPORT_PLUGIN(confgate::predictors::PinholePredictor, confgate::sdk::HeadingPredictor,
                       "confgate/PinholePredictor", "Analytic bearing from the box centre and the camera model.",
                       confgate::predictors::kParams)
