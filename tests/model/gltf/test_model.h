#pragma once
// A small AppearanceModel built by hand, whose shape, heights and texture the
// tests know: for the exporter's adapter and the export command.
#include <cmath>

#include "model/pca/appearance_model.h"

namespace hf::test {

inline constexpr int kR = 64;  // mean-shape image size
inline constexpr int kG = 5;   // kG x kG landmarks

// A 5 x 5 grid of landmarks over a dome, 3 modes:
//   1 jaw: the bottom two rows of landmarks move down (shape only),
//   2 puff: a height bump in the middle of the image (heights only),
//   3 both: landmarks bulge forward and the heights ripple.
// Eye mask: an 8 x 8 texel square left of the centre. `flat` zeroes every height.
inline pca::AppearanceModel make_model(bool flat = false) {
  pca::AppearanceModel m;
  const int L = kG * kG;
  m.topology.image_size = kR;
  m.topology.mean_px.resize(L, 2);
  m.topology.mean_img.resize(L, 2);
  m.mean_shape.resize(L, 3);
  for (int j = 0; j < kG; ++j)
    for (int i = 0; i < kG; ++i) {
      const int l = j * kG + i;
      const float px = 4.0f + 56.0f * i / (kG - 1), py = 4.0f + 56.0f * j / (kG - 1);
      m.topology.mean_px.row(l) << px, py;
      m.topology.mean_img.row(l) << px, py;
      const float x = (px - 32) * 2.0f, y = -(py - 32) * 2.0f;  // mm, y up
      m.mean_shape.row(l) << x, y, 30.0f * std::exp(-(x * x + y * y) / 5000.0f);
    }
  m.topology.triangles.resize(2 * (kG - 1) * (kG - 1), 3);
  int t = 0;
  for (int j = 0; j + 1 < kG; ++j)
    for (int i = 0; i + 1 < kG; ++i) {
      const int a = j * kG + i, b = a + 1, c = a + kG, d = c + 1;
      // cross((b-a),(c-a)) < 0 in pixel coordinates (y down): a, b, c is clockwise on screen.
      m.topology.triangles.row(t++) << a, b, c;
      m.topology.triangles.row(t++) << b, d, c;
    }
  m.topology.used = geom::ValidMask::Constant(L, true);
  m.mask = cv::Mat::zeros(kR, kR, CV_8UC1);
  m.mask(cv::Rect(14, 20, 8, 8)).setTo(255);
  m.texels = pca::unmasked_texels(m.mask);
  const int M = m.num_texels(), K = 3;
  m.mean_height.resize(M);
  m.mean_texture.resize(3 * M);
  m.height_modes = Eigen::MatrixXf::Zero(M, K);
  m.texture_modes = Eigen::MatrixXf::Zero(3 * M, K);
  for (int i = 0; i < M; ++i) {
    const float x = (m.texels[i] % kR + 0.5f) / kR, y = (m.texels[i] / kR + 0.5f) / kR;
    m.mean_height[i] = flat ? 0.0f : 2.0f * std::sin(6 * x) * std::cos(5 * y);
    m.mean_texture.segment<3>(3 * i) << 0.4f + 0.3f * x, 0.5f, 0.6f + 0.2f * y;
    if (!flat) {
      m.height_modes(i, 1) = std::exp(-((x - 0.5f) * (x - 0.5f) + (y - 0.5f) * (y - 0.5f)) / 0.02f);
      m.height_modes(i, 2) = 0.5f * std::sin(12 * x);
    }
    m.texture_modes.block<3, 1>(3 * i, 0) << 0.0f, 0.01f, 0.0f;
    m.texture_modes.block<3, 1>(3 * i, 2) << 0.02f * x, 0.0f, -0.01f;
  }
  m.shape_modes = Eigen::MatrixXf::Zero(3 * L, K);
  for (int l = 0; l < L; ++l) {
    const float y = m.mean_shape(l, 1);
    if (y < -20) m.shape_modes(3 * l + 1, 0) = -1.0f;  // jaw
    m.shape_modes(3 * l + 2, 2) =
        0.5f * std::exp(-(m.mean_shape.row(l).head<2>().squaredNorm()) / 3000.0f);
  }
  m.eigenvalues = Eigen::VectorXd(K);
  m.eigenvalues << 16.0, 4.0, 1.0;  // sd 4, 2, 1
  m.all_eigenvalues = m.eigenvalues;
  m.fps = 25.0;
  for (int f = 0; f < 20; ++f) {
    pca::TrainingFrame fr;
    fr.frame = f + 3;  // the training starts at scan frame 3
    fr.params = Eigen::VectorXf(K);
    fr.params << 4.0f * std::sin(0.4f * f), 2.0f * std::cos(0.3f * f), std::sin(0.7f * f);
    fr.pose.R =
        Eigen::AngleAxisd(0.1 * std::sin(0.2 * f), Eigen::Vector3d::UnitY()).toRotationMatrix();
    fr.pose.t = Eigen::Vector3d(f * 0.5, 0, -2);
    m.frames.push_back(fr);
  }
  return m;
}

}  // namespace hf::test
