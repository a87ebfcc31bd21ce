#pragma once
// Tracking of hand-placed landmarks (mouth corners, lip and eyelid points):
// the paper's Downhill Simplex registration of a patch under a small local
// warp, which follows regions whose appearance changes fast. Each frame the
// warp (centre + 2x2 matrix A, mapping patch offsets x to centre + A x) that
// maximises a Gaussian-weighted NCC against the start frame's patch and the
// previous frame's (warped) patch is found by Nelder-Mead, initialised from
// the previous frame's warp and from a coarse-to-fine NCC translation search.
#include <vector>

#include <Eigen/Core>

#include "model/track/ncc.h"
#include "model/track/nelder_mead.h"

namespace hf::track {

enum class HandWarp {
  Translation,  // centre only (2 parameters)
  Similarity,   // centre, log-scale, rotation (4)
  Affine,       // centre and a full 2x2 matrix (6)
};

struct HandOptions {
  int patch_radius = 10;         // patch is (2r+1)^2 pixels of the start frame
  HandWarp warp = HandWarp::Affine;
  float anchor_weight = 0.5f;    // weight of the start frame's patch; 1 - this for the previous frame's
  float weak_threshold = 0.75f;  // frames whose score falls below are flagged weak
  float weak_disagreement = 1.5f;  // px: frames where forward and backward passes differ more are weak
  float smoothness = 0.5f;       // penalty weight on |A - A_previous|^2 (score units)
  // A second, narrow Gaussian weighting (sigma px) of the same samples, mixed
  // into the score with this weight: it keeps the landmark on the right side
  // of an edge that the wide patch cannot tell apart (the two lips at a
  // mouth corner move apart; the wide patch follows whichever lip has more
  // texture, the narrow one the edge's polarity at the point itself).
  float fine_sigma = 2.5f;
  float fine_weight = 0.5f;
  // The narrow weights also fall off with the start frame's grey-level
  // difference from the landmark's own (adaptive support weights, Yoon &
  // Kweon 2006): grey levels; 0 = spatial weights only.
  float fine_grey_sigma = 20.0f;
  // Coarse translation search that gives the simplex its second start.
  TrackerParams coarse{21, 4, 3, UpdatePolicy::Previous};
  NelderMeadOptions simplex{300, 1e-6, 1e-3};
};

// One hand landmark's pass, in pass order (element 0 is the start frame).
struct HandPass {
  std::vector<Eigen::Vector2f> px;  // texture pixels
  std::vector<float> score;         // combined weighted NCC in [-1, 1]; 1 at the start
  std::vector<Eigen::Matrix2f> warp;  // the local matrix A in each frame (identity at the start)
};

// Tracks each start[i] (position in frame `from`) to frame `to`, one frame at
// a time; points in parallel. Requires options.coarse.levels <= seq.max_levels().
std::vector<HandPass> track_hand_pass(const Sequence& seq, const std::vector<Eigen::Vector2f>& start,
                                      int from, int to, const HandOptions& options = {});

}  // namespace hf::track
