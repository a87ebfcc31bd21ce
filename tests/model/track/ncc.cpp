#include "model/track/ncc.h"

#include <algorithm>

#include <catch2/catch.hpp>

#include "tests/model/track/synthetic_warp.h"

using namespace hf::track;
using hf::track::testing::random_texture;
using hf::track::testing::warp_sequence;

namespace {

std::vector<Eigen::Vector2f> grid_points(int size, int n, int margin) {
  std::vector<Eigen::Vector2f> pts;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      pts.emplace_back(margin + (size - 2.0f * margin) * (i + 0.37f) / n,
                       margin + (size - 2.0f * margin) * (j + 0.61f) / n);
  return pts;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST_CASE("ncc tracker: registers a sub-pixel shift to a tenth of a pixel", "[track][ncc]") {
  cv::Mat base = random_texture(128, 3);
  auto seq = warp_sequence(base, 2, {2.3, -1.7}, 0.0, 1.0);
  cv::Mat templ;
  cv::getRectSubPix(seq.frames[0], cv::Size(15, 15), cv::Point2f(60.2f, 70.6f), templ, CV_32F);
  float score = 0;
  Eigen::Vector2f p = register_template(seq.frames[1], templ, {60.2f, 70.6f}, 4, &score);
  CHECK((p - Eigen::Vector2f(62.5f, 68.9f)).norm() < 0.08);  // warpAffine itself rounds to 1/32 px
  CHECK(score > 0.98);
}

TEST_CASE("ncc tracker: follows a translating, rotating, scaling texture", "[track][ncc]") {
  cv::Mat base = random_texture(256, 7);
  // 12 frames: 1.5 px/frame drift, 0.8 deg/frame turn, 0.5 %/frame zoom.
  auto seq = warp_sequence(base, 12, {1.5, -0.9}, 0.8, 1.005);
  Sequence s(seq.frames, 3);
  auto pts = grid_points(256, 8, 64);
  for (UpdatePolicy pol : {UpdatePolicy::Fixed, UpdatePolicy::Previous, UpdatePolicy::Anchored}) {
    TrackerParams p;
    p.update = pol;
    RoundTrip rt = track_round_trip(s, pts, p);
    std::vector<double> err;
    for (size_t i = 0; i < pts.size(); ++i)
      for (int f = 0; f < 12; ++f) err.push_back((rt.forward[i].px[f] - seq.apply(f, pts[i])).norm());
    INFO("policy " << to_string(pol));
    CHECK(median(err) < 0.25);
    CHECK(*std::max_element(err.begin(), err.end()) < 1.5);
    CHECK(median(std::vector<double>(rt.round_trip_error.begin(), rt.round_trip_error.end())) < 0.3);
  }
}

TEST_CASE("ncc tracker: a point whose patch is replaced has a large round-trip error",
          "[track][ncc]") {
  cv::Mat base = random_texture(192, 11);
  auto seq = warp_sequence(base, 10, {1.0, 0.5}, 0.0, 1.0);
  // Frames 4..6: paste unrelated texture over a square, as an occluder would.
  cv::Rect box(64, 64, 72, 72);
  for (int f = 4; f <= 6; ++f) random_texture(192, 99 + f)(box).copyTo(seq.frames[f](box));
  Sequence s(seq.frames, 3);
  std::vector<Eigen::Vector2f> pts{{96.0f, 96.0f}, {40.0f, 150.0f}};
  TrackerParams p;
  p.update = UpdatePolicy::Previous;
  RoundTrip rt = track_round_trip(s, pts, p);
  CHECK(rt.fb_error[0] > 2.0f);
  CHECK(rt.round_trip_error[0] > 0.5f);
  CHECK(rt.fb_error[1] < 0.2f);
  CHECK(rt.round_trip_error[1] < 0.1f);
}
