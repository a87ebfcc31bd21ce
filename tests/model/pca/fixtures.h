#pragma once
// Generated training sets for the PCA tests: encoded frames with a known
// low-rank structure, f_j = mean + sum_k c_jk u_k (+ noise), so the model's
// modes, eigenvalues, projections and syntheses can be checked against truth.
//
// The shape part of every mode is a symmetric linear strain S of an isotropic
// mean shape (sum_i m_i m_i^T = c I): such a deformation leaves Procrustes'
// optimum at the identity, so alignment does not mix pose into the modes (up
// to one global rotation, fixed by the gauge). Every frame is then moved by a
// random rigid pose.
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "model/geom/encoded_frame.h"
#include "model/pca/appearance_model.h"
#include "model/pca/procrustes.h"

namespace hf::pca::test {

struct SetOptions {
  int frames = 30;
  int size = 16;       // R
  int landmarks = 12;  // L
  std::vector<double> sigmas = {3.0, 2.0,
                                1.0};  // standard deviations of the true modes (unit weights)
  double noise = 0.0;  // i.i.d. noise std added to every unmasked value (shape in mm too)
  bool random_pose = true;
  unsigned seed = 7;
};

struct SyntheticSet {
  geom::CoarseTopology topology;
  cv::Mat mask;  // disk inside the R x R image; 255 outside
  std::vector<int> texels;
  std::vector<geom::EncodedFrame> frames;
  Eigen::VectorXd mean;     // D = 3L + 4M, in the model's layout (shape in model coordinates)
  Eigen::MatrixXd modes;    // D x k, orthonormal (unit weights)
  Eigen::MatrixXd coeffs;   // N x k, zero-mean, orthogonal columns: c_jk
  std::vector<Pose> poses;  // the rigid pose of each frame
  int L = 0, M = 0;
};

inline Eigen::Matrix3d random_rotation(std::mt19937& rng, double max_angle) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Vector3d axis(u(rng), u(rng), u(rng));
  axis.normalize();
  return Eigen::AngleAxisd(max_angle * u(rng), axis).toRotationMatrix();
}

inline SyntheticSet make_set(const SetOptions& o) {
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> g(0.0, 1.0);
  SyntheticSet s;
  const int R = o.size, L = o.landmarks, N = o.frames, k = static_cast<int>(o.sigmas.size());
  s.L = L;
  // Mask: a disk, so the texel set is not the whole image.
  s.mask = cv::Mat(R, R, CV_8UC1, cv::Scalar(255));
  for (int y = 0; y < R; ++y)
    for (int x = 0; x < R; ++x)
      if (std::hypot(x + 0.5 - R / 2.0, y + 0.5 - R / 2.0) < 0.45 * R) s.mask.at<uchar>(y, x) = 0;
  s.texels = unmasked_texels(s.mask);
  s.M = static_cast<int>(s.texels.size());
  const int M = s.M, D = 3 * L + 4 * M;

  // Isotropic, centred mean shape, about 50 mm across.
  Eigen::MatrixX3d ms(L, 3);
  for (int i = 0; i < L; ++i) ms.row(i) << g(rng), g(rng), g(rng);
  ms.rowwise() -= ms.colwise().mean();
  Eigen::Matrix3d C = ms.transpose() * ms;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  ms = ms * es.operatorInverseSqrt() * 30.0;
  s.topology.image_size = R;
  s.topology.mean_px.resize(L, 2);
  s.topology.mean_img.resize(L, 2);
  for (int i = 0; i < L; ++i) {
    s.topology.mean_px.row(i) << static_cast<float>(100 + ms(i, 0)),
        static_cast<float>(100 - ms(i, 1));
    s.topology.mean_img.row(i) << static_cast<float>(R / 2.0 + ms(i, 0) * R / 200),
        static_cast<float>(R / 2.0 - ms(i, 1) * R / 200);
  }
  s.topology.triangles.resize(L - 2, 3);
  for (int t = 0; t < L - 2; ++t) s.topology.triangles.row(t) << 0, t + 1, t + 2;

  s.mean.resize(D);
  for (int i = 0; i < L; ++i)
    for (int c = 0; c < 3; ++c) s.mean[3 * i + c] = ms(i, c);
  for (int i = 0; i < M; ++i) s.mean[3 * L + i] = 2.0 * std::sin(0.3 * i);  // heights, mm
  for (int i = 0; i < 3 * M; ++i)
    s.mean[3 * L + M + i] = 0.5 + 0.2 * std::cos(0.11 * i);  // texture

  // Modes: symmetric strains on the shape, random on heights and texture, then orthonormalised.
  Eigen::MatrixXd U(D, k);
  for (int m = 0; m < k; ++m) {
    Eigen::Matrix3d S;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) S(a, b) = g(rng);
    S = (0.5 * (S + S.transpose())).eval();  // eval: transpose aliases S
    Eigen::MatrixX3d d = ms * S;             // rows m_i^T S = (S m_i)^T
    for (int i = 0; i < L; ++i)
      for (int c = 0; c < 3; ++c) U(3 * i + c, m) = d(i, c) * 0.05;
    for (int i = 3 * L; i < D; ++i) U(i, m) = g(rng) * 0.05;
  }
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(U);
  s.modes = qr.householderQ() * Eigen::MatrixXd::Identity(D, k);

  // Coefficients: zero-mean, orthogonal columns with sum_j c_jk^2 = (N - 1) sigma_k^2.
  Eigen::MatrixXd Cf(N, k);
  for (int j = 0; j < N; ++j)
    for (int m = 0; m < k; ++m) Cf(j, m) = g(rng);
  Cf.rowwise() -= Cf.colwise().mean();
  Eigen::HouseholderQR<Eigen::MatrixXd> qc(Cf);
  Eigen::MatrixXd Q = qc.householderQ() * Eigen::MatrixXd::Identity(N, k);
  for (int m = 0; m < k; ++m) Q.col(m) *= std::sqrt(N - 1.0) * o.sigmas[m];
  s.coeffs = Q;

  for (int j = 0; j < N; ++j) {
    Eigen::VectorXd f = s.mean + s.modes * s.coeffs.row(j).transpose();
    if (o.noise > 0)
      for (int i = 0; i < D; ++i) f[i] += o.noise * g(rng);
    Pose p;
    if (o.random_pose) {
      p.R = random_rotation(rng, 0.4);
      p.t = Eigen::Vector3d(g(rng), g(rng), g(rng)) * 20.0;
    }
    s.poses.push_back(p);
    geom::EncodedFrame e;
    e.frame = j;
    MatX3f shape(L, 3);
    for (int i = 0; i < L; ++i)
      for (int c = 0; c < 3; ++c) shape(i, c) = static_cast<float>(f[3 * i + c]);
    e.shape3d = p.apply(shape);
    // Masked texels hold garbage the model must ignore.
    e.height = cv::Mat(R, R, CV_32FC1, cv::Scalar(1e6));
    e.texture = cv::Mat(R, R, CV_32FC3, cv::Scalar(-7, 9, 1e5));
    e.missing = cv::Mat::zeros(R, R, CV_8UC1);
    for (int i = 0; i < M; ++i) {
      int y = s.texels[i] / R, x = s.texels[i] % R;
      e.height.at<float>(y, x) = static_cast<float>(f[3 * L + i]);
      cv::Vec3f& t = e.texture.at<cv::Vec3f>(y, x);
      for (int c = 0; c < 3; ++c) t[c] = static_cast<float>(f[3 * L + M + 3 * i + c]);
    }
    s.frames.push_back(std::move(e));
  }
  return s;
}

}  // namespace hf::pca::test
