#pragma once
// Bilinear interpolation of images, the one kernel behind every sampler of
// the tree (grey images in tracking, float height images, colour textures,
// the optical flow): which four samples, with which weights.
//
// Coordinates here are array coordinates: sample (c, r) sits at (c, r), so a
// caller in the project's pixel convention (docs/scan-format.md: pixel
// centres at +0.5) subtracts 0.5 first.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>

namespace hf {

enum class Wrap { Clamp, RepeatX };  // RepeatX: columns wrap around (cylindrical maps)

// The four samples around (x, y) of a width x height image and the fractions
// between them. Clamp: (x, y) is clamped into [0, width - 1] x [0, height - 1]
// first (like GL_CLAMP_TO_EDGE); RepeatX: x wraps, y clamps.
struct BilinearTaps {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  float fx = 0, fy = 0;

  // The value at (x, y) from vCR, the value at (xC, yR): two lerps along x,
  // then one along y, a + f (b - a) (this exact form: the hand tracker's
  // iterations follow it to the last bit). V: float, or a fixed-size Eigen vector.
  template <class V>
  V blend(const V& v00, const V& v10, const V& v01, const V& v11) const {
    const V a = v00 + fx * (v10 - v00), b = v01 + fx * (v11 - v01);
    return a + fy * (b - a);
  }
};

inline BilinearTaps bilinear_taps(float x, float y, int width, int height,
                                  Wrap wrap = Wrap::Clamp) {
  BilinearTaps t;
  y = std::clamp(y, 0.0f, static_cast<float>(height - 1));
  t.y0 = std::min(static_cast<int>(y), std::max(height - 2, 0));
  t.y1 = std::min(t.y0 + 1, height - 1);
  t.fy = y - static_cast<float>(t.y0);
  if (wrap == Wrap::RepeatX) {
    const float fl = std::floor(x);
    t.fx = x - fl;
    const int ix = static_cast<int>(fl);
    t.x0 = ((ix % width) + width) % width;
    t.x1 = (t.x0 + 1) % width;
  } else {
    x = std::clamp(x, 0.0f, static_cast<float>(width - 1));
    t.x0 = std::min(static_cast<int>(x), std::max(width - 2, 0));
    t.x1 = std::min(t.x0 + 1, width - 1);
    t.fx = x - static_cast<float>(t.x0);
  }
  return t;
}

// Bilinear sample of a single-channel image of T (uchar, float, ...) at array
// coordinates (x, y), clamped to the border.
template <class T>
float bilinear_at_clamped(const cv::Mat& image, float x, float y) {
  const BilinearTaps t = bilinear_taps(x, y, image.cols, image.rows);
  const T* r0 = image.ptr<T>(t.y0);
  const T* r1 = image.ptr<T>(t.y1);
  return t.blend(static_cast<float>(r0[t.x0]), static_cast<float>(r0[t.x1]),
                 static_cast<float>(r1[t.x0]), static_cast<float>(r1[t.x1]));
}
// Inside [0, cols - 1) x [0, rows - 1) the taps are (int(x), int(y)) and
// the next ones, exactly what bilinear_taps gives there, without its
// clamps: small enough to inline into the trackers' per-sample loops (the
// affine refinement spent half its time in the call). Only for (x, y)
// known to be inside (a caller that checked a whole patch at once).
template <class T>
inline float bilinear_at_inside(const cv::Mat& image, float x, float y) {
  BilinearTaps t;
  t.x0 = static_cast<int>(x), t.y0 = static_cast<int>(y);
  t.fx = x - static_cast<float>(t.x0), t.fy = y - static_cast<float>(t.y0);
  const T* r0 = image.ptr<T>(t.y0) + t.x0;
  const T* r1 = reinterpret_cast<const T*>(reinterpret_cast<const uchar*>(r0) + image.step[0]);
  return t.blend(static_cast<float>(r0[0]), static_cast<float>(r0[1]), static_cast<float>(r1[0]),
                 static_cast<float>(r1[1]));
}

// Samples of a CV_8UC1 image along a line: out[k] = bilinear_at_inside<uchar>
// (image, ax * (k0 + k) + bx, ay * (k0 + k) + by) for k < n, to the last bit
// (the same operations in the same order), four at a time in vector
// registers (GCC and Clang vector extensions: SSE on x86-64, NEON on ARM).
// The affine refinement's rows of warped pixels (its time was three
// quarters in this sampling). Every point must be inside, as there.
inline void bilinear_line_inside_u8(const cv::Mat& image, float ax, float bx, float ay, float by,
                                    int k0, int n, float* out) {
  typedef float F4 __attribute__((vector_size(16)));
  typedef int I4 __attribute__((vector_size(16)));
  const uchar* base = image.data;
  const size_t step = image.step[0];
  int k = 0;
  for (; k + 4 <= n; k += 4) {
    const F4 kf = static_cast<float>(k0 + k) + F4{0.0f, 1.0f, 2.0f, 3.0f};
    const F4 x = ax * kf + bx, y = ay * kf + by;
    const I4 xi = __builtin_convertvector(x, I4), yi = __builtin_convertvector(y, I4);
    const F4 fx = x - __builtin_convertvector(xi, F4), fy = y - __builtin_convertvector(yi, F4);
    // Each sample's two pixels of a row in one 16-bit load (little-endian:
    // the left one in the low byte).
    const uchar* r[4];
    for (int j = 0; j < 4; ++j) r[j] = base + static_cast<size_t>(yi[j]) * step + xi[j];
    auto pair = [](const uchar* p) {
      std::uint16_t v;
      std::memcpy(&v, p, sizeof v);
      return static_cast<int>(v);
    };
    const I4 top{pair(r[0]), pair(r[1]), pair(r[2]), pair(r[3])};
    const I4 bottom{pair(r[0] + step), pair(r[1] + step), pair(r[2] + step), pair(r[3] + step)};
    const F4 v00 = __builtin_convertvector(top & 255, F4),
             v10 = __builtin_convertvector(top >> 8, F4);
    const F4 v01 = __builtin_convertvector(bottom & 255, F4);
    const F4 v11 = __builtin_convertvector(bottom >> 8, F4);
    const F4 a = v00 + fx * (v10 - v00), b = v01 + fx * (v11 - v01);
    const F4 v = a + fy * (b - a);
    std::memcpy(out + k, &v, sizeof v);
  }
  for (; k < n; ++k) {
    const float kf = static_cast<float>(k0 + k);
    out[k] = bilinear_at_inside<uchar>(image, ax * kf + bx, ay * kf + by);
  }
}

template <class T>
inline float bilinear_at(const cv::Mat& image, float x, float y) {
  if (x >= 0.0f && y >= 0.0f && x < static_cast<float>(image.cols - 1) &&
      y < static_cast<float>(image.rows - 1))
    return bilinear_at_inside<T>(image, x, y);
  return bilinear_at_clamped<T>(image, x, y);
}

}  // namespace hf
