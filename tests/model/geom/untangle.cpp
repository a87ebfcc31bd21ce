// relax_folds (model/geom/untangle.h): a thin ridge in the heights folds the
// regenerated mesh; the relaxation removes the folds at every level, leaves
// the heights away from the ridge as they were, and leaves a smooth height
// image untouched.
#include "model/geom/untangle.h"

#include <catch2/catch.hpp>

#include "model/geom/lod.h"
#include "tests/model/geom/fixtures.h"

using namespace hf;
using namespace hf::geom;

namespace {

struct Case {
  CoarseTopology topo;
  TexelMap map;
  MatX3f shape3d;
};

Case sphere_cap() {
  Case c;
  TopologyOptions opt;
  opt.image_size = 128;
  const MatX2f xy = test::jittered_disc(40, 14, 3, 11);
  c.topo = triangulate_mean_shape(test::to_pixels(xy, {}), opt);
  c.map = build_texel_map(c.topo);
  c.shape3d = test::lift_exact(xy, [](float x, float y) { return test::sphere_z(x, y); });
  return c;
}

int folds_at(const Case& c, int level, const cv::Mat& height) {
  const Mesh m = regenerate_mesh(build_lod_grid(c.topo, level), c.topo, c.shape3d, height);
  return folded_edges(m.V, m.F);
}

}  // namespace

TEST_CASE("untangle: a thin ridge that folds the mesh is relaxed, the rest left", "[geom][lod]") {
  const Case c = sphere_cap();
  // A ridge 1 texel (about 0.7 mm) wide, 2 mm high and 40 texels long in the
  // middle of the face.
  cv::Mat h(128, 128, CV_32FC1, cv::Scalar(0));
  h.col(64).rowRange(44, 84).setTo(2.f);
  int before = 0;
  for (int level : {8, 16, 32}) before += folds_at(c, level, h);
  REQUIRE(before > 0);
  UntangleOptions o;
  o.rounds = 20;
  cv::Mat relaxed = h.clone();
  const int updates = relax_folds(relaxed, c.topo, c.map, c.shape3d, o);
  CHECK(updates > 0);
  for (int level : {8, 16, 32}) CHECK(folds_at(c, level, relaxed) == 0);
  // Texels more than the relaxation can reach (rounds x max_average_step
  // texels) from the ridge keep their heights exactly.
  double far = 0;
  for (int i = 0; i < 128; ++i)
    for (int j = 0; j < 128; ++j)
      if (std::abs(j - 64) > o.rounds * o.max_average_step)
        far = std::max(far, double(std::abs(relaxed.at<float>(i, j))));
  CHECK(far == 0.0);
  // Deterministic: the same input gives the same heights.
  cv::Mat again = h.clone();
  relax_folds(again, c.topo, c.map, c.shape3d, o);
  CHECK(cv::norm(again, relaxed, cv::NORM_INF) == 0.0);
}

TEST_CASE("untangle: a smooth height image is left as it is", "[geom][lod]") {
  const Case c = sphere_cap();
  cv::Mat h(128, 128, CV_32FC1);
  for (int i = 0; i < 128; ++i)
    for (int j = 0; j < 128; ++j)
      h.at<float>(i, j) = 3.f * std::sin(0.08f * static_cast<float>(i + 2 * j));
  cv::Mat relaxed = h.clone();
  CHECK(relax_folds(relaxed, c.topo, c.map, c.shape3d) == 0);
  CHECK(cv::norm(relaxed, h, cv::NORM_INF) == 0.0);
}

TEST_CASE("untangle: a corrugation two texels wide is averaged at the step it folds at",
          "[geom][lod]") {
  const Case c = sphere_cap();
  // Columns of 2 mm high, two texels wide, two apart: the surface folds at
  // every column's side, and the nearest four neighbours of each folded
  // texel hold one of its own height and one of the other.
  cv::Mat h(128, 128, CV_32FC1, cv::Scalar(0));
  for (int j = 40; j < 88; ++j)
    if ((j / 2) % 2) h(cv::Rect(j, 44, 1, 40)).setTo(2.f);
  int before = 0;
  for (int level : {8, 16, 32}) before += folds_at(c, level, h);
  REQUIRE(before > 100);
  auto left = [&](int max_step) {
    UntangleOptions o;
    o.max_average_step = max_step;
    cv::Mat r = h.clone();
    relax_folds(r, c.topo, c.map, c.shape3d, o);
    int n = 0;
    for (int level : {8, 16, 32}) n += folds_at(c, level, r);
    return n;
  };
  const int nearest = left(1), stepped = left(UntangleOptions{}.max_average_step);
  WARN("folded edges at L = 8, 16 and 32: " << before << " before, " << nearest
                                            << " after the nearest neighbours' mean, " << stepped
                                            << " after the default");
  CHECK(nearest > 0);  // measured: 52
  CHECK(stepped == 0);
}
