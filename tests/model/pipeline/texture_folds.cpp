// The frames to correct that the landmark editor marks: what the build's
// unfolding in the texture leaves turned over, frame by frame.
#include "model/pipeline/texture_folds.h"

#include <catch2/catch.hpp>

#include "model/core/error.h"
#include "model/geom/coarse.h"

using namespace hf;

namespace {

// A 6 x 6 grid of landmarks 30 px apart, nudged by a formula (the same in
// every build), tracked through four frames that translate it.
struct Fixture {
  track::Tracks tracks;
  geom::CoarseTopology topo;
  std::vector<std::string> names;
  int mid = 0;  // an interior landmark

  Fixture() {
    MatX2f mean(36, 2);
    for (int i = 0; i < 36; ++i)
      mean.row(i) << 100.f + 30.f * (i % 6) + 3.f * std::sin(1.7f * i),
          100.f + 30.f * (i / 6) + 3.f * std::cos(2.3f * i);
    topo = geom::triangulate_mean_shape(mean);
    mid = 2 * 6 + 2;
    tracks.num_frames = 4;
    tracks.image_width = tracks.image_height = 512;
    for (int i = 0; i < 36; ++i) {
      track::Track t;
      t.name = "m" + std::to_string(i);
      t.kind = track::LandmarkKind::Auto;
      t.status = track::TrackStatus::Kept;
      for (int f = 0; f < 4; ++f) {
        t.px.push_back(topo.mean_px.row(i).transpose() + Eigen::Vector2f(2.f * f, -1.f * f));
        t.confidence.push_back(1.0f);
      }
      tracks.tracks.push_back(t);
      names.push_back(t.name);
    }
  }
  // The interior landmark thrown across its neighbours in `frame`.
  void throw_across(int frame) {
    tracks.tracks[static_cast<std::size_t>(mid)].px[static_cast<std::size_t>(frame)] +=
        Eigen::Vector2f(45.f, 35.f);
  }
};

}  // namespace

TEST_CASE("texture folds: the frames where the build leaves coarse triangles turned over",
          "[pipeline][folds]") {
  Fixture fx;
  REQUIRE(fx.topo.num_triangles() > 30);
  // Frame 1: a matched landmark thrown across: the build may not move it,
  // its triangles stay turned. Frame 2: the same, but filled there (a weak
  // frame): the unfolding moves it back, nothing is left. Frame 3: filled,
  // but a person locked it there: left as placed.
  fx.throw_across(1);
  fx.throw_across(2);
  fx.throw_across(3);
  track::Track& t = fx.tracks.tracks[static_cast<std::size_t>(fx.mid)];
  t.weak_frames = {2, 3};
  t.locks = {3};
  const pipeline::TextureFolds folds = pipeline::texture_folds(fx.tracks, fx.topo, fx.names);
  REQUIRE(folds.triangles.size() == 4);
  CHECK(folds.triangles[0].empty());
  CHECK(folds.triangles[2].empty());
  CHECK(folds.frames == std::vector<int>{1, 3});
  CHECK(folds.triangles[1] == folds.triangles[3]);
  // Every one reported is turned over (or nearly flat: a quarter of its area
  // in frame 0 at most) and has the thrown landmark as a corner.
  for (int tri : folds.triangles[1]) {
    const Eigen::Vector3i c = fx.topo.triangles.row(tri).transpose();
    CHECK((c.array() == fx.mid).any());
    auto area = [&](int f) {
      const auto& p = fx.tracks.tracks;
      const Eigen::Vector2f a = p[static_cast<std::size_t>(c[0])].px[static_cast<std::size_t>(f)],
                            b = p[static_cast<std::size_t>(c[1])].px[static_cast<std::size_t>(f)],
                            d = p[static_cast<std::size_t>(c[2])].px[static_cast<std::size_t>(f)];
      const Eigen::Vector2f u = b - a, v = d - a;
      return u.x() * v.y() - u.y() * v.x();
    };
    CHECK(area(1) / area(0) < 0.25f);  // of either orientation
  }
  CHECK(folds.triangles[1].size() >= 2);
  for (int v = 0; v < 36; ++v) CHECK(folds.track_of_vertex[static_cast<std::size_t>(v)] == v);
  // The tracks changed since the build (a landmark of the model missing, or rejected): an error
  // that says to rebuild.
  track::Tracks other = fx.tracks;
  other.tracks[5].status = track::TrackStatus::Rejected;
  CHECK_THROWS_WITH(pipeline::texture_folds(other, fx.topo, fx.names),
                    Catch::Contains("\"m5\"") && Catch::Contains("rebuild"));
}
