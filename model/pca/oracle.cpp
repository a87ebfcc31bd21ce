#include "model/pca/oracle.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "model/core/error.h"

namespace hf::pca {

std::vector<OracleError> oracle_point_errors(const GroundTruthPoints& gt,
                                             const std::vector<int>& modes, Scaling scaling) {
  const int N = static_cast<int>(gt.xyz.size());
  if (N < 2) throw Error("oracle: the ground truth needs at least 2 frames");
  const size_t P = gt.xyz[0].size();
  std::vector<int> keep;
  for (size_t p = 0; p < P; ++p) {
    bool all = true;
    for (int f = 0; f < N && all; ++f) all = p < gt.xyz[f].size() && gt.xyz[f][p].has_value();
    if (all) keep.push_back(static_cast<int>(p));
  }
  if (keep.size() < 3)
    throw Error("oracle: fewer than 3 ground-truth points are visible in every frame");
  const int L = static_cast<int>(keep.size());
  std::vector<MatX3f> shapes(N, MatX3f(L, 3));
  for (int f = 0; f < N; ++f)
    for (int i = 0; i < L; ++i) shapes[f].row(i) = gt.xyz[f][keep[i]]->transpose();
  AlignOptions ao;
  ao.scaling = scaling;
  Alignment al = align_shapes(shapes, ao);
  Eigen::MatrixXd Y(N, 3 * L);
  for (int f = 0; f < N; ++f)
    Y.row(f) = Eigen::Map<const Eigen::RowVectorXf>(al.aligned[f].data(), 3 * L).cast<double>();
  Y.rowwise() -= Y.colwise().mean();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Y * Y.transpose());
  Eigen::MatrixXd V = es.eigenvectors().rowwise().reverse();
  std::vector<OracleError> out;
  for (int k : modes) {
    k = std::clamp(k, 0, N - 1);
    // Reconstruction of the training vectors with k modes: V_k V_k^T Y.
    Eigen::MatrixXd R = Y - V.leftCols(k) * (V.leftCols(k).transpose() * Y);
    out.push_back({k, std::sqrt(R.squaredNorm() / (static_cast<double>(N) * L))});
  }
  return out;
}

}  // namespace hf::pca
