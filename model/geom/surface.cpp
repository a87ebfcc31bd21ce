#include "model/geom/surface.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "model/core/bilinear.h"

namespace hf::geom {

CoarseSurface make_coarse_surface(const CoarseTopology& topology, const MatX3f& shape3d) {
  CoarseSurface s;
  s.triangles = &topology.triangles;
  s.V = shape3d;
  s.N = vertex_normals(shape3d, topology.triangles);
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
      Eigen::Vector2d d = (topology.mean_img.row(i) - topology.mean_img.row(j)).transpose().cast<double>();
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
