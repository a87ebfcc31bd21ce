// Cylindrical rasteriser and texture renderer (raster.h).
#include "model/synth/raster.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace hf::synth {

namespace {
constexpr float kMinRadiusMm = 40.f;  // the face and neck lie 55-110 mm from the axis
}  // namespace

CylRaster rasterise(const MatX3f& V, const MatX3i& F, const Cylinder& cyl, int width, int height,
                    const std::vector<bool>* deep) {
  CylRaster r;
  r.width = width;
  r.height = height;
  const size_t n = static_cast<size_t>(width) * height;
  r.tri.assign(n, -1);
  r.l0.assign(n, 0.f);
  r.l1.assign(n, 0.f);
  r.radius.assign(n, -1.f);
  r.px.resize(V.rows(), 2);
  std::vector<float> rad(V.rows());
  for (int i = 0; i < V.rows(); ++i) {
    Eigen::Vector3f p = V.row(i);
    r.px.row(i) = cyl.pixel(p, width, height).transpose();
    rad[i] = std::hypot(p.x() - cyl.cx, p.z() - cyl.cz);
  }
  for (int f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    const float ax = r.px(a, 0), ay = r.px(a, 1), bx = r.px(b, 0), by = r.px(b, 1), cx = r.px(c, 0),
                cy = r.px(c, 1);
    // A triangle across the seam behind the head would span the image.
    if (std::max({ax, bx, cx}) - std::min({ax, bx, cx}) > 0.5f * width) continue;
    // The inside of the mouth near the cylinder's axis (once the head turns
    // and the jaw opens wide) spans a wide angle or turns behind the axis,
    // and would show beside the face.
    if (deep && (*deep)[f] &&
        (std::max({ax, bx, cx}) - std::min({ax, bx, cx}) > width / 6.0f ||
         std::max({rad[a], rad[b], rad[c]}) < kMinRadiusMm))
      continue;
    float den = (by - cy) * (ax - cx) + (cx - bx) * (ay - cy);
    if (std::abs(den) < 1e-12f) continue;
    int x0 = std::max(0, static_cast<int>(std::floor(std::min({ax, bx, cx}) - 0.5f)));
    int x1 = std::min(width - 1, static_cast<int>(std::ceil(std::max({ax, bx, cx}) - 0.5f)));
    int y0 = std::max(0, static_cast<int>(std::floor(std::min({ay, by, cy}) - 0.5f)));
    int y1 = std::min(height - 1, static_cast<int>(std::ceil(std::max({ay, by, cy}) - 0.5f)));
    const float inv = 1.f / den;
    for (int y = y0; y <= y1; ++y) {
      const float py = y + 0.5f;
      for (int x = x0; x <= x1; ++x) {
        const float qx = x + 0.5f;
        float l0 = ((by - cy) * (qx - cx) + (cx - bx) * (py - cy)) * inv;
        float l1 = ((cy - ay) * (qx - cx) + (ax - cx) * (py - cy)) * inv;
        float l2 = 1.f - l0 - l1;
        if (l0 < 0.f || l1 < 0.f || l2 < 0.f) continue;
        float d = l0 * rad[a] + l1 * rad[b] + l2 * rad[c];
        size_t k = static_cast<size_t>(y) * width + x;
        if (d > r.radius[k]) {
          r.radius[k] = d;
          r.tri[k] = f;
          r.l0[k] = l0;
          r.l1[k] = l1;
        }
      }
    }
  }
  return r;
}

Eigen::Vector3f raster_bary(const CylRaster& r, const MatX3i& F, int f, const Eigen::Vector2f& q) {
  Eigen::Vector2f a = r.px.row(F(f, 0)), b = r.px.row(F(f, 1)), c = r.px.row(F(f, 2));
  float den = (b.y() - c.y()) * (a.x() - c.x()) + (c.x() - b.x()) * (a.y() - c.y());
  if (std::abs(den) < 1e-20f) return {1.f / 3, 1.f / 3, 1.f / 3};
  float l0 = ((b.y() - c.y()) * (q.x() - c.x()) + (c.x() - b.x()) * (q.y() - c.y())) / den;
  float l1 = ((c.y() - a.y()) * (q.x() - c.x()) + (a.x() - c.x()) * (q.y() - c.y())) / den;
  return {l0, l1, 1.f - l0 - l1};
}

cv::Mat render_texture(const CylRaster& r, const Head& head, const MatX3f& normals,
                       const SkinMaterial& skin, cv::Size size) {
  cv::Mat hi(r.height, r.width, CV_32FC3, cv::Scalar(0.04f, 0.04f, 0.04f));
  const Eigen::Vector3f light = Eigen::Vector3f(0.25f, 0.45f, 1.f).normalized();
  // Sample spacing on the face (radius ~100 mm around the axis; v is finer).
  const float footprint = 2.f * 3.14159265f * 100.f / r.width;
  for (int y = 0; y < r.height; ++y) {
    cv::Vec3f* row = hi.ptr<cv::Vec3f>(y);
    for (int x = 0; x < r.width; ++x) {
      size_t k = static_cast<size_t>(y) * r.width + x;
      int f = r.tri[k];
      if (f < 0) continue;
      float l0 = r.l0[k], l1 = r.l1[k], l2 = 1.f - l0 - l1;
      int a = head.F(f, 0), b = head.F(f, 1), c = head.F(f, 2);
      Eigen::Vector3f rest = l0 * head.V.row(a) + l1 * head.V.row(b) + l2 * head.V.row(c);
      Eigen::Vector3f col = head.kind[f] == TriangleKind::InnerMouth ? skin.inner_mouth(rest)
                                                                     : skin.skin(rest, footprint);
      Eigen::Vector3f n =
          (l0 * normals.row(a) + l1 * normals.row(b) + l2 * normals.row(c)).normalized();
      float shade = 0.88f + 0.12f * std::max(0.f, n.dot(light));
      col *= shade;
      row[x] = cv::Vec3f(col.z(), col.y(), col.x());  // BGR
    }
  }
  cv::Mat lo;
  if (size != hi.size())
    cv::resize(hi, lo, size, 0, 0, cv::INTER_AREA);
  else
    lo = hi;
  cv::Mat out;
  lo.convertTo(out, CV_8UC3, 255.0);
  return out;
}

}  // namespace hf::synth
