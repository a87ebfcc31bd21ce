// The truth coverage figure (model/export/truth_coverage.h): points the test
// places on, near and off each frame's exported surface.
#include "model/export/truth_coverage.h"

#include <catch2/catch.hpp>

#include "model/core/error.h"
#include "model/export/frame_meshes.h"
#include "tests/model/gltf/test_model.h"

using namespace hf;

TEST_CASE("truth coverage: points on the exported surface count, points off it do not",
          "[export][coverage]") {
  const pca::AppearanceModel model = test::make_model();
  const int N = model.num_frames();
  REQUIRE(N >= 2);
  exports::TruthCoverageOptions o;
  o.lod = 4;
  // The surfaces the measure sees: export --meshes at LOD 4, posed.
  const gltf::ParamSequence seq = gltf::training_sequence(model, -1);
  exports::FrameMeshOptions mo;
  mo.lod = o.lod;
  exports::FrameMeshBuilder builder(model, static_cast<int>(seq.params.cols()), mo);
  int last_frame = 0;
  for (const auto& f : model.frames) last_frame = std::max(last_frame, f.frame);
  GroundTruthPoints truth;
  truth.xyz.resize(last_frame + 1);
  for (int j = 0; j < N; ++j) {
    const Mesh& m = builder.frame(seq, j);
    auto& pts = truth.xyz[model.frames[j].frame];
    // Frame j: 4 + j vertices exactly on it (covered), one 0.5 mm off a face's
    // plane at its centroid (covered), one 3 mm off (not), one hidden.
    for (int i = 0; i < 4 + j; ++i) pts.push_back(m.V.row(i * 7 % m.num_vertices()).transpose());
    const Eigen::Vector3f a = m.V.row(m.F(5, 0)), b = m.V.row(m.F(5, 1)), c = m.V.row(m.F(5, 2));
    const Eigen::Vector3f n = (b - a).cross(c - a).normalized(), g = (a + b + c) / 3.0f;
    pts.push_back(g + 0.5f * n);
    pts.push_back(g + 3.0f * n);
    pts.push_back(std::nullopt);
  }
  const exports::TruthCoverage r = exports::truth_coverage(model, truth, o);
  REQUIRE(static_cast<int>(r.frames.size()) == N);
  for (int j = 0; j < N; ++j) {
    INFO("frame " << j);
    CHECK(r.frames[j].visible == 4 + j + 2);
    CHECK(r.frames[j].covered == 4 + j + 1);
    CHECK(r.frames[j].uncovered == std::vector<int>{4 + j + 1});  // the one 3 mm off
  }
  // The worst frame is the first (the fewest points on the surface).
  CHECK(r.worst_frame == model.frames[0].frame);
  CHECK(r.worst_fraction == Approx(5.0 / 6.0));
  CHECK(r.median_mm < 1e-3);                   // most points lie on the surface
  CHECK(r.p95_mm == Approx(3.0).margin(0.3));  // the far ones: about 3 mm off

  // Truth of another sequence (no frame in range): a clear error.
  GroundTruthPoints none;
  CHECK_THROWS_AS(exports::truth_coverage(model, none, o), Error);
}
