#include "model/track/edit.h"

#include <algorithm>

#include "model/core/error.h"

namespace hf::track {

namespace {

void check(const Tracks& t, int index, int frame, const Sequence& seq) {
  if (index < 0 || index >= static_cast<int>(t.tracks.size()))
    throw Error("landmark " + std::to_string(index) + " does not exist (the tracks have " +
                std::to_string(t.tracks.size()) + ")");
  if (frame < 0 || frame >= t.num_frames)
    throw Error("frame " + std::to_string(frame) + " is out of range: the tracks have " +
                std::to_string(t.num_frames) + " frames");
  if (seq.num_frames() != t.num_frames)
    throw Error("the tracks have " + std::to_string(t.num_frames) + " frames but the sequence " +
                std::to_string(seq.num_frames()) +
                "; open the scan folder the tracks were made on");
}

struct Pass {
  std::vector<Eigen::Vector2f> px;
  std::vector<float> score;
};

// One pass from `start` (the tracks' convention; the trackers' inside, ncc.h).
Pass run(const Track& tr, const Tracks& t, const Sequence& seq, int from, int to,
         const Eigen::Vector2f& start, const EditOptions& o) {
  const Eigen::Vector2f centred = to_centred(start, seq.size());
  Pass out;
  if (tr.kind == LandmarkKind::Hand) {
    HandOptions h = o.hand;
    h.coarse.levels = std::min(h.coarse.levels, seq.max_levels());
    HandPass p = track_hand_pass(seq, {centred}, from, to, h)[0];
    out = {p.px, p.score};
  } else {
    TrackerParams p = t.params;
    p.levels = std::min(p.levels, seq.max_levels());
    PassTrack r = track_pass(seq, {centred}, from, to, p)[0];
    out = {r.px, r.score};
  }
  for (Eigen::Vector2f& q : out.px) q = from_centred(q);
  return out;
}

// Re-tracks track `index` over [a, b] from the anchor a (and b, when b is an
// anchor too: both directions, blended linearly). The frames it moves are
// marked in redone, and those where the two directions part by more than
// the hand tracker's weak_disagreement in parted.
void retrack(Tracks& t, int index, int a, int b, bool b_is_anchor, const Sequence& seq,
             const EditOptions& o, std::vector<char>& redone, std::vector<char>& parted) {
  Track& tr = t.tracks[index];
  if (b <= a) return;
  Pass fwd = run(tr, t, seq, a, b, tr.px[a], o);
  if (!b_is_anchor) {
    for (int f = a + 1; f <= b; ++f) {
      tr.px[f] = fwd.px[f - a];
      tr.confidence[f] = std::clamp(fwd.score[f - a], -1.0f, 1.0f);
      redone[f] = 1;
    }
    return;
  }
  Pass bwd = run(tr, t, seq, b, a, tr.px[b], o);  // bwd.px[k] is frame b - k
  for (int f = a + 1; f < b; ++f) {
    float w = static_cast<float>(f - a) / static_cast<float>(b - a);
    tr.px[f] = (1.0f - w) * fwd.px[f - a] + w * bwd.px[b - f];
    tr.confidence[f] =
        std::clamp((1.0f - w) * fwd.score[f - a] + w * bwd.score[b - f], -1.0f, 1.0f);
    redone[f] = 1;
    parted[f] = (fwd.px[f - a] - bwd.px[b - f]).norm() > o.hand.weak_disagreement;
  }
}

// Re-tracks around `frame`: from the anchor before it to the anchor after it.
void retrack_around(Tracks& t, int index, int frame, const Sequence& seq, const EditOptions& o) {
  Track& tr = t.tracks[index];
  const int last = t.num_frames - 1;
  std::vector<int> anchors{0};
  for (int l : tr.locks)
    if (l != 0) anchors.push_back(l);
  int prev = -1, next = -1;  // nearest anchors strictly before / after `frame`
  for (int x : anchors) {
    if (x < frame) prev = x;
    if (x > frame && next < 0) next = x;
  }
  std::vector<char> redone(t.num_frames, 0), parted(t.num_frames, 0);
  auto to_next = [&](int from) {
    if (next >= 0)
      retrack(t, index, from, next, true, seq, o, redone, parted);
    else
      retrack(t, index, from, last, false, seq, o, redone, parted);
  };
  if (frame == 0 || tr.locked(frame)) {  // `frame` is an anchor: both sides
    if (prev >= 0) retrack(t, index, prev, frame, true, seq, o, redone, parted);
    to_next(frame);
  } else {  // `frame` was unlocked: the whole segment across it
    to_next(prev);
  }
  // Weak frames: on the re-tracked frames, a low confidence or the two
  // directions parting; elsewhere as they were. A locked frame never is.
  const float thr = tr.kind == LandmarkKind::Hand ? o.hand.weak_threshold : 0.7f;
  std::vector<int> weak;
  for (int f = 0; f <= last; ++f) {
    if (tr.locked(f)) continue;
    const bool was = std::binary_search(tr.weak_frames.begin(), tr.weak_frames.end(), f);
    if (redone[f] ? tr.confidence[f] < thr || parted[f] : was) weak.push_back(f);
  }
  tr.weak_frames = weak;
}

}  // namespace

void set_landmark(Tracks& t, int index, int frame, const Eigen::Vector2f& pos, const Sequence& seq,
                  const EditOptions& o) {
  check(t, index, frame, seq);
  Track& tr = t.tracks[index];
  tr.px[frame] = pos;
  tr.confidence[frame] = 1.0f;
  if (!tr.locked(frame))
    tr.locks.insert(std::upper_bound(tr.locks.begin(), tr.locks.end(), frame), frame);
  retrack_around(t, index, frame, seq, o);
}

void unlock_landmark(Tracks& t, int index, int frame, const Sequence& seq, const EditOptions& o) {
  check(t, index, frame, seq);
  Track& tr = t.tracks[index];
  auto it = std::find(tr.locks.begin(), tr.locks.end(), frame);
  if (it == tr.locks.end()) return;
  tr.locks.erase(it);
  if (frame == 0) return;  // frame 0 stays the seed anchor
  retrack_around(t, index, frame, seq, o);
}

void TrackEditor::set_landmark(int index, int frame, const Eigen::Vector2f& pos) {
  Tracks before = tracks_;
  hf::track::set_landmark(tracks_, index, frame, pos, *seq_, options_);
  undo_.push_back(std::move(before));
  redo_.clear();
}

void TrackEditor::unlock(int index, int frame) {
  Tracks before = tracks_;
  unlock_landmark(tracks_, index, frame, *seq_, options_);
  undo_.push_back(std::move(before));
  redo_.clear();
}

bool TrackEditor::undo() {
  if (undo_.empty()) return false;
  redo_.push_back(std::move(tracks_));
  tracks_ = std::move(undo_.back());
  undo_.pop_back();
  return true;
}

bool TrackEditor::redo() {
  if (redo_.empty()) return false;
  undo_.push_back(std::move(tracks_));
  tracks_ = std::move(redo_.back());
  redo_.pop_back();
  return true;
}

}  // namespace hf::track
