#pragma once
// The cylindrical texture projection of docs/scan-format.md ("texture_projection":
// "cylindrical"). Axis: the vertical line x = cx, z = cz.
//   u = 0.5 + atan2(x - cx, z - cz) / (2 pi)   (0.5 straight ahead, growing toward +x)
//   v = (y - y0) / (y1 - y0)
//   pixel (col, row) = (u * width, (1 - v) * height), origin top-left.
#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace hf {

struct Cylinder {
  float cx = 0.f, cz = 0.f;       // axis position, mm
  float y0 = -120.f, y1 = 120.f;  // y range mapped to v in [0, 1], mm

  Eigen::Vector2f uv(const Eigen::Vector3f& p) const {
    float u = 0.5f + std::atan2(p.x() - cx, p.z() - cz) / (2.f * std::numbers::pi_v<float>);
    float v = (p.y() - y0) / (y1 - y0);
    return {u, v};
  }
  // Texture pixel of a point, origin top-left, y down (landmarks.json convention).
  Eigen::Vector2f pixel(const Eigen::Vector3f& p, int width, int height) const {
    Eigen::Vector2f t = uv(p);
    return {t.x() * width, (1.f - t.y()) * height};
  }
  // The point `radius` mm from the axis that pixel() maps to px: its
  // inverse on the cylinder of that radius.
  Eigen::Vector3f point(const Eigen::Vector2f& px, int width, int height, float radius) const {
    const float a = (px.x() / static_cast<float>(width) - 0.5f) * 2.f * std::numbers::pi_v<float>;
    const float v = 1.f - px.y() / static_cast<float>(height);
    return {cx + radius * std::sin(a), y0 + v * (y1 - y0), cz + radius * std::cos(a)};
  }
};

// OBJ uv (v up) to pixel (y down) and back, for a width x height texture.
inline Eigen::Vector2f uv_to_pixel(const Eigen::Vector2f& uv, int width, int height) {
  return {uv.x() * width, (1.f - uv.y()) * height};
}
inline Eigen::Vector2f pixel_to_uv(const Eigen::Vector2f& px, int width, int height) {
  return {px.x() / width, 1.f - px.y() / height};
}

}  // namespace hf
