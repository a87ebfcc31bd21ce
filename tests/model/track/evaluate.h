#pragma once
// Scoring tracks against ground_truth/points.json: shared by the tracking
// test on a generated sequence and bench_track. Tracks and truth points are
// matched by index (track i was seeded at truth point i), never by nearest
// neighbour.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "model/scan/ground_truth.h"
#include "model/track/tracks.h"

namespace hf::track::testing {

// Per-track true errors, px, over the frames where the truth point is visible.
struct TrackTruth {
  std::vector<float> err;  // one per visible frame
  bool always_visible = true;
  float max_err() const { return err.empty() ? 0.0f : *std::max_element(err.begin(), err.end()); }
};

inline TrackTruth truth_of(const Track& t, const GroundTruthPoints& gt, int point) {
  TrackTruth r;
  for (size_t f = 0; f < gt.uv_px.size() && f < t.px.size(); ++f) {
    const auto& g = gt.uv_px[f][point];
    if (!g) {
      r.always_visible = false;
      continue;
    }
    r.err.push_back((t.px[f] - *g).norm());
  }
  return r;
}

inline float pct(std::vector<float> v, double q) {
  if (v.empty()) return 0.0f;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

// Area under the ROC curve of `score` for predicting `positive` (ties count
// half): the probability that a random positive scores above a random negative.
inline double roc_auc(const std::vector<float>& score, const std::vector<bool>& positive) {
  std::vector<size_t> idx(score.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return score[a] < score[b]; });
  double rank_sum = 0, npos = 0;
  for (size_t i = 0; i < idx.size();) {
    size_t j = i;
    while (j < idx.size() && score[idx[j]] == score[idx[i]]) ++j;
    double avg_rank = 0.5 * (i + 1 + j);  // 1-based ranks i+1..j
    for (size_t k = i; k < j; ++k)
      if (positive[idx[k]]) rank_sum += avg_rank, ++npos;
    i = j;
  }
  double nneg = static_cast<double>(score.size()) - npos;
  if (npos == 0 || nneg == 0) return 0.5;
  return (rank_sum - npos * (npos + 1) / 2) / (npos * nneg);
}

// The figures for auto tracks seeded at truth points.
struct AutoScore {
  int candidates = 0, unoccluded = 0, unoccluded_kept = 0, kept = 0;
  float median = 0, p95 = 0;  // true error over (kept track, visible frame), px
  double auc = 0.5;           // of the forward-backward error for "max true error > 1 px"
  int positives = 0;          // tracks with max true error > 1 px
  double survival() const { return unoccluded ? double(unoccluded_kept) / unoccluded : 0.0; }
};

// tracks[k] was seeded at truth point gt_index[k]. `error` picks the track's
// forward-backward error used for the AUC.
template <class ErrorOf>
AutoScore score_auto(const std::vector<Track>& tracks, const GroundTruthPoints& gt,
                     const std::vector<int>& gt_index, ErrorOf error) {
  AutoScore s;
  std::vector<float> kept_err, score;
  std::vector<bool> bad;
  for (size_t k = 0; k < tracks.size(); ++k) {
    const Track& t = tracks[k];
    TrackTruth tt = truth_of(t, gt, gt_index[k]);
    ++s.candidates;
    bool kept = t.status == TrackStatus::Kept;
    if (tt.always_visible) {
      ++s.unoccluded;
      s.unoccluded_kept += kept;
    }
    if (kept) {
      ++s.kept;
      kept_err.insert(kept_err.end(), tt.err.begin(), tt.err.end());
    }
    score.push_back(error(t));
    bad.push_back(tt.max_err() > 1.0f);
    s.positives += bad.back();
  }
  s.median = pct(kept_err, 0.5);
  s.p95 = pct(kept_err, 0.95);
  s.auc = roc_auc(score, bad);
  return s;
}

}  // namespace hf::track::testing
