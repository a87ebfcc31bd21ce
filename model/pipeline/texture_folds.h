#pragma once
// The coarse triangles that turn over in the texture, frame by frame, as the
// build meets them (model/pipeline/build.cpp, step 2): landmarks filled from
// their neighbours there may be moved back (geom::unfold_coarse_frame),
// matched and hand-placed positions never, so the triangles left turned are
// where a person should correct the landmarks. The build counts them; the
// landmark editor marks their frames and draws them.
#include <string>
#include <vector>

#include "model/geom/encoded_frame.h"
#include "model/track/tracks.h"

namespace hf::pipeline {

// Which of `num_vertices` coarse vertices the unfolding may move in `frame`:
// the automatic landmarks (kept[i], i < kept.size()) in their weak frames,
// unless a person locked them there. Steiner vertices (i >= kept.size())
// follow the landmarks and are never moved themselves.
std::vector<char> unfold_movable(const std::vector<const track::Track*>& kept, int frame,
                                 int num_vertices);

struct TextureFolds {
  // Per frame of the tracks, the coarse triangles left turned over: indices
  // into topology.triangles, ascending.
  std::vector<std::vector<int>> triangles;
  std::vector<int> frames;  // the frames with any, ascending
  // Per coarse vertex, the index of its track in Tracks::tracks (-1: a
  // Steiner vertex), to draw the triangles.
  std::vector<int> track_of_vertex;
};

// What the build's unfolding in the texture leaves turned over in every
// frame of `tracks`. `names` are the model's coarse vertex names
// (AppearanceModel::landmark_names); each landmark is the kept track of that
// name. Triangles with a Steiner vertex are not judged (its weights live in
// the build cache). Throws hf::Error when a landmark of the model has no
// kept track of that name or lacks frames (the tracks changed since the
// build: rebuild).
TextureFolds texture_folds(const track::Tracks& tracks, const geom::CoarseTopology& topology,
                           const std::vector<std::string>& names);

}  // namespace hf::pipeline
