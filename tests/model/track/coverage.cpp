// The coverage map (model/track/coverage.h): landmarks the test places, and
// which texels they cover, in a frame where some are weak.
#include "model/track/coverage.h"

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include "model/core/error.h"

using namespace hf::track;

namespace {

Track at(float x, float y, std::vector<int> weak = {}, TrackStatus s = TrackStatus::Kept) {
  Track t;
  t.status = s;
  t.px = {Eigen::Vector2f(x, y), Eigen::Vector2f(x, y)};
  t.confidence = {1, 1};
  t.weak_frames = std::move(weak);
  return t;
}

}  // namespace

TEST_CASE("coverage map: sure, weak-only and bare texels around placed landmarks",
          "[track][coverage]") {
  Tracks tr;
  tr.num_frames = 2;
  tr.image_width = 200;
  tr.image_height = 100;
  tr.tracks = {at(20, 50), at(100, 50, {1}), at(180, 50, {}, TrackStatus::Rejected)};
  const cv::Mat region(100, 200, CV_8UC1, cv::Scalar(255));
  const float reach = 10.0f;

  const CoverageMap f0 = coverage_map(tr, 0, region, reach);
  auto cover = [](const CoverageMap& m, int x, int y) { return Cover(m.cover.at<uchar>(y, x)); };
  CHECK(cover(f0, 20, 50) == Cover::Covered);
  CHECK(cover(f0, 29, 50) == Cover::Covered);
  CHECK(cover(f0, 31, 50) == Cover::Bare);
  CHECK(cover(f0, 100, 58) == Cover::Covered);
  CHECK(cover(f0, 180, 50) == Cover::Bare);  // a rejected track covers nothing
  // Two discs of radius 10 (about 2 x 314 texels of 20000) are covered.
  CHECK(1.0 - f0.bare_share == Approx(2 * 3.14159 * 100 / 20000.0).epsilon(0.05));
  CHECK(f0.weak_share == 0.0);
  CHECK(f0.farthest_px == Approx(std::hypot(200 - 1 - 100.0, 50.0)).epsilon(0.01));

  // Frame 1: the middle landmark is weak there.
  const CoverageMap f1 = coverage_map(tr, 1, region, reach);
  CHECK(cover(f1, 100, 50) == Cover::WeakOnly);
  CHECK(cover(f1, 20, 50) == Cover::Covered);
  CHECK(f1.weak_share == Approx(3.14159 * 100 / 20000.0).epsilon(0.05));

  // Outside the region: nothing.
  cv::Mat half = region.clone();
  half.colRange(0, 100).setTo(0);
  const CoverageMap h = coverage_map(tr, 0, half, reach);
  CHECK(cover(h, 20, 50) == Cover::Outside);
  CHECK(h.bare_share == Approx(1.0 - 3.14159 * 100 / 2 / 10000.0).epsilon(0.02));

  CHECK_THROWS_AS(coverage_map(tr, 2, region, reach), hf::Error);
}

TEST_CASE("coverage map: the patch region keeps patches on the face and off the mask",
          "[track][coverage]") {
  cv::Mat face(100, 100, CV_8UC1, cv::Scalar(0));
  cv::rectangle(face, cv::Rect(10, 10, 80, 80), cv::Scalar(255), -1);
  cv::Mat mask(100, 100, CV_8UC1, cv::Scalar(0));
  cv::circle(mask, cv::Point(50, 50), 5, cv::Scalar(255), -1);
  const cv::Mat r = patch_region(face, mask, 6);
  CHECK(r.at<uchar>(50, 17) == 255);  // 7 px inside the face's edge
  CHECK(r.at<uchar>(50, 14) == 0);    // within 6 px of it
  CHECK(r.at<uchar>(50, 61) == 255);  // beyond the mask (radius 5) dilated by 4 px
  CHECK(r.at<uchar>(50, 57) == 0);
  CHECK(r.at<uchar>(50, 50) == 0);
  CHECK(coverage_reach(24.0f, 1024) == 48.0f);
}
