#include "model/core/rigid.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <string>

#include "model/core/error.h"

namespace hf {

MatX3f Pose::apply(const MatX3f& model_points) const {
  return apply(Eigen::MatrixX3d(model_points.cast<double>())).cast<float>();
}

Eigen::MatrixX3d Pose::apply(const Eigen::MatrixX3d& x) const {
  return (scale * x * R.transpose()).rowwise() + t.transpose();
}

MatX3f Pose::remove(const MatX3f& frame_points) const {
  Eigen::MatrixX3d x = frame_points.cast<double>();
  Eigen::MatrixX3d y = ((x.rowwise() - t.transpose()) * R) / scale;
  return y.cast<float>();
}

Pose umeyama(const Eigen::MatrixX3d& src, const Eigen::MatrixX3d& dst, Scaling scaling) {
  if (src.rows() != dst.rows() || src.rows() < 3)
    throw Error("rigid alignment needs two shapes of at least 3 equal-numbered points (got " +
                std::to_string(src.rows()) + " and " + std::to_string(dst.rows()) + ")");
  const double n = static_cast<double>(src.rows());
  Eigen::RowVector3d mu_s = src.colwise().mean();
  Eigen::RowVector3d mu_d = dst.colwise().mean();
  Eigen::MatrixX3d xs = src.rowwise() - mu_s;
  Eigen::MatrixX3d xd = dst.rowwise() - mu_d;
  Eigen::Matrix3d cov = xd.transpose() * xs / n;  // Sigma_xy of Umeyama (dst x src)
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d d = Eigen::Vector3d::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) d(2) = -1.0;
  Pose p;
  p.R = svd.matrixU() * d.asDiagonal() * svd.matrixV().transpose();
  double var_s = xs.squaredNorm() / n;
  if (scaling == Scaling::Similarity && var_s > 0)
    p.scale = svd.singularValues().dot(d) / var_s;
  else
    p.scale = 1.0;
  p.t = mu_d.transpose() - p.scale * p.R * mu_s.transpose();
  return p;
}

Pose umeyama(const MatX3f& src, const MatX3f& dst, Scaling scaling) {
  return umeyama(Eigen::MatrixX3d(src.cast<double>()), Eigen::MatrixX3d(dst.cast<double>()),
                 scaling);
}

}  // namespace hf
