// hf::bilinear_taps / bilinear_at, the one bilinear kernel behind the image
// samplers: exact on a linear ramp, clamped at the border, wrapping in x.
#include "model/core/bilinear.h"

#include <catch2/catch.hpp>

using namespace hf;

TEST_CASE("bilinear: reproduces a linear ramp, clamps at the border, wraps in x",
          "[core][bilinear]") {
  // f(c, r) = 3c + 7r + 1 at sample (c, r): bilinear interpolation is exact.
  cv::Mat ramp(5, 8, CV_32FC1), grey(5, 8, CV_8UC1);
  for (int r = 0; r < ramp.rows; ++r)
    for (int c = 0; c < ramp.cols; ++c) {
      ramp.at<float>(r, c) = 3.f * c + 7.f * r + 1.f;
      grey.at<uchar>(r, c) = static_cast<uchar>(3 * c + 7 * r + 1);
    }
  for (float y : {0.f, 0.25f, 1.5f, 3.99f, 4.f})
    for (float x : {0.f, 0.4f, 2.5f, 6.75f, 7.f}) {
      CHECK(bilinear_at<float>(ramp, x, y) == Approx(3 * x + 7 * y + 1).margin(1e-4));
      CHECK(bilinear_at<uchar>(grey, x, y) == Approx(3 * x + 7 * y + 1).margin(1e-4));
    }
  // Outside: the nearest border value (GL_CLAMP_TO_EDGE).
  CHECK(bilinear_at<float>(ramp, -3.f, 2.f) == Approx(15.f));
  CHECK(bilinear_at<float>(ramp, 20.f, -1.f) == Approx(22.f));
  CHECK(bilinear_at<float>(ramp, 1.f, 9.f) == Approx(32.f));
  // A one-pixel image samples that pixel everywhere.
  const cv::Mat one(1, 1, CV_32FC1, cv::Scalar(4.5));
  CHECK(bilinear_at<float>(one, 0.3f, -2.f) == 4.5f);
  // RepeatX: between the last column and the first.
  const BilinearTaps t = bilinear_taps(7.25f, 1.f, 8, 5, Wrap::RepeatX);
  CHECK(t.x0 == 7);
  CHECK(t.x1 == 0);
  CHECK(t.fx == Approx(0.25f));
  const BilinearTaps n = bilinear_taps(-0.5f, 1.f, 8, 5, Wrap::RepeatX);
  CHECK(n.x0 == 7);
  CHECK(n.x1 == 0);
  CHECK(n.fx == Approx(0.5f));
  CHECK(t.blend(10.f, 20.f, 30.f, 40.f) == Approx(12.5f));  // fy = 0 at row 1
}

TEST_CASE("bilinear: the line sampler equals the pointwise one to the last bit",
          "[core][bilinear]") {
  // Random bytes, with a submatrix (row step larger than the width) and
  // lines at odd angles and lengths that are not multiples of four.
  cv::Mat big(70, 90, CV_8UC1);
  cv::RNG rng(17);
  rng.fill(big, cv::RNG::UNIFORM, 0, 256);
  const cv::Mat img = big(cv::Rect(5, 3, 60, 50));
  int lines = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 23, k0 = -(trial % 11);
    const float ax = rng.uniform(0.8f, 1.2f), ay = rng.uniform(-0.2f, 0.2f);
    const float bx = rng.uniform(12.0f, 30.0f), by = rng.uniform(8.0f, 40.0f);
    std::vector<float> line(static_cast<size_t>(n));
    bilinear_line_inside_u8(img, ax, bx, ay, by, k0, n, line.data());
    bool same = true;
    for (int k = 0; k < n; ++k) {
      const float kf = static_cast<float>(k0 + k);
      same = same && line[static_cast<size_t>(k)] ==
                         bilinear_at_inside<uchar>(img, ax * kf + bx, ay * kf + by);
    }
    lines += same;
  }
  CHECK(lines == 200);
  // And on a ramp it is the ramp (the submatrix's own rows, not the parent's).
  cv::Mat ramp(6, 40, CV_8UC1);
  for (int r = 0; r < ramp.rows; ++r)
    for (int c = 0; c < ramp.cols; ++c) ramp.at<uchar>(r, c) = static_cast<uchar>(2 * c + 9 * r);
  float v[9];
  bilinear_line_inside_u8(ramp, 1.5f, 10.0f, 0.25f, 1.5f, -4, 9, v);
  for (int k = 0; k < 9; ++k) {
    const float x = 1.5f * (k - 4) + 10.0f, y = 0.25f * (k - 4) + 1.5f;
    CHECK(v[k] == Approx(2 * x + 9 * y).margin(1e-3));
  }
}
