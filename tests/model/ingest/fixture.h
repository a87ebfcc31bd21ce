#pragma once
// An analytic "head" for the ingest tests: a surface r(theta, y) around the
// vertical axis (a height field in cylindrical coordinates, with a nose-like
// bump), sampled as an irregular, jittered triangle mesh with holes, and a
// procedural cylindrical texture whose colour is a known function of the
// surface point. The true cylindrical texture is that function at the texel
// centres.
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "model/core/cylinder.h"
#include "model/core/mesh.h"
#include "model/ingest/cylindrical.h"

namespace hf::test_ingest {

struct TestHead {
  Mesh mesh;        // cylindrical UVs
  cv::Mat texture;  // CV_8UC3 true cylindrical texture
  Cylinder cylinder;
};

inline float head_radius(float theta, float y) {
  const float nose =
      22.f * std::exp(-(theta * theta) / (2 * 0.12f * 0.12f) - (y * y) / (2 * 22.f * 22.f));
  const float chin = 6.f * std::exp(-(theta * theta) / (2 * 0.35f * 0.35f) -
                                    ((y + 60) * (y + 60)) / (2 * 15.f * 15.f));
  return 85.f + 6.f * std::cos(2 * theta) + nose + chin - 0.0015f * y * y;
}

// BGR in 0..255 at cylindrical (u, v): smooth skin-like colour with blotches
// and fine stripes a few texels wide at 256 px.
inline cv::Vec3f head_colour(float u, float v) {
  const float tau = 2 * std::numbers::pi_v<float>;
  const float s = std::sin(tau * 9 * u + 3 * std::sin(tau * 2 * v));
  const float t = std::sin(tau * 13 * v + 2 * std::cos(tau * 3 * u));
  const float fine = std::sin(tau * 28 * u) * std::sin(tau * 24 * v);
  const float b = 110 + 30 * s + 15 * fine;
  const float g = 130 + 35 * t - 10 * s;
  const float r = 180 + 25 * s * t + 20 * fine;
  return {b, g, r};
}

inline cv::Mat head_texture(int size) {
  cv::Mat tex(size, size, CV_8UC3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const cv::Vec3f c = head_colour((x + 0.5f) / size, 1.f - (y + 0.5f) / size);
      tex.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                    cv::saturate_cast<uchar>(c[2]));
    }
  return tex;
}

// `theta_span` radians around the front (2 pi: all the way round, so
// triangles straddle the seam at the back); `rows` x `cols` grid, jittered,
// random diagonals, a few round holes when `holes`.
inline TestHead make_test_head(int texture_size, int rows, int cols, float theta_span, bool holes,
                               unsigned seed = 7) {
  TestHead h;
  h.cylinder.y0 = -110.f;
  h.cylinder.y1 = 110.f;
  const bool full = theta_span >= 2 * std::numbers::pi_v<float> - 1e-4f;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(-0.35f, 0.35f);
  const int ncols = full ? cols : cols + 1;
  const float y0 = -100.f, y1 = 100.f;
  std::vector<Eigen::Vector3f> V;
  for (int r = 0; r <= rows; ++r)
    for (int c = 0; c < ncols; ++c) {
      const float jt = (r == 0 || r == rows) ? 0.f : U(rng),
                  jc = (!full && (c == 0 || c == cols)) ? 0.f : U(rng);
      const float theta = -0.5f * theta_span + theta_span * (c + jc) / cols +
                          (full ? std::numbers::pi_v<float> : 0.f);
      const float y = y0 + (y1 - y0) * (r + jt) / rows;
      const float rad = head_radius(std::remainder(theta, 2 * std::numbers::pi_v<float>), y);
      V.emplace_back(rad * std::sin(theta), y, rad * std::cos(theta));
    }
  auto id = [&](int r, int c) { return r * ncols + (full ? c % cols : c); };
  std::vector<Eigen::Vector3i> F;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int a = id(r, c), b = id(r, c + 1), d = id(r + 1, c), e = id(r + 1, c + 1);
      // Counter-clockwise seen from outside (+radius).
      if (rng() % 2) {
        F.emplace_back(a, b, e);
        F.emplace_back(a, e, d);
      } else {
        F.emplace_back(a, b, d);
        F.emplace_back(b, e, d);
      }
    }
  if (holes) {
    const Eigen::Vector3f centres[] = {{-30, 30, 0}, {30, 30, 0}, {45, -50, 0}};
    std::erase_if(F, [&](const Eigen::Vector3i& f) {
      const Eigen::Vector3f m = (V[f[0]] + V[f[1]] + V[f[2]]) / 3.f;
      for (const auto& c : centres)
        if (m.z() > 0 && std::hypot(m.x() - c.x(), m.y() - c.y()) < 9.f) return true;
      return false;
    });
  }
  Mesh m;
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (size_t i = 0; i < V.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = V[i].transpose();
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (size_t i = 0; i < F.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = F[i].transpose();
  h.mesh = ingest::with_cylindrical_uv(m, h.cylinder);
  h.texture = head_texture(texture_size);
  return h;
}

}  // namespace hf::test_ingest

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "model/core/atomic_file.h"
#include "model/scan/landmarks.h"
#include "model/scan/mesh_io.h"

namespace hf::test_ingest {

// Writes a small cylindrical scan folder of the analytic head, as a
// generator would: `frames` frames (each sampled afresh), sequence.json with
// the cylinder, landmarks.json and mask.png on frame 0's texture. Returns the
// frames' meshes and the (common) true texture.
inline std::vector<TestHead> write_test_folder(const std::filesystem::path& dir, int frames,
                                               int texture_size) {
  std::filesystem::remove_all(dir);
  std::vector<TestHead> heads;
  for (int f = 0; f < frames; ++f) {
    TestHead h = make_test_head(texture_size, 50, 80, 3.0f, true, 11 + f);
    char stem[32];
    std::snprintf(stem, sizeof stem, "frame_%04d", f);
    write_obj(dir / (std::string(stem) + ".obj"), h.mesh, std::string(stem) + ".png");
    write_image_atomic(dir / (std::string(stem) + ".png"), h.texture);
    heads.push_back(std::move(h));
  }
  const Cylinder& c = heads[0].cylinder;
  nlohmann::json seq = {{"fps", 30},
                        {"cylinder", {{"center", {c.cx, c.cz}}, {"y_range", {c.y0, c.y1}}}}};
  write_file_atomic(dir / "sequence.json", seq.dump(2));
  LandmarkSet lm;
  lm.image_width = lm.image_height = texture_size;
  const float s = texture_size / 256.f;
  lm.landmarks = {{"nose_tip", {128.3f * s, 128.7f * s}},
                  {"mouth_left", {140.2f * s, 170.4f * s}},
                  {"brow_right", {101.6f * s, 90.1f * s}}};
  write_landmarks_json(dir / "landmarks.json", lm);
  cv::Mat mask(texture_size, texture_size, CV_8UC1, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(int(110 * s), int(150 * s), int(36 * s), int(14 * s)),
                cv::Scalar(255), cv::FILLED);
  write_image_atomic(dir / "mask.png", mask);
  return heads;
}

}  // namespace hf::test_ingest
