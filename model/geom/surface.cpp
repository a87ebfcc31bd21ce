#include "model/geom/surface.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "model/core/bilinear.h"

namespace hf::geom {

NormalStencil ray_normal_stencil(const MatX3i& triangles, int num_landmarks, int smoothing) {
  const int L = num_landmarks;
  // Per vertex: its weights over the triangles (sorted maps: a fixed order of
  // summation, so every build sums the same numbers the same way).
  std::vector<std::map<int, double>> w(static_cast<std::size_t>(L));
  std::vector<std::set<int>> nb(static_cast<std::size_t>(L));
  for (Eigen::Index t = 0; t < triangles.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles(t, k), b = triangles(t, (k + 1) % 3);
      w[static_cast<std::size_t>(a)][static_cast<int>(t)] = 1.0;
      nb[static_cast<std::size_t>(a)].insert(b);
      nb[static_cast<std::size_t>(b)].insert(a);
    }
  for (int step = 0; step < smoothing; ++step) {
    std::vector<std::map<int, double>> next(w.size());
    for (int v = 0; v < L; ++v) {
      auto& out = next[static_cast<std::size_t>(v)];
      for (const auto& [t, x] : w[static_cast<std::size_t>(v)]) out[t] += 0.5 * x;
      const auto& ring = nb[static_cast<std::size_t>(v)];
      if (ring.empty()) continue;
      const double share = 0.5 / static_cast<double>(ring.size());
      for (int u : ring)
        for (const auto& [t, x] : w[static_cast<std::size_t>(u)]) out[t] += share * x;
    }
    w = std::move(next);
  }
  NormalStencil s;
  for (int v = 0; v < L; ++v) {
    double top = 0;
    for (const auto& [t, x] : w[static_cast<std::size_t>(v)]) top = std::max(top, x);
    for (const auto& [t, x] : w[static_cast<std::size_t>(v)]) {
      if (x < 1e-4 * top) continue;
      s.vertex.push_back(v);
      s.triangle.push_back(t);
      s.weight.push_back(static_cast<float>(x / top));
    }
  }
  return s;
}

MatX3f ray_normals(const NormalStencil& stencil, const MatX3i& triangles, const MatX3f& shape3d) {
  const Eigen::Index T = triangles.rows();
  MatX3f face(T, 3);
  for (Eigen::Index t = 0; t < T; ++t) {
    const Eigen::Vector3f a = shape3d.row(triangles(t, 0)).transpose(),
                          b = shape3d.row(triangles(t, 1)).transpose(),
                          c = shape3d.row(triangles(t, 2)).transpose();
    face.row(t) = (b - a).cross(c - a).transpose();
  }
  MatX3f N = MatX3f::Zero(shape3d.rows(), 3);
  for (std::size_t k = 0; k < stencil.vertex.size(); ++k)
    N.row(stencil.vertex[k]) += stencil.weight[k] * face.row(stencil.triangle[k]);
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    const float len = N.row(i).norm();
    if (len > 0) N.row(i) /= len;
  }
  return N;
}

MatX3f ray_normals(const CoarseTopology& topology, const MatX3f& shape3d) {
  if (topology.ray_smoothing == 0) return vertex_normals(shape3d, topology.triangles);
  return ray_normals(
      ray_normal_stencil(topology.triangles, topology.num_landmarks(), topology.ray_smoothing),
      topology.triangles, shape3d);
}

CoarseSurface make_coarse_surface(const CoarseTopology& topology, const MatX3f& shape3d) {
  CoarseSurface s;
  s.triangles = &topology.triangles;
  s.V = shape3d;
  s.N = ray_normals(topology, shape3d);
  s.base = topology.ray_base;
  return s;
}

float sample_bilinear(const cv::Mat& image, float x, float y) {
  return bilinear_at<float>(image, x - 0.5f, y - 0.5f);  // texel centres at +0.5
}

float mm_per_texel(const CoarseTopology& topology, const MatX3f& shape3d) {
  double mm = 0, tx = 0;
  const MatX3i& T = topology.triangles;
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    for (int e = 0; e < 3; ++e) {
      int a = T(t, e), b = T(t, (e + 1) % 3);
      mm += (shape3d.row(a) - shape3d.row(b)).norm();
      tx += (topology.mean_img.row(a) - topology.mean_img.row(b)).norm();
    }
  return tx > 0 ? static_cast<float>(mm / tx) : 1.f;
}

Eigen::Vector2f mm_per_texel_xy(const CoarseTopology& topology, const MatX3f& shape3d) {
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  const MatX3i& T = topology.triangles;
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    for (int e = 0; e < 3; ++e) {
      int i = T(t, e), j = T(t, (e + 1) % 3);
      Eigen::Vector2d d =
          (topology.mean_img.row(i) - topology.mean_img.row(j)).transpose().cast<double>();
      Eigen::Vector2d row(d.x() * d.x(), d.y() * d.y());
      const double l2 = (shape3d.row(i) - shape3d.row(j)).squaredNorm();
      A += row * row.transpose();
      b += row * l2;
    }
  const float iso = mm_per_texel(topology, shape3d);
  if (std::abs(A.determinant()) < 1e-9 * std::max(1.0, A.squaredNorm())) return {iso, iso};
  Eigen::Vector2d s2 = A.ldlt().solve(b);
  if (s2.x() <= 0 || s2.y() <= 0) return {iso, iso};
  return {static_cast<float>(std::sqrt(s2.x())), static_cast<float>(std::sqrt(s2.y()))};
}

}  // namespace hf::geom
