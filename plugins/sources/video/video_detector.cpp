// DetectionSource over a user's footage.
#include <limits>
#include <memory>
#include <string>

#include "../common/frame_reader.hpp"
#include "confgate/sdk/detection_source.hpp"
#include "confgate/sdk/export.hpp"
#include "confgate/vision/detector.hpp"

namespace confgate::sources {

class VideoDetector final : public sdk::DetectionSource {
 public:
  void configure(const sdk::ParameterSet& p) override {
    const std::string input = p.string("input");
    const std::string& method = p.string("detector");
    vision::ColorDetectorConfig colour;
    colour.hue_center = p.number("hue_center");
    colour.hue_width = p.number("hue_width");
    colour.min_saturation = p.number("min_saturation");
    colour.min_value = p.number("min_value");
    colour.min_area_px = p.number("min_area_px");
    if (method == "color")
      colour_ = std::make_unique<vision::ColorBlobDetector>(colour);
    else if (method == "background")
      background_ = std::make_unique<vision::BackgroundDetector>(colour.min_area_px);
    else
      throw sdk::ConfigError("detector must be 'color' or 'background', got '" + method + "'");

    frames_.open(input, p.number("fps"));
  }

  sdk::SourceStatus next(sdk::Detection& out) noexcept override {
    try {
      const sdk::SourceStatus status = frames_.next(image_, error_);
      if (status != sdk::SourceStatus::kFrame) return status;
      const vision::PixelDetection d = colour_ ? colour_->detect(image_) : background_->detect(image_);
      out = sdk::Detection{};
      out.frame = frames_.frame();
      out.stamp = frames_.stamp();
      out.image_width = image_.cols;
      out.image_height = image_.rows;
      vision::apply(d, out);
      return sdk::SourceStatus::kFrame;
    } catch (const std::exception& e) {
      error_ = std::string("OpenCV failed on frame ") + std::to_string(frames_.index()) + ": " + e.what();
      return sdk::SourceStatus::kError;
    }
  }

  const char* error_message() const noexcept override { return error_.c_str(); }

  bool image(sdk::ImageView& out) const noexcept override {
    if (image_.empty()) return false;
    out = vision::view_of(image_);
    return true;
  }

 private:
  FrameReader frames_;
  cv::Mat image_;
  std::unique_ptr<vision::ColorBlobDetector> colour_;
  std::unique_ptr<vision::BackgroundDetector> background_;
  std::string error_;
};

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
const confgate_param_spec kParams[] = {
    {"input", CONFGATE_PARAM_STRING, "", "",
     "Video file, image folder (sorted by name) or pattern such as frames/%05d.png", -kInf, kInf, CONFGATE_ROLE_PLAIN},
    {"detector", CONFGATE_PARAM_STRING, "color", "", "color (HSV threshold) or background (MOG2, static camera)", -kInf,
     kInf, CONFGATE_ROLE_PLAIN},
    {"fps", CONFGATE_PARAM_NUMBER, "0", "Hz", "Frame rate for stamps; 0 = the video's own, else 30", 0, 1000,
     CONFGATE_ROLE_PLAIN},
    {"hue_center", CONFGATE_PARAM_NUMBER, "0", "OpenCV hue (0-180)", "Colour of the UGV (0 = red)", 0, 180,
     CONFGATE_ROLE_PLAIN},
    {"hue_width", CONFGATE_PARAM_NUMBER, "12", "OpenCV hue (0-180)", "Accepted hue distance from hue_center", 0, 90,
     CONFGATE_ROLE_PLAIN},
    {"min_saturation", CONFGATE_PARAM_NUMBER, "90", "0-255", "Minimum saturation of UGV pixels", 0, 255,
     CONFGATE_ROLE_PLAIN},
    {"min_value", CONFGATE_PARAM_NUMBER, "50", "0-255", "Minimum brightness of UGV pixels", 0, 255,
     CONFGATE_ROLE_PLAIN},
    {"min_area_px", CONFGATE_PARAM_NUMBER, "40", "px^2", "Smaller blobs are ignored", 0, 1e9, CONFGATE_ROLE_PLAIN},
};
}  // namespace

}  // namespace confgate::sources

CONFGATE_EXPORT_PLUGIN(confgate::sources::VideoDetector, confgate::sdk::DetectionSource, "confgate/VideoDetector",
                       "Boxes the UGV in a video file or image folder.", confgate::sources::kParams)
