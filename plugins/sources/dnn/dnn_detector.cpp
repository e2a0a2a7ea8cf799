// DetectionSource on OpenCV's DNN module for a user's own ONNX detector
// (YOLOv5, YOLOv8 or YOLOv8-OBB exports): each frame is letterboxed into the
// network's input, the output decoded (yolo_decoder.hpp), and of the boxes
// of the configured class the highest-scoring one is the UGV, or, with
// nearest_previous, the one nearest the previous frame's box (a tracker's
// association, so a second vehicle of the class does not steal the track).
// An oriented box (yolov8-obb) gives the detection's box_angle and
// box_elongation; x1..y2 is the axis-aligned box around it.
#include <cmath>
#include <limits>
#include <string>

#include <opencv2/dnn.hpp>

#include "../common/frame_reader.hpp"
#include "bounded_load.hpp"
#include "confgate/sdk/detection_source.hpp"
#include "confgate/sdk/export.hpp"
#include "yolo_decoder.hpp"

namespace confgate::sources {

class DnnDetector final : public sdk::DetectionSource {
 public:
  void configure(const sdk::ParameterSet& p) override {
    const std::string& model = p.string("model");
    if (model.empty()) throw sdk::ConfigError("parameter 'model' is empty: name the detector's .onnx file");
    const auto layout = parse_yolo_layout(p.string("layout"));
    if (!layout)
      throw sdk::ConfigError("layout must be yolov5, yolov8 or yolov8-obb, got '" + p.string("layout") + "'");
    settings_.layout = *layout;
    settings_.score_threshold = p.number("score_threshold");
    settings_.nms_threshold = p.number("nms_threshold");
    settings_.class_index = static_cast<int>(p.integer("class_index"));
    size_ = static_cast<int>(p.integer("input_size"));
    nearest_previous_ = p.boolean("nearest_previous");
    const auto limits = dnn_load::limits_from(p.number("max_load_memory_mb"), p.number("load_timeout_s"));
    const int side = size_;
    const std::string refused = dnn_load::probe_onnx_model(model, limits, [side](cv::dnn::Net& net) {
      net.setInput(cv::dnn::blobFromImage(cv::Mat(side, side, CV_8UC3, cv::Scalar(114, 114, 114)), 1.0 / 255.0,
                                          cv::Size(side, side), cv::Scalar(), true, false));
      (void)net.forward();
    });
    if (!refused.empty()) throw sdk::ConfigError("cannot read ONNX detector " + model + ": " + refused);
    try {
      net_ = cv::dnn::readNetFromONNX(model);
    } catch (const cv::Exception& e) {
      throw sdk::ConfigError("cannot read ONNX detector " + model + ": " + e.err);
    }
    if (net_.empty()) throw sdk::ConfigError("ONNX detector " + model + " is empty");
    net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    // The output's shape is checked on a grey frame now: a model of another
    // layout fails at configure time, naming both.
    cv::Mat grey(size_, size_, CV_8UC3, cv::Scalar(114, 114, 114)), blob;
    std::string why;
    try {
      cv::dnn::blobFromImage(grey, blob, 1.0 / 255.0, cv::Size(size_, size_), cv::Scalar(), true, false);
      net_.setInput(blob);
      (void)decode_yolo(net_.forward(), settings_, Letterbox{}, &why);
    } catch (const cv::Exception& e) {
      throw sdk::ConfigError("ONNX detector " + model + " does not take a 1x3x" + std::to_string(size_) + "x" +
                             std::to_string(size_) + " image (input_size): " + e.err);
    }
    if (!why.empty()) throw sdk::ConfigError("ONNX detector " + model + ": " + why);
    frames_.open(p.string("input"), p.number("fps"));
  }

  sdk::SourceStatus next(sdk::Detection& out) noexcept override {
    try {
      const sdk::SourceStatus status = frames_.next(image_, error_);
      if (status != sdk::SourceStatus::kFrame) return status;
      const Letterbox box = letterbox(image_, size_, input_);
      cv::dnn::blobFromImage(input_, blob_, 1.0 / 255.0, cv::Size(size_, size_), cv::Scalar(), true, false);
      net_.setInput(blob_);
      std::string why;
      const std::vector<YoloBox> boxes = decode_yolo(net_.forward(), settings_, box, &why);
      if (!why.empty()) {
        error_ = "frame " + std::to_string(frames_.frame()) + ": " + why;
        return sdk::SourceStatus::kError;
      }
      out = sdk::Detection{};
      out.frame = frames_.frame();
      out.stamp = frames_.stamp();
      out.image_width = image_.cols;
      out.image_height = image_.rows;
      const YoloBox* chosen = boxes.empty() ? nullptr : &boxes.front();
      if (chosen && nearest_previous_ && has_previous_) {
        double nearest = std::numeric_limits<double>::infinity();
        for (const auto& b : boxes) {
          const double d = std::hypot(b.cx - previous_x_, b.cy - previous_y_);
          if (d < nearest) {
            nearest = d;
            chosen = &b;
          }
        }
      }
      if (chosen) fill(*chosen, out);
      return sdk::SourceStatus::kFrame;
    } catch (const std::exception& e) {
      error_ = std::string("OpenCV failed on frame ") + std::to_string(frames_.index()) + ": " + e.what();
      return sdk::SourceStatus::kError;
    }
  }

  const char* error_message() const noexcept override { return error_.c_str(); }

 private:
  void fill(const YoloBox& b, sdk::Detection& out) noexcept {
    const cv::Rect2d r = aligned_bounds(b);
    out.x1 = std::max(0.0, r.x);
    out.y1 = std::max(0.0, r.y);
    out.x2 = std::min(static_cast<double>(out.image_width), r.x + r.width);
    out.y2 = std::min(static_cast<double>(out.image_height), r.y + r.height);
    out.detected = out.x2 > out.x1 && out.y2 > out.y1;
    out.score = b.score;
    if (settings_.layout == YoloLayout::kV8Obb) {
      // The long side's direction, folded into [-90, 90).
      double axis = (b.w >= b.h ? b.angle : b.angle + M_PI / 2) * 180.0 / M_PI;
      axis = std::fmod(axis + 90.0, 180.0);
      if (axis < 0) axis += 180.0;
      out.box_angle = axis - 90.0 >= 90.0 ? -90.0 : axis - 90.0;
      out.box_elongation = std::max(b.w, b.h) / std::min(b.w, b.h);
    }
    previous_x_ = b.cx;
    previous_y_ = b.cy;
    has_previous_ = out.detected;
  }

  FrameReader frames_;
  cv::dnn::Net net_;
  cv::Mat image_, input_, blob_;
  YoloDecodeSettings settings_;
  int size_ = 640;
  bool nearest_previous_ = false, has_previous_ = false;
  double previous_x_ = 0, previous_y_ = 0;
  std::string error_;
};

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
const confgate_param_spec kParams[] = {
    {"input", CONFGATE_PARAM_STRING, "", "",
     "Video file, image folder (sorted by name) or pattern such as frames/%05d.png", -kInf, kInf, CONFGATE_ROLE_PLAIN},
    {"model", CONFGATE_PARAM_STRING, "", "", "The detector's ONNX file (YOLOv5, YOLOv8 or YOLOv8-OBB export)", -kInf,
     kInf, CONFGATE_ROLE_PLAIN},
    {"layout", CONFGATE_PARAM_STRING, "yolov8", "",
     "Output layout: yolov5 [1, N, 5+C], yolov8 [1, 4+C, N] or yolov8-obb [1, 5+C, N] (angle last, radians)", -kInf,
     kInf, CONFGATE_ROLE_PLAIN},
    {"input_size", CONFGATE_PARAM_INTEGER, "640", "px", "The network's square input (frames are letterboxed into it)",
     8, 8192, CONFGATE_ROLE_PLAIN},
    {"score_threshold", CONFGATE_PARAM_NUMBER, "0.25", "", "Boxes scoring below this are dropped", 0, 1,
     CONFGATE_ROLE_PLAIN},
    {"nms_threshold", CONFGATE_PARAM_NUMBER, "0.45", "", "IoU above which the lower-scoring of two boxes is dropped", 0,
     1, CONFGATE_ROLE_PLAIN},
    {"class_index", CONFGATE_PARAM_INTEGER, "-1", "", "The UGV's class in the network's output; -1: any class", -1,
     100000, CONFGATE_ROLE_PLAIN},
    {"nearest_previous", CONFGATE_PARAM_BOOLEAN, "false", "",
     "Of the boxes of the class, take the one nearest the previous frame's (else the highest-scoring)", -kInf, kInf,
     CONFGATE_ROLE_PLAIN},
    {"fps", CONFGATE_PARAM_NUMBER, "0", "Hz", "Frame rate for stamps; 0 = the video's own, else 30", 0, 1000,
     CONFGATE_ROLE_PLAIN},
    {"max_load_memory_mb", CONFGATE_PARAM_NUMBER, "1024", "MiB",
     "Memory the model's load and first forward pass may add; a model that needs more is refused", 16, 1048576,
     CONFGATE_ROLE_PLAIN},
    {"load_timeout_s", CONFGATE_PARAM_NUMBER, "60", "s", "Time the model's load and first forward pass may take", 0.1,
     86400, CONFGATE_ROLE_PLAIN},
};
}  // namespace

}  // namespace confgate::sources

CONFGATE_EXPORT_PLUGIN(confgate::sources::DnnDetector, confgate::sdk::DetectionSource, "confgate/DnnDetector",
                       "Boxes the UGV with the user's ONNX detector (YOLOv5/v8, v8-OBB) in a video or image folder.",
                       confgate::sources::kParams)
