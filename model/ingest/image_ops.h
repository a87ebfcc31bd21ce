#pragma once
// Small image operations shared by the ingest stage: bilinear sampling in the
// project's pixel convention, hole filling, masked PSNR, triangle scan
// conversion at texel centres.
//
// Pixel convention (docs/scan-format.md): continuous pixel coordinates (x, y), origin
// at the top-left corner of the image, x right, y down; pixel (c, r) covers
// [c, c + 1) x [r, r + 1), so its centre is (c + 0.5, r + 0.5).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "model/core/bilinear.h"

namespace hf::ingest {

// Bilinear sample of a CV_8UC3 or CV_32FC3 image at continuous pixel (x, y)
// (hf::bilinear_taps; Wrap::RepeatX: the cylindrical map wraps around in u).
// Returns the channel values as stored (0..255 for 8-bit, as-is for float).
Eigen::Vector3f sample_bilinear(const cv::Mat& image, float x, float y, Wrap wrap = Wrap::Clamp);

// Fills the texels where `known` is 0 with a smooth extension of the known
// ones (push-pull: a pyramid of masked averages, coarse levels filling the
// fine ones). `image` CV_32FC3 or CV_8UC3, modified in place; `known` CV_8UC1.
// Where nothing at all is known, the image is left as it is.
void fill_push_pull(cv::Mat& image, const cv::Mat& known);

// PSNR in dB between two images of the same size and type (8-bit: peak 255;
// float: peak 1), over the texels where `mask` (CV_8UC1) is non-zero, or over
// all texels when `mask` is empty. Returns +inf for identical images.
double psnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask = cv::Mat());

// Calls fn(x, y, b0, b1, b2) for every texel (x, y) of a width x height grid
// whose centre (x + 0.5, y + 0.5) lies inside the triangle p0 p1 p2 (continuous
// pixel coordinates), with barycentric coordinates of that centre. Texel
// centres exactly on an edge shared by two triangles may be visited by both.
// Degenerate triangles visit nothing. Either winding.
template <class Fn>
void rasterise_triangle(const Eigen::Vector2f& p0, const Eigen::Vector2f& p1,
                        const Eigen::Vector2f& p2, int width, int height, Fn&& fn) {
  const float area = (p1.x() - p0.x()) * (p2.y() - p0.y()) - (p2.x() - p0.x()) * (p1.y() - p0.y());
  if (!(std::abs(area) > 1e-12f)) return;
  const float inv = 1.f / area;
  const float minx = std::min({p0.x(), p1.x(), p2.x()}), maxx = std::max({p0.x(), p1.x(), p2.x()});
  const float miny = std::min({p0.y(), p1.y(), p2.y()}), maxy = std::max({p0.y(), p1.y(), p2.y()});
  const int x0 = std::max(0, static_cast<int>(std::ceil(minx - 0.5f)));
  const int x1 = std::min(width - 1, static_cast<int>(std::floor(maxx - 0.5f)));
  const int y0 = std::max(0, static_cast<int>(std::ceil(miny - 0.5f)));
  const int y1 = std::min(height - 1, static_cast<int>(std::floor(maxy - 0.5f)));
  constexpr float eps = -1e-5f;
  for (int y = y0; y <= y1; ++y) {
    const float py = y + 0.5f;
    for (int x = x0; x <= x1; ++x) {
      const float px = x + 0.5f;
      const float b1 =
          ((px - p0.x()) * (p2.y() - p0.y()) - (p2.x() - p0.x()) * (py - p0.y())) * inv;
      const float b2 =
          ((p1.x() - p0.x()) * (py - p0.y()) - (px - p0.x()) * (p1.y() - p0.y())) * inv;
      const float b0 = 1.f - b1 - b2;
      if (b0 < eps || b1 < eps || b2 < eps) continue;
      fn(x, y, b0, b1, b2);
    }
  }
}

}  // namespace hf::ingest
