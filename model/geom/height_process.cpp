#include "model/geom/height_process.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "model/core/bilinear.h"

namespace hf::geom {

namespace {

struct Grid {
  int w = 0, h = 0;
  std::vector<float> v;
  std::vector<uint8_t> unknown;
};

void relax(Grid& g, int iterations) {
  // Red-black SOR of the 5-point Laplacian on the unknown texels; missing
  // neighbours (image border) are left out (Neumann). Within one colour the
  // updates are independent, so rows run in parallel.
  const float omega = 1.85f;
  auto sweep_row = [&](int y, int colour) {
    const int row = y * g.w;
    for (int x = (y + colour) & 1; x < g.w; x += 2) {
      const int i = row + x;
      if (!g.unknown[i]) continue;
      float s = 0;
      int n = 0;
      if (x > 0) s += g.v[i - 1], ++n;
      if (x + 1 < g.w) s += g.v[i + 1], ++n;
      if (y > 0) s += g.v[i - g.w], ++n;
      if (y + 1 < g.h) s += g.v[i + g.w], ++n;
      if (n) g.v[i] += omega * (s / n - g.v[i]);
    }
  };
  const bool parallel = static_cast<size_t>(g.w) * g.h >= 128 * 128;
  for (int it = 0; it < iterations; ++it)
    for (int colour = 0; colour < 2; ++colour) {
      if (parallel)
        tbb::parallel_for(tbb::blocked_range<int>(0, g.h, 16),
                          [&](const tbb::blocked_range<int>& r) {
                            for (int y = r.begin(); y < r.end(); ++y) sweep_row(y, colour);
                          });
      else
        for (int y = 0; y < g.h; ++y) sweep_row(y, colour);
    }
}

void solve(Grid& g, int iterations) {
  bool any_unknown = false, any_known = false;
  for (uint8_t u : g.unknown) (u ? any_unknown : any_known) = true;
  if (!any_unknown || !any_known) return;
  if (g.w > 2 || g.h > 2) {
    // Restrict: the mean of the known texels of each 2 x 2 block.
    Grid c;
    c.w = (g.w + 1) / 2;
    c.h = (g.h + 1) / 2;
    c.v.assign(static_cast<size_t>(c.w) * c.h, 0.f);
    c.unknown.assign(c.v.size(), 1);
    std::vector<int> cnt(c.v.size(), 0);
    for (int y = 0; y < g.h; ++y)
      for (int x = 0; x < g.w; ++x) {
        const int i = y * g.w + x;
        if (g.unknown[i]) continue;
        const int k = (y / 2) * c.w + x / 2;
        c.v[k] += g.v[i];
        cnt[k]++;
      }
    for (size_t k = 0; k < c.v.size(); ++k)
      if (cnt[k]) c.v[k] /= cnt[k], c.unknown[k] = 0;
    solve(c, iterations);
    // Prolong: bilinear from the coarse level as the initial guess.
    for (int y = 0; y < g.h; ++y)
      for (int x = 0; x < g.w; ++x) {
        const int i = y * g.w + x;
        if (!g.unknown[i]) continue;
        const BilinearTaps t =
            bilinear_taps((x + 0.5f) / 2 - 0.5f, (y + 0.5f) / 2 - 0.5f, c.w, c.h);
        g.v[i] = t.blend(c.v[t.y0 * c.w + t.x0], c.v[t.y0 * c.w + t.x1], c.v[t.y1 * c.w + t.x0],
                         c.v[t.y1 * c.w + t.x1]);
      }
  } else {
    double s = 0;
    int n = 0;
    for (size_t i = 0; i < g.v.size(); ++i)
      if (!g.unknown[i]) s += g.v[i], ++n;
    for (size_t i = 0; i < g.v.size(); ++i)
      if (g.unknown[i]) g.v[i] = static_cast<float>(s / n);
  }
  relax(g, iterations);
}

}  // namespace

void harmonic_fill(cv::Mat& image, const cv::Mat& unknown, int iterations) {
  CV_Assert(image.type() == CV_32FC1 && unknown.type() == CV_8UC1 &&
            image.size() == unknown.size());
  Grid g;
  g.w = image.cols;
  g.h = image.rows;
  g.v.resize(static_cast<size_t>(g.w) * g.h);
  g.unknown.resize(g.v.size());
  for (int y = 0; y < g.h; ++y) {
    const float* r = image.ptr<float>(y);
    const uint8_t* u = unknown.ptr<uint8_t>(y);
    for (int x = 0; x < g.w; ++x) {
      g.v[y * g.w + x] = r[x];
      g.unknown[y * g.w + x] = u[x] ? 1 : 0;
    }
  }
  solve(g, iterations);
  for (int y = 0; y < g.h; ++y) {
    float* r = image.ptr<float>(y);
    for (int x = 0; x < g.w; ++x) r[x] = g.v[y * g.w + x];
  }
}

cv::Mat process_height(const cv::Mat& height, const cv::Mat& missing, const TexelMap& texel_map,
                       const HeightProcessOptions& options, const cv::Mat& texture) {
  CV_Assert(height.type() == CV_32FC1);
  cv::Mat h = height.clone();
  cv::Mat inside = texel_map.triangle >= 0;
  cv::Mat hole = missing.empty() ? cv::Mat(h.size(), CV_8UC1, cv::Scalar(0)) : (missing & inside);
  // Holes and outside are solved together, with the face's measured texels
  // as the only boundary data: the outside is free, never pinned to zero, so
  // it does not pull the face's border down.
  if (options.fill_outside) {
    harmonic_fill(h, hole | ~inside, options.fill_iterations);
  } else {
    if (cv::countNonZero(hole) > 0) {
      cv::Mat tmp = h.clone();
      harmonic_fill(tmp, hole | ~inside, options.fill_iterations);
      tmp.copyTo(h, hole);
    }
    h.setTo(0, ~inside);
  }

  if (options.denoise != Denoise::None) {
    cv::Mat d;
    if (options.denoise == Denoise::Gaussian)
      cv::GaussianBlur(h, d, cv::Size(), options.gaussian_sigma_px);
    else
      cv::bilateralFilter(h, d, -1, options.bilateral_sigma_mm, options.bilateral_sigma_px);
    d.copyTo(h, inside);
  }
  if (options.detail == Detail::FromTexture && !texture.empty()) {
    cv::Mat y;
    if (texture.channels() == 3)
      cv::cvtColor(texture, y, cv::COLOR_BGR2GRAY);
    else
      y = texture;
    y.convertTo(y, CV_32F);
    cv::Mat blur;
    cv::GaussianBlur(y, blur, cv::Size(), options.detail_sigma_px);
    cv::Mat detail = (y - blur) * options.detail_gain_mm;
    cv::Mat with = h + detail;
    with.copyTo(h, inside);
  }
  return h;
}

}  // namespace hf::geom
