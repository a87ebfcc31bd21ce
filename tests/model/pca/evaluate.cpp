#include "model/pca/evaluate.h"

#include <catch2/catch.hpp>

#include "model/core/error.h"
#include "model/pca/build.h"
#include "model/pca/synthesis.h"
#include "tests/model/pca/fixtures.h"

using namespace hf;
using namespace hf::pca;

namespace {

// Mean squared texture and height error over the unmasked texels between a
// synthesis and an encoded frame.
Eigen::Vector2d sq_errors(const AppearanceModel& m, const Eigen::VectorXf& b,
                          const geom::EncodedFrame& f) {
  const int M = m.num_texels();
  Eigen::VectorXf h(M), t(3 * M);
  image_to_texels(f.height, 1, m.texels, h.data());
  image_to_texels(f.texture, 3, m.texels, t.data());
  return {(synthesize_height(m, b) - h).cast<double>().squaredNorm() / M,
          (synthesize_texture(m, b) - t).cast<double>().squaredNorm() / (3.0 * M)};
}

}  // namespace

TEST_CASE("evaluation: compactness is monotone and generalisation falls with modes",
          "[pca][eval]") {
  test::SetOptions so;
  so.frames = 25;
  so.noise = 0.01;
  test::SyntheticSet s = test::make_set(so);
  AppearanceModel m = build_model(s.topology, s.mask, s.frames, BuildOptions{});
  EvalOptions eo;
  eo.max_modes = 10;
  Evaluation ev = evaluate(m, eo);
  REQUIRE(ev.modes.size() == 10);
  for (size_t k = 1; k < ev.compactness.size(); ++k)
    CHECK(ev.compactness[k] >= ev.compactness[k - 1]);
  CHECK(ev.compactness.back() <= 1.0 + 1e-12);
  // Three true modes carry nearly all the variance.
  CHECK(ev.compactness[2] > 0.95);
  CHECK(ev.compactness[1] < 0.95);
  for (size_t k = 1; k < ev.generalisation.size(); ++k) {
    // Up to the true rank every block's error falls; beyond it the noise
    // modes, fitted in the weighted metric, may trade a little between blocks.
    double slack = k < 3 ? 1e-9 : 0.01;
    CHECK(ev.generalisation[k].texture <= ev.generalisation[k - 1].texture * (1 + slack));
    CHECK(ev.generalisation[k].height_mm <= ev.generalisation[k - 1].height_mm * (1 + slack));
    CHECK(ev.reconstruction[k].texture <= ev.reconstruction[k - 1].texture * (1 + 1e-9));
  }
  // Beyond the true rank, what is left is the noise (0.01 per value).
  CHECK(ev.generalisation[0].texture > 3 * ev.generalisation[2].texture);
  CHECK(ev.generalisation[4].texture == Approx(0.01).epsilon(0.25));
  CHECK(ev.generalisation[4].height_mm == Approx(0.01).epsilon(0.25));
  // Leave-one-out is harder than reconstructing a training frame.
  CHECK(ev.generalisation[4].texture > ev.reconstruction[4].texture);
  // Specificity: samples are about as far from training frames as their noise, never closer.
  for (const BlockError& e : ev.specificity) {
    CHECK(e.texture > 0.005);
    CHECK(std::isfinite(e.shape_mm));
  }
  CHECK(ev.reconstruction[9].texture_psnr_db() > 40.0);
}

TEST_CASE("evaluation: Gram-based leave-one-out matches rebuilding the model without the frame",
          "[pca][eval]") {
  test::SetOptions so;
  so.frames = 12;
  so.noise = 0.02;
  test::SyntheticSet s = test::make_set(so);
  BuildOptions o;
  o.variance_fraction = 1.0;
  AppearanceModel m = build_model(s.topology, s.mask, s.frames, o);
  EvalOptions eo;
  eo.max_modes = 6;
  Evaluation ev = evaluate(m, eo);
  // Height and texture do not depend on the alignment, so a brute-force
  // leave-one-out over them must agree with the Gram computation.
  for (int k : {1, 3, 6}) {
    Eigen::Vector2d acc = Eigen::Vector2d::Zero();
    for (int i = 0; i < so.frames; ++i) {
      std::vector<geom::EncodedFrame> rest;
      for (int j = 0; j < so.frames; ++j)
        if (j != i) rest.push_back(s.frames[j]);
      BuildOptions oi = o;
      oi.weighting = BlockWeighting::Manual;
      oi.weights = m.weights;  // the evaluation keeps the full model's weights
      AppearanceModel mi = build_model(s.topology, s.mask, rest, oi);
      // Alignment changes the shape block slightly; compare a projection
      // without it by zeroing the shape weight's effect: project by hand.
      const int M = mi.num_texels();
      Eigen::VectorXf h(M), t(3 * M);
      image_to_texels(s.frames[i].height, 1, mi.texels, h.data());
      image_to_texels(s.frames[i].texture, 3, mi.texels, t.data());
      Projection p = project(mi, s.frames[i], k);
      acc += sq_errors(mi, p.params, s.frames[i]);
    }
    acc /= so.frames;
    CHECK(std::sqrt(acc[1]) == Approx(ev.generalisation[k - 1].texture).epsilon(0.02));
    CHECK(std::sqrt(acc[0]) == Approx(ev.generalisation[k - 1].height_mm).epsilon(0.02));
  }
  // Reconstruction of the training frames matches projecting them.
  for (int k : {2, 5}) {
    Eigen::Vector2d acc = Eigen::Vector2d::Zero();
    for (int i = 0; i < so.frames; ++i)
      acc += sq_errors(m, m.frames[i].params.head(k), s.frames[i]);
    acc /= so.frames;
    CHECK(std::sqrt(acc[1]) == Approx(ev.reconstruction[k - 1].texture).epsilon(1e-3));
    CHECK(std::sqrt(acc[0]) == Approx(ev.reconstruction[k - 1].height_mm).epsilon(1e-3));
  }
}

TEST_CASE("evaluation: a model without its Gram matrices cannot be evaluated", "[pca][eval]") {
  test::SetOptions so;
  so.frames = 5;
  test::SyntheticSet s = test::make_set(so);
  BuildOptions o;
  o.keep_gram = false;
  AppearanceModel m = build_model(s.topology, s.mask, s.frames, o);
  CHECK_THROWS_WITH(evaluate(m), Catch::Contains("gram.bin"));
}
