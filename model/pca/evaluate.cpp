#include "model/pca/evaluate.h"

#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <random>
#include <string>

#include "model/core/error.h"

namespace hf::pca {
namespace {

struct Eig {
  Eigen::VectorXd lam;  // descending, positive
  Eigen::MatrixXd V;    // columns
};

Eig eig_desc(const Eigen::MatrixXd& G, int max_rank) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G);
  Eigen::VectorXd lam = es.eigenvalues().reverse();
  Eigen::MatrixXd V = es.eigenvectors().rowwise().reverse();
  const double lmax = lam.size() ? std::max(lam[0], 0.0) : 0.0;
  int r = 0;
  while (r < std::min<int>(max_rank, static_cast<int>(lam.size())) && lam[r] > lmax * 1e-12 &&
         lam[r] > 1e-300)
    ++r;
  return {lam.head(r), V.leftCols(r)};
}

// Squared block errors -> RMS in physical units.
BlockError to_rms(const Eigen::Vector3d& se, int L, int M) {
  return {std::sqrt(std::max(0.0, se[0]) / L), std::sqrt(std::max(0.0, se[1]) / M),
          std::sqrt(std::max(0.0, se[2]) / (3.0 * M))};
}

}  // namespace

double BlockError::texture_psnr_db() const {
  if (texture <= 0) return std::numeric_limits<double>::infinity();
  return 20.0 * std::log10(1.0 / texture);
}

Evaluation evaluate(const AppearanceModel& m, const EvalOptions& o, const Progress& progress) {
  if (m.gram.empty())
    throw Error(
        "evaluation needs the model's training Gram matrices (gram.bin), and this model has none; "
        "rebuild it");
  const int N = m.gram.num_frames();
  if (N < 3)
    throw Error("evaluation needs at least 3 training frames, the model has " + std::to_string(N));
  const int L = m.num_landmarks(), M = m.num_texels();
  const std::array<const Eigen::MatrixXd*, 3> H = {&m.gram.shape, &m.gram.height, &m.gram.texture};
  const Eigen::Vector3d w2(m.weights.shape * m.weights.shape, m.weights.height * m.weights.height,
                           m.weights.texture * m.weights.texture);
  Eigen::MatrixXd G = w2[0] * *H[0] + w2[1] * *H[1] + w2[2] * *H[2];

  Evaluation ev;
  ev.num_frames = N;
  Eig full = eig_desc(G, N - 1);
  const int r = static_cast<int>(full.lam.size());
  // Leave-one-out models have rank N - 2.
  const int kmax = std::max(1, std::min({o.max_modes, r, N - 2}));
  for (int k = 1; k <= kmax; ++k) ev.modes.push_back(k);
  const double total = full.lam.sum();
  double acc = 0.0;
  for (int k = 0; k < kmax; ++k) ev.compactness.push_back((acc += full.lam[k]) / total);

  // --- reconstruction of the training frames ---
  std::vector<Eigen::MatrixXd> HV(3), VHV(3);
  for (int b = 0; b < 3; ++b) {
    HV[b] = *H[b] * full.V.leftCols(kmax);
    VHV[b] = full.V.leftCols(kmax).transpose() * HV[b];
  }
  std::vector<Eigen::Vector3d> rec(kmax, Eigen::Vector3d::Zero());
  for (int j = 0; j < N; ++j) {
    for (int b = 0; b < 3; ++b) {
      double s1 = 0.0, s2 = 0.0;
      for (int k = 0; k < kmax; ++k) {
        const double vk = full.V(j, k);
        s1 += vk * HV[b](j, k);
        double cross = 0.0;
        for (int mm = 0; mm < k; ++mm) cross += full.V(j, mm) * VHV[b](mm, k);
        s2 += 2.0 * vk * cross + vk * vk * VHV[b](k, k);
        rec[k][b] += (*H[b])(j, j) - 2.0 * s1 + s2;
      }
    }
  }
  for (int k = 0; k < kmax; ++k) ev.reconstruction.push_back(to_rms(rec[k] / N, L, M));
  progress.step("evaluating", 0.05);

  // --- generalisation: leave one out ---
  std::vector<std::vector<Eigen::Vector3d>> loo(
      N, std::vector<Eigen::Vector3d>(kmax, Eigen::Vector3d::Zero()));
  std::atomic<int> done{0};
  std::mutex pm;
  tbb::parallel_for(0, N, [&](int i) {
    std::vector<int> S;
    for (int a = 0; a < N; ++a)
      if (a != i) S.push_back(a);
    const int n = N - 1;
    // Recentre every block on the mean of S: H' = H - m 1^T - 1 m^T + c.
    std::array<Eigen::MatrixXd, 3> Hss;
    std::array<Eigen::VectorXd, 3> Hsi;
    std::array<double, 3> Hii;
    Eigen::MatrixXd Gss = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd Gsi = Eigen::VectorXd::Zero(n);
    for (int b = 0; b < 3; ++b) {
      const Eigen::MatrixXd& Hb = *H[b];
      Eigen::VectorXd mvec = Eigen::VectorXd::Zero(N);
      for (int a : S) mvec += Hb.col(a);
      mvec /= n;
      double c = 0.0;
      for (int a : S) c += mvec[a];
      c /= n;
      Hss[b].resize(n, n);
      Hsi[b].resize(n);
      for (int x = 0; x < n; ++x) {
        for (int y = 0; y < n; ++y) Hss[b](x, y) = Hb(S[x], S[y]) - mvec[S[x]] - mvec[S[y]] + c;
        Hsi[b][x] = Hb(S[x], i) - mvec[S[x]] - mvec[i] + c;
      }
      Hii[b] = Hb(i, i) - 2.0 * mvec[i] + c;
      Gss += w2[b] * Hss[b];
      Gsi += w2[b] * Hsi[b];
    }
    Eig e = eig_desc(Gss, n - 1);
    const int kk = std::min(kmax, static_cast<int>(e.lam.size()));
    Eigen::MatrixXd A = e.V.leftCols(kk) * e.lam.head(kk).cwiseSqrt().cwiseInverse().asDiagonal();
    Eigen::VectorXd coef = A.transpose() * Gsi;  // projection of the left-out frame
    for (int b = 0; b < 3; ++b) {
      Eigen::MatrixXd HA = Hss[b] * A;  // n x kk
      Eigen::VectorXd Halpha = Eigen::VectorXd::Zero(n);
      double lin = 0.0, quad = 0.0;
      for (int k = 0; k < kmax; ++k) {
        if (k < kk) {
          const double ck = coef[k];
          lin += ck * A.col(k).dot(Hsi[b]);
          quad += 2.0 * ck * A.col(k).dot(Halpha) + ck * ck * A.col(k).dot(HA.col(k));
          Halpha += ck * HA.col(k);
        }
        loo[i][k][b] = Hii[b] - 2.0 * lin + quad;
      }
    }
    int d = ++done;
    std::lock_guard<std::mutex> lock(pm);
    progress.step("evaluating", 0.05 + 0.75 * d / N);
  });
  for (int k = 0; k < kmax; ++k) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    for (int i = 0; i < N; ++i) s += loo[i][k];
    ev.generalisation.push_back(to_rms(s / N, L, M));
  }

  // --- specificity ---
  // b ~ N(0, lambda / (N - 1)); sample = sum_k b_k phi_k with phi_k's block b
  // Y_b^T a_k, a_k = v_k / sqrt(lambda_k). Distances via Q_b = A^T H_b A and C_b = A^T H_b.
  Eigen::MatrixXd A =
      full.V.leftCols(kmax) * full.lam.head(kmax).cwiseSqrt().cwiseInverse().asDiagonal();
  std::vector<Eigen::MatrixXd> Q(3), C(3);
  for (int b = 0; b < 3; ++b) {
    C[b] = A.transpose() * *H[b];  // kmax x N
    Q[b] = C[b] * A;
  }
  Eigen::VectorXd sd = (full.lam.head(kmax) / (N - 1.0)).cwiseSqrt();
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const int S = std::max(1, o.samples);
  Eigen::MatrixXd Z(kmax, S);
  for (int s = 0; s < S; ++s)
    for (int k = 0; k < kmax; ++k) Z(k, s) = g(rng) * sd[k];
  ev.specificity.resize(kmax);
  tbb::parallel_for(0, kmax, [&](int k0) {
    const int k = k0 + 1;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int s = 0; s < S; ++s) {
      Eigen::VectorXd bvec = Z.col(s).head(k);
      Eigen::Vector3d q;
      std::array<Eigen::RowVectorXd, 3> u;
      for (int b = 0; b < 3; ++b) {
        q[b] = bvec.dot(Q[b].topLeftCorner(k, k) * bvec);
        u[b] = bvec.transpose() * C[b].topRows(k);
      }
      int best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      Eigen::Vector3d best_blocks = Eigen::Vector3d::Zero();
      for (int j = 0; j < N; ++j) {
        Eigen::Vector3d d;
        for (int b = 0; b < 3; ++b) d[b] = std::max(0.0, q[b] - 2.0 * u[b][j] + (*H[b])(j, j));
        double wd = w2.dot(d);
        if (wd < best_d) best_d = wd, best = j, best_blocks = d;
      }
      (void)best;
      BlockError e = to_rms(best_blocks, L, M);
      sum += Eigen::Vector3d(e.shape_mm, e.height_mm, e.texture);
    }
    sum /= S;
    ev.specificity[k0] = {sum[0], sum[1], sum[2]};
  });
  progress.step("evaluating", 1.0);
  return ev;
}

}  // namespace hf::pca
