// Folded edges of the exact regeneration (issue 17) on small generated
// sequences (gentle and realistic performances, seeds used nowhere else), at
// L = 8, 16 and 32, against the true surface of the same frames: the smoothed
// ray directions from the PN triangles (CoarseTopology::ray_smoothing and
// ray_base, the defaults) must fold
// clearly less than the paper's vertex normals, and no frame may fold more
// than the bound measured when this was written (with a margin). Each build
// computes the same counts every run (ray_normal_stencil sums in a fixed
// order; relax_folds is a fixed number of Jacobi rounds, each texel on its
// own; folded_edges sorts), but the builds differ: folds are threshold events
// and every step from the generated scan on rounds differently, so the clang
// sanitizer build, where this test runs too, counts within about 20 % of
// gcc's (below); the bounds hold for both.
#include <catch2/catch.hpp>

#include "model/synth/synth.h"
#include "tests/helpers.h"
#include "tests/model/geom/fold_check.h"

using namespace hf;

namespace {

struct Totals {
  std::vector<int> paper, smoothed;  // per level, summed over the frames
  std::vector<int> worst;            // per level, the smoothed rays' worst frame
  int truth = 0;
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
  t.smoothed.assign(setup.levels.size(), 0);
  t.worst.assign(setup.levels.size(), 0);
  // The paper's rays (vertex normals from the flat triangles), then the
  // defaults (smoothed directions from the PN triangles).
  for (int smoothing : {0, geom::kDefaultRaySmoothing}) {
    setup.ray_smoothing = smoothing;
    setup.ray_base = smoothing ? geom::kDefaultRayBase : geom::RayBase::Linear;
    const auto counts = geom::test::count_folds(tmp.path(), setup);
    REQUIRE(static_cast<int>(counts.size()) == frames);
    for (const auto& c : counts) {
      t.truth = std::max(t.truth, c.truth);
      for (size_t l = 0; l < setup.levels.size(); ++l) {
        (smoothing ? t.smoothed : t.paper)[l] += c.regenerated[l];
        if (smoothing) t.worst[l] = std::max(t.worst[l], c.regenerated[l]);
      }
    }
  }
  for (size_t l = 0; l < setup.levels.size(); ++l)
    WARN("L = " << setup.levels[l] << ": folded edges over " << frames
                << " frames, paper's normals " << t.paper[l] << ", smoothed rays " << t.smoothed[l]
                << " (worst frame " << t.worst[l] << "); the truth at most " << t.truth
                << " a frame");
  return t;
}

}  // namespace

TEST_CASE("regeneration folds: smoothed rays fold less, gentle performance",
          "[geom][folds][synth]") {
  // Measured (gcc release, ray smoothing 8 from the PN triangles, bake bound
  // 25 mm, folds relaxed in the heights): the paper's rays 243 / 482 / 896 at
  // L = 8 / 16 / 32, ours 119 / 209 / 474; from the flat triangles 134 / 267 /
  // 691; before issue 17's changes (smoothing 2, bound 15 mm) 146 / 360 / 939.
  // Clang sanitizer build: paper's 250 / 487 / 982, ours 109 / 177 / 398
  // (flat triangles 129 / 226 / 629). The truth 8 a frame: still far above it here (256^2
  // images, so L = 32 samples finer than the texels).
  const Totals t = measure(synth::PerformanceKind::Gentle, 1701, 3);
  CHECK(t.smoothed[0] <= 0.7 * t.paper[0]);
  for (size_t l = 0; l < t.paper.size(); ++l) CHECK(t.smoothed[l] <= 0.6 * t.paper[l]);
  CHECK(t.smoothed[0] <= 140);
  CHECK(t.smoothed[1] <= 245);
  CHECK(t.smoothed[2] <= 550);
}

TEST_CASE("regeneration folds: no frame folds more than the truth, realistic performance",
          "[geom][folds][synth]") {
  // Measured (gcc release): the paper's rays 45 / 62 / 107, ours 0 / 3 / 0
  // (from the flat triangles 1 / 3 / 0, worst frame 1 / 2 / 0); the truth at
  // most 8 a frame. Before issue 17's changes: smoothed 8 / 10 / 26, worst 5 /
  // 4 / 10. Clang sanitizer build: paper's 44 / 80 / 147, ours 1 / 1 / 1
  // (flat triangles 2 / 1 / 1).
  const Totals t = measure(synth::PerformanceKind::Real, 1702, 3);
  for (size_t l = 0; l < t.paper.size(); ++l) {
    CHECK(t.smoothed[l] <= 0.2 * t.paper[l]);
    CHECK(t.worst[l] <= t.truth);  // every frame, at L = 8, 16 and 32
  }
}
