#pragma once
// A LinearFace the tests know analytically: an n x n grid over a dome
// (z = 40 exp(-r^2 / 2 / 45^2) mm) spanning [-60, 60] mm in x and y, with
// smooth modes of known shape: a jaw drop, a cheek puff, a lateral stretch,
// then sinusoidal ripples. Standard deviation of mode k: 4 / (k + 1) mm;
// ranges +-3 sd. Texture: a 64 x 64 colour gradient. UVs: x, y mapped to
// [0, 1] (v down).
#include <cmath>
#include <opencv2/core.hpp>
#include <string>

#include "model/gltf/morph_mesh.h"

namespace hf::test {

inline gltf::LinearFace synthetic_face(int n, int modes, bool colors = false) {
  gltf::LinearFace f;
  const int V = n * n;
  f.mean.resize(V, 3);
  f.uvs.resize(V, 2);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float x = -60.0f + 120.0f * i / (n - 1), y = 60.0f - 120.0f * j / (n - 1);
      const float z = 40.0f * std::exp(-(x * x + y * y) / (2 * 45.0f * 45.0f));
      f.mean.row(j * n + i) << x, y, z;
      f.uvs.row(j * n + i) << static_cast<float>(i) / (n - 1), static_cast<float>(j) / (n - 1);
    }
  f.triangles.resize(2 * (n - 1) * (n - 1), 3);
  int t = 0;
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      // Counter-clockwise seen from +z (y up, rows go down in y).
      f.triangles.row(t++) << a, c, b;
      f.triangles.row(t++) << b, c, d;
    }
  f.lower.resize(modes);
  f.upper.resize(modes);
  for (int k = 0; k < modes; ++k) {
    MatX3f m = MatX3f::Zero(V, 3);
    for (int v = 0; v < V; ++v) {
      const float x = f.mean(v, 0), y = f.mean(v, 1);
      if (k == 0) {  // jaw: the lower half moves down and back
        const float s = y < 0 ? -y / 60.0f : 0.0f;
        m.row(v) << 0.0f, -s, -0.3f * s;
      } else if (k == 1) {  // cheeks puff out
        const float g =
            std::exp(-((std::abs(x) - 30) * (std::abs(x) - 30) + y * y) / (2 * 15.0f * 15.0f));
        m.row(v) << 0.2f * g * (x > 0 ? 1 : -1), 0.0f, g;
      } else if (k == 2) {  // lateral stretch
        m.row(v) << x / 60.0f, 0.0f, 0.0f;
      } else {
        m.row(v) << 0.0f, 0.0f, std::sin(0.05f * (k + 1) * x + k) * std::cos(0.04f * k * y);
      }
    }
    f.modes.push_back(m);
    f.names.push_back("mode_" + std::to_string(k + 1));
    const float sd = 4.0f / (k + 1);
    f.lower[k] = -3 * sd;
    f.upper[k] = 3 * sd;
  }
  if (colors) {
    f.mean_color = MatX3f::Constant(V, 3, 0.8f);
    for (int k = 0; k < modes; ++k) {
      MatX3f c(V, 3);
      for (int v = 0; v < V; ++v)
        c.row(v) << 0.01f * (k + 1) * f.uvs(v, 0), 0.0f, -0.01f * f.uvs(v, 1);
      f.color_modes.push_back(c);
    }
  }
  f.texture = cv::Mat(64, 64, CV_8UC3);
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c) f.texture.at<cv::Vec3b>(r, c) = cv::Vec3b(90 + c, 120 + r, 200);
  return f;
}

}  // namespace hf::test
