#include "model/track/edit.h"

#include <catch2/catch.hpp>

#include "model/core/error.h"
#include "model/track/track.h"
#include "tests/model/track/synthetic_warp.h"

using namespace hf::track;

namespace {

Tracks tracks_of(const testing::WarpSequence& seq, const Sequence& s,
                 const std::vector<Eigen::Vector2f>& pts) {
  TrackOptions o;
  Tracks t;
  t.num_frames = s.num_frames();
  t.image_width = s.size().width;
  t.image_height = s.size().height;
  t.tracks = track_candidates(s, pts, t.params, o);
  return t;
}

}  // namespace

TEST_CASE("correction by hand: a set landmark is locked and its neighbours re-tracked",
          "[track][edit]") {
  cv::Mat base = testing::random_texture(160, 13);
  auto seq = testing::warp_sequence(base, 12, {1.0, 0.6}, 0.5, 1.0);
  Sequence s(seq.frames, 3);
  std::vector<Eigen::Vector2f> pts{{70.0f, 80.0f}, {100.0f, 60.0f}};
  Tracks t = tracks_of(seq, s, pts);
  // Spoil frames 4..11 of landmark 0 as a failed track would.
  for (int f = 4; f < 12; ++f) t.tracks[0].px[f] += Eigen::Vector2f(6.0f, -4.0f);
  const Tracks original = t;

  TrackEditor ed(t, s);
  ed.set_landmark(0, 7, seq.apply(7, pts[0]));
  const Track& tr = ed.tracks().tracks[0];
  CHECK(tr.locks == std::vector<int>{7});
  CHECK(tr.px[7] == seq.apply(7, pts[0]));
  for (int f = 0; f < 12; ++f) {
    INFO("frame " << f);
    CHECK((tr.px[f] - seq.apply(f, pts[0])).norm() < 0.4f);
  }
  // Landmark 1 untouched.
  CHECK(ed.tracks().tracks[1].px == original.tracks[1].px);

  // A second lock; unlock the first: still consistent.
  ed.set_landmark(0, 10, seq.apply(10, pts[0]) + Eigen::Vector2f(0.2f, 0.0f));
  CHECK(ed.tracks().tracks[0].locks == std::vector<int>({7, 10}));
  CHECK(ed.tracks().tracks[0].px[10] == seq.apply(10, pts[0]) + Eigen::Vector2f(0.2f, 0.0f));
  ed.unlock(0, 7);
  CHECK(ed.tracks().tracks[0].locks == std::vector<int>{10});
  CHECK((ed.tracks().tracks[0].px[7] - seq.apply(7, pts[0])).norm() < 0.4f);

  // Undo all three edits, then redo one.
  CHECK(ed.undo());
  CHECK(ed.undo());
  CHECK(ed.tracks().tracks[0].locks == std::vector<int>{7});
  CHECK(ed.undo());
  CHECK_FALSE(ed.can_undo());
  CHECK(ed.tracks().tracks[0].px == original.tracks[0].px);
  CHECK(ed.tracks().tracks[0].locks.empty());
  CHECK(ed.redo());
  CHECK(ed.tracks().tracks[0].locks == std::vector<int>{7});
  CHECK(ed.can_redo());
  ed.set_landmark(1, 3, seq.apply(3, pts[1]));
  CHECK_FALSE(ed.can_redo());

  CHECK_THROWS_AS(ed.set_landmark(5, 3, {0, 0}), hf::Error);
  CHECK_THROWS_AS(ed.set_landmark(0, 12, {0, 0}), hf::Error);
}

TEST_CASE("correction by hand: weak frames where the re-tracked directions part, kept elsewhere",
          "[track][edit]") {
  cv::Mat base = testing::random_texture(160, 13);
  auto seq = testing::warp_sequence(base, 12, {1.0, 0.6}, 0.5, 1.0);
  Sequence s(seq.frames, 3);
  const std::vector<Eigen::Vector2f> pts{{70.0f, 80.0f}};
  Tracks t = tracks_of(seq, s, pts);
  // Already corrected at frame 7, and weak in frames 2 and 9.
  t.tracks[0].px[7] = seq.apply(7, pts[0]);
  t.tracks[0].locks = {7};
  t.tracks[0].weak_frames = {2, 9};
  {
    // A good correction at frame 10 re-tracks 8-11 only: frame 9 is sure
    // now, frame 2 (not re-tracked) stays weak.
    TrackEditor ed(t, s);
    ed.set_landmark(0, 10, seq.apply(10, pts[0]));
    CHECK(ed.tracks().tracks[0].weak_frames == std::vector<int>{2});
  }
  {
    // One 5 px off: tracked from 7 and back from 10, the two directions part
    // in frames 8 and 9.
    TrackEditor ed(t, s);
    ed.set_landmark(0, 10, seq.apply(10, pts[0]) + Eigen::Vector2f(5.0f, 0.0f));
    CHECK(ed.tracks().tracks[0].weak_frames == std::vector<int>{2, 8, 9});
  }
}
