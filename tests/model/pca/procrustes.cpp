#include "model/pca/procrustes.h"

#include <catch2/catch.hpp>
#include <random>

#include "model/core/error.h"
#include "tests/model/pca/fixtures.h"

using namespace hf;
using namespace hf::pca;

namespace {
MatX3f random_shape(std::mt19937& rng, int L, double spread) {
  std::normal_distribution<float> g(0.f, static_cast<float>(spread));
  MatX3f s(L, 3);
  for (int i = 0; i < L; ++i) s.row(i) << g(rng), g(rng), g(rng);
  return s;
}
}  // namespace

TEST_CASE("procrustes: umeyama recovers a known rotation, translation and scale",
          "[pca][procrustes]") {
  std::mt19937 rng(3);
  MatX3f src = random_shape(rng, 20, 40.0);
  Pose truth;
  truth.R = test::random_rotation(rng, 2.5);
  truth.t = {12.0, -40.0, 7.5};
  truth.scale = 1.3;
  MatX3f dst = truth.apply(src);

  Pose p = umeyama(src, dst, Scaling::Similarity);
  CHECK((p.R - truth.R).norm() < 1e-5);
  CHECK((p.t - truth.t).norm() < 1e-3);
  CHECK(p.scale == Approx(1.3).epsilon(1e-5));
  CHECK(p.R.determinant() == Approx(1.0).epsilon(1e-9));

  // Rigid: same rotation, scale stays 1.
  truth.scale = 1.0;
  Pose r = umeyama(src, truth.apply(src), Scaling::Rigid);
  CHECK(r.scale == 1.0);
  CHECK((r.R - truth.R).norm() < 1e-5);
  CHECK((r.t - truth.t).norm() < 1e-3);
  // remove() inverts apply().
  CHECK((r.remove(truth.apply(src)) - src).cwiseAbs().maxCoeff() < 1e-3f);
}

TEST_CASE("procrustes: a mirror image gives a proper rotation, not a reflection",
          "[pca][procrustes]") {
  std::mt19937 rng(5);
  MatX3f src = random_shape(rng, 15, 30.0);
  MatX3f dst = src;
  dst.col(0) = -dst.col(0);
  Pose p = umeyama(src, dst, Scaling::Rigid);
  CHECK(p.R.determinant() == Approx(1.0).epsilon(1e-9));
  CHECK((p.R * p.R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-9);
}

TEST_CASE("procrustes: generalised alignment recovers every frame's pose of one rigid shape",
          "[pca][procrustes]") {
  std::mt19937 rng(11);
  MatX3f base = random_shape(rng, 25, 35.0);
  std::vector<MatX3f> shapes;
  std::vector<Pose> truth;
  for (int i = 0; i < 12; ++i) {
    Pose p;
    p.R = test::random_rotation(rng, 0.6);
    p.t = Eigen::Vector3d(i * 3.0, -i * 1.5, 10.0 - i);
    truth.push_back(p);
    shapes.push_back(p.apply(base));
  }
  Alignment a = align_shapes(shapes);
  CHECK(a.rms_mm < 1e-4);
  // The model frame is frame 0's, centred: its centroid is the origin.
  CHECK(a.mean.colwise().mean().norm() < 1e-4f);
  for (int i = 0; i < 12; ++i) {
    CHECK((a.poses[i].apply(a.mean) - shapes[i]).cwiseAbs().maxCoeff() < 1e-3f);
    // Relative poses are those of the truth: R_i R_0^T.
    Eigen::Matrix3d rel = a.poses[i].R * a.poses[0].R.transpose();
    CHECK((rel - truth[i].R * truth[0].R.transpose()).norm() < 1e-5);
    CHECK(a.poses[i].scale == 1.0);
  }
}

TEST_CASE("procrustes: similarity alignment removes scale and keeps frame 0's size",
          "[pca][procrustes]") {
  std::mt19937 rng(13);
  MatX3f base = random_shape(rng, 18, 30.0);
  std::vector<MatX3f> shapes;
  for (int i = 0; i < 8; ++i) {
    Pose p;
    p.R = test::random_rotation(rng, 0.5);
    p.scale = 0.8 + 0.05 * i;
    p.t = Eigen::Vector3d(i, 2.0 * i, -i);
    shapes.push_back(p.apply(base));
  }
  AlignOptions o;
  o.scaling = Scaling::Similarity;
  Alignment a = align_shapes(shapes, o);
  CHECK(a.rms_mm < 1e-4);
  MatX3f c0 = shapes[0].rowwise() - shapes[0].colwise().mean();
  CHECK(a.mean.norm() == Approx(c0.norm()).epsilon(1e-5));
  for (int i = 0; i < 8; ++i) {
    CHECK(a.poses[i].scale / a.poses[0].scale == Approx((0.8 + 0.05 * i) / 0.8).epsilon(1e-5));
    CHECK((a.poses[i].apply(a.mean) - shapes[i]).cwiseAbs().maxCoeff() < 1e-3f);
  }
}

TEST_CASE("procrustes: shapes of different sizes are rejected with the frame named",
          "[pca][procrustes]") {
  std::mt19937 rng(1);
  std::vector<MatX3f> shapes = {random_shape(rng, 10, 1.0), random_shape(rng, 9, 1.0)};
  CHECK_THROWS_WITH(align_shapes(shapes), Catch::Contains("frame 1 has 9 landmarks"));
  CHECK_THROWS_AS(umeyama(shapes[0], shapes[1], Scaling::Rigid), Error);
}
