#pragma once
// A small synthetic face model for the GL tests: an n x n grid of landmarks
// over an R x R mean-shape image, lifted onto a sphere cap (mm), with K
// random smooth modes of shape, height and texture. The tests know every
// number, so they compute the CPU reference themselves.
#include <opencv2/imgproc.hpp>
#include <random>

#include "engine/render/face_data.h"
#include "model/geom/coarse.h"
#include "model/geom/encoded_frame.h"

namespace hf::test {

inline cv::Mat smooth_random(int size, int type, std::mt19937& rng, float scale) {
  cv::Mat m(size, size, type);
  cv::randn(m, 0.0, 1.0);
  std::uniform_int_distribution<int> seed(0, 1 << 30);
  cv::theRNG().state = static_cast<uint64_t>(seed(rng));
  cv::randn(m, 0.0, 1.0);
  cv::GaussianBlur(m, m, cv::Size(0, 0), size / 10.0);
  double lo, hi;
  cv::minMaxLoc(m.reshape(1), &lo, &hi);
  m *= scale / std::max(std::abs(lo), std::abs(hi));
  return m;
}

// The coarse topology of a test face in geom's types.
inline geom::CoarseTopology topology_of(const engine::FaceData& d) {
  geom::CoarseTopology t;
  t.image_size = d.image_size;
  t.triangles.resize(static_cast<Eigen::Index>(d.triangles.size()), 3);
  for (size_t i = 0; i < d.triangles.size(); ++i)
    for (int c = 0; c < 3; ++c) t.triangles(static_cast<Eigen::Index>(i), c) = d.triangles[i][c];
  t.mean_img.resize(static_cast<Eigen::Index>(d.mean_img.size()), 2);
  for (size_t i = 0; i < d.mean_img.size(); ++i) {
    t.mean_img(static_cast<Eigen::Index>(i), 0) = d.mean_img[i].x;
    t.mean_img(static_cast<Eigen::Index>(i), 1) = d.mean_img[i].y;
  }
  t.mean_px = t.mean_img;
  t.ray_smoothing = d.ray_smoothing;
  t.ray_base = d.pn_base ? geom::RayBase::PnTriangles : geom::RayBase::Linear;
  return t;
}

inline engine::FaceData make_test_face(int R = 32, int n = 4, int K = 3, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  engine::FaceData d;
  d.image_size = R;
  d.ray_smoothing = geom::kDefaultRaySmoothing;  // the GPU's stencil sums, as new models have
  d.pn_base = geom::kDefaultRayBase == geom::RayBase::PnTriangles;  // likewise
  const float lo = R * 0.125f, hi = R * 0.875f;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float x = lo + (hi - lo) * i / (n - 1), y = lo + (hi - lo) * j / (n - 1);
      d.mean_img.push_back({x, y});
      // Sphere cap of radius 60 mm seen from +z; image y down = 3D y up.
      const float X = (x - R / 2.0f) * 96.0f / R, Y = -(y - R / 2.0f) * 96.0f / R;
      d.mean_shape.push_back({X, Y, std::sqrt(60.0f * 60.0f - X * X - Y * Y)});
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n, e = c + 1;
      // Counter-clockwise as the image is viewed with y down (geom's rule).
      d.triangles.push_back({a, c, b});
      d.triangles.push_back({b, c, e});
    }
  d.mean_height = smooth_random(R, CV_32FC1, rng, 1.5f);
  d.mean_texture = smooth_random(R, CV_32FC3, rng, 0.3f) + cv::Scalar(0.5, 0.4, 0.3);
  for (int k = 0; k < K; ++k) {
    std::vector<glm::vec3> s;
    for (int i = 0; i < n * n; ++i) s.push_back({g(rng), g(rng), g(rng)});
    d.shape_modes.push_back(s);
    d.height_modes.push_back(smooth_random(R, CV_32FC1, rng, 0.5f));
    d.texture_modes.push_back(smooth_random(R, CV_32FC3, rng, 0.1f));
    d.sd.push_back(1.0f / (k + 1));
  }
  d.owner = geom::build_texel_map(topology_of(d)).triangle;
  return d;
}

// A LOD grid with samples per coarse triangle (not shared across edges; the
// tests of displacement do not need sharing): L-subdivided barycentrics.
inline engine::GridData make_test_grid(const engine::FaceData& d, int L) {
  engine::GridData g;
  g.level = L;
  for (int t = 0; t < static_cast<int>(d.triangles.size()); ++t) {
    const int first = static_cast<int>(g.triangle.size());
    auto id = [&](int i, int j) { return first + j * (L + 1) - j * (j - 1) / 2 + i; };
    for (int j = 0; j <= L; ++j)
      for (int i = 0; i + j <= L; ++i) {
        const glm::vec3 b{1.0f - float(i + j) / L, float(i) / L, float(j) / L};
        const glm::ivec3 tri = d.triangles[t];
        const glm::vec2 q =
            b.x * d.mean_img[tri.x] + b.y * d.mean_img[tri.y] + b.z * d.mean_img[tri.z];
        g.triangle.push_back(t);
        g.bary.push_back(b);
        g.uv.push_back(q / float(d.image_size));
      }
    for (int j = 0; j < L; ++j)
      for (int i = 0; i + j < L; ++i) {
        g.faces.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        if (i + j + 1 < L) g.faces.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
  }
  return g;
}

}  // namespace hf::test
