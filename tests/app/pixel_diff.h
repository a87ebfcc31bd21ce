#pragma once
// The GUI and session tests' picture comparison: how much of a region two
// screenshots (CV_8UC3) differ in.
#include <algorithm>
#include <cstdlib>
#include <opencv2/core.hpp>

namespace hf::test::gui {

// Per-pixel largest channel difference of two images' regions.
struct PixelDiff {
  double mean = 0;      // mean of the per-pixel largest channel difference
  double fraction = 0;  // share of pixels differing by more than `threshold`
  int max = 0;
};
inline PixelDiff diff(const cv::Mat& a, const cv::Mat& b, cv::Rect r, int threshold) {
  PixelDiff d;
  long over = 0;
  double sum = 0;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) {
      const cv::Vec3b p = a.at<cv::Vec3b>(y, x), q = b.at<cv::Vec3b>(y, x);
      int m = 0;
      for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(int(p[c]) - int(q[c])));
      sum += m;
      over += m > threshold;
      d.max = std::max(d.max, m);
    }
  const double n = static_cast<double>(r.area());
  d.mean = sum / n;
  d.fraction = over / n;
  return d;
}

}  // namespace hf::test::gui
