#include "model/ingest/image_ops.h"

#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace hf::ingest {

namespace {

template <class T>
Eigen::Vector3f texel(const cv::Mat& m, int x, int y) {
  const auto& p = m.at<cv::Vec<T, 3>>(y, x);
  return {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])};
}

template <class T>
Eigen::Vector3f bilinear(const cv::Mat& m, float x, float y, Wrap wrap) {
  const BilinearTaps t =
      bilinear_taps(x - 0.5f, y - 0.5f, m.cols, m.rows, wrap);  // texel centres at +0.5
  return t.blend<Eigen::Vector3f>(texel<T>(m, t.x0, t.y0), texel<T>(m, t.x1, t.y0),
                                  texel<T>(m, t.x0, t.y1), texel<T>(m, t.x1, t.y1));
}

}  // namespace

Eigen::Vector3f sample_bilinear(const cv::Mat& image, float x, float y, Wrap wrap) {
  CV_Assert(image.type() == CV_8UC3 || image.type() == CV_32FC3);
  if (image.type() == CV_8UC3) return bilinear<unsigned char>(image, x, y, wrap);
  return bilinear<float>(image, x, y, wrap);
}

void fill_push_pull(cv::Mat& image, const cv::Mat& known) {
  CV_Assert(image.type() == CV_8UC3 || image.type() == CV_32FC3);
  CV_Assert(known.type() == CV_8UC1 && known.size() == image.size());
  if (cv::countNonZero(known) == 0 || cv::countNonZero(known) == static_cast<int>(known.total()))
    return;
  cv::Mat img;
  image.convertTo(img, CV_32FC3);
  cv::Mat w;
  known.convertTo(w, CV_32FC1, 1.0 / 255.0);
  cv::threshold(w, w, 0.0, 1.0, cv::THRESH_BINARY);

  // Push: weighted means on a pyramid, halving until one texel remains.
  cv::Mat w3;
  cv::merge(std::vector<cv::Mat>{w, w, w}, w3);
  std::vector<cv::Mat> colour{img.mul(w3)};
  std::vector<cv::Mat> weight{w};
  while (colour.back().cols > 1 || colour.back().rows > 1) {
    cv::Size s((colour.back().cols + 1) / 2, (colour.back().rows + 1) / 2);
    cv::Mat c, ww;
    cv::resize(colour.back(), c, s, 0, 0, cv::INTER_AREA);
    cv::resize(weight.back(), ww, s, 0, 0, cv::INTER_AREA);
    colour.push_back(c);
    weight.push_back(ww);
  }
  // Pull: from the coarsest level down, a level's texels with no weight take
  // the (bilinear) upsampled value of the level above.
  cv::Mat filled;
  for (int l = static_cast<int>(colour.size()) - 1; l >= 0; --l) {
    cv::Mat c = colour[l], ww = weight[l];
    cv::Mat mean(c.size(), CV_32FC3);
    cv::Mat up;
    if (!filled.empty()) cv::resize(filled, up, c.size(), 0, 0, cv::INTER_LINEAR);
    for (int y = 0; y < c.rows; ++y)
      for (int x = 0; x < c.cols; ++x) {
        const float a = ww.at<float>(y, x);
        cv::Vec3f v = a > 1e-6f ? c.at<cv::Vec3f>(y, x) / a : cv::Vec3f(0, 0, 0);
        if (!up.empty()) {
          // Blend partially known texels with the coarser estimate.
          const float t = std::min(1.f, a);
          v = t * v + (1.f - t) * up.at<cv::Vec3f>(y, x);
        }
        mean.at<cv::Vec3f>(y, x) = v;
      }
    filled = mean;
  }
  cv::Mat out;
  filled.convertTo(out, image.type());
  out.copyTo(image, known == 0);
}

double psnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  CV_Assert(a.size() == b.size() && a.type() == b.type());
  CV_Assert(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == a.size()));
  const double peak = a.depth() == CV_8U ? 255.0 : 1.0;
  cv::Mat fa, fb;
  a.convertTo(fa, CV_64F);
  b.convertTo(fb, CV_64F);
  cv::Mat d = fa - fb;
  d = d.mul(d);
  const int ch = a.channels();
  double sum = 0;
  long n = 0;
  for (int y = 0; y < d.rows; ++y) {
    const double* row = d.ptr<double>(y);
    for (int x = 0; x < d.cols; ++x) {
      if (!mask.empty() && mask.at<unsigned char>(y, x) == 0) continue;
      for (int c = 0; c < ch; ++c) sum += row[x * ch + c];
      n += ch;
    }
  }
  if (n == 0 || sum == 0) return std::numeric_limits<double>::infinity();
  const double mse = sum / n;
  return 10.0 * std::log10(peak * peak / mse);
}

}  // namespace hf::ingest
