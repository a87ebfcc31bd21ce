// The sequence's dense motion prior (ncc.h, Sequence::predict): DIS optical
// flow between consecutive frames, computed once, stored as 1/16 px
// fixed-point on a pyramid level at most 640 px wide.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <opencv2/video/tracking.hpp>

#include "model/core/bilinear.h"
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
  const BilinearTaps t = bilinear_taps(p.x() * s, p.y() * s, flow.cols, flow.rows);
  auto at = [&](int x, int y) {
    const cv::Vec2s v = flow.at<cv::Vec2s>(y, x);
    return Eigen::Vector2f(v[0], v[1]);
  };
  const Eigen::Vector2f d =
      t.blend<Eigen::Vector2f>(at(t.x0, t.y0), at(t.x1, t.y0), at(t.x0, t.y1), at(t.x1, t.y1));
  return p + d / (kUnits * s);
}

}  // namespace hf::track
