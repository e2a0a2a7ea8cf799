// Writes a PNG of a frame with its box, a heading compass and the gate's
// action. Lives in its own library (libconfgate_render.so, OpenCV's image
// codecs) that the CLI loads only for `confgate sim --render`, so every
// other command starts without those dependencies.
#pragma once

#include <cstddef>
#include <cstdint>

#include "confgate/sdk/detection_source.hpp"

extern "C" {

struct confgate_render_request {
  const confgate::sdk::ImageView* image;  // null: a grey canvas of the detection's image size
  const confgate::sdk::Detection* detection;
  double theta_hat;  // NaN if none
  int has_decision;  // 0 / 1
  int executed;      // 1 EXECUTE, 0 HOLD
  std::uint32_t hold_count;
  double command;    // issued heading when has_decision
  const char* file;  // PNG to write
};

/// 0 on success; otherwise a message in error.
int confgate_render_frame(const confgate_render_request* request, char* error, std::size_t error_size);

#define CONFGATE_RENDER_SYMBOL "confgate_render_frame"
typedef int (*confgate_render_fn)(const confgate_render_request*, char*, std::size_t);
}
