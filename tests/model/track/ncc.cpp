#include "model/track/ncc.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <optional>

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

TEST_CASE("ncc search: the integer scores are NCC, for small and very large templates",
          "[track][ncc]") {
  // The search sums int16 products in int32 lanes, moved to int64 every
  // so many rows: a 151 px template of a bright image (grey 200-251, so its
  // lanes would pass 2^31 without that) takes that path, a 9 px one not.
  // Its integer peak's score, with no sub-pixel refinement, against NCC
  // computed here in double: the template in fixed point (1/8 grey level)
  // is all that differs.
  cv::Mat img;
  random_texture(400, 11).convertTo(img, CV_8U, 0.2, 200);
  for (int t : {9, 151}) {
    const cv::Point2f at(200.0f, 190.0f);
    cv::Mat templ;
    cv::getRectSubPix(img, cv::Size(t, t), at, templ, CV_32F);
    // The image 3 px right, 2 px down, dimmed and biased.
    cv::Mat shifted;
    const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, 3, 0, 1, 2);
    cv::warpAffine(img, shifted, M, img.size(), cv::INTER_NEAREST);
    shifted.convertTo(shifted, CV_8U, 0.9, 20);
    float score = 0;
    const Eigen::Vector2f p =
        register_template(shifted, templ, {at.x + 1, at.y + 1}, 4, &score, false);
    INFO("template " << t);
    CHECK(p.x() == Approx(at.x + 3));
    CHECK(p.y() == Approx(at.y + 2));
    // NCC in double of the template and the window at the found place.
    cv::Mat win;
    cv::getRectSubPix(shifted, cv::Size(t, t), cv::Point2f(p.x(), p.y()), win, CV_32F);
    double st = 0, sw = 0, stt = 0, sww = 0, stw = 0;
    const int n = t * t;
    for (int y = 0; y < t; ++y)
      for (int x = 0; x < t; ++x) {
        const double a = templ.at<float>(y, x), b = win.at<float>(y, x);
        st += a, sw += b, stt += a * a, sww += b * b, stw += a * b;
      }
    const double ncc = (stw - st * sw / n) / std::sqrt((stt - st * st / n) * (sww - sw * sw / n));
    CHECK(ncc > 0.99);
    CHECK(score == Approx(ncc).margin(2e-4));
  }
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
      for (int f = 0; f < 12; ++f)
        err.push_back((rt.forward[i].px[f] - seq.apply(f, pts[i])).norm());
    INFO("policy " << to_string(pol));
    CHECK(median(err) < 0.25);
    CHECK(*std::max_element(err.begin(), err.end()) < 1.5);
    CHECK(median(std::vector<double>(rt.round_trip_error.begin(), rt.round_trip_error.end())) <
          0.3);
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

TEST_CASE("affine refinement: registers a sheared, stretched patch that NCC matches with a bias",
          "[track][ncc]") {
  cv::Mat base = random_texture(160, 5);
  // Frame 1: 12 % vertical stretch, 8 % shear and a sub-pixel shift about (80, 80).
  const cv::Matx23d m(1.0, 0.08, 80 - 80 - 0.08 * 80 + 0.4, 0.0, 1.12, 80 - 1.12 * 80 - 0.3);
  cv::Mat f1;
  cv::warpAffine(base, f1, cv::Mat(m), base.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  auto apply = [&](const Eigen::Vector2f& p) {
    return Eigen::Vector2f(static_cast<float>(m(0, 0) * p.x() + m(0, 1) * p.y() + m(0, 2)),
                           static_cast<float>(m(1, 0) * p.x() + m(1, 1) * p.y() + m(1, 2)));
  };
  std::vector<double> err_ncc, err_affine;
  for (const Eigen::Vector2f& p : grid_points(160, 5, 40)) {
    cv::Mat templ;
    cv::getRectSubPix(base, cv::Size(15, 15), cv::Point2f(p.x(), p.y()), templ, CV_32F);
    const Eigen::Vector2f truth = apply(p);
    float s = 0;
    const Eigen::Vector2f q =
        register_template(f1, templ, truth + Eigen::Vector2f(0.6f, -0.5f), 3, &s);
    err_ncc.push_back((q - truth).norm());
    std::optional<Eigen::Vector2f> r = register_affine(base, p, f1, q);
    REQUIRE(r);
    err_affine.push_back((*r - truth).norm());
  }
  INFO("median error: NCC " << median(err_ncc) << ", affine " << median(err_affine));
  // Measured: NCC 0.19, affine 0.021 (max 0.053).
  CHECK(median(err_affine) < 0.04);
  CHECK(*std::max_element(err_affine.begin(), err_affine.end()) < 0.1);
  CHECK(median(err_affine) < 0.5 * median(err_ncc));

  // A flat patch (or one textured along one direction only) cannot be
  // registered; a start far outside the basin runs past max_shift.
  cv::Mat flat(64, 64, CV_8UC1, cv::Scalar(100));
  CHECK_FALSE(register_affine(flat, {32.0f, 32.0f}, flat, {32.0f, 32.0f}));
  cv::Mat stripes(64, 64, CV_8UC1);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      stripes.at<uchar>(y, x) = static_cast<uchar>(128 + 100 * std::sin(0.5 * x));
  CHECK_FALSE(register_affine(stripes, {32.0f, 32.0f}, stripes, {32.0f, 32.0f}));
  CHECK_FALSE(register_affine(base, {80.0f, 80.0f}, f1,
                              apply({80.0f, 80.0f}) + Eigen::Vector2f(1.5f, 0.0f), 15, 0.5f));
}

TEST_CASE(
    "round trip: the affine refinement removes the bias a stretching texture gives both passes, "
    "and the warp error flags it",
    "[track][ncc]") {
  cv::Mat base = random_texture(160, 21);
  auto seq = testing::stretch_sequence(base, 12, {80.0f, 80.0f}, 1.0f);
  Sequence s(seq.frames, 3);
  // Points in the stretching band (one sigma above and below the centre) and far from it.
  std::vector<Eigen::Vector2f> band, calm;
  for (float x : {60.0f, 70.0f, 80.0f, 90.0f, 100.0f}) {
    band.push_back({x, 60.0f});
    band.push_back({x, 100.0f});
    calm.push_back({x - 30.0f, 140.0f});
  }
  std::vector<Eigen::Vector2f> pts = band;
  pts.insert(pts.end(), calm.begin(), calm.end());
  TrackerParams p{15, 4, 2, UpdatePolicy::Fixed};
  RoundTrip plain = track_round_trip(s, pts, p, {Refinement::None});
  RoundTrip refined = track_round_trip(s, pts, p);
  auto true_err = [&](const RoundTrip& rt, size_t i) {
    double m = 0;
    for (int f = 0; f < 12; ++f)
      m = std::max(m, double((rt.forward[i].px[f] - seq.truth(f, pts[i])).norm()));
    return m;
  };
  std::vector<double> e_plain, e_refined, fb_plain, warp_band, warp_calm;
  for (size_t i = 0; i < band.size(); ++i) {
    e_plain.push_back(true_err(plain, i));
    e_refined.push_back(true_err(refined, i));
    fb_plain.push_back(plain.fb_error[i]);
    warp_band.push_back(refined.warp_error[i]);
  }
  for (size_t i = band.size(); i < pts.size(); ++i) {
    CHECK(true_err(refined, i) < 0.25);
    warp_calm.push_back(refined.warp_error[i]);
  }
  // Measured: band NCC 0.39, refined 0.19, fb 0.06, warp error 0.26 (calm 0.019).
  INFO("band: max true error NCC " << median(e_plain) << " refined " << median(e_refined) << ", fb "
                                   << median(fb_plain) << ", warp error band " << median(warp_band)
                                   << " calm " << median(warp_calm));
  CHECK(median(e_refined) < 0.6 * median(e_plain));
  CHECK(median(fb_plain) < 0.5 * median(e_plain));   // the round trip misses the shared bias
  CHECK(median(warp_band) > 0.5 * median(e_plain));  // the warp error sees it
  CHECK(median(warp_band) > 3.0 * median(warp_calm));
  CHECK(refined.warp_error.size() == pts.size());
  CHECK(plain.warp_error == std::vector<float>(pts.size(), 0.0f));
}

TEST_CASE(
    "motion prior: the dense flow carries points that move farther between frames than the search "
    "reaches",
    "[track][ncc][motion]") {
  cv::Mat base = random_texture(320, 11);
  // 17 px a frame: beyond what 2 levels with radius 2 reach (4 px a search,
  // three re-centred searches: 12 px) from the previous position.
  auto seq = warp_sequence(base, 6, {15.0, -8.0}, 0.3, 1.0);
  Sequence s(seq.frames, 3);
  TrackerParams p{15, 2, 2, UpdatePolicy::Anchored};
  std::vector<Eigen::Vector2f> pts;
  for (const Eigen::Vector2f& q : grid_points(320, 5, 40))
    if (q.x() < 200 && q.y() > 80) pts.push_back(q);  // they stay inside the image for 5 frames
  auto errors = [&] {
    RoundTrip rt = track_round_trip(s, pts, p);
    std::vector<double> err;
    for (size_t i = 0; i < pts.size(); ++i)
      for (int f = 0; f < 6; ++f)
        err.push_back((rt.forward[i].px[f] - seq.apply(f, pts[i])).norm());
    return err;
  };
  const Eigen::Vector2f q(100.f, 150.f);
  CHECK((s.predict(0, 1, q) - seq.apply(1, q)).norm() < 1.5);
  CHECK((s.predict(1, 0, seq.apply(1, q)) - q).norm() < 1.5);
  CHECK((s.predict(0, 2, q) - q).norm() == 0.0f);  // only neighbouring frames are predicted
  std::vector<double> with_prior = errors();
  CHECK(median(with_prior) < 0.2);
  CHECK(*std::max_element(with_prior.begin(), with_prior.end()) < 1.0);
  s.set_motion_prior(false);
  CHECK((s.predict(0, 1, q) - q).norm() == 0.0f);
  std::vector<double> without = errors();
  CHECK(median(without) > 3.0);  // the search alone loses them
}
