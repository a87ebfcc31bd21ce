#include "model/pca/surface_eval.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <regex>
#include <unordered_map>

#include "model/core/error.h"
#include "model/geom/lod.h"
#include "model/pca/synthesis.h"
#include "model/scan/mesh_io.h"

namespace hf::pca {
namespace fs = std::filesystem;

namespace {

// Squared distance from p to triangle abc (Ericson, Real-Time Collision Detection 5.1.5).
float point_triangle_sq(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                        const Eigen::Vector3f& c) {
  Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
  Eigen::Vector3f bp = p - b;
  float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();
  float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    float v = d1 / (d1 - d3);
    return (ap - v * ab).squaredNorm();
  }
  Eigen::Vector3f cp = p - c;
  float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();
  float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    float w = d2 / (d2 - d6);
    return (ap - w * ac).squaredNorm();
  }
  float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    float w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return (bp - w * (c - b)).squaredNorm();
  }
  float denom = 1.f / (va + vb + vc);
  float v = vb * denom, w = vc * denom;
  return (p - (a + ab * v + ac * w)).squaredNorm();
}

}  // namespace

struct SurfaceDistance::Impl {
  MatX3f V;
  MatX3i F;
  Eigen::Vector3f lo;
  float cell = 1.f;
  Eigen::Vector3i dims;
  std::unordered_map<long long, std::vector<int>> cells;

  long long key(int x, int y, int z) const {
    return (static_cast<long long>(x) * dims.y() + y) * dims.z() + z;
  }
  Eigen::Vector3i cell_of(const Eigen::Vector3f& p) const {
    Eigen::Vector3f q = (p - lo) / cell;
    return {std::clamp(static_cast<int>(std::floor(q.x())), 0, dims.x() - 1),
            std::clamp(static_cast<int>(std::floor(q.y())), 0, dims.y() - 1),
            std::clamp(static_cast<int>(std::floor(q.z())), 0, dims.z() - 1)};
  }
};

SurfaceDistance::SurfaceDistance(const Mesh& s) {
  auto impl = std::make_shared<Impl>();
  impl->V = s.V;
  impl->F = s.F;
  if (s.num_faces() > 0) {
    impl->lo = s.V.colwise().minCoeff().transpose();
    Eigen::Vector3f hi = s.V.colwise().maxCoeff().transpose();
    double edge = 0;
    for (int f = 0; f < s.num_faces(); ++f)
      edge += (s.V.row(s.F(f, 0)) - s.V.row(s.F(f, 1))).norm();
    impl->cell = std::max(1e-3f, static_cast<float>(2.0 * edge / s.num_faces()));
    Eigen::Vector3f ext = (hi - impl->lo) / impl->cell;
    impl->dims = {static_cast<int>(ext.x()) + 1, static_cast<int>(ext.y()) + 1, static_cast<int>(ext.z()) + 1};
    for (int f = 0; f < s.num_faces(); ++f) {
      Eigen::Vector3f a = s.V.row(s.F(f, 0)), b = s.V.row(s.F(f, 1)), c = s.V.row(s.F(f, 2));
      Eigen::Vector3i c0 = impl->cell_of(a.cwiseMin(b).cwiseMin(c)), c1 = impl->cell_of(a.cwiseMax(b).cwiseMax(c));
      for (int x = c0.x(); x <= c1.x(); ++x)
        for (int y = c0.y(); y <= c1.y(); ++y)
          for (int z = c0.z(); z <= c1.z(); ++z) impl->cells[impl->key(x, y, z)].push_back(f);
    }
  }
  impl_ = impl;
}

float SurfaceDistance::distance(const Eigen::Vector3f& p) const {
  const Impl& m = *impl_;
  if (m.F.rows() == 0) return std::numeric_limits<float>::infinity();
  Eigen::Vector3i c = m.cell_of(p);
  // Distance from p to the clamped cell's box, so rings around far points start right.
  float best = std::numeric_limits<float>::infinity();
  const int maxr = std::max({m.dims.x(), m.dims.y(), m.dims.z()});
  Eigen::Vector3f q = (p - m.lo) / m.cell;
  float outside = 0.f;
  for (int d = 0; d < 3; ++d) {
    float lo = 0.f, hi = static_cast<float>(m.dims[d]);
    if (q[d] < lo) outside = std::max(outside, lo - q[d]);
    if (q[d] > hi) outside = std::max(outside, q[d] - hi);
  }
  for (int r = 0; r <= maxr; ++r) {
    for (int x = c.x() - r; x <= c.x() + r; ++x)
      for (int y = c.y() - r; y <= c.y() + r; ++y)
        for (int z = c.z() - r; z <= c.z() + r; ++z) {
          if (std::max({std::abs(x - c.x()), std::abs(y - c.y()), std::abs(z - c.z())}) != r) continue;
          if (x < 0 || y < 0 || z < 0 || x >= m.dims.x() || y >= m.dims.y() || z >= m.dims.z()) continue;
          auto it = m.cells.find(m.key(x, y, z));
          if (it == m.cells.end()) continue;
          for (int f : it->second) {
            float d = point_triangle_sq(p, m.V.row(m.F(f, 0)), m.V.row(m.F(f, 1)), m.V.row(m.F(f, 2)));
            best = std::min(best, d);
          }
        }
    // Every point not yet examined is at least r cells (plus the outside gap) away.
    float reach = (static_cast<float>(r) + outside) * m.cell;
    if (best < reach * reach) break;
  }
  return std::sqrt(best);
}

std::vector<fs::path> clean_surface_files(const fs::path& scan_dir) {
  std::vector<std::pair<long, fs::path>> found;
  fs::path gt = scan_dir / "ground_truth";
  if (!fs::is_directory(gt)) return {};
  static const std::regex re(R"(frame_(\d+)_clean\.obj)");
  for (const auto& e : fs::directory_iterator(gt)) {
    std::smatch mt;
    std::string name = e.path().filename().string();
    if (std::regex_match(name, mt, re)) found.emplace_back(std::stol(mt[1].str()), e.path());
  }
  std::sort(found.begin(), found.end());
  std::vector<fs::path> out;
  for (auto& f : found) out.push_back(f.second);
  return out;
}

std::vector<SurfaceError> surface_errors(const AppearanceModel& m, const std::vector<fs::path>& clean,
                                         const SurfaceEvalOptions& o, const Progress& progress) {
  std::vector<int> ks = o.modes.empty() ? std::vector<int>{m.num_modes()} : o.modes;
  for (int& k : ks) k = std::clamp(k, 0, m.num_modes());
  geom::LodGrid grid = geom::build_lod_grid(m.topology, o.lod_level);
  // Grid nodes on masked texels are not modelled: skip them.
  const int R = m.image_size();
  std::vector<char> use(grid.num_points());
  for (int p = 0; p < grid.num_points(); ++p) {
    int x = std::clamp(static_cast<int>(grid.uv(p, 0) * R), 0, R - 1);
    int y = std::clamp(static_cast<int>(grid.uv(p, 1) * R), 0, R - 1);
    use[p] = m.mask.at<uchar>(y, x) == 0;
  }
  std::vector<std::vector<float>> d(ks.size());
  const int stride = std::max(1, o.frame_stride);
  const int n = std::min<int>(m.num_frames(), static_cast<int>(clean.size()));
  for (int j = 0; j < n; j += stride) {
    progress.step("surface error", static_cast<double>(j) / n);
    ObjResult obj = read_obj(clean[j]);
    SurfaceDistance sd(obj.mesh);
    for (size_t q = 0; q < ks.size(); ++q) {
      Eigen::VectorXf b = m.frames[j].params.head(ks[q]);
      Synthesis syn = synthesize(m, b, &m.frames[j].pose);
      Mesh regen = geom::regenerate_mesh(grid, m.topology, syn.shape3d, syn.height);
      for (int p = 0; p < regen.num_vertices(); ++p)
        if (use[p]) d[q].push_back(sd.distance(regen.V.row(p).transpose()));
    }
  }
  if (n == 0 || d[0].empty())
    throw Error("surface error: no training frame has a clean surface to measure against");
  std::vector<SurfaceError> out;
  for (size_t q = 0; q < ks.size(); ++q) {
    std::vector<float>& v = d[q];
    SurfaceError e;
    e.modes = ks[q];
    e.points = static_cast<long>(v.size());
    double s = 0, s2 = 0;
    for (float x : v) s += x, s2 += static_cast<double>(x) * x;
    e.mean_mm = s / v.size();
    e.rms_mm = std::sqrt(s2 / v.size());
    std::sort(v.begin(), v.end());
    e.p95_mm = v[static_cast<size_t>(0.95 * (v.size() - 1))];
    e.max_mm = v.back();
    out.push_back(e);
  }
  progress.step("surface error", 1.0);
  return out;
}

}  // namespace hf::pca
