#include "model/pca/surface_eval.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <regex>

#include "model/core/error.h"
#include "model/geom/height.h"
#include "model/geom/lod.h"
#include "model/pca/synthesis.h"
#include "model/scan/mesh_io.h"

namespace hf::pca {
namespace fs = std::filesystem;

namespace {
constexpr float kUnbounded = std::numeric_limits<float>::infinity();  // every vertex is measured
}  // namespace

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

std::vector<SurfaceError> surface_errors(const AppearanceModel& m,
                                         const std::vector<fs::path>& clean,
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
  std::vector<SurfaceError> out(ks.size());
  const int stride = std::max(1, o.frame_stride);
  const int n = std::min<int>(m.num_frames(), static_cast<int>(clean.size()));
  for (int j = 0; j < n; j += stride) {
    progress.step("surface error", static_cast<double>(j) / n);
    ObjResult obj = read_obj(clean[j]);
    const geom::ScanRayCaster surface(obj.mesh);
    for (size_t q = 0; q < ks.size(); ++q) {
      Eigen::VectorXf b = m.frames[j].params.head(ks[q]);
      Synthesis syn = synthesize(m, b, &m.frames[j].pose);
      Mesh regen = geom::regenerate_mesh(grid, m.topology, syn.shape3d, syn.height);
      for (int p = 0; p < regen.num_vertices(); ++p) {
        if (!use[p]) continue;
        const Eigen::Vector3f v = regen.V.row(p).transpose();
        d[q].push_back(surface.distance(v, kUnbounded));
        if (d[q].back() > out[q].max_mm)
          out[q].max_mm = d[q].back(), out[q].worst_frame = m.frames[j].frame, out[q].worst_at = v;
      }
    }
  }
  if (n == 0 || d[0].empty())
    throw Error("surface error: no training frame has a clean surface to measure against");
  for (size_t q = 0; q < ks.size(); ++q) {
    std::vector<float>& v = d[q];
    SurfaceError& e = out[q];
    e.modes = ks[q];
    e.points = static_cast<long>(v.size());
    double s = 0, s2 = 0;
    for (float x : v) s += x, s2 += static_cast<double>(x) * x;
    e.mean_mm = s / v.size();
    e.rms_mm = std::sqrt(s2 / v.size());
    std::sort(v.begin(), v.end());
    e.p95_mm = v[static_cast<size_t>(0.95 * (v.size() - 1))];
  }
  progress.step("surface error", 1.0);
  return out;
}

}  // namespace hf::pca
