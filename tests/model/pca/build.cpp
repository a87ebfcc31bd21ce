#include "model/pca/build.h"

#include <catch2/catch.hpp>

#include "model/core/error.h"
#include "model/pca/synthesis.h"
#include "tests/model/pca/fixtures.h"

using namespace hf;
using namespace hf::pca;

namespace {

// The model's weighted mode k as a D-vector in the fixture's layout.
Eigen::VectorXd model_mode(const AppearanceModel& m, int k) {
  const int L = m.num_landmarks(), M = m.num_texels();
  Eigen::VectorXd v(3 * L + 4 * M);
  v.head(3 * L) = m.weights.shape * m.shape_modes.col(k).cast<double>();
  v.segment(3 * L, M) = m.weights.height * m.height_modes.col(k).cast<double>();
  v.tail(3 * M) = m.weights.texture * m.texture_modes.col(k).cast<double>();
  return v;
}

// The true modes expressed in the model's frame (its mean is the true mean
// turned by one global rotation, the gauge of the alignment).
Eigen::MatrixXd true_modes_in_model_frame(const test::SyntheticSet& s, const AppearanceModel& m) {
  MatX3f true_mean(s.L, 3);
  for (int i = 0; i < s.L; ++i)
    for (int c = 0; c < 3; ++c) true_mean(i, c) = static_cast<float>(s.mean[3 * i + c]);
  Pose g = umeyama(true_mean, m.mean_shape, Scaling::Rigid);
  Eigen::MatrixXd U = s.modes;
  for (int k = 0; k < U.cols(); ++k)
    for (int i = 0; i < s.L; ++i) U.col(k).segment<3>(3 * i) = g.R * U.col(k).segment<3>(3 * i);
  return U;
}

BuildOptions unit_weights() {
  BuildOptions o;
  o.weighting = BlockWeighting::Manual;
  o.weights = {1.0, 1.0, 1.0};
  return o;
}

}  // namespace

TEST_CASE("pca: recovers known modes and eigenvalues of a low-rank sequence", "[pca]") {
  test::SetOptions so;
  so.frames = 30;
  test::SyntheticSet s = test::make_set(so);
  BuildOptions o = unit_weights();
  o.variance_fraction = 0.999999;
  AppearanceModel m = build_model(s.topology, s.mask, s.frames, o);

  REQUIRE(m.num_modes() == 3);
  CHECK(m.eigenvalues[0] == Approx(9.0).epsilon(1e-4));
  CHECK(m.eigenvalues[1] == Approx(4.0).epsilon(1e-4));
  CHECK(m.eigenvalues[2] == Approx(1.0).epsilon(1e-4));
  for (int k = 3; k < m.all_eigenvalues.size(); ++k) CHECK(m.all_eigenvalues[k] < 1e-6);

  Eigen::MatrixXd U = true_modes_in_model_frame(s, m);
  for (int k = 0; k < 3; ++k) {
    Eigen::VectorXd v = model_mode(m, k);
    CHECK(v.norm() == Approx(1.0).epsilon(1e-4));
    CHECK(std::abs(v.dot(U.col(k))) == Approx(1.0).epsilon(1e-4));
  }
  // Parameters of the training frames are the true coefficients (up to each mode's sign).
  for (int k = 0; k < 3; ++k) {
    double sign = model_mode(m, k).dot(U.col(k)) > 0 ? 1.0 : -1.0;
    for (int j = 0; j < so.frames; ++j)
      CHECK(m.frames[j].params[k] == Approx(sign * s.coeffs(j, k)).margin(1e-3));
  }
  // Mean height and texture are the truth; masked garbage never enters.
  for (int i = 0; i < s.M; ++i) {
    REQUIRE(m.mean_height[i] == Approx(s.mean[3 * s.L + i]).margin(1e-5));
    REQUIRE(m.mean_texture[3 * i + 1] == Approx(s.mean[3 * s.L + s.M + 3 * i + 1]).margin(1e-5));
  }
}

TEST_CASE("pca: noisy data still finds the known modes' subspace", "[pca]") {
  test::SetOptions so;
  so.frames = 40;
  so.noise = 0.01;
  test::SyntheticSet s = test::make_set(so);
  BuildOptions o = unit_weights();
  o.modes = 3;
  AppearanceModel m = build_model(s.topology, s.mask, s.frames, o);
  REQUIRE(m.num_modes() == 3);
  Eigen::MatrixXd U = true_modes_in_model_frame(s, m);
  for (int k = 0; k < 3; ++k) CHECK(std::abs(model_mode(m, k).dot(U.col(k))) > 0.999);
  // Noise adds about D * noise^2 of variance spread over the other modes.
  CHECK(m.eigenvalues[0] == Approx(9.0).epsilon(0.05));
  CHECK(m.eigenvalues[2] == Approx(1.0).epsilon(0.1));
  CHECK(m.all_eigenvalues.size() == so.frames - 1);
}

TEST_CASE("pca: equal-variance block weights give every block unit total variance",
          "[pca][weights]") {
  test::SetOptions so;
  so.noise = 0.02;
  test::SyntheticSet s = test::make_set(so);
  AppearanceModel m = build_model(s.topology, s.mask, s.frames, BuildOptions{});
  REQUIRE(m.weighting == BlockWeighting::EqualVariance);
  // Independent check of the height and texture blocks' variance from the raw frames.
  const int N = so.frames, M = s.M;
  Eigen::MatrixXd H(N, M), T(N, 3 * M);
  for (int j = 0; j < N; ++j) {
    Eigen::VectorXf h(M), t(3 * M);
    image_to_texels(s.frames[j].height, 1, s.texels, h.data());
    image_to_texels(s.frames[j].texture, 3, s.texels, t.data());
    H.row(j) = h.cast<double>().transpose();
    T.row(j) = t.cast<double>().transpose();
  }
  H.rowwise() -= H.colwise().mean();
  T.rowwise() -= T.colwise().mean();
  double vh = H.squaredNorm() / (N - 1), vt = T.squaredNorm() / (N - 1);
  CHECK(m.block_variance[1] == Approx(vh).epsilon(1e-5));
  CHECK(m.block_variance[2] == Approx(vt).epsilon(1e-5));
  CHECK(m.weights.height * m.weights.height * vh == Approx(1.0).epsilon(1e-5));
  CHECK(m.weights.texture * m.weights.texture * vt == Approx(1.0).epsilon(1e-5));
  CHECK(m.weights.shape * m.weights.shape * m.block_variance[0] == Approx(1.0).epsilon(1e-5));
  // Total weighted variance is then 3 (one per block), the sum of all eigenvalues.
  CHECK(m.all_eigenvalues.sum() == Approx(3.0).epsilon(1e-5));
  // The blocks' raw variances differ a lot; unweighted, one would dominate.
  CHECK(std::max({vh, vt}) / std::min({vh, vt}) > 2.0);
}

TEST_CASE("pca: modes kept by count and by variance fraction", "[pca]") {
  Eigen::VectorXd ev(5);
  ev << 5, 3, 1, 0.5, 0.5;  // cumulative 0.5, 0.8, 0.9, 0.95, 1.0
  CHECK(select_modes(ev, 2, 0.5) == 2);
  CHECK(select_modes(ev, 9, 0.5) == 5);
  CHECK(select_modes(ev, 0, 0.5) == 1);
  CHECK(select_modes(ev, 0, 0.85) == 3);
  CHECK(select_modes(ev, 0, 0.9) == 3);
  CHECK(select_modes(ev, 0, 1.0) == 5);
}

TEST_CASE("pca: projection and synthesis round trip exactly at full rank", "[pca][synthesis]") {
  test::SetOptions so;
  so.frames = 20;
  so.noise = 0.05;  // full rank N - 1
  test::SyntheticSet s = test::make_set(so);
  BuildOptions o;
  o.variance_fraction = 1.0;
  AppearanceModel m = build_model(s.topology, s.mask, s.frames, o);
  REQUIRE(m.num_modes() == so.frames - 1);
  for (int j = 0; j < so.frames; j += 3) {
    const geom::EncodedFrame& f = s.frames[j];
    Projection p = project(m, f);
    // Same parameters and pose as the build found.
    CHECK((p.params - m.frames[j].params).cwiseAbs().maxCoeff() < 2e-4f);
    CHECK((p.pose.R - m.frames[j].pose.R).norm() < 1e-5);
    CHECK(p.residual < 1e-6);
    Synthesis syn = synthesize(m, p.params, &p.pose);
    CHECK((syn.shape3d - f.shape3d).cwiseAbs().maxCoeff() < 1e-3f);
    for (int t : s.texels) {
      int y = t / so.size, x = t % so.size;
      REQUIRE(syn.height.at<float>(y, x) == Approx(f.height.at<float>(y, x)).margin(1e-4));
      cv::Vec3f a = syn.texture.at<cv::Vec3f>(y, x), b = f.texture.at<cv::Vec3f>(y, x);
      REQUIRE(cv::norm(a - b) < 1e-4);
    }
    // Masked texels are zero in the synthesis.
    CHECK(syn.height.at<float>(0, 0) == 0.f);
  }
}

TEST_CASE("pca: truncated projection is the least-squares fit and leaves the residual",
          "[pca][synthesis]") {
  test::SetOptions so;
  so.noise = 0.01;
  test::SyntheticSet s = test::make_set(so);
  BuildOptions o = unit_weights();
  o.variance_fraction = 1.0;
  AppearanceModel m = build_model(s.topology, s.mask, s.frames, o);
  Projection p3 = project(m, s.frames[4], 3);
  REQUIRE(p3.params.size() == 3);
  // With 3 modes the residual is about the noise energy D * noise^2 (of D values, less the fitted
  // ones).
  const double D = 3 * s.L + 4 * s.M;
  CHECK(p3.residual == Approx(D * 1e-4).epsilon(0.3));
  Projection pall = project(m, s.frames[4]);
  CHECK(pall.residual < 1e-6);
  CHECK((pall.params.head(3) - p3.params).norm() < 1e-5);
}

TEST_CASE("pca: the builder rejects frames that do not match and too few frames", "[pca]") {
  test::SetOptions so;
  so.frames = 3;
  test::SyntheticSet s = test::make_set(so);
  ModelBuilder b(s.topology, s.mask, BuildOptions{});
  geom::EncodedFrame bad = s.frames[0];
  bad.height = cv::Mat::zeros(8, 8, CV_32FC1);
  CHECK_THROWS_WITH(b.add(bad),
                    Catch::Contains("frame 0") && Catch::Contains("height image must be 16 x 16"));
  bad = s.frames[1];
  bad.shape3d.conservativeResize(5, 3);
  CHECK_THROWS_WITH(b.add(bad), Catch::Contains("has 5 landmarks"));
  b.add(s.frames[0]);
  CHECK_THROWS_WITH(b.build(), Catch::Contains("at least 2 frames"));
  bad = s.frames[2];
  bad.texture.at<cv::Vec3f>(8, 8)[0] = std::nanf("");
  CHECK_THROWS_WITH(b.add(bad), Catch::Contains("non-finite"));
  CHECK_THROWS_WITH(ModelBuilder(s.topology, cv::Mat::zeros(4, 4, CV_8UC1), BuildOptions{}),
                    Catch::Contains("mask must be an 16 x 16"));
}

TEST_CASE("pca: the disk-backed store gives the same model as memory", "[pca][storage]") {
  test::SetOptions so;
  so.noise = 0.02;
  test::SyntheticSet s = test::make_set(so);
  BuildOptions mem;
  mem.modes = 5;
  mem.storage = Storage::Memory;
  BuildOptions disk = mem;
  disk.storage = Storage::Disk;
  disk.scratch_dir = HEIGHTFACE_TEST_TMP;
  AppearanceModel a = build_model(s.topology, s.mask, s.frames, mem);
  ModelBuilder b(s.topology, s.mask, disk);
  for (const auto& f : s.frames) b.add(f);
  CHECK(b.on_disk());
  AppearanceModel d = b.build();
  CHECK((a.eigenvalues - d.eigenvalues).norm() < 1e-12);
  CHECK((a.texture_modes - d.texture_modes).cwiseAbs().maxCoeff() == 0.f);
  // Auto spills to disk once the limit is passed, with the same result.
  BuildOptions au = mem;
  au.storage = Storage::Auto;
  au.memory_limit_bytes = store_bytes(10, s.M) + 5 * (3 * s.L + 4 * s.M) * 4;
  au.scratch_dir = HEIGHTFACE_TEST_TMP;
  ModelBuilder c(s.topology, s.mask, au);
  for (const auto& f : s.frames) c.add(f);
  CHECK(c.on_disk());
  CHECK((c.build().height_modes - a.height_modes).cwiseAbs().maxCoeff() == 0.f);
  // Memory only, over the limit: a clear error up front.
  BuildOptions tight = mem;
  tight.memory_limit_bytes = 1000;
  CHECK_THROWS_WITH(ModelBuilder(s.topology, s.mask, tight, 30), Catch::Contains("over the limit"));
}
