#include "model/track/seed.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <random>

namespace hf::track {

namespace {

// Uniform grid of buckets for "is any accepted point closer than d?".
class SpacingGrid {
 public:
  // Cells are at least d wide (so neighbours within d are in the 3x3 block)
  // and at most 1024 per side (so a tiny d does not allocate a huge grid).
  SpacingGrid(float d, cv::Size size)
      : d_(d),
        cell_(
            std::max({d, static_cast<float>(std::max(size.width, size.height)) / 1024.0f, 1e-3f})),
        nx_(std::max(1, static_cast<int>(size.width / cell_) + 1)),
        ny_(std::max(1, static_cast<int>(size.height / cell_) + 1)),
        cells_(static_cast<size_t>(nx_) * ny_) {}

  bool free(const Eigen::Vector2f& p) const {
    int cx = cell_x(p), cy = cell_y(p);
    for (int y = std::max(0, cy - 1); y <= std::min(ny_ - 1, cy + 1); ++y)
      for (int x = std::max(0, cx - 1); x <= std::min(nx_ - 1, cx + 1); ++x)
        for (const Eigen::Vector2f& q : cells_[y * nx_ + x])
          if ((q - p).squaredNorm() < d_ * d_) return false;
    return true;
  }
  void add(const Eigen::Vector2f& p) { cells_[cell_y(p) * nx_ + cell_x(p)].push_back(p); }

 private:
  int cell_x(const Eigen::Vector2f& p) const {
    return std::clamp(static_cast<int>(p.x() / cell_), 0, nx_ - 1);
  }
  int cell_y(const Eigen::Vector2f& p) const {
    return std::clamp(static_cast<int>(p.y() / cell_), 0, ny_ - 1);
  }
  float d_, cell_;
  int nx_, ny_;
  std::vector<std::vector<Eigen::Vector2f>> cells_;
};

}  // namespace

std::vector<Eigen::Vector2f> seed_candidates(const cv::Mat& grey, const cv::Mat& region_in,
                                             const SeedOptions& o) {
  CV_Assert(grey.type() == CV_8UC1);
  cv::Mat region = region_in.empty() ? cv::Mat(grey.size(), CV_8UC1, cv::Scalar(255)) : region_in;
  CV_Assert(region.size() == grey.size() && region.type() == CV_8UC1);
  std::vector<Eigen::Vector2f> out;
  const double area = cv::countNonZero(region);
  if (area < 1 || o.count <= 0) return out;
  // Spacing at which `count` points tile the region (a hexagonal packing
  // fits about 1.15 area / d^2; a little tighter leaves room for the grid).
  const float d = static_cast<float>(std::sqrt(area / o.count) * 0.9);
  SpacingGrid grid(d, grey.size());

  std::vector<cv::Point2f> corners;
  int want_corners = static_cast<int>(o.count * o.corner_share);
  if (want_corners > 0)
    cv::goodFeaturesToTrack(grey, corners, want_corners, o.corner_quality, d, region, 5);
  for (const cv::Point2f& c : corners) {
    Eigen::Vector2f p(c.x, c.y);
    if (grid.free(p)) grid.add(p), out.push_back(p);
  }
  // Jittered grid over the whole image, visited in random order, where the
  // region allows and nothing is near.
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);
  std::vector<Eigen::Vector2f> cand;
  for (float y = d * 0.5f; y < grey.rows; y += d)
    for (float x = d * 0.5f; x < grey.cols; x += d) {
      Eigen::Vector2f p(x + jitter(rng) * d, y + jitter(rng) * d);
      int ix = static_cast<int>(std::lround(p.x())), iy = static_cast<int>(std::lround(p.y()));
      if (ix < 0 || iy < 0 || ix >= grey.cols || iy >= grey.rows) continue;
      if (region.at<uchar>(iy, ix) == 0) continue;
      cand.push_back(p);
    }
  std::shuffle(cand.begin(), cand.end(), rng);
  for (float scale : {1.0f, 0.75f, 0.55f}) {
    SpacingGrid g2(d * scale, grey.size());
    for (const auto& p : out) g2.add(p);
    for (const auto& p : cand) {
      if (static_cast<int>(out.size()) >= o.count) break;
      if (g2.free(p)) g2.add(p), out.push_back(p);
    }
  }
  if (static_cast<int>(out.size()) > o.count) out.resize(o.count);
  return out;
}

std::vector<int> thin_by_spacing(const std::vector<Eigen::Vector2f>& points,
                                 const std::vector<float>& priority, const std::vector<int>& keep,
                                 int target) {
  const int n = static_cast<int>(points.size());
  std::vector<char> is_kept(n, 0);
  for (int k : keep) is_kept[k] = 1;
  std::vector<int> order;
  for (int i = 0; i < n; ++i)
    if (!is_kept[i]) order.push_back(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return priority[a] < priority[b]; });
  Eigen::AlignedBox2f box;
  for (const auto& p : points) box.extend(p);
  auto pick = [&](float d) {
    std::vector<int> sel(keep.begin(), keep.end());
    if (n == 0) return sel;
    cv::Size size(static_cast<int>(box.max().x()) + 2, static_cast<int>(box.max().y()) + 2);
    SpacingGrid g(d, cv::Size(std::max(size.width, 1), std::max(size.height, 1)));
    for (int k : keep) g.add(points[k].cwiseMax(0.0f));
    for (int i : order) {
      Eigen::Vector2f p = points[i].cwiseMax(0.0f);
      if (g.free(p)) g.add(p), sel.push_back(i);
    }
    return sel;
  };
  if (n <= target) return pick(0.0f);
  // The count falls (almost monotonically) as the spacing grows: bisect for
  // the largest spacing that still gives `target`.
  float lo = 0.0f, hi = box.isEmpty() ? 1.0f : box.diagonal().norm() + 1.0f;
  for (int it = 0; it < 30; ++it) {
    float mid = 0.5f * (lo + hi);
    if (static_cast<int>(pick(mid).size()) >= target)
      lo = mid;
    else
      hi = mid;
  }
  return pick(lo);
}

}  // namespace hf::track
