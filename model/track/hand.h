#pragma once
// Tracking of hand-placed landmarks (mouth corners, lip and eyelid points):
// the paper's Downhill Simplex registration of a patch under a small local
// warp, which follows regions whose appearance changes fast. Each frame the
// warp (centre + 2x2 matrix A, mapping patch offsets x to centre + A x) that
// maximises a Gaussian-weighted NCC against the start frame's patch and the
// previous frame's (warped) patch is found by Nelder-Mead, initialised from
// the previous frame's warp and from a coarse-to-fine NCC translation search.
#include <Eigen/Core>
#include <vector>

#include "model/track/ncc.h"
#include "model/track/nelder_mead.h"

namespace hf::track {

// Texels at or below this grey level hold no surface: a scan's texture is
// near-black outside the captured region.
inline constexpr float kNoDataGrey = 12.0f;

enum class HandWarp {
  Translation,  // centre only (2 parameters)
  Similarity,   // centre, log-scale, rotation (4)
  Affine,       // centre and a full 2x2 matrix (6)
};

// Whether a landmark on a dark seam (the lip line at a mouth corner, an eye
// slit) is tracked with a crack in its patch: the two sides of the seam get
// their own offset (+-g/2, a 2-vector "gap"), so the patch follows lips that
// part; the landmark is the crack's middle (a mouth corner is midway between
// the lips: the commissure, which moves with both).
enum class HandSeam {
  Auto,  // a crack where frame 0 shows a dark seam ending at or passing through the landmark
  Off,   // never (one affine patch)
};

struct HandOptions {
  int patch_radius = 10;  // patch is (2r+1)^2 pixels of the start frame
  HandWarp warp = HandWarp::Affine;
  // Off by default: a real mouth's lips stay joined at the commissure and the
  // opening grows from the middle (lens-shaped), so the patch around a corner
  // deforms but does not crack. The crack follows only a commissure torn
  // apart (the opening's end a straight vertical edge), which the generator
  // produced before its jaw split faded toward the corners; on the lens-shaped
  // openings (realistic performance, seeds 201-203 and 301) the crack put the
  // corners 11-24 px off in the widest frames, one patch 2-6 px (one 22 px,
  // 3.5 px once re-locking came in).
  HandSeam seam = HandSeam::Off;
  // A seam: some ray from the landmark (seam_length px) darker than the
  // parallel rays seam_offset px to either side by at least this, in grey levels.
  float seam_contrast = 40.0f;
  float seam_length = 6.0f, seam_offset = 3.0f;
  float anchor_weight =
      0.5f;  // weight of the start frame's patch; 1 - this for the previous frame's
  float weak_threshold = 0.75f;  // frames whose score falls below are flagged weak
  float weak_disagreement =
      1.5f;                 // px: frames where forward and backward passes differ more are weak
  float smoothness = 0.5f;  // penalty weight on |A - A_previous|^2 (score units)
  // A second, narrow Gaussian weighting (sigma px) of the same samples, mixed
  // into the score with this weight: it keeps the landmark on the right side
  // of an edge that the wide patch cannot tell apart (the two lips at a
  // mouth corner move apart; the wide patch follows whichever lip has more
  // texture, the narrow one the edge's polarity at the point itself).
  // Not used for a landmark tracked with a crack (HandSeam).
  float fine_sigma = 2.5f;
  float fine_weight = 0.5f;
  // The narrow weights also fall off with the start frame's grey-level
  // difference from the landmark's own (adaptive support weights, Yoon &
  // Kweon 2006): grey levels; 0 = spatial weights only.
  float fine_grey_sigma = 20.0f;
  // Coarse translation search that gives the simplex its second start.
  TrackerParams coarse{21, 4, 3, UpdatePolicy::Previous};
  // Re-locking: each frame, the start frame's patch is also searched for over
  // +-radius * 2^(levels-1) px around the prediction; the track moves there
  // when the start frame's patch alone fits it better by relock_margin
  // (NCC) and that place is nearer the neighbouring tracks' motion (the
  // prior) than the track. search_radius 0: never.
  TrackerParams relock{21, 8, 4, UpdatePolicy::Fixed};
  float relock_margin = 0.1f;
  // ... and fits its new place at least this well: in the widest openings
  // a mouth corner's start patch fits nowhere well, and a re-lock there
  // went 14-45 px wrong (start patch fits 0.71 and 0.74; the re-locks that
  // brought a slipped corner back fitted 0.78-0.85; realistic seeds 201,
  // 203, 301, 303, 601).
  float relock_min_fit = 0.76f;
  // A landmark on a dark feature (its darkest texel within 2 px in the start
  // frame at least dark_contrast grey levels below its patch's median) keeps
  // to it where its passes part (keep_on_dark, track.h): in the widest
  // openings one pass carried a mouth corner down the lower lip's outer
  // edge onto light skin while the other stayed at the opening's end
  // (realistic seed 601, tracked as a build: 60.5 -> 7.9 px at worst).
  bool keep_on_dark = true;
  float dark_contrast = 30.0f;
  // ... and to its corner: where the passes part and both are still beside
  // the dark, the backward position is taken when its corner strength
  // (Shi-Tomasi, a Gaussian window of corner_sigma px at 512 px wide, in
  // proportion above) is corner_ratio times the forward one's. In the widest
  // openings a mouth corner's forward pass slid down the opening's side, an
  // edge (corner strength 65-300 against 1500-6000 at the true corner; seeds
  // 201 and 303 as a build 19.6 -> 2.7 and 2.9 px). 0: no corner test.
  float corner_ratio = 4.0f;
  float corner_sigma = 1.5f;
  NelderMeadOptions simplex{300, 1e-6, 1e-3};
};

// One hand landmark's pass, in pass order (element 0 is the start frame).
struct HandPass {
  std::vector<Eigen::Vector2f> px;    // texture pixels
  std::vector<float> score;           // combined weighted NCC in [-1, 1]; 1 at the start
  std::vector<Eigen::Matrix2f> warp;  // the local matrix A in each frame (identity at the start)
  std::vector<Eigen::Vector2f> gap;   // the seam's opening in each frame, px (zero without a seam)
  bool seam = false;                  // tracked with a crack along a seam
  float seam_contrast = 0.0f;         // the seam test's contrast at the start, grey levels
};

// Tracks each start[i] (position in frame `from`) to frame `to`, one frame at
// a time; points in parallel. Requires options.coarse.levels <= seq.max_levels().
// prior (optional): prior[i][f], a guess of point i in frame f (from the
// neighbouring automatic tracks), tried as one more start of the simplex.
std::vector<HandPass> track_hand_pass(
    const Sequence& seq, const std::vector<Eigen::Vector2f>& start, int from, int to,
    const HandOptions& options = {},
    const std::vector<std::vector<Eigen::Vector2f>>* prior = nullptr);

}  // namespace hf::track
