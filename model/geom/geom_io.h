#pragma once
// On-disk form of the geometry stage's results (an "encoded folder"), for the
// CLI's encode/regen commands and anyone who wants to look at them as pictures:
//   topology.json              CoarseTopology (triangles, mean shape, image placement)
//   frame_XXXX.json            shape3d (mm), px, per-landmark status, height scale/offset
//   frame_XXXX_texture.png     shape-free texture, 8-bit BGR
//   frame_XXXX_height.png      height, 16-bit: h_mm = offset_mm + scale_mm * value
//   frame_XXXX_missing.png     255 where no height was found before inpainting
//   mask.png                   mean-shape mask (once, when there is one)
// All files are written atomically.
#include <filesystem>

#include "model/geom/encoded_frame.h"

namespace hf::geom {

// The 16-bit height encoding: 1 um steps, +-32.767 mm.
constexpr float kHeightScaleMm = 0.001f;
constexpr float kHeightOffsetMm = -32.768f;

void write_topology(const std::filesystem::path& path, const CoarseTopology& topology);
// Throws hf::Error naming the file when it is missing or malformed.
CoarseTopology read_topology(const std::filesystem::path& path);

// Writes frame `enc.frame`'s files into `dir` (created if needed).
void write_encoded_frame(const std::filesystem::path& dir, const EncodedFrame& enc);
// Reads frame `frame` back from `dir` (texture as CV_32FC3 [0, 1], height
// CV_32FC1 mm, quantised to 1 um). Throws hf::Error naming the missing or
// malformed file.
EncodedFrame read_encoded_frame(const std::filesystem::path& dir, int frame);

}  // namespace hf::geom
