#pragma once
// Candidate landmarks on frame 0 and the thinning of the final set.
#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace hf::track {

struct SeedOptions {
  int count = 1000;              // candidates wanted
  double corner_quality = 0.01;  // goodFeaturesToTrack quality level (fraction of the best corner)
  double corner_share = 0.7;  // at most this fraction of `count` from corners; the rest on a grid
  std::uint64_t seed = 1;     // jitter of the grid
};

// Seeds candidates on `grey` (frame 0, CV_8UC1) inside `region` (CV_8UC1, 255
// = may seed; empty = everywhere): the strongest Shi-Tomasi corners under a
// minimum spacing chosen from the region's area and `count`, topped up on a
// jittered grid of the same spacing where the texture is flat. Returns at
// most `count` distinct points, in pixels, corners first. Deterministic.
std::vector<Eigen::Vector2f> seed_candidates(const cv::Mat& grey, const cv::Mat& region,
                                             const SeedOptions& options = {});

// Picks a well-spread subset: every index in `keep` first (hand points), then
// the others in order of increasing `priority` (e.g. round-trip error), each
// accepted when at least d pixels from all accepted points; d is the largest
// spacing giving at least `target` points (or all that exist). Returns
// indices into `points`, `keep` first. `priority` has points.size() entries.
std::vector<int> thin_by_spacing(const std::vector<Eigen::Vector2f>& points,
                                 const std::vector<float>& priority, const std::vector<int>& keep,
                                 int target);

}  // namespace hf::track
