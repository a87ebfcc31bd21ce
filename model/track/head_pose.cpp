#include "model/track/head_pose.h"

#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "model/core/mesh.h"

namespace hf::track {

namespace {
constexpr std::int64_t kEmpty = -1;  // no cell key is negative (21-bit fields)
}  // namespace

ReferenceSurface::ReferenceSurface(const Mesh& frame0, float cell_mm)
    : V_(frame0.V), N_(vertex_normals(frame0)), cell_(cell_mm) {
  std::vector<std::pair<std::int64_t, int>> cells;  // (cell key, vertex)
  for (int i = 0; i < V_.rows(); ++i) {
    if (N_.row(i).squaredNorm() == 0.0f) continue;  // on no face
    const Eigen::Vector3f p = V_.row(i);
    cells.emplace_back(key(static_cast<int>(std::floor(p.x() / cell_)),
                           static_cast<int>(std::floor(p.y() / cell_)),
                           static_cast<int>(std::floor(p.z() / cell_))),
                       i);
  }
  std::sort(cells.begin(), cells.end());
  std::size_t occupied = 0;
  for (std::size_t k = 0; k < cells.size(); ++k)
    occupied += k == 0 || cells[k].first != cells[k - 1].first;
  std::size_t size = 16;
  while (size < 2 * occupied) size *= 2;  // at most half full
  keys_.assign(size, kEmpty);
  begin_.assign(size, 0);
  end_.assign(size, 0);
  order_.resize(cells.size());
  xyz_.resize(3 * cells.size());
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const int i = cells[k].second;
    order_[k] = i;
    for (int c = 0; c < 3; ++c) xyz_[3 * k + c] = V_(i, c);
    if (k == 0 || cells[k].first != cells[k - 1].first) {
      const std::size_t s = slot(cells[k].first);
      keys_[s] = cells[k].first;
      begin_[s] = static_cast<std::uint32_t>(k);
    }
    end_[slot(cells[k].first)] = static_cast<std::uint32_t>(k + 1);
  }
}

std::int64_t ReferenceSurface::key(int x, int y, int z) {
  return (static_cast<std::int64_t>(x & 0x1FFFFF) << 42) |
         (static_cast<std::int64_t>(y & 0x1FFFFF) << 21) | static_cast<std::int64_t>(z & 0x1FFFFF);
}

std::size_t ReferenceSurface::slot(std::int64_t k) const {
  const std::size_t mask = keys_.size() - 1;
  std::size_t s =
      static_cast<std::size_t>((static_cast<std::uint64_t>(k) * 0x9E3779B97F4A7C15ull) >> 20) &
      mask;
  while (keys_[s] != kEmpty && keys_[s] != k) s = (s + 1) & mask;
  return s;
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
        const std::size_t s = slot(key(cx + dx, cy + dy, cz + dz));
        if (keys_[s] == kEmpty) continue;
        for (std::uint32_t k = begin_[s]; k < end_[s]; ++k) {
          const float* q = &xyz_[3 * static_cast<std::size_t>(k)];
          const float ex = q[0] - p.x(), ey = q[1] - p.y(), ez = q[2] - p.z();
          const float d = ex * ex + ey * ey + ez * ez;
          const int i = order_[k];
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
  const int tried = (n + stride - 1) / stride;
  std::vector<int> nearest(static_cast<std::size_t>(tried));
  for (int it = 0; it < o.iterations; ++it) {
    // The nearest reference vertices in parallel, the matches in order.
    tbb::parallel_for(0, tried, [&](int k) {
      nearest[static_cast<std::size_t>(k)] =
          ref.nearest(pose.apply(moving.row(k * stride).transpose()));
    });
    m.clear();
    for (int k = 0; k < tried; ++k) {
      const int j = nearest[static_cast<std::size_t>(k)];
      if (j < 0) continue;
      const Eigen::Vector3f x = pose.apply(moving.row(k * stride).transpose());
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
