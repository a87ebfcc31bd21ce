// Head poses from the scans and the head-fixed textures (issue 14), against
// the generator's truth.
#include "model/track/head_pose.h"

#include <catch2/catch.hpp>

#include "model/scan/ground_truth.h"
#include "model/scan/scan_folder.h"
#include "model/synth/performance.h"
#include "model/synth/synth.h"
#include "model/track/head_fixed.h"
#include "model/track/scan_input.h"
#include "tests/helpers.h"

using namespace hf;

TEST_CASE(
    "head pose: the scans' rigid motion is found within half a millimetre, and head-fixed frames "
    "map back to "
    "the truth",
    "[track][head]") {
  static const test::TempDir tmp("head_pose");
  const auto dir = tmp.path() / "scan";
  synth::Options so;
  so.frames = 24;
  so.texture_size = 256;
  so.vertices = 6000;
  so.seed = 12;
  so.performance = synth::PerformanceKind::Real;
  synth::generate(dir, so);
  const std::vector<synth::FrameState> perf =
      synth::make_performance(24, 12, synth::PerformanceKind::Real, 30.0);
  ScanFolder folder(dir);
  track::ScanTrackingInput in = track::read_for_tracking(folder);
  REQUIRE(in.input.head_fixed);
  const track::HeadFixedFrames& hf = *in.input.head_fixed;
  REQUIRE(hf.num_frames() == 24);
  float worst = 0, moved = 0;
  for (int f = 1; f < 24; ++f) {
    // Truth, frame f -> frame 0: p0 = R^T (p - pivot - t) + pivot.
    const synth::Pose& P = perf[f].pose;
    for (const Eigen::Vector3f& probe :
         {Eigen::Vector3f(0, 20, 95), Eigen::Vector3f(40, 0, 70), Eigen::Vector3f(-40, 40, 75)}) {
      const Eigen::Vector3f truth = P.R.transpose() * (probe - P.pivot - P.t) + P.pivot;
      worst = std::max(worst, (hf.poses()[f].apply(probe) - truth).norm());
      moved = std::max(moved, (probe - truth).norm());
    }
  }
  INFO("worst probe error " << worst << " mm, the head moved up to " << moved << " mm");
  CHECK(moved > 10.0f);  // the head really moved
  CHECK(worst < 0.6f);
  // A forehead material point stays near its frame-0 pixel in the head-fixed
  // frames: mapped back, it lands on its true pixel.
  const GroundTruthPoints gt = read_ground_truth_points(dir / "ground_truth" / "points.json");
  std::vector<float> err;
  for (size_t i = 0; i < gt.names.size(); ++i) {
    if (gt.names[i] != "nose_bridge" && gt.names[i] != "brow_left_outer" &&
        gt.names[i] != "nose_tip")
      continue;
    for (int f = 1; f < 24; ++f) {
      if (!gt.uv_px[0][i] || !gt.uv_px[f][i]) continue;
      err.push_back((hf.to_texture(f, *gt.uv_px[0][i]) - *gt.uv_px[f][i]).norm());
    }
  }
  REQUIRE(err.size() > 30);
  std::sort(err.begin(), err.end());
  INFO("median " << err[err.size() / 2] << " px, worst " << err.back() << " px");
  CHECK(err[err.size() / 2] < 0.6f);
  CHECK(err.back() < 2.0f);
  // The inverse map: a texture pixel back to the head-fixed pixel that shows
  // it (at the same points).
  float inverse = 0;
  for (size_t i = 0; i < gt.names.size(); ++i) {
    if (gt.names[i] != "nose_bridge" && gt.names[i] != "brow_left_outer" &&
        gt.names[i] != "nose_tip")
      continue;
    const Eigen::Vector2f q = *gt.uv_px[0][i];
    for (int f = 1; f < 24; ++f)
      inverse = std::max(inverse, (hf.to_head_fixed(f, hf.to_texture(f, q)) - q).norm());
  }
  CHECK(inverse < 0.05f);

  // The tracking stage on these frames: the hand landmarks tracked in the
  // textures (the default) or head-fixed end up in the textures either way,
  // on their true pixels (measured: median 0.76 / 0.73 px, p95 2.0 / 1.6 px;
  // the head moves many pixels here: a track left in the other frame, or
  // mapped twice, would be that far off).
  REQUIRE(!in.input.hand.empty());
  track::TrackOptions o;
  o.target_count = 40;
  for (bool in_texture : {true, false}) {
    o.hand_in_texture = in_texture;
    const track::TrackResult r = track::track_sequence(in.sequence, in.input, o);
    std::vector<float> e;
    for (const track::Track& t : r.tracks.tracks) {
      if (t.kind != track::LandmarkKind::Hand) continue;
      const auto it = std::find(gt.names.begin(), gt.names.end(), t.name);
      REQUIRE(it != gt.names.end());
      const size_t i = static_cast<size_t>(it - gt.names.begin());
      for (int f = 1; f < 24; ++f)
        if (gt.uv_px[f][i]) e.push_back((t.px[f] - *gt.uv_px[f][i]).norm());
    }
    REQUIRE(e.size() > 100);
    std::sort(e.begin(), e.end());
    INFO((in_texture ? "in the textures" : "head-fixed")
         << ": hand landmarks median " << e[e.size() / 2] << " px, p95 " << e[e.size() * 95 / 100]);
    CHECK(e[e.size() / 2] < 1.0f);
    CHECK(e[e.size() * 95 / 100] < 2.5f);
  }
}
