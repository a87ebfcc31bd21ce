#pragma once
// The NCC point tracker: templates registered frame to frame by normalised
// cross-correlation (TM_CCOEFF_NORMED) over a search window, coarse to fine
// on a Gaussian pyramid, with sub-pixel refinement of the peak. Works on
// images alone (no scan files), so it is tested on synthetic warps.
#include <Eigen/Core>
#include <algorithm>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "model/track/tracks.h"

namespace hf::track {

// Two conventions for a position in an image. Landmarks, tracks and ground
// truth (files, the GUI, TrackInput, Tracks) put pixel (c, r)'s centre at
// (c + 0.5, r + 0.5) (docs/design.md); the trackers sample with pixel
// centres on integers, as OpenCV does (Sequence, the NCC, affine and hand
// trackers, HeadFixedFrames). track_sequence, track_candidates and the
// edits (edit.h) convert at their boundary; everything they call is
// centred. Tracking a file position unconverted follows the point half a
// pixel right of and below it, and reports it as if it were the point: off
// by (J - I) (0.5, 0.5) where the skin around it stretches or turns by J
// (2.5 px at a temple that the head's pitch turned toward the cylinder,
// frame 0's texture stretched 4.4 times there).
inline Eigen::Vector2f to_centred(const Eigen::Vector2f& p, cv::Size size) {
  return {std::clamp(p.x() - 0.5f, 0.0f, static_cast<float>(size.width - 1)),
          std::clamp(p.y() - 0.5f, 0.0f, static_cast<float>(size.height - 1))};
}
inline Eigen::Vector2f from_centred(const Eigen::Vector2f& p) {
  return p + Eigen::Vector2f(0.5f, 0.5f);
}

// Grey Gaussian pyramids of every frame of a sequence, CV_8UC1 (uint8 keeps
// hundreds of 1024² frames in memory; interpolation is done in float).
// pyramid(f)[0] is frame f at full resolution, level l is 2^-l of it, and a
// point x at level 0 is x / 2^l at level l.
class Sequence {
 public:
  Sequence() = default;
  explicit Sequence(int max_levels) : max_levels_(max_levels) {}
  // Builds from frames: CV_8UC1, CV_8UC3 (BGR) or CV_32FC1 in [0, 255]; all
  // of one size.
  Sequence(const std::vector<cv::Mat>& frames, int max_levels);

  // Appends one frame (same types as above). Throws hf::Error when its size
  // differs from frame 0's.
  void add_frame(const cv::Mat& frame);

  int num_frames() const { return static_cast<int>(pyr_.size()); }
  int max_levels() const { return max_levels_; }
  cv::Size size() const { return pyr_.empty() ? cv::Size() : pyr_[0][0].size(); }
  const cv::Mat& level(int frame, int l) const { return pyr_.at(frame).at(l); }

  // Where a point at p in frame `from` is predicted in frame `to` (from +- 1)
  // by the dense motion between them: DIS optical flow (Kroeger et al. 2016)
  // on the pyramid level at most 640 px wide, computed for every pair of
  // consecutive frames, both ways, on first use (thread-safe; about 1 MB per
  // pair and direction). p itself when the motion prior is off or the frames
  // are not neighbours. The trackers start their searches there, so a point
  // that moves 15 px or more between frames (a jaw opening fast, a head
  // turn) is still inside their search windows.
  Eigen::Vector2f predict(int from, int to, const Eigen::Vector2f& p) const;
  // On by default; off: predict returns p (the tracker searches around the
  // previous position, as it did before the prior).
  void set_motion_prior(bool on);
  bool motion_prior() const { return motion_on_; }

 private:
  struct Motion;
  const Motion& motion() const;
  void reset_motion();
  int max_levels_ = 4;
  std::vector<std::vector<cv::Mat>> pyr_;
  bool motion_on_ = true;
  std::shared_ptr<Motion> motion_;  // computed lazily; reset when frames are added
};

// Converts a frame to CV_8UC1 grey (BGR, grey, or float in [0, 255]).
cv::Mat to_grey_u8(const cv::Mat& frame);

// One pass of one point: its position and match score in every frame of the
// pass, in pass order (element 0 is the start frame).
struct PassTrack {
  std::vector<Eigen::Vector2f> px;  // texture pixels
  std::vector<float> score;         // NCC in [-1, 1]; 1 at the start frame
};

// Tracks points from frame `from` to frame `to` (either direction, one frame
// at a time) with `params`. start[i] is point i's position in `from`; the
// template is taken there. Points run in parallel (TBB). Requires
// params.levels <= seq.max_levels() and from, to in range.
std::vector<PassTrack> track_pass(const Sequence& seq, const std::vector<Eigen::Vector2f>& start,
                                  int from, int to, const TrackerParams& params);

// How a round trip's positions are finished after the NCC passes.
enum class Refinement {
  // Every forward and backward position (frames 1..N-1, and where the
  // backward pass came back to in frame 0) is re-registered by an affine warp
  // (gain and bias projected out) of the frame-0 patch, inverse-compositional
  // Gauss-Newton from the NCC position (Baker & Matthews 2004): where
  // the skin stretches or shears inside the template, NCC's translation-only
  // match is biased the same way in both passes (the round trip cannot see
  // it); the warp removes most of that bias, and how far it had to move the
  // point measures how much the NCC match could be trusted.
  Affine,
  None,  // the NCC positions as they are
};

struct RoundTripOptions {
  Refinement refinement = Refinement::Affine;
  // Side of the frame-0 patch the affine refinement registers (odd), whatever
  // the tracker's template. 15 px chosen on seeds 7 and 8: of 11..27, the
  // lowest median true error (0.097 / 0.088 px over all tracks) with p95 and
  // AUC near the best; 21 and 27 have longer tails (p95 0.74 / 0.64 and 0.88
  // / 0.80 px), 11 and 13 a higher median (0.10-0.11 px). It used to grow to
  // the tracker's template: where the search picks 21 px (realistic seeds
  // 202, 203, 301), 15 px instead gave AUC 0.860 / 0.898 / 0.950 -> 0.850 /
  // 0.914 / 0.969, survival +0.4 to +2.2 points, and 18 % more frames/s.
  int warp_template_size = 15;
};

// Forward-backward tracking of points seeded in frame 0: forward 0..N-1,
// then backward N-1..0 starting where the forward pass ended, both refined
// (RoundTripOptions).
struct RoundTrip {
  // Frame order 0..N-1 (the backward pass re-indexed). Refined positions
  // when refinement is Affine; the scores are the NCC passes'.
  std::vector<PassTrack> forward;
  std::vector<PassTrack> backward;
  std::vector<float> round_trip_error;  // |NCC backward[0] - start|, px (the paper's round trip)
  std::vector<float> fb_error;          // max_f |forward[f] - backward[f]|, px
  // max_f |forward[f] - NCC forward[f]|, px: how far the affine refinement
  // moved the NCC match (0 without refinement). Large where the template
  // deforms or the match is ambiguous.
  std::vector<float> warp_error;
  // Per point, per frame: how far the refinement moved the forward and the
  // backward pass's match there (2 px where it failed; 0 without
  // refinement): local evidence of where along the sequence each pass went
  // wrong, independent of the other pass. Frame 0 of the forward pass: 0.
  std::vector<std::vector<float>> forward_move, backward_move;
};

RoundTrip track_round_trip(const Sequence& seq, const std::vector<Eigen::Vector2f>& start,
                           const TrackerParams& params, const RoundTripOptions& options = {});

// Registers the size x size patch of `from` centred at p_from (both CV_8UC1)
// in `to` under an affine warp, gain and bias: inverse-compositional
// Gauss-Newton on sum_x |I_to(A x + c) - (g T(x) + b)|^2 over the centre c and
// the 2x2 A, from c = start, A = identity, with g and b fitted in closed form
// (at most `iterations` steps). Returns the refined centre, or nullopt when it
// moved more than `max_shift` px from start, the warp degenerated, or the
// patch is flat or textured along one direction only. Exposed for tests.
std::optional<Eigen::Vector2f> register_affine(const cv::Mat& from, const Eigen::Vector2f& p_from,
                                               const cv::Mat& to, const Eigen::Vector2f& start,
                                               int size = 15, float max_shift = 2.0f,
                                               int iterations = 10);

// One coarse-to-fine step: registers the template of frame `from` at `p_from`
// (params.template_size, every level) in frame `to`, starting the search at
// `pred`. Returns the position in `to` and writes the NCC there to *score.
Eigen::Vector2f track_step(const Sequence& seq, int from, const Eigen::Vector2f& p_from, int to,
                           const Eigen::Vector2f& pred, const TrackerParams& params, float* score);

// Registers the template `templ` (float, odd square) in `image` around
// `centre` (integer search over +-radius, then sub-pixel refinement by a
// parabola fit, re-centred by bilinear resampling until the step is below
// 0.02 px). Returns the refined position and writes the NCC there to *score.
// Exposed for tests.
Eigen::Vector2f register_template(const cv::Mat& image, const cv::Mat& templ,
                                  const Eigen::Vector2f& centre, int radius, float* score,
                                  bool subpixel = true);

}  // namespace hf::track
