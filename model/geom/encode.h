#pragma once
// One scan frame encoded in the mean-shape image space (paper section 3):
// landmarks lifted to 3D, shape-free texture, processed height image.
#include <opencv2/core.hpp>

#include "model/core/mesh.h"
#include "model/core/progress.h"
#include "model/geom/encoded_frame.h"
#include "model/geom/height.h"
#include "model/geom/height_process.h"
#include "model/geom/lift.h"
#include "model/geom/untangle.h"

namespace hf::geom {

struct EncodeOptions {
  LiftOptions lift;
  HeightOptions height;
  HeightProcessOptions process;
  // Heights relaxed where the rebuilt surface folds (untangle.h), after the
  // processing.
  UntangleOptions untangle;
  // The mean-shape mask (carry_mask of frame 0's mask.png), copied into every
  // encoded frame; empty: none.
  cv::Mat mask;
};

// The coarse vertices an encoding may move in 3D after their lift, where a
// coarse triangle is left turned over on the face (unturn_in_3d, lift.h):
// movable[i] for each (empty: none moves), and every vertex's position in a
// reference frame for their rigid proposals (empty: none).
struct Unturn3d {
  std::vector<char> movable;
  MatX3f reference;
};

// Wall-clock milliseconds of each step of one encode.
struct EncodeTimings {
  double lift_ms = 0, warp_ms = 0, scene_ms = 0, bake_ms = 0, process_ms = 0, total_ms = 0;
};

// Encodes one frame.
//   scan     the frame's mesh (mm, per-corner UVs)
//   texture  the frame's texture (CV_8UC3 BGR); its size converts UVs to pixels
//   px       #L x 2 the frame's landmark pixels (tracker output)
//   valid    #L tracked flags (empty: all tracked); lost landmarks are placed
//            from their neighbours (complete_landmarks) and flagged NotTracked
//   unturn   the vertices moved in 3D where their lift turns a coarse
//            triangle over (flagged OffScan)
// The topology and texel map are shared by all frames. Throws hf::Error on
// mismatched sizes or a mesh without UVs.
EncodedFrame encode_frame(const Mesh& scan, const cv::Mat& texture, const MatX2f& px,
                          const CoarseTopology& topology, const TexelMap& texel_map,
                          const EncodeOptions& options = {}, const ValidMask& valid = {},
                          EncodeTimings* timings = nullptr,
                          const Progress& progress = no_progress(), const Unturn3d& unturn = {});

}  // namespace hf::geom
