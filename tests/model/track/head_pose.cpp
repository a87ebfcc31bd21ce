// Head poses from the scans and the head-fixed textures (issue 14), against
// the generator's truth.
#include "model/track/head_pose.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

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
      // The map works in the trackers' pixel centres (ncc.h); the truth in the files'.
      err.push_back((hf.to_texture(f, track::to_centred(*gt.uv_px[0][i], {256, 256})) -
                     track::to_centred(*gt.uv_px[f][i], {256, 256}))
                        .norm());
    }
  }
  REQUIRE(err.size() > 30);
  std::sort(err.begin(), err.end());
  INFO("median " << err[err.size() / 2] << " px, worst " << err.back() << " px");
  // Measured: median 0.074 px, worst 0.54 (with the truth's pixel centres
  // handed over unconverted: 0.128).
  CHECK(err[err.size() / 2] < 0.1f);
  CHECK(err.back() < 2.0f);
  // The inverse map: a texture pixel back to the head-fixed pixel that shows
  // it (at the same points).
  float inverse = 0;
  for (size_t i = 0; i < gt.names.size(); ++i) {
    if (gt.names[i] != "nose_bridge" && gt.names[i] != "brow_left_outer" &&
        gt.names[i] != "nose_tip")
      continue;
    const Eigen::Vector2f q = track::to_centred(*gt.uv_px[0][i], {256, 256});
    for (int f = 1; f < 24; ++f)
      inverse = std::max(inverse, (hf.to_head_fixed(f, hf.to_texture(f, q)) - q).norm());
  }
  CHECK(inverse < 0.05f);
  // ... and over the face, every 4th texel of every frame within 90 degrees
  // of straight ahead, where the map is smooth (its Jacobian within 10 % of
  // those half a pixel away) and stretches frame 0's texture by up to about
  // 4 (the sides of the face as the head turns): mapped to a texture pixel
  // and back, a texel lands where it shows that pixel. Measured: 2 of 28352
  // probes off by more than 0.05 px, at the chin's lower edge, 0.51 px at
  // worst (the fixed-point iteration this replaced: 479, 35.4 px).
  int probes = 0, missed = 0;
  float worst_miss = 0, most_stretch = 0;
  for (int f = 1; f < 24; ++f)
    for (int y = 0; y < 256; y += 4)
      for (int x = 64; x < 192; x += 4) {  // 90 degrees either side of straight ahead
        if (!in.input.region.empty() && in.input.region.at<uchar>(y, x) == 0) continue;
        const Eigen::Vector2f q(static_cast<float>(x), static_cast<float>(y));
        const Eigen::Matrix2f J = hf.jacobian(f, q);
        const float stretch = J.norm();
        if (!(J.determinant() > 0.25f) || stretch > 4.0f * std::sqrt(2.0f)) continue;
        bool smooth = true;
        for (const Eigen::Vector2f& e : {Eigen::Vector2f(0.5f, 0), Eigen::Vector2f(0, 0.5f)})
          smooth = smooth && (hf.jacobian(f, q + e) - J).norm() < 0.1f * stretch;
        if (!smooth) continue;
        ++probes;
        most_stretch = std::max(most_stretch, stretch);
        const Eigen::Vector2f p = hf.to_texture(f, q);
        const float miss = (hf.to_texture(f, hf.to_head_fixed(f, p)) - p).norm();
        worst_miss = std::max(worst_miss, miss);
        if (miss > 0.05f) ++missed;
      }
  INFO(probes << " probes, Frobenius stretch up to " << most_stretch << ", " << missed
              << " missed by more than 0.05 px, worst " << worst_miss << " px");
  CHECK(probes > 20000);
  CHECK(missed <= 10);
  CHECK(worst_miss < 1.0f);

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

TEST_CASE(
    "head pose: the reference surface's nearest vertex is the brute-force nearest of the 27 cells "
    "around the query, ties to the lower index",
    "[track][head]") {
  // A bumpy sheet of 60 x 60 vertices 1.3 mm apart (several to a 4 mm cell,
  // negative coordinates too), duplicated vertices for ties, and one vertex
  // on no face (never returned).
  Mesh m;
  const int side = 60;
  m.V.resize(side * side + 2, 3);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x)
      m.V.row(y * side + x) << 1.3f * x - 40.0f, 1.3f * y - 35.0f,
          6.0f * std::sin(0.21f * x) * std::cos(0.17f * y);
  m.V.row(side * side) = m.V.row(5 * side + 7);  // a duplicate of vertex 5 * side + 7
  m.V.row(side * side + 1) << 0.5f, 0.5f, 0.5f;  // on no face
  std::vector<Eigen::Vector3i> faces;
  for (int y = 0; y + 1 < side; ++y)
    for (int x = 0; x + 1 < side; ++x) {
      const int a = y * side + x;
      faces.emplace_back(a, a + 1, a + side + 1);
      faces.emplace_back(a, a + side + 1, a + side);
    }
  faces.emplace_back(side * side, 5 * side + 8, 6 * side + 8);  // the duplicate has a face
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t k = 0; k < faces.size(); ++k)
    m.F.row(static_cast<Eigen::Index>(k)) = faces[k].transpose();
  const float cell = 4.0f;
  const track::ReferenceSurface ref(m, cell);
  const MatX3f N = vertex_normals(m);
  auto brute = [&](const Eigen::Vector3f& p) {
    int best = -1;
    float bd = cell * cell * 2.25f;
    const Eigen::Vector3i c = (p / cell).array().floor().cast<int>();
    for (int i = 0; i < m.V.rows(); ++i) {
      if (N.row(i).squaredNorm() == 0.0f) continue;
      const Eigen::Vector3f v = m.V.row(i).transpose();
      const Eigen::Vector3i ci = (v / cell).array().floor().cast<int>();
      if ((ci - c).cwiseAbs().maxCoeff() > 1) continue;
      const float d = (v - p).squaredNorm();
      if (d < bd || (d == bd && i < best)) bd = d, best = i;
    }
    return best;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> ux(-45.f, 42.f), uy(-40.f, 44.f), uz(-12.f, 12.f);
  int found = 0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector3f p(ux(rng), uy(rng), uz(rng));
    const int j = ref.nearest(p);
    REQUIRE(j == brute(p));
    found += j >= 0;
  }
  CHECK(found > 1000);  // most queries near the sheet find a vertex
  CHECK(found < 3000);  // and those far from it none
  // A query on the duplicated vertex: the lower index of the two.
  CHECK(ref.nearest(m.V.row(5 * side + 7).transpose()) == 5 * side + 7);
  CHECK(ref.nearest(Eigen::Vector3f(0.5f, 0.5f, 0.5f)) != side * side + 1);
}
