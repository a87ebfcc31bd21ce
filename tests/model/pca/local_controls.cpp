#include "model/pca/local_controls.h"

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <string>

#include "model/core/error.h"

using namespace hf;
using namespace hf::pca;

namespace {

// A flat face, 56 x 56 mm on a 64 x 64 image (1 mm per texel), a 9 x 9 grid
// of coarse vertices at 4 + 7 i texels, every texel modelled.
constexpr int kR = 64, kGrid = 9;

int vertex(int i, int j) { return j * kGrid + i; }  // column i (x), row j (y)

AppearanceModel flat_face() {
  AppearanceModel m;
  const int L = kGrid * kGrid;
  m.topology.image_size = kR;
  m.topology.mean_px.resize(L, 2);
  m.topology.mean_img.resize(L, 2);
  m.mean_shape.resize(L, 3);
  for (int j = 0; j < kGrid; ++j)
    for (int i = 0; i < kGrid; ++i) {
      const float x = 4.f + 7.f * i, y = 4.f + 7.f * j;
      m.topology.mean_img.row(vertex(i, j)) << x, y;
      m.topology.mean_px.row(vertex(i, j)) << x, y;
      m.mean_shape.row(vertex(i, j)) << x - 32.f, 32.f - y, 0.f;
    }
  m.topology.triangles.resize(2 * (kGrid - 1) * (kGrid - 1), 3);
  int t = 0;
  for (int j = 0; j + 1 < kGrid; ++j)
    for (int i = 0; i + 1 < kGrid; ++i) {
      m.topology.triangles.row(t++) << vertex(i, j), vertex(i, j + 1), vertex(i + 1, j);
      m.topology.triangles.row(t++) << vertex(i + 1, j), vertex(i, j + 1), vertex(i + 1, j + 1);
    }
  m.topology.used = geom::ValidMask::Constant(L, true);
  m.mask = cv::Mat::zeros(kR, kR, CV_8UC1);
  m.texels = unmasked_texels(m.mask);
  const int M = m.num_texels();
  m.mean_height = Eigen::VectorXf::Zero(M);
  m.mean_texture = Eigen::VectorXf::Constant(3 * M, 0.5f);
  m.landmark_names.assign(static_cast<std::size_t>(L), "");
  for (int l = 0; l < L; ++l)
    m.landmark_names[static_cast<std::size_t>(l)] = "steiner " + std::to_string(l);
  // Named vertices (the subject's right on the image's left).
  m.landmark_names[vertex(2, 1)] = "brow_right_inner";
  m.landmark_names[vertex(6, 1)] = "brow_left_inner";
  m.landmark_names[vertex(2, 3)] = "eye_right_inner";
  m.landmark_names[vertex(6, 3)] = "eye_left_inner";
  m.landmark_names[vertex(3, 6)] = "mouth_right";
  m.landmark_names[vertex(5, 6)] = "mouth_left";
  m.landmark_names[vertex(4, 8)] = "chin";
  return m;
}

// A Gaussian field around image point c (sigma texels): heights `h` mm at the
// texels, and coarse displacement `v` (mm) of the vertices weighted the same.
struct Field {
  Eigen::VectorXf shape, height;  // 3L, M
};
Field bump(const AppearanceModel& m, Eigen::Vector2f c, float sigma, float h, Eigen::Vector3f v) {
  Field f;
  f.height.resize(m.num_texels());
  for (int i = 0; i < m.num_texels(); ++i) {
    const Eigen::Vector2f p(m.texels[i] % kR + 0.5f, m.texels[i] / kR + 0.5f);
    f.height[i] = h * std::exp(-(p - c).squaredNorm() / (2 * sigma * sigma));
  }
  f.shape.resize(3 * m.num_landmarks());
  for (int l = 0; l < m.num_landmarks(); ++l) {
    const Eigen::Vector2f p = m.topology.mean_img.row(l);
    f.shape.segment<3>(3 * l) = v * std::exp(-(p - c).squaredNorm() / (2 * sigma * sigma));
  }
  return f;
}

// Modes that are a random rotation of `fields` (each field one standard
// deviation), eigenvalues `lambda`; N training frames with known parameters.
AppearanceModel mixed_model(AppearanceModel m, const std::vector<Field>& fields,
                            const Eigen::VectorXd& lambda, Eigen::MatrixXd& mixing) {
  const int K = static_cast<int>(fields.size());
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd X(K, K);
  for (int a = 0; a < K; ++a)
    for (int b = 0; b < K; ++b) X(a, b) = g(rng);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(X);
  mixing = qr.householderQ();  // mode k per sd = sum_i mixing(i, k) field_i
  m.eigenvalues = lambda;
  m.all_eigenvalues = lambda;
  m.shape_modes = Eigen::MatrixXf::Zero(3 * m.num_landmarks(), K);
  m.height_modes = Eigen::MatrixXf::Zero(m.num_texels(), K);
  m.texture_modes = Eigen::MatrixXf::Zero(3 * m.num_texels(), K);
  for (int k = 0; k < K; ++k) {
    for (int i = 0; i < K; ++i) {
      const float w = static_cast<float>(mixing(i, k) / std::sqrt(lambda[k]));
      m.shape_modes.col(k) += w * fields[i].shape;
      m.height_modes.col(k) += w * fields[i].height;
    }
  }
  for (int j = 0; j < 10; ++j) {
    TrainingFrame f;
    f.frame = j;
    f.params.resize(K);
    for (int k = 0; k < K; ++k) f.params[k] = static_cast<float>(std::sqrt(lambda[k]) * g(rng));
    f.residual = 0.01 * (j + 1);
    m.frames.push_back(f);
  }
  return m;
}

}  // namespace

TEST_CASE(
    "local controls: locality of a uniform field is the area fraction, of a half field twice it",
    "[pca][controls]") {
  AppearanceModel m = flat_face();
  const int M = m.num_texels();
  m.eigenvalues = Eigen::Vector2d(1.0, 1.0);
  m.all_eigenvalues = m.eigenvalues;
  m.shape_modes = Eigen::MatrixXf::Zero(3 * m.num_landmarks(), 2);
  m.height_modes = Eigen::MatrixXf::Zero(M, 2);
  m.texture_modes = Eigen::MatrixXf::Zero(3 * M, 2);
  // Mode 0 lifts the whole face by 1 mm; mode 1 only its left half (x < 32).
  for (int i = 0; i < M; ++i) {
    m.height_modes(i, 0) = 1.f;
    m.height_modes(i, 1) = m.texels[i] % kR < 32 ? 1.f : 0.f;
  }
  LocalControls c = compute_local_controls(m);
  // The face is the coarse mesh's extent: 56 x 56 texels of 1 mm^2.
  CHECK(c.face_area_mm2 == Approx(56.0 * 56.0).epsilon(0.01));
  CHECK(c.mode_locality[0] == Approx(0.25).margin(0.005));
  CHECK(c.mode_locality[1] == Approx(0.5).margin(0.03));
}

TEST_CASE("local controls: undo a random rotation of local bumps and name them by region",
          "[pca][controls]") {
  AppearanceModel face = flat_face();
  const Eigen::Vector3f none = Eigen::Vector3f::Zero();
  // Four local motions at the right eye, left eye, lips (the coarse vertices
  // slide up too) and chin, of different sizes.
  std::vector<Field> fields = {bump(face, {18.f, 25.f}, 3.f, 2.0f, none),
                               bump(face, {46.f, 25.f}, 3.f, 1.5f, none),
                               bump(face, {32.f, 46.f}, 3.5f, 1.0f, {0.f, 2.f, 0.f}),
                               bump(face, {32.f, 58.f}, 3.f, 2.5f, none)};
  Eigen::MatrixXd mixing;
  const AppearanceModel m = mixed_model(face, fields, Eigen::Vector4d(4.0, 2.0, 1.0, 0.5), mixing);
  const LocalControls c = compute_local_controls(m);
  const int K = 4;
  REQUIRE(c.num_controls() == K);
  CHECK(c.converged);

  // The rotation is orthogonal and undoes the mixing: mixing * Q is a signed
  // permutation (control i = one field).
  CHECK((c.rotation.transpose() * c.rotation - Eigen::MatrixXd::Identity(K, K)).norm() < 1e-9);
  const Eigen::MatrixXd P = mixing * c.rotation;
  for (int i = 0; i < K; ++i) CHECK(P.col(i).cwiseAbs().maxCoeff() > 0.99);

  // Every control is one bump, all of whose energy lies within 25 % of the
  // face's area. (So do the mixed modes' four small bumps: locality alone
  // does not tell one region from several; region_share below does.)
  CHECK(mixing.cwiseAbs().colwise().maxCoeff().mean() < 0.9);  // the modes are mixed
  for (const LocalControl& lc : c.controls) CHECK(lc.locality > 0.999);

  // Named by region, ordered jaw, lips, ..., right eye, left eye.
  REQUIRE(c.named_from_landmarks);
  CHECK(c.controls[0].name == "jaw");
  CHECK(c.controls[1].name == "lips");
  CHECK(c.controls[2].name == "right eye");
  CHECK(c.controls[3].name == "left eye");
  for (const LocalControl& lc : c.controls) CHECK(lc.region_share > 0.9);
  CHECK(c.controls[2].centre_img.x() == Approx(18.0).margin(0.5));
  // Energy shares: the chin bump is the largest (2.5 mm), the lips next.
  CHECK(c.controls[0].energy_share > c.controls[3].energy_share);
  double sum = 0;
  for (const LocalControl& lc : c.controls) sum += lc.energy_share;
  CHECK(sum == Approx(1.0).epsilon(1e-9));

  // Reconstruction: the same span, so the residuals agree (well within 5 %).
  CHECK(c.residual_modes == Approx(0.055).epsilon(1e-6));
  CHECK(std::abs(c.residual_controls - c.residual_modes) < 0.05 * c.residual_modes);
  CHECK(std::abs(c.residual_controls - c.residual_modes) < 1e-9);

  // Conversions round-trip, and one control at 1 sd is its field.
  for (const TrainingFrame& f : m.frames) {
    const Eigen::VectorXf y = controls_from_params(m, c, f.params);
    CHECK((params_from_controls(m, c, y) - f.params).norm() < 1e-5 * f.params.norm());
    const Eigen::VectorXf z =
        (f.params.cast<double>().cwiseQuotient(m.eigenvalues.cwiseSqrt())).cast<float>();
    CHECK((mode_sd_from_controls(c, controls_from_mode_sd(c, z)) - z).norm() < 1e-5 * z.norm());
    // Variance is kept: |y| = |z| (an orthogonal map of standard deviations).
    CHECK(y.norm() == Approx(z.norm()).epsilon(1e-5));
  }
  Eigen::VectorXf unit = Eigen::VectorXf::Zero(K);
  unit[0] = 1.f;  // the jaw control
  const Eigen::VectorXf b = params_from_controls(m, c, unit);
  const Eigen::VectorXf h = m.height_modes * b;
  CHECK((h.cwiseAbs() - fields[3].height).norm() < 0.01 * fields[3].height.norm());
  CHECK_THROWS_AS(params_from_controls(m, c, Eigen::VectorXf::Zero(3)), Error);

  // Deterministic: the same model gives the same rotation.
  CHECK((compute_local_controls(m).rotation - c.rotation).norm() == 0.0);
  // The picture has a tile per control.
  const cv::Mat pic = local_controls_picture(m, c, 64, 2);
  CHECK(pic.cols == 128);
  CHECK(pic.type() == CV_8UC3);
}

TEST_CASE("local controls: a model without landmark names is named from the face's box",
          "[pca][controls]") {
  AppearanceModel face = flat_face();
  face.landmark_names.clear();
  // The box spans 4..60 texels: the jaw anchor at 95 % down (57.2), the left
  // eye (the image's right) at (0.7, 0.38) -> (43.2, 25.3).
  std::vector<Field> fields = {bump(face, {32.f, 58.f}, 3.f, 2.0f, Eigen::Vector3f::Zero()),
                               bump(face, {44.f, 25.f}, 3.f, 1.0f, Eigen::Vector3f::Zero())};
  Eigen::MatrixXd mixing;
  const AppearanceModel m = mixed_model(face, fields, Eigen::Vector2d(2.0, 1.0), mixing);
  const LocalControls c = compute_local_controls(m);
  CHECK_FALSE(c.named_from_landmarks);
  REQUIRE(c.num_controls() == 2);
  CHECK(c.controls[0].name == "jaw");
  CHECK(c.controls[1].name == "left eye");
}

TEST_CASE("local controls: a motion of both brows is named brows, a tiny one detail",
          "[pca][controls]") {
  AppearanceModel face = flat_face();
  // A brow raise over the whole upper face (both brow anchors at x = 18 and
  // 46), a right-eye motion, and a 0.02 mm flicker near the chin: under
  // 0.1 % of the energy.
  std::vector<Field> fields = {bump(face, {32.f, 11.f}, 8.f, 0.f, {0.f, 3.f, 0.f}),
                               bump(face, {18.f, 25.f}, 3.f, 2.0f, Eigen::Vector3f::Zero()),
                               bump(face, {32.f, 58.f}, 3.f, 0.02f, Eigen::Vector3f::Zero())};
  Eigen::MatrixXd mixing;
  const AppearanceModel m = mixed_model(face, fields, Eigen::Vector3d(3.0, 2.0, 1.0), mixing);
  const LocalControls c = compute_local_controls(m);
  REQUIRE(c.num_controls() == 3);
  CHECK(c.controls[0].name == "right eye");
  CHECK(c.controls[1].name == "brows");
  CHECK(c.controls[1].both_sides);
  CHECK(c.controls[2].name == "detail");
  CHECK(c.controls[2].detail);
  CHECK(c.controls[2].energy_share < 1e-3);
}
