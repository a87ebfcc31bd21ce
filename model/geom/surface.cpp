#include "model/geom/surface.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace hf::geom {

MatX3f vertex_normals(const MatX3f& V, const MatX3i& F) {
  MatX3f N = MatX3f::Zero(V.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    Eigen::Vector3f a = V.row(F(f, 0)).transpose(), b = V.row(F(f, 1)).transpose(),
                    c = V.row(F(f, 2)).transpose();
    Eigen::Vector3f n = (b - a).cross(c - a);  // length = 2 x area: area weighting
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += n.transpose();
  }
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    float len = N.row(i).norm();
    if (len > 0) N.row(i) /= len;
  }
  return N;
}

MatX3f vertex_normals(const Mesh& mesh) { return vertex_normals(mesh.V, mesh.F); }

CoarseSurface make_coarse_surface(const CoarseTopology& topology, const MatX3f& shape3d) {
  CoarseSurface s;
  s.triangles = &topology.triangles;
  s.V = shape3d;
  s.N = vertex_normals(shape3d, topology.triangles);
  return s;
}

float sample_bilinear(const cv::Mat& image, float x, float y) {
  const float fx = std::clamp(x - 0.5f, 0.f, static_cast<float>(image.cols - 1));
  const float fy = std::clamp(y - 0.5f, 0.f, static_cast<float>(image.rows - 1));
  const int x0 = std::min(static_cast<int>(fx), image.cols - 1);
  const int y0 = std::min(static_cast<int>(fy), image.rows - 1);
  const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
  const float ax = fx - x0, ay = fy - y0;
  const float* r0 = image.ptr<float>(y0);
  const float* r1 = image.ptr<float>(y1);
  return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x1]);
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
