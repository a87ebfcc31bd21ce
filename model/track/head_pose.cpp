#include "model/track/head_pose.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "model/core/mesh.h"

namespace hf::track {

ReferenceSurface::ReferenceSurface(const Mesh& frame0, float cell_mm)
    : V_(frame0.V), N_(vertex_normals(frame0)), cell_(cell_mm) {
  for (int i = 0; i < V_.rows(); ++i) {
    if (N_.row(i).squaredNorm() == 0.0f) continue;  // on no face
    const Eigen::Vector3f p = V_.row(i);
    grid_[key(static_cast<int>(std::floor(p.x() / cell_)),
              static_cast<int>(std::floor(p.y() / cell_)),
              static_cast<int>(std::floor(p.z() / cell_)))]
        .push_back(i);
  }
}

std::int64_t ReferenceSurface::key(int x, int y, int z) const {
  return (static_cast<std::int64_t>(x & 0x1FFFFF) << 42) |
         (static_cast<std::int64_t>(y & 0x1FFFFF) << 21) | static_cast<std::int64_t>(z & 0x1FFFFF);
}

int ReferenceSurface::nearest(const Eigen::Vector3f& p) const {
  const int cx = static_cast<int>(std::floor(p.x() / cell_)),
            cy = static_cast<int>(std::floor(p.y() / cell_)),
            cz = static_cast<int>(std::floor(p.z() / cell_));
  int best = -1;
  float bd = cell_ * cell_ * 2.25f;  // within 1.5 cells
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        auto it = grid_.find(key(cx + dx, cy + dy, cz + dz));
        if (it == grid_.end()) continue;
        for (int i : it->second) {
          const float d = (V_.row(i).transpose() - p).squaredNorm();
          if (d < bd || (d == bd && i < best)) bd = d, best = i;
        }
      }
  return best;
}

HeadPose register_rigid(const ReferenceSurface& ref, const MatX3f& moving, const HeadPose& init,
                        const PoseOptions& o) {
  HeadPose pose = init;
  const int n = static_cast<int>(moving.rows());
  if (n == 0) return pose;
  const int stride = std::max(1, n / std::max(1, o.max_points));
  struct Match {
    Eigen::Vector3f x, q, nrm;
    float r;
  };
  std::vector<Match> m;
  for (int it = 0; it < o.iterations; ++it) {
    m.clear();
    int tried = 0;
    for (int i = 0; i < n; i += stride) {
      ++tried;
      const Eigen::Vector3f x = pose.apply(moving.row(i).transpose());
      const int j = ref.nearest(x);
      if (j < 0) continue;
      const Eigen::Vector3f q = ref.vertices().row(j).transpose();
      if ((x - q).norm() > o.max_match_mm) continue;
      const Eigen::Vector3f nrm = ref.normals().row(j).transpose();
      m.push_back({x, q, nrm, (x - q).dot(nrm)});
    }
    pose.matched = tried ? static_cast<float>(m.size()) / tried : 0.0f;
    if (m.size() < 12) break;
    // Keep the closest fraction (stable order: ties by position in the list).
    const size_t keep = std::max<size_t>(12, static_cast<size_t>(o.keep * m.size()));
    std::stable_sort(m.begin(), m.end(),
                     [](const Match& a, const Match& b) { return std::abs(a.r) < std::abs(b.r); });
    m.resize(std::min(keep, m.size()));
    // Point-to-plane, linearised: (x + w x x + tau - q) . n = 0.
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    double ss = 0;
    for (const Match& k : m) {
      Eigen::Matrix<double, 6, 1> J;
      J.head<3>() = k.x.cross(k.nrm).cast<double>();
      J.tail<3>() = k.nrm.cast<double>();
      A += J * J.transpose();
      b -= J * static_cast<double>(k.r);
      ss += static_cast<double>(k.r) * k.r;
    }
    pose.rms_mm = static_cast<float>(std::sqrt(ss / m.size()));
    pose.iterations = it + 1;
    const Eigen::Matrix<double, 6, 1> d = A.ldlt().solve(b);
    if (!d.allFinite()) break;
    const Eigen::Vector3f w = d.head<3>().cast<float>(), tau = d.tail<3>().cast<float>();
    const float angle = w.norm();
    const Eigen::Matrix3f dR = angle > 0 ? Eigen::AngleAxisf(angle, w / angle).toRotationMatrix()
                                         : Eigen::Matrix3f::Identity();
    pose.R = dR * pose.R;
    pose.t = dR * pose.t + tau;
    // Re-orthonormalise (float drift over many compositions).
    Eigen::JacobiSVD<Eigen::Matrix3f> svd(pose.R, Eigen::ComputeFullU | Eigen::ComputeFullV);
    pose.R = svd.matrixU() * svd.matrixV().transpose();
    if (angle < 1e-6f && tau.norm() < 1e-4f) break;
  }
  return pose;
}

}  // namespace hf::track
