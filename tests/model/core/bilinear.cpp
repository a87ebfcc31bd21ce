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
