#include "model/geom/lod.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "model/core/error.h"
#include "model/geom/surface.h"

namespace hf::geom {

LodGrid build_lod_grid(const CoarseTopology& topology, int level) {
  if (level < 1 || level > 64)
    throw Error("LOD level " + std::to_string(level) + " is out of range; use 1 to 64.");
  const int L = level;
  const MatX3i& T = topology.triangles;
  const int nt = static_cast<int>(T.rows());

  std::vector<int> owner;
  std::vector<Eigen::Vector3f> bary;
  auto add_point = [&](int t, const Eigen::Vector3f& b) {
    owner.push_back(t);
    bary.push_back(b);
    return static_cast<int>(owner.size()) - 1;
  };
  std::map<int, int> corner_point;                              // landmark -> point
  std::map<std::pair<int, int>, std::vector<int>> edge_points;  // (lo, hi) -> L-1 points from lo

  std::vector<Eigen::Vector3i> faces;
  std::vector<int> face_tri;
  faces.reserve(static_cast<size_t>(nt) * L * L);
  std::vector<int> local((L + 1) * (L + 1), -1);
  for (int t = 0; t < nt; ++t) {
    const int a = T(t, 0), b = T(t, 1), c = T(t, 2);
    auto bary_of = [L](int i, int j) {
      return Eigen::Vector3f(static_cast<float>(L - i - j) / L, static_cast<float>(i) / L,
                             static_cast<float>(j) / L);
    };
    // Point on coarse edge u->v, k steps (1..L-1) from u; created by the first
    // triangle that needs it, so both sides share it.
    auto edge_point = [&](int u, int v, int k, int i, int j) {
      std::pair<int, int> key{std::min(u, v), std::max(u, v)};
      auto it = edge_points.find(key);
      if (it == edge_points.end()) {
        std::vector<int> pts(L - 1);
        // Create in order from key.first; positions are on this triangle.
        for (int s = 1; s < L; ++s) {
          int kk = (u == key.first) ? s : L - s;  // steps from u
          // (i, j) of the point kk steps from u along u->v in this triangle:
          int ii, jj;
          if (u == a && v == b)
            ii = kk, jj = 0;
          else if (u == a && v == c)
            ii = 0, jj = kk;
          else /* b -> c */
            ii = L - kk, jj = kk;
          pts[s - 1] = add_point(t, bary_of(ii, jj));
        }
        it = edge_points.emplace(key, std::move(pts)).first;
      }
      (void)i, (void)j;
      int s = (u == key.first) ? k : L - k;
      return it->second[s - 1];
    };
    auto corner = [&](int lm, int i, int j) {
      auto it = corner_point.find(lm);
      if (it != corner_point.end()) return it->second;
      int p = add_point(t, bary_of(i, j));
      corner_point[lm] = p;
      return p;
    };
    auto idx = [&](int i, int j) -> int& { return local[i * (L + 1) + j]; };
    for (int i = 0; i <= L; ++i)
      for (int j = 0; i + j <= L; ++j) {
        int p;
        if (i == 0 && j == 0)
          p = corner(a, 0, 0);
        else if (i == L)
          p = corner(b, L, 0);
        else if (j == L)
          p = corner(c, 0, L);
        else if (j == 0)
          p = edge_point(a, b, i, i, j);
        else if (i == 0)
          p = edge_point(a, c, j, i, j);
        else if (i + j == L)
          p = edge_point(b, c, j, i, j);
        else
          p = add_point(t, bary_of(i, j));
        idx(i, j) = p;
      }
    for (int i = 0; i < L; ++i)
      for (int j = 0; i + j < L; ++j) {
        faces.emplace_back(idx(i, j), idx(i + 1, j), idx(i, j + 1));
        face_tri.push_back(t);
        if (i + j < L - 1) {
          faces.emplace_back(idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
          face_tri.push_back(t);
        }
      }
  }

  LodGrid g;
  g.level = L;
  const int np = static_cast<int>(owner.size());
  g.triangle.resize(np);
  g.bary.resize(np, 3);
  g.uv.resize(np, 2);
  const float R = static_cast<float>(topology.image_size);
  for (int p = 0; p < np; ++p) {
    g.triangle(p) = owner[p];
    g.bary.row(p) = bary[p].transpose();
    Eigen::Vector2f x = Eigen::Vector2f::Zero();
    for (int k = 0; k < 3; ++k) x += bary[p][k] * topology.mean_img.row(T(owner[p], k)).transpose();
    g.uv.row(p) = (x / R).transpose();
  }
  g.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  g.face_triangle.resize(static_cast<Eigen::Index>(faces.size()));
  for (size_t f = 0; f < faces.size(); ++f) {
    g.faces.row(static_cast<Eigen::Index>(f)) = faces[f].transpose();
    g.face_triangle(static_cast<Eigen::Index>(f)) = face_tri[f];
  }
  return g;
}

VecXf node_heights(const LodGrid& grid, const cv::Mat& height) {
  CV_Assert(height.type() == CV_32FC1);
  VecXf h(grid.num_points());
  const float W = static_cast<float>(height.cols), H = static_cast<float>(height.rows);
  tbb::parallel_for(0, grid.num_points(), [&](int p) {
    h(p) = sample_bilinear(height, grid.uv(p, 0) * W, grid.uv(p, 1) * H);
  });
  return h;
}

Mesh regenerate_mesh_from_nodes(const LodGrid& grid, const CoarseTopology& topology,
                                const MatX3f& shape3d, const VecXf& heights) {
  CV_Assert(heights.size() == grid.num_points());
  CV_Assert(shape3d.rows() == topology.num_landmarks());
  const CoarseSurface s = make_coarse_surface(topology, shape3d);
  Mesh m;
  m.V.resize(grid.num_points(), 3);
  m.UV.resize(grid.num_points(), 2);
  tbb::parallel_for(0, grid.num_points(), [&](int p) {
    Eigen::Vector3f base, n;
    base_and_normal(s, grid.triangle(p), grid.bary.row(p).transpose(), base, n);
    m.V.row(p) = (base + heights(p) * n).transpose();
    m.UV(p, 0) = grid.uv(p, 0);
    m.UV(p, 1) = 1.f - grid.uv(p, 1);
  });
  m.F = grid.faces;
  m.FUV = grid.faces;
  return m;
}

int folded_edges(const MatX3f& V, const MatX3i& F) {
  const Eigen::Index nf = F.rows();
  std::vector<Eigen::Vector3d> n(static_cast<size_t>(nf));
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose().cast<double>(),
                          b = V.row(F(f, 1)).transpose().cast<double>(),
                          c = V.row(F(f, 2)).transpose().cast<double>();
    n[static_cast<size_t>(f)] = (b - a).cross(c - a);
  }
  // (lo, hi, face) for every edge of every face, sorted: the faces of an edge
  // are then adjacent.
  std::vector<std::array<int, 3>> e;
  e.reserve(static_cast<size_t>(nf) * 3);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      e.push_back({std::min(a, b), std::max(a, b), static_cast<int>(f)});
    }
  std::sort(e.begin(), e.end());
  int folds = 0;
  for (size_t i = 0; i < e.size();) {
    size_t j = i;
    while (j < e.size() && e[j][0] == e[i][0] && e[j][1] == e[i][1]) ++j;
    if (j - i == 2 && n[static_cast<size_t>(e[i][2])].dot(n[static_cast<size_t>(e[i + 1][2])]) < 0)
      ++folds;
    i = j;
  }
  return folds;
}

Mesh regenerate_mesh(const LodGrid& grid, const CoarseTopology& topology, const MatX3f& shape3d,
                     const cv::Mat& height) {
  return regenerate_mesh_from_nodes(grid, topology, shape3d, node_heights(grid, height));
}

}  // namespace hf::geom
