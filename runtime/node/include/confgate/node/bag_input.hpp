// A rosbag2 recording (MCAP) as replay input: the confgate_msgs/Detection or
// vision_msgs/Detection2DArray messages of one topic, in file order, as the
// rows `confgate replay` gates (the same code path as a CSV).
#pragma once

#include <filesystem>
#include <string>

#include "confgate/io/mcap.hpp"
#include "confgate/io/replay_input.hpp"
#include "confgate/node/vision_input.hpp"

namespace confgate::node {

struct BagInputOptions {
  /// The ROS topic to read ("/uav1/detections"); empty: the file's only
  /// topic of a detection type.
  std::string topic;
  /// For Detection2DArray topics (the image size is not in the message).
  VisionInput vision;
};

/// Throws core::InputError (file, message number, what) for an unknown
/// or ambiguous topic or a message that does not decode;
/// std::invalid_argument for a Detection2DArray topic without an image size
/// (vision_input_of); io::mcap::FormatError for a malformed file.
io::ReplayInput read_bag_replay_input(const std::filesystem::path& file, const BagInputOptions& options);

/// The Detection2DArray settings of a recorded topic: each flag given, else
/// what a confgate recording stored in the channel metadata
/// (confgate.image_width, .image_height, .class_id, .min_score). Throws
/// std::invalid_argument naming every missing flag when the image size is
/// known from neither.
VisionInput vision_input_of(const std::filesystem::path& file, const std::string& topic,
                            const io::mcap::Channel& channel, const VisionInput& flags);

/// True when `file` starts with the MCAP magic.
bool is_mcap_file(const std::filesystem::path& file);
/// Throws std::invalid_argument when `file` is named like a bag (.mcap, any
/// case) but does not start with the MCAP magic, quoting the bytes it starts
/// with (a git-lfs pointer, say), instead of letting it be read as a CSV.
void check_named_mcap_is_mcap(const std::filesystem::path& file);

}  // namespace confgate::node
