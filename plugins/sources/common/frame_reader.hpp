// Frames of a user's footage, in order: a video file, an image folder
// (sorted by name) or a printf pattern such as frames/%05d.png. Shared by
// the footage sources (VideoDetector, DnnDetector). Header-only; the source
// links opencv_imgcodecs and opencv_videoio.
#pragma once

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "confgate/sdk/detection_source.hpp"

namespace confgate::sources {

class FrameReader {
 public:
  /// Throws sdk::ConfigError naming the input. fps <= 0: the video's own,
  /// else 30.
  void open(const std::string& input, double fps) {
    namespace fs = std::filesystem;
    if (input.empty())
      throw sdk::ConfigError(
          "parameter 'input' is empty: give a video file, an image folder or a pattern like frames/%05d.png");
    fps_ = fps;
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
      if (fps_ <= 0.0) fps_ = 30.0;
      return;
    }
    if (input.find('%') == std::string::npos && !fs::exists(input, ec))
      throw sdk::ConfigError("input " + input + " does not exist");
    if (!capture_.open(input) || !capture_.isOpened())
      throw sdk::ConfigError("cannot open " + input + " as a video or image sequence (unsupported or corrupt file?)");
    input_ = input;
    const double native = capture_.get(cv::CAP_PROP_FPS);
    if (native > 0.0 && native < 1000.0 && fps <= 0.0) fps_ = native;
    if (fps_ <= 0.0) fps_ = 30.0;
  }

  /// The next frame into image; kError with *error set for a corrupt frame
  /// or one whose size differs from the first's. May throw cv::Exception.
  sdk::SourceStatus next(cv::Mat& image, std::string& error) {
    if (!files_.empty()) {
      if (index_ >= files_.size()) return sdk::SourceStatus::kEnd;
      const std::filesystem::path& file = files_[index_];
      image = cv::imread(file.string(), cv::IMREAD_COLOR);
      if (image.empty()) {
        error = "cannot decode image " + file.string() + " (corrupt or not an image)";
        return sdk::SourceStatus::kError;
      }
    } else if (!capture_.read(image) || image.empty()) {
      if (index_ == 0) {
        error = "no frame could be decoded from " + input_ + " (corrupt or empty video?)";
        return sdk::SourceStatus::kError;
      }
      return sdk::SourceStatus::kEnd;
    }
    if (!first_size_.empty() && image.size() != first_size_) {
      error = "frame " + std::to_string(index_) + " is " + std::to_string(image.cols) + "x" +
              std::to_string(image.rows) + ", the first was " + std::to_string(first_size_.width) + "x" +
              std::to_string(first_size_.height) + (files_.empty() ? "" : " (" + files_[index_].string() + ")");
      return sdk::SourceStatus::kError;
    }
    first_size_ = image.size();
    ++index_;
    return sdk::SourceStatus::kFrame;
  }

  /// The frame last returned: its index and stamp [s].
  std::int64_t frame() const noexcept { return static_cast<std::int64_t>(index_) - 1; }
  double stamp() const noexcept { return static_cast<double>(frame()) / fps_; }
  std::size_t index() const noexcept { return index_; }

 private:
  std::vector<std::filesystem::path> files_;
  std::size_t index_ = 0;
  cv::VideoCapture capture_;
  std::string input_;
  double fps_ = 30.0;
  cv::Size first_size_;
};

}  // namespace confgate::sources
