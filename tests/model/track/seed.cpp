#include "model/track/seed.h"

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/model/track/synthetic_warp.h"

using namespace hf::track;

TEST_CASE("seeding: fills the region with the requested count, spaced, inside it",
          "[track][seed]") {
  cv::Mat grey = testing::random_texture(256, 5);
  // Flatten the left half: the grid must cover it where corners cannot.
  grey(cv::Rect(0, 0, 128, 256)).setTo(128);
  cv::Mat region(256, 256, CV_8UC1, cv::Scalar(0));
  cv::circle(region, {128, 128}, 100, cv::Scalar(255), cv::FILLED);
  SeedOptions o;
  o.count = 300;
  auto pts = seed_candidates(grey, region, o);
  CHECK(pts.size() >= 270);
  CHECK(pts.size() <= 300);
  int left = 0;
  float min_d = 1e9f;
  for (size_t i = 0; i < pts.size(); ++i) {
    CHECK(region.at<uchar>(cvRound(pts[i].y()), cvRound(pts[i].x())) == 255);
    left += pts[i].x() < 128;
    for (size_t j = 0; j < i; ++j) min_d = std::min(min_d, (pts[i] - pts[j]).norm());
  }
  // Area pi 100^2 / 300 -> spacing ~ 10 px; no clusters.
  CHECK(min_d > 4.0f);
  CHECK(left > 0.3 * pts.size());
  // Deterministic.
  CHECK(seed_candidates(grey, region, o) == pts);
}

TEST_CASE("thinning: keeps the must-keep points and spreads the rest", "[track][seed]") {
  std::vector<Eigen::Vector2f> pts;
  std::vector<float> prio;
  // A dense cluster at the corner and a sparse grid elsewhere.
  for (int i = 0; i < 200; ++i) pts.emplace_back(5.0f + (i % 20) * 0.5f, 5.0f + (i / 20) * 0.5f);
  cv::RNG rng(3);
  for (int i = 0; i < 300; ++i)
    pts.emplace_back(rng.uniform(20.0f, 220.0f), rng.uniform(20.0f, 220.0f));
  for (size_t i = 0; i < pts.size(); ++i) prio.push_back(static_cast<float>(i % 7));
  std::vector<int> keep{3, 250};
  float min_d = 1e9f;
  auto sel = thin_by_spacing(pts, prio, keep, 60);
  CHECK(sel.size() >= 60);
  CHECK(sel.size() <= 66);
  CHECK(sel[0] == 3);
  CHECK(sel[1] == 250);
  int in_cluster = 0;
  for (int i : sel) in_cluster += i < 200;
  CHECK(in_cluster <= 3);
  for (size_t i = 2; i < sel.size(); ++i)
    for (size_t j = 0; j < i; ++j) min_d = std::min(min_d, (pts[sel[i]] - pts[sel[j]]).norm());
  CHECK(min_d > 15.0f);  // 60 points well spread over 200^2 px: about 25 px apart
  // Fewer points than the target: all of them.
  CHECK(thin_by_spacing({{1, 1}, {2, 2}}, {0, 0}, {}, 10).size() == 2);
}
