#pragma once
// A picture of the tracks for a person to judge: a contact sheet of frames
// with every landmark drawn where it was tracked, coloured by its
// forward-backward error (green 0, yellow half the threshold, red at or above
// it), rejected candidates as grey crosses, hand landmarks as labelled
// squares (magenta in frames flagged weak), and each landmark's trail over
// the previous frames.
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "model/track/tracks.h"

namespace hf::track {

struct PreviewOptions {
  std::vector<int> frames;  // frames to draw; empty: up to 4 spread over the sequence
  int columns = 2;          // of the contact sheet
  int trail = 8;            // frames of trail drawn behind each landmark (0: none)
  int max_side = 1024;      // each tile is scaled down to at most this many pixels a side
};

// Colour (BGR) of an error e against threshold t.
cv::Scalar error_colour(float e, float t);

// Draws the contact sheet; `texture(f)` returns frame f's texture (CV_8UC3
// BGR, the tracks' image size). Returns CV_8UC3.
cv::Mat draw_preview(const Tracks& tracks, const std::function<cv::Mat(int)>& texture,
                     const PreviewOptions& options = {});

}  // namespace hf::track
