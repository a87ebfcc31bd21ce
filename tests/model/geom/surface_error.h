#pragma once
// Point-to-surface error of a regenerated mesh against a frame's clean
// surface (ground_truth/frame_XXXX_clean.obj of a generated sequence), split
// by where the scan had a surface: faces whose centroid's texel the scan
// measured, and faces in the scan's holes (the encoded frame's missing-mask).
// Shared by the geometry accuracy tests and the CLI's encode/regen test.
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

#include "model/core/mesh.h"
#include "model/geom/height.h"

namespace hf::geom::test {

struct RegenError {
  std::vector<float> measured;  // mm, faces over texels the scan covered
  std::vector<float> holes;     // mm, faces over texels where the scan had no surface
  std::vector<float> all() const {
    std::vector<float> a = measured;
    a.insert(a.end(), holes.begin(), holes.end());
    return a;
  }
};

inline double rms(const std::vector<float>& v) {
  if (v.empty()) return 0.0;
  double s = 0;
  for (float x : v) s += static_cast<double>(x) * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

inline double percentile(std::vector<float> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

// Distances (capped at `cap` mm) from each face centroid of `regen` (a
// regenerated mesh: UVs in OBJ convention into the R x R mean-shape image,
// R = missing.rows) to the clean surface; faces on masked texels (`mask`
// non-zero, may be empty) are left out.
inline RegenError regen_error(const Mesh& regen, const cv::Mat& mask, const cv::Mat& missing,
                              const ScanRayCaster& clean, float cap = 20.f) {
  RegenError e;
  const int R = missing.rows;
  for (int q = 0; q < regen.num_faces(); ++q) {
    Eigen::Vector2f uv = Eigen::Vector2f::Zero();
    Eigen::Vector3f c = Eigen::Vector3f::Zero();
    for (int k = 0; k < 3; ++k) {
      uv += regen.UV.row(regen.FUV(q, k)).transpose() / 3.f;
      c += regen.V.row(regen.F(q, k)).transpose() / 3.f;
    }
    const int x = std::clamp(static_cast<int>(uv.x() * R), 0, R - 1);
    const int y = std::clamp(static_cast<int>((1.f - uv.y()) * R), 0, R - 1);
    if (!mask.empty() && mask.at<uint8_t>(y, x)) continue;
    const float d = std::min(clean.distance(c, cap), cap);
    (missing.at<uint8_t>(y, x) ? e.holes : e.measured).push_back(d);
  }
  return e;
}

// The raw scan's own distances to the clean surface (per vertex, capped).
inline std::vector<float> scan_distances(const Mesh& scan, const ScanRayCaster& clean,
                                         float cap = 20.f) {
  std::vector<float> d;
  d.reserve(static_cast<size_t>(scan.num_vertices()));
  for (int v = 0; v < scan.num_vertices(); ++v)
    d.push_back(std::min(clean.distance(scan.V.row(v).transpose(), cap), cap));
  return d;
}

// The same at the raw scan's face centroids (between its vertices, so its
// facets' chord error counts, as it does for the regenerated mesh).
inline std::vector<float> scan_centroid_distances(const Mesh& scan, const ScanRayCaster& clean,
                                                  float cap = 20.f) {
  std::vector<float> d;
  d.reserve(static_cast<size_t>(scan.num_faces()));
  for (int f = 0; f < scan.num_faces(); ++f) {
    const Eigen::Vector3f c =
        (scan.V.row(scan.F(f, 0)) + scan.V.row(scan.F(f, 1)) + scan.V.row(scan.F(f, 2)))
            .transpose() /
        3.f;
    d.push_back(std::min(clean.distance(c, cap), cap));
  }
  return d;
}

}  // namespace hf::geom::test
