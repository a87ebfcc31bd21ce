#pragma once
// The tracking stage (paper section 3.1): candidate landmarks seeded on frame
// 0 are tracked forward 1..N-1 and back by the NCC tracker; the round trip
// rejects the unreliable ones and chooses the tracker's parameters for the
// sequence; hand-placed landmarks are tracked by Nelder-Mead and always kept;
// the survivors are thinned to a well-spread set.
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "model/core/progress.h"
#include "model/scan/landmarks.h"
#include "model/track/hand.h"
#include "model/track/ncc.h"
#include "model/track/seed.h"
#include "model/track/tracks.h"

namespace hf::track {

// Which forward-backward error rejects a candidate and drives the search.
enum class ErrorMeasure {
  RoundTrip,           // |start - end| at frame 0 after 0..N-1..0 (the paper's)
  MaxForwardBackward,  // max over frames |forward - backward| (also catches errors mid-way)
  // max(MaxForwardBackward, RoundTrip::warp_error): also sees the bias both
  // passes share where the skin deforms inside the template (how far the
  // affine refinement had to move the NCC match).
  ForwardBackwardAndWarp,
};

// The tracker's parameters chosen per sequence by minimising a quantile of
// the forward-backward error over a grid of settings, on a subset of candidates.
struct ParameterSearch {
  bool enabled = true;
  std::vector<int> template_sizes{11, 15, 21};
  std::vector<std::pair<int, int>> levels_and_radius{{2, 6}, {3, 4}};  // levels, coarsest radius
  std::vector<UpdatePolicy> policies{UpdatePolicy::Fixed, UpdatePolicy::Previous,
                                     UpdatePolicy::Anchored};
  int subset = 150;       // candidates tracked per setting (an even stride through all)
  double quantile = 0.8;  // of the error over the subset, minimised
};

enum class Thinning { Spacing, None };

struct TrackOptions {
  SeedOptions seeding;
  TrackerParams params;  // used as is when the search is disabled
  ParameterSearch search;
  RoundTripOptions round_trip;  // the affine refinement of both passes
  ErrorMeasure measure = ErrorMeasure::ForwardBackwardAndWarp;
  float max_error = 1.5f;  // px: candidates whose error (by `measure`) is above are rejected (1.5:
                           // survival 80-82 %, p95 0.32-0.36 px on seeds 7, 8)
  Thinning thinning = Thinning::Spacing;
  int target_count = 100;        // auto + hand landmarks after thinning
  float weak_auto_score = 0.7f;  // auto frames whose NCC is below are listed as weak
  // A candidate whose error is above max_error in at most this fraction of
  // the frames (its patch occluded or disoccluded for a while: the lips
  // parting, skin folding at a mouth corner) is kept rather than rejected:
  // those frames are filled from the neighbouring tracks' motion (fitted to
  // the track where it is good on either side) and listed as weak, and its
  // error is that of its good frames. 0: any bad frame rejects (the paper's rule).
  // Coverage of the final set (seeded candidates only): no texel of the
  // seeding region (frame 0's face less mask.png, a template away from its
  // edge) is farther from a landmark on frame 0 than this (px of a 512 px
  // texture, scaled with the texture) or the set's mean spacing
  // sqrt(region area / target_count), whichever is larger. Where the final set leaves one, the
  // nearest candidate joins, a rejected one moving with its neighbours in its
  // bad frames (listed weak). 0: off.
  float coverage_px = 24.0f;
  // Border landmarks (seeded candidates only): points along the face's edge,
  // this many px in (of any texture size), the coverage reach apart, that move
  // with their kept neighbours and are weak in every frame but 0, so that the
  // coarse mesh reaches the edge of the scanned face (docs/tracking.md). 0: off.
  float border_px = 3.0f;
  // Slips (a track off its skin for a frame or two while both passes agree,
  // which the round trip cannot see): the rejecting error is at least this
  // times the track's slip_error, how far its acceleration departs from its
  // neighbours' (tracks.h), in px at any texture size like the other errors
  // (scaled with the texture, 512 / width, it kept 2.6-3.8 % more of the true
  // points at 1024^2 but lost a mouth corner on seed 402). Judged after the
  // gap fills and the hand tracks, which it leaves as they were: it changes
  // which candidates are kept, not the fills. 0: off, the default: at 1 it
  // lifts the gentle seeds' ROC AUC over 0.9 (1001: 0.872 -> 0.934), but the
  // models built from its tracks fold more (seed 601: 9.7 -> 13.1 folded
  // edges a frame; 202, judged before the fills: 16.9 -> 20.8) and 601's
  // surface error rose (0.56 -> 0.85 mm RMS): the coarse mesh's landmarks
  // near the mouth change (docs/tracking.md, section 3b). At 0.6 (rejected
  // above a departure of 2.5 px, ranked below it) the gentle AUCs pass 0.9
  // too (0.913, 0.907) and the realistic seeds lose 0-2 % of their true
  // points, but the models still fold more (201: 6.6 -> 8.3 a frame, 8 -> 19
  // frames above their clean surface; 601's worst frame 150 -> 304).
  float slip_weight = 0.0f;
  float max_gap_fraction = 0.3f;  // 0.3 on seeds 201-203 of the realistic performance (survival
                                  // 64-78 %, p95 1.04-1.08 px)
  HandOptions hand;
  // With head-fixed frames: the hand landmarks are tracked in the frames'
  // own textures (their prior, the automatic tracks, mapped there), not in
  // the head-fixed ones. The head-fixed map is frame 0's surface moved
  // rigidly: where the face is not rigid (the jaw, the chin at the capture's
  // edge) or frame 0's surface is not the face (an eye's filled hole) it
  // tears and smears a patch that the hand tracker, following one landmark
  // with nothing to reject it, cannot survive (seed 402 at 1024²: chin 67 px,
  // an eye corner 4 px off from frame 1 on; in the textures 0.6 and 0.7 px).
  bool hand_in_texture = true;
};

class HeadFixedFrames;

// What the stage is given: frames and everything known on frame 0.
struct TrackInput {
  cv::Mat region;  // CV_8UC1 on frame 0, 255 = the scan covers it (empty: the whole image)
  cv::Mat mask;    // CV_8UC1, 255 = leave out (mask.png); may be empty
  std::vector<Landmark> hand;                       // hand-placed on frame 0 (landmarks.json)
  std::optional<std::vector<Landmark>> candidates;  // given candidates instead of seeding
  // The same frames with the head's rigid motion removed (head_fixed.h):
  // when given, the automatic trackers run there (the hand tracker too
  // unless TrackOptions::hand_in_texture) and the tracks are mapped back to
  // the frames' own textures. Its frame count and size are the sequence's.
  std::shared_ptr<const HeadFixedFrames> head_fixed;
};

struct SearchRow {
  TrackerParams params;
  double statistic = 0.0;  // the quantile of the error, px
};

struct TrackReport {
  int candidates = 0, survivors = 0, hand = 0, final_count = 0;
  int gapped = 0;  // survivors kept through a few bad frames (TrackOptions::max_gap_fraction)
  int coverage_added =
      0;  // candidates added to the final set for coverage (TrackOptions::coverage_px)
  int border_added = 0;      // border landmarks (TrackOptions::border_px)
  int border_uncovered = 0;  // border points left out: off the scan in some frame
  float error_p50 = 0, error_p80 = 0, error_p95 = 0;  // over all candidates, px, by `measure`
  TrackerParams chosen;
  std::vector<SearchRow> search;  // one row per setting tried (empty when disabled)
  int weak_hand_frames = 0;
  double seconds = 0.0;
};

struct TrackResult {
  Tracks tracks;      // hand landmarks first, then the thinned survivors
  Tracks candidates;  // hand landmarks, then every candidate in input order (kept or rejected)
  TrackReport report;
};

// Runs the stage on a sequence (at least 1 frame; 5 pyramid levels are
// enough for every setting). Throws hf::Error when a hand landmark or given
// candidate lies outside the image, or nothing can be seeded.
TrackResult track_sequence(const Sequence& seq, const TrackInput& input,
                           const TrackOptions& options = {},
                           const Progress& progress = no_progress());

// Tracks auto candidates forward and back with fixed parameters and fills
// tracks (kind Auto) with their forward positions, scores, errors and status.
std::vector<Track> track_candidates(const Sequence& seq, const std::vector<Eigen::Vector2f>& start,
                                    const TrackerParams& params, const TrackOptions& options);

// Fills the gap frames of `tracks` (gaps[i]: sorted frames of track i to fill;
// empty: none) from the motion of the other tracks near it on frame 0 that
// are good in that frame (not a gap, not weak; an affine field fitted to
// the 8 nearest, as neighbour_motion), corrected to meet the track
// where it is good before and after each gap. With `seq` (its motion prior
// on), the sequence's dense motion chained forward from the good frame
// before each gap and backward from the one after it is the other fill; of
// the two, the one whose forward and backward estimates agree better is
// used (the neighbours lag where the whole region is in gaps at once, the
// jaw dropping fast; the dense motion is lost on new texture), and each
// filled track's error becomes at least that disagreement. Exposed for tests.
void fill_gaps(std::vector<Track>& tracks, const std::vector<std::vector<int>>& gaps,
               const Sequence* seq = nullptr);

// Slips (TrackOptions::slip_weight): sets every track's slip_error, raises
// its error to slip_weight times it, and rejects the kept tracks that are
// then above max_error (their gaps, if any, cleared; the frames where they
// slip, with their gaps, in rejected_bad). Tracks are candidates, all of one
// length, in the frames where they are judged (track_sequence: the
// textures); gaps[i] (optional) are track i's frames not to judge nor be
// guided by. Exposed for tests.
void reject_slips(std::vector<Track>& tracks, std::vector<std::vector<int>>* gaps,
                  std::vector<std::vector<int>>* rejected_bad, const TrackOptions& options);

// A landmark carried off the capture in a frame (onto a texel at or below
// kNoDataGrey of that frame's texture: an automatic track filled through a
// gap while the jaw drops past the capture's lower edge) is put back on the
// nearest captured texel within 48 px, 2 px in, and the frame listed weak:
// lifted to 3D there, not extrapolated past the scan's edge (a flap under
// the chin). Frames 1 on; track_sequence applies it to the final set, in
// the textures. Exposed for tests.
void hold_on_capture(Track& t, const Sequence& seq);

// Tracks hand landmarks forward and back (Nelder-Mead); kind Hand, always kept.
// prior (optional): per landmark, a guess in every frame (track_hand_pass).
std::vector<Track> track_hand_landmarks(
    const Sequence& seq, const std::vector<Eigen::Vector2f>& start, const HandOptions& options,
    const std::vector<std::vector<Eigen::Vector2f>>* prior = nullptr);

// A hand landmark on a dark feature (HandOptions::keep_on_dark: a mouth
// corner at the end of the lips' dark line or of the opening, an eye corner
// at the slit, a brow) stays beside it: the frames where its forward pass
// `fwd` has left the feature and its backward pass `bwd` (both in frame
// order, centred, ncc.h) has not, which track_hand_landmarks takes from the
// backward pass. In such a frame the passes part by more than
// weak_disagreement, the backward position has a texel within 2 px nearly
// as dark as the landmark's darkest in frame 0 (within a quarter of the
// contrast: the median of its start patch less that darkest, at least
// dark_contrast), and the forward position's darkest is lighter than the
// backward one's by more than that quarter. Or both are still beside it,
// and the backward position is at its corner while the forward one has slid
// along its edge (HandOptions::corner_ratio: the Shi-Tomasi corner strength
// there that many times the forward one's). Exposed for tests.
std::vector<int> keep_on_dark(const Sequence& seq, const Eigen::Vector2f& start,
                              const std::vector<Eigen::Vector2f>& fwd,
                              const std::vector<Eigen::Vector2f>& bwd, const HandOptions& options);

// Where the motion of the kept tracks near p0 (on frame 0) carries it in
// every frame: their displacements from frame 0 (the 8 nearest that are good
// in that frame, not weak; nearer ones weighted more) fitted by an affine
// field around p0, so turns and stretches of the skin are followed.
std::vector<Eigen::Vector2f> neighbour_motion(const std::vector<Track>& tracks,
                                              const Eigen::Vector2f& p0);

// The value quantile q in [0, 1] of v (nearest rank); 0 for an empty v.
float quantile(std::vector<float> v, double q);

}  // namespace hf::track
