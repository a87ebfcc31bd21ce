#pragma once
// Analytic fixtures of the geometry tests: landmark sets, height-field scan
// meshes (a sphere cap, a plane with a bump) with orthographic texture
// coordinates, and a coarse topology placed on them.
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "model/core/mesh.h"
#include "model/geom/coarse.h"
#include "model/geom/encoded_frame.h"

namespace hf::geom::test {

// Orthographic "texture projection" of the fixtures: x in [-half, half] mm to
// pixel [0, size], y up to pixel rows down.
struct OrthoUV {
  float half = 60.f;
  int size = 512;
  Eigen::Vector2f pixel(float x, float y) const {
    return {(x + half) / (2 * half) * size, (half - y) / (2 * half) * size};
  }
  Eigen::Vector2f xy(const Eigen::Vector2f& px) const {
    return {px.x() / size * 2 * half - half, half - px.y() / size * 2 * half};
  }
};

// A grid mesh of the height field z = f(x, y) over [-extent, extent]^2 with
// `step` mm spacing, UVs from the orthographic projection (OBJ convention).
// `drop(x, y)` true removes the faces whose centroid satisfies it (holes).
inline Mesh height_field_mesh(const std::function<float(float, float)>& f, float extent, float step,
                              const OrthoUV& ortho,
                              const std::function<bool(float, float)>& drop = nullptr) {
  const int n = static_cast<int>(std::round(2 * extent / step)) + 1;
  Mesh m;
  m.V.resize(n * n, 3);
  m.UV.resize(n * n, 2);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      float x = -extent + j * step, y = -extent + i * step;
      m.V.row(i * n + j) << x, y, f(x, y);
      Eigen::Vector2f px = ortho.pixel(x, y);
      m.UV.row(i * n + j) << px.x() / ortho.size, 1.f - px.y() / ortho.size;
    }
  std::vector<Eigen::Vector3i> faces;
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      int a = i * n + j, b = a + 1, c = a + n, d = c + 1;
      // Alternate the diagonal so the mesh has no preferred direction.
      Eigen::Vector3i t1 = ((i + j) % 2) ? Eigen::Vector3i(a, b, d) : Eigen::Vector3i(a, b, c);
      Eigen::Vector3i t2 = ((i + j) % 2) ? Eigen::Vector3i(a, d, c) : Eigen::Vector3i(b, d, c);
      for (const auto& t : {t1, t2}) {
        if (drop) {
          Eigen::Vector3f c3 = (m.V.row(t[0]) + m.V.row(t[1]) + m.V.row(t[2])).transpose() / 3.f;
          if (drop(c3.x(), c3.y())) continue;
        }
        faces.push_back(t);
      }
    }
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t k = 0; k < faces.size(); ++k)
    m.F.row(static_cast<Eigen::Index>(k)) = faces[k].transpose();
  m.FUV = m.F;
  return m;
}

// Landmarks on a jittered grid inside a disc of radius `radius` (mm), as
// (x, y) positions.
inline MatX2f jittered_disc(float radius, float spacing, float jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-jitter, jitter);
  std::vector<Eigen::Vector2f> pts;
  for (float y = -radius; y <= radius + 1e-3f; y += spacing)
    for (float x = -radius; x <= radius + 1e-3f; x += spacing) {
      Eigen::Vector2f p(x + u(rng), y + u(rng));
      if (p.norm() <= radius) pts.push_back(p);
    }
  MatX2f out(static_cast<Eigen::Index>(pts.size()), 2);
  for (size_t i = 0; i < pts.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  return out;
}

// Landmarks on a 10 mm grid inside 40 mm (mm, (x, y)), each nudged by a fixed
// formula: no random numbers, so the same triangulation from every compiler
// and standard library.
inline std::vector<Eigen::Vector2f> nudged_grid() {
  std::vector<Eigen::Vector2f> pts;
  for (int gy = -4; gy <= 4; ++gy)
    for (int gx = -4; gx <= 4; ++gx) {
      const Eigen::Vector2f p(10.f * gx, 10.f * gy);
      if (p.norm() > 40.f) continue;
      const float k = static_cast<float>(pts.size());
      pts.push_back(p + Eigen::Vector2f(0.7f * std::sin(1.7f * k), 0.7f * std::cos(2.3f * k)));
    }
  return pts;
}

// Landmark pixels of (x, y) positions under the orthographic projection.
inline MatX2f to_pixels(const MatX2f& xy, const OrthoUV& ortho) {
  MatX2f px(xy.rows(), 2);
  for (Eigen::Index i = 0; i < xy.rows(); ++i)
    px.row(i) = ortho.pixel(xy(i, 0), xy(i, 1)).transpose();
  return px;
}

// The landmarks lifted exactly onto z = f(x, y).
inline MatX3f lift_exact(const MatX2f& xy, const std::function<float(float, float)>& f) {
  MatX3f out(xy.rows(), 3);
  for (Eigen::Index i = 0; i < xy.rows(); ++i)
    out.row(i) << xy(i, 0), xy(i, 1), f(xy(i, 0), xy(i, 1));
  return out;
}

inline float sphere_z(float x, float y, float R = 80.f) {
  return std::sqrt(std::max(0.f, R * R - x * x - y * y));
}

inline float bump_z(float x, float y) {
  return 4.f * std::exp(-((x - 5) * (x - 5) + (y + 3) * (y + 3)) / (2 * 9.f * 9.f));
}

}  // namespace hf::geom::test
