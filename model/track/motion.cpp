// The sequence's dense motion prior (ncc.h, Sequence::predict): DIS optical
// flow between consecutive frames, computed once, stored as 1/16 px
// fixed-point on a pyramid level at most 640 px wide.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <opencv2/video/tracking.hpp>

#include "model/track/ncc.h"

namespace hf::track {

namespace {
constexpr float kUnits = 16.0f;  // fixed-point steps per pixel of the flow level
constexpr int kMaxFlowWidth = 640;
}  // namespace

struct Sequence::Motion {
  std::once_flag once;
  int level = 0;
  std::vector<cv::Mat> forward;   // [f]: frame f -> f + 1, CV_16SC2
  std::vector<cv::Mat> backward;  // [f]: frame f + 1 -> f
};

void Sequence::set_motion_prior(bool on) { motion_on_ = on; }

void Sequence::reset_motion() { motion_ = std::make_shared<Motion>(); }

const Sequence::Motion& Sequence::motion() const {
  Motion& m = *motion_;
  std::call_once(m.once, [&] {
    const int n = num_frames();
    int l = 0;
    while (l + 1 < max_levels_ && pyr_[0][l].cols > kMaxFlowWidth) ++l;
    m.level = l;
    m.forward.resize(std::max(n - 1, 0));
    m.backward.resize(std::max(n - 1, 0));
    tbb::parallel_for(0, 2 * std::max(n - 1, 0), [&](int k) {
      const int f = k / 2;
      const bool fwd = k % 2 == 0;
      const cv::Mat& a = pyr_[fwd ? f : f + 1][l];
      const cv::Mat& b = pyr_[fwd ? f + 1 : f][l];
      cv::Ptr<cv::DISOpticalFlow> dis =
          cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_MEDIUM);
      cv::Mat flow;
      dis->calc(a, b, flow);
      cv::Mat fixed;
      flow.convertTo(fixed, CV_16SC2, kUnits);
      (fwd ? m.forward : m.backward)[f] = std::move(fixed);
    });
  });
  return m;
}

Eigen::Vector2f Sequence::predict(int from, int to, const Eigen::Vector2f& p) const {
  if (!motion_on_ || std::abs(to - from) != 1 || from < 0 || to < 0 || from >= num_frames() ||
      to >= num_frames() || !motion_)
    return p;
  const Motion& m = motion();
  const cv::Mat& flow = to > from ? m.forward[from] : m.backward[to];
  const float s = 1.0f / static_cast<float>(1 << m.level);
  const float x = std::clamp(p.x() * s, 0.0f, static_cast<float>(flow.cols - 1));
  const float y = std::clamp(p.y() * s, 0.0f, static_cast<float>(flow.rows - 1));
  const int ix = std::min(static_cast<int>(x), flow.cols - 2),
            iy = std::min(static_cast<int>(y), flow.rows - 2);
  if (ix < 0 || iy < 0) return p;
  const float fx = x - ix, fy = y - iy;
  const cv::Vec2s* r0 = flow.ptr<cv::Vec2s>(iy) + ix;
  const cv::Vec2s* r1 = flow.ptr<cv::Vec2s>(iy + 1) + ix;
  Eigen::Vector2f d;
  for (int c = 0; c < 2; ++c)
    d[c] = (1 - fy) * ((1 - fx) * r0[0][c] + fx * r0[1][c]) +
           fy * ((1 - fx) * r1[0][c] + fx * r1[1][c]);
  return p + d / (kUnits * s);
}

}  // namespace hf::track
