#include "model/core/mesh.h"

#include <Eigen/Geometry>
#include <cmath>

namespace hf {

MatX3f vertex_normals(const MatX3f& V, const MatX3i& F) {
  MatX3f N = MatX3f::Zero(V.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3f a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3f n = (b - a).cross(c - a);  // length = twice the area: area weighting
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += n.transpose();
  }
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    const float len = N.row(i).norm();
    if (len > 0 && std::isfinite(len))
      N.row(i) /= len;
    else
      N.row(i).setZero();
  }
  return N;
}

MatX3f vertex_normals(const Mesh& mesh) { return vertex_normals(mesh.V, mesh.F); }

}  // namespace hf
