// DetectionSource over a user's footage.
#include <algorithm>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "confgate/sdk/detection_source.hpp"
#include "confgate/sdk/export.hpp"
#include "confgate/vision/detector.hpp"

namespace confgate::sources {
namespace fs = std::filesystem;

class VideoDetector final : public sdk::DetectionSource {
 public:
  void configure(const sdk::ParameterSet& p) override {
    const std::string input = p.string("input");
    if (input.empty())
      throw sdk::ConfigError(
          "parameter 'input' is empty: give a video file, an image folder or a pattern like frames/%05d.png");
    fps_ = p.number("fps");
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

    std::error_code ec;
    if (fs::is_directory(input, ec)) {
      for (const auto& e : fs::directory_iterator(input, ec)) {
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
        if (e.is_regular_file() &&
            (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff"))
          files_.push_back(e.path());
      }
      std::sort(files_.begin(), files_.end());
      if (files_.empty()) throw sdk::ConfigError("image folder " + input + " holds no .png/.jpg/.bmp/.tif images");
      return;
    }
    if (input.find('%') == std::string::npos && !fs::exists(input, ec))
      throw sdk::ConfigError("input " + input + " does not exist");
    if (!capture_.open(input) || !capture_.isOpened())
      throw sdk::ConfigError("cannot open " + input + " as a video or image sequence (unsupported or corrupt file?)");
    input_ = input;
    const double native = capture_.get(cv::CAP_PROP_FPS);
    if (native > 0.0 && native < 1000.0 && p.number("fps") <= 0.0) fps_ = native;
    if (fps_ <= 0.0) fps_ = 30.0;
  }

  sdk::SourceStatus next(sdk::Detection& out) noexcept override {
    try {
      if (!files_.empty()) {
        if (index_ >= files_.size()) return sdk::SourceStatus::kEnd;
        const fs::path& file = files_[index_];
        image_ = cv::imread(file.string(), cv::IMREAD_COLOR);
        if (image_.empty()) {
          error_ = "cannot decode image " + file.string() + " (corrupt or not an image)";
          return sdk::SourceStatus::kError;
        }
      } else if (!capture_.read(image_) || image_.empty()) {
        if (index_ == 0) {
          error_ = "no frame could be decoded from " + input_ + " (corrupt or empty video?)";
          return sdk::SourceStatus::kError;
        }
        return sdk::SourceStatus::kEnd;
      }
      if (!first_size_.empty() && image_.size() != first_size_) {
        error_ = "frame " + std::to_string(index_) + " is " + std::to_string(image_.cols) + "x" +
                 std::to_string(image_.rows) + ", the first was " + std::to_string(first_size_.width) + "x" +
                 std::to_string(first_size_.height) + (files_.empty() ? "" : " (" + files_[index_].string() + ")");
        return sdk::SourceStatus::kError;
      }
      first_size_ = image_.size();
      const vision::PixelDetection d = colour_ ? colour_->detect(image_) : background_->detect(image_);
      out = sdk::Detection{};
      out.frame = static_cast<std::int64_t>(index_);
      out.stamp = static_cast<double>(index_) / (fps_ > 0.0 ? fps_ : 30.0);
      out.image_width = image_.cols;
      out.image_height = image_.rows;
      vision::apply(d, out);
      ++index_;
      return sdk::SourceStatus::kFrame;
    } catch (const std::exception& e) {
      error_ = std::string("OpenCV failed on frame ") + std::to_string(index_) + ": " + e.what();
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
  std::vector<fs::path> files_;
  std::size_t index_ = 0;
  cv::VideoCapture capture_;
  std::string input_;
  double fps_ = 30.0;
  cv::Mat image_;
  cv::Size first_size_;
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
