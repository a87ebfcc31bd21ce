#pragma once
// Rigid (optionally similarity) least-squares alignment of two point sets:
// Umeyama's closed form ("Least-squares estimation of transformation
// parameters between two point patterns", PAMI 1991). The one copy of this
// kernel: the model's Procrustes alignment (model/pca/procrustes.h) and the
// coarse vertices' moves in 3D (geom::unturn_in_3d, model/geom/lift.h).
#include <Eigen/Core>

#include "model/core/mesh.h"

namespace hf {

// A pose: x_frame = scale * R * x_model + t (mm). R is a proper rotation
// (det +1); scale is 1 for rigid alignment.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1.0;

  // Applies the pose to #L x 3 points in model coordinates (mm).
  MatX3f apply(const MatX3f& model_points) const;
  Eigen::MatrixX3d apply(const Eigen::MatrixX3d& model_points) const;
  // The inverse: frame coordinates back to model coordinates.
  MatX3f remove(const MatX3f& frame_points) const;
};

enum class Scaling { Rigid, Similarity };

// Umeyama: the pose minimising sum_i |dst_i - (s R src_i + t)|^2 over
// rotations R (reflections excluded), translations t and, with
// Scaling::Similarity, scales s > 0. src, dst: #L x 3, same order, L >= 3
// (hf::Error otherwise). Degenerate input (all points coincident) gives the
// identity rotation.
Pose umeyama(const MatX3f& src, const MatX3f& dst, Scaling scaling);
Pose umeyama(const Eigen::MatrixX3d& src, const Eigen::MatrixX3d& dst, Scaling scaling);

}  // namespace hf
