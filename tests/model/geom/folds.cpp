// Folded edges of the exact regeneration (issue 17) on small generated
// sequences (gentle and realistic performances, seeds used nowhere else), at
// L = 8, 16 and 32, against the true surface of the same frames: with the
// defaults (coarse mesh triangulated in the image's space, smoothed ray
// directions, CoarseTopology::ray_smoothing and ray_base) no frame may fold
// more than its true surface, at any level; the paper's vertex normals are
// measured beside them. Each build computes the same counts every run
// (ray_normal_stencil sums in a fixed order; relax_folds is a fixed number of
// Jacobi rounds, each texel on its own; folded_edges sorts); the clang
// sanitizer build, where this test runs too, rounds differently from the
// generated scan on, so its counts may differ by a fold or two (below).
#include <catch2/catch.hpp>

#include "model/synth/synth.h"
#include "tests/helpers.h"
#include "tests/model/geom/fold_check.h"

using namespace hf;

namespace {

struct Totals {
  std::vector<int> paper, ours;  // per level, summed over the frames
  std::vector<int> above;        // per level, how far the worst frame of ours exceeds its truth
  int truth = 0;                 // the truth's folds, summed over the frames
};

Totals measure(synth::PerformanceKind kind, std::uint64_t seed, int frames) {
  const hf::test::TempDir tmp("folds");
  synth::Options so;
  so.frames = frames;
  so.texture_size = 256;
  so.vertices = 8000;
  so.seed = seed;
  so.performance = kind;
  synth::generate(tmp.path(), so);
  geom::test::FoldSetup setup;
  Totals t;
  t.paper.assign(setup.levels.size(), 0);
  t.ours.assign(setup.levels.size(), 0);
  t.above.assign(setup.levels.size(), -1000);
  // The paper's rays (vertex normals from the flat triangles), then the defaults.
  for (bool paper : {true, false}) {
    setup.ray_smoothing = paper ? 0 : geom::kDefaultRaySmoothing;
    setup.ray_base = paper ? geom::RayBase::Linear : geom::kDefaultRayBase;
    const auto counts = geom::test::count_folds(tmp.path(), setup);
    REQUIRE(static_cast<int>(counts.size()) == frames);
    for (const auto& c : counts) {
      if (!paper) t.truth += c.truth;
      for (size_t l = 0; l < setup.levels.size(); ++l) {
        (paper ? t.paper : t.ours)[l] += c.regenerated[l];
        if (!paper) t.above[l] = std::max(t.above[l], c.regenerated[l] - c.truth);
      }
    }
  }
  for (size_t l = 0; l < setup.levels.size(); ++l)
    WARN("L = " << setup.levels[l] << ": folded edges over " << frames
                << " frames, paper's normals " << t.paper[l] << ", ours " << t.ours[l]
                << " (worst frame " << t.above[l] << " against its truth); the truth " << t.truth);
  return t;
}

}  // namespace

TEST_CASE("regeneration folds: no frame folds more than the truth, gentle performance",
          "[geom][folds][synth]") {
  // Measured (gcc release): see docs/geometry.md.
  const Totals t = measure(synth::PerformanceKind::Gentle, 1701, 3);
  for (size_t l = 0; l < t.ours.size(); ++l) {
    CHECK(t.above[l] <= 0);  // every frame, at L = 8, 16 and 32
    CHECK(t.ours[l] <= t.paper[l]);
  }
}

TEST_CASE("regeneration folds: no frame folds more than the truth, realistic performance",
          "[geom][folds][synth]") {
  const Totals t = measure(synth::PerformanceKind::Real, 1702, 3);
  for (size_t l = 0; l < t.ours.size(); ++l) {
    CHECK(t.above[l] <= 0);
    CHECK(t.ours[l] <= t.paper[l]);
  }
}
