#pragma once
// Synthetic image sequences with known motion, for testing the trackers on
// images alone: a smooth random texture warped by a known affine map per frame.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace hf::track::testing {

// A smooth random grey texture (blurred noise at two scales), CV_8UC1.
inline cv::Mat random_texture(int size, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat fine(size, size, CV_32F), coarse(size / 8, size / 8, CV_32F);
  rng.fill(fine, cv::RNG::UNIFORM, 0.0, 255.0);
  rng.fill(coarse, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), 1.5);
  cv::resize(coarse, coarse, cv::Size(size, size), 0, 0, cv::INTER_CUBIC);
  cv::Mat mix = 0.5 * fine + 0.5 * coarse;
  cv::normalize(mix, mix, 10, 245, cv::NORM_MINMAX);
  cv::Mat out;
  mix.convertTo(out, CV_8U);
  return out;
}

// Frame f of a sequence is `base` warped by A_f x + b_f, where the map turns
// by `deg_per_frame` and scales by `scale_per_frame` about the image centre
// and translates by `shift_per_frame` px; point x of frame 0 is at A_f x + b_f.
struct WarpSequence {
  std::vector<cv::Mat> frames;
  std::vector<cv::Matx23d> maps;  // frame 0 -> frame f
  Eigen::Vector2f apply(int f, const Eigen::Vector2f& p) const {
    const cv::Matx23d& m = maps[f];
    return {static_cast<float>(m(0, 0) * p.x() + m(0, 1) * p.y() + m(0, 2)),
            static_cast<float>(m(1, 0) * p.x() + m(1, 1) * p.y() + m(1, 2))};
  }
};

inline WarpSequence warp_sequence(const cv::Mat& base, int frames, Eigen::Vector2d shift_per_frame,
                                  double deg_per_frame, double scale_per_frame) {
  WarpSequence s;
  cv::Point2f c(base.cols * 0.5f, base.rows * 0.5f);
  for (int f = 0; f < frames; ++f) {
    cv::Mat r = cv::getRotationMatrix2D(c, deg_per_frame * f, std::pow(scale_per_frame, f));
    cv::Matx23d m(r);
    m(0, 2) += shift_per_frame.x() * f;
    m(1, 2) += shift_per_frame.y() * f;
    cv::Mat out;
    cv::warpAffine(base, out, cv::Mat(m), base.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
    s.frames.push_back(out);
    s.maps.push_back(m);
  }
  return s;
}

// A non-rigid "mouth opening": frame f stretches the texture vertically
// around `c` by a Gaussian bump of width sigma whose amplitude grows by
// `amp_per_frame` px per frame, plus a global shift. truth(f, p) solves
// x - d_f(x) = p by fixed-point iteration (the warp is invertible: |grad d| < 1).
struct StretchSequence {
  std::vector<cv::Mat> frames;
  Eigen::Vector2f c;
  float sigma = 20.0f, amp_per_frame = 0.5f;
  Eigen::Vector2f shift_per_frame{0.7f, 0.3f};
  Eigen::Vector2f d(int f, const Eigen::Vector2f& x) const {
    Eigen::Vector2f r = x - c;
    float g = std::exp(-r.squaredNorm() / (2 * sigma * sigma));
    return Eigen::Vector2f(0.0f, amp_per_frame * f * g * r.y() / sigma) + shift_per_frame * f;
  }
  Eigen::Vector2f truth(int f, const Eigen::Vector2f& p) const {
    Eigen::Vector2f x = p;
    for (int it = 0; it < 100; ++it) x = p + d(f, x);
    return x;
  }
};

inline StretchSequence stretch_sequence(const cv::Mat& base, int frames, Eigen::Vector2f c,
                                        float amp_per_frame) {
  StretchSequence s;
  s.c = c;
  s.amp_per_frame = amp_per_frame;
  for (int f = 0; f < frames; ++f) {
    cv::Mat mx(base.size(), CV_32F), my(base.size(), CV_32F);
    for (int y = 0; y < base.rows; ++y)
      for (int x = 0; x < base.cols; ++x) {
        Eigen::Vector2f q(static_cast<float>(x), static_cast<float>(y));
        Eigen::Vector2f src = q - s.d(f, q);
        mx.at<float>(y, x) = src.x();
        my.at<float>(y, x) = src.y();
      }
    cv::Mat out;
    cv::remap(base, out, mx, my, cv::INTER_CUBIC, cv::BORDER_REFLECT);
    s.frames.push_back(out);
  }
  return s;
}

}  // namespace hf::track::testing
