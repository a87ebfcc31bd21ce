#include "model/pca/procrustes.h"

#include <cmath>
#include <string>

#include "model/core/error.h"

namespace hf::pca {
namespace {

Eigen::MatrixX3d to_double(const MatX3f& m) { return m.cast<double>(); }

double rms_between(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
  if (a.rows() == 0) return 0.0;
  return std::sqrt((a - b).squaredNorm() / static_cast<double>(a.rows()));
}

}  // namespace

Alignment align_shapes(const std::vector<MatX3f>& shapes, const AlignOptions& options) {
  if (shapes.empty()) throw Error("Procrustes alignment: no shapes to align");
  const Eigen::Index L = shapes[0].rows();
  if (L < 3)
    throw Error("Procrustes alignment: shapes need at least 3 landmarks (got " + std::to_string(L) +
                ")");
  std::vector<Eigen::MatrixX3d> x(shapes.size());
  for (size_t i = 0; i < shapes.size(); ++i) {
    if (shapes[i].rows() != L)
      throw Error("Procrustes alignment: frame " + std::to_string(i) + " has " +
                  std::to_string(shapes[i].rows()) + " landmarks, frame 0 has " +
                  std::to_string(L));
    if (!shapes[i].allFinite())
      throw Error("Procrustes alignment: frame " + std::to_string(i) +
                  " has a non-finite landmark position");
    x[i] = to_double(shapes[i]);
  }
  Eigen::MatrixX3d mean = x[0].rowwise() - x[0].colwise().mean();
  const double size0 = mean.norm();  // RMS size of the reference, kept under Similarity
  Alignment out;
  out.poses.resize(x.size());
  std::vector<Eigen::MatrixX3d> aligned(x.size());
  for (int it = 0; it < std::max(1, options.max_iterations); ++it) {
    Eigen::MatrixX3d sum = Eigen::MatrixX3d::Zero(L, 3);
    for (size_t i = 0; i < x.size(); ++i) {
      // Pose maps model -> frame, so fit frame <- mean; aligned = pose^-1(frame).
      Pose to_model = umeyama(x[i], mean, options.scaling);
      aligned[i] = to_model.apply(x[i]);
      sum += aligned[i];
    }
    Eigen::MatrixX3d next = sum / static_cast<double>(x.size());
    // Fix the gauge: bring the new mean back onto the old one (rigidly) and
    // keep its size, so the model frame stays frame 0's, centred.
    next = next.rowwise() - next.colwise().mean();
    Pose g = umeyama(next, mean, Scaling::Rigid);
    next = g.apply(next);
    next = next.rowwise() - next.colwise().mean();
    if (options.scaling == Scaling::Similarity && next.norm() > 0) next *= size0 / next.norm();
    double moved = rms_between(next, mean);
    mean = next;
    out.iterations = it + 1;
    if (moved < options.tolerance_mm) break;
  }
  // Final poses against the converged mean.
  out.aligned.resize(x.size());
  double se = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    Pose to_model = umeyama(x[i], mean, options.scaling);
    Eigen::MatrixX3d a = to_model.apply(x[i]);
    // Invert: frame = s R a + t  with  a = s' R' x + t'.
    Pose p;
    p.R = to_model.R.transpose();
    p.scale = 1.0 / to_model.scale;
    p.t = -p.scale * p.R * to_model.t;
    out.poses[i] = p;
    out.aligned[i] = a.cast<float>();
    se += (a - mean).squaredNorm();
  }
  out.mean = mean.cast<float>();
  out.rms_mm = std::sqrt(se / static_cast<double>(x.size() * L));
  return out;
}

}  // namespace hf::pca
