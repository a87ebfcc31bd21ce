#include "model/track/hand.h"

#include <algorithm>
#include <catch2/catch.hpp>

#include "tests/model/track/synthetic_warp.h"

using namespace hf::track;

TEST_CASE("hand tracker: follows points in a region that stretches as a mouth opens",
          "[track][hand]") {
  cv::Mat base = testing::random_texture(160, 21);
  // 10 frames; the bump grows to 4.5 px of stretch at sigma 20: the patch's
  // vertical scale changes by ~20 % near the centre.
  auto seq = testing::stretch_sequence(base, 10, {80.0f, 80.0f}, 0.5f);
  Sequence s(seq.frames, 3);
  std::vector<Eigen::Vector2f> pts{{95.0f, 70.0f}, {68.0f, 92.0f}, {80.0f, 62.0f}, {80.0f, 101.0f}};
  auto pass = track_hand_pass(s, pts, 0, 9);
  std::vector<float> err;
  for (size_t i = 0; i < pts.size(); ++i)
    for (int f = 0; f < 10; ++f) err.push_back((pass[i].px[f] - seq.truth(f, pts[i])).norm());
  std::sort(err.begin(), err.end());
  CHECK(err[err.size() / 2] < 0.3f);
  CHECK(err.back() < 1.0f);
  for (const auto& p : pass) CHECK(*std::min_element(p.score.begin(), p.score.end()) > 0.75f);

  // Backward from the last frame arrives where the point started.
  std::vector<Eigen::Vector2f> ends;
  for (const auto& p : pass) ends.push_back(p.px.back());
  auto back = track_hand_pass(s, ends, 9, 0);
  for (size_t i = 0; i < pts.size(); ++i) CHECK((back[i].px.back() - pts[i]).norm() < 0.6f);
}

TEST_CASE("hand tracker: every warp model follows a rotating, zooming texture", "[track][hand]") {
  cv::Mat base = testing::random_texture(160, 4);
  auto seq = testing::warp_sequence(base, 8, {1.2, 0.4}, 1.0, 1.01);
  Sequence s(seq.frames, 3);
  std::vector<Eigen::Vector2f> pts{{60.0f, 70.0f}, {100.0f, 90.0f}};
  for (HandWarp w : {HandWarp::Translation, HandWarp::Similarity, HandWarp::Affine}) {
    HandOptions o;
    o.warp = w;
    auto pass = track_hand_pass(s, pts, 0, 7, o);
    float worst = 0;
    for (size_t i = 0; i < pts.size(); ++i)
      for (int f = 0; f < 8; ++f)
        worst = std::max(worst, (pass[i].px[f] - seq.apply(f, pts[i])).norm());
    INFO("warp " << static_cast<int>(w));
    CHECK(worst < (w == HandWarp::Translation ? 1.0f : 0.5f));
  }
}

TEST_CASE("hand tracker: a covered patch scores low", "[track][hand]") {
  cv::Mat base = testing::random_texture(128, 8);
  auto seq = testing::warp_sequence(base, 6, {0.5, 0.5}, 0.0, 1.0);
  seq.frames[3](cv::Rect(40, 40, 50, 50)).setTo(90);
  Sequence s(seq.frames, 3);
  auto pass = track_hand_pass(s, {{64.0f, 64.0f}}, 0, 5);
  CHECK(pass[0].score[2] > 0.9f);
  CHECK(pass[0].score[3] < 0.5f);
}

TEST_CASE("hand tracker: a corner of a dark seam that opens stays midway between its sides",
          "[track][hand]") {
  // A textured "face" with a dark horizontal seam (a closed mouth) from x = 40
  // to the corner at x = 100, y = 80. Frame f opens it: everything above the
  // seam's line moves up by f, everything below down by f (the lips part,
  // the opening dark), 12 frames: 22 px open at the end. The corner, the
  // seam's end, is midway between the lips in every frame: (100, 80).
  cv::Mat tex = testing::random_texture(200, 5);
  std::vector<cv::Mat> frames;
  const int n = 12;
  for (int f = 0; f < n; ++f) {
    cv::Mat im(160, 160, CV_8UC1);
    for (int y = 0; y < 160; ++y)
      for (int x = 0; x < 160; ++x) {
        const float dy = y - 80.0f;
        // Beside the mouth the skin stretches (no crack); inside it opens.
        const bool mouth = x <= 100;
        int src;
        if (mouth && std::abs(dy) <= f + 1.0f) {
          im.at<uchar>(y, x) = 25;  // the seam / the opening
          continue;
        }
        if (mouth)
          src = static_cast<int>(std::lround(dy > 0 ? y - f : y + f));
        else
          src = static_cast<int>(std::lround(80.0f + dy * 40.0f / (40.0f + f)));
        im.at<uchar>(y, x) = tex.at<uchar>(std::clamp(src, 0, 199) + 20, x + 20);
      }
    frames.push_back(im);
  }
  Sequence s(frames, 3);
  const Eigen::Vector2f corner(100.0f, 80.0f);
  for (HandSeam seam : {HandSeam::Auto, HandSeam::Off}) {
    HandOptions o;
    o.seam = seam;
    auto pass = track_hand_pass(s, {corner}, 0, n - 1, o);
    float worst = 0;
    for (int f = 0; f < n; ++f) worst = std::max(worst, (pass[0].px[f] - corner).norm());
    INFO("seam " << (seam == HandSeam::Auto ? "auto" : "off") << ": worst " << worst);
    if (seam == HandSeam::Auto) {
      CHECK(pass[0].seam);
      CHECK(worst < 1.5f);
      // The gap it found is the opening, 2f px (minus the seam's own 3 px at rest).
      CHECK(pass[0].gap.back().norm() > 15.0f);
    } else {
      CHECK(!pass[0].seam);
      CHECK(worst > 3.0f);  // one patch follows one side
    }
  }
}

TEST_CASE(
    "hand tracker: a landmark that jumps farther than its searches re-locks onto its start "
    "patch",
    "[track][hand]") {
  // A textured image seen through a 160 px window: frames 0-3 still, from
  // frame 4 the content is 40 px to the right (one jump, then still), with no
  // dense-motion prior. The frame-to-frame searches reach 16 px, so the
  // landmark is lost in frame 4; the re-locking search (+-64 px with frame
  // 0's patch) finds it again.
  const cv::Mat tex = testing::random_texture(260, 33);
  const int n = 8, jump = 40;
  std::vector<cv::Mat> frames;
  for (int f = 0; f < n; ++f) {
    const int shift = f >= 4 ? jump : 0;
    frames.push_back(tex(cv::Rect(60 - shift, 50, 160, 160)).clone());
  }
  Sequence s(frames, 4);
  s.set_motion_prior(false);
  const Eigen::Vector2f p0(70.0f, 80.0f);
  auto worst_after_jump = [&](const HandOptions& o) {
    auto pass = track_hand_pass(s, {p0}, 0, n - 1, o);
    float worst = 0;
    for (int f = 4; f < n; ++f)
      worst = std::max(worst, (pass[0].px[f] - (p0 + Eigen::Vector2f(jump, 0))).norm());
    return worst;
  };
  HandOptions off;
  off.relock.search_radius = 0;
  const float lost = worst_after_jump(off), relocked = worst_after_jump(HandOptions{});
  INFO("worst after the jump: without re-locking " << lost << " px, with " << relocked << " px");
  CHECK(lost > 10.0f);
  CHECK(relocked < 0.5f);
}

TEST_CASE(
    "hand tracker: re-locking does not pull a landmark away from where its neighbours' motion "
    "puts it",
    "[track][hand]") {
  // A still scene. From frame 4 the landmark's own surroundings change look
  // (another texture mixed in: its start patch fits there less well), and an
  // exact copy of its start patch appears 40 px to the right, inside the
  // re-locking search. The neighbours' motion (the prior) says the landmark
  // did not move: the track must stay. Without a prior, the look-alike wins
  // (what the seed-401 nose ala did in a fast nod, lit differently).
  const cv::Mat tex = testing::random_texture(200, 41), other = testing::random_texture(200, 42);
  const int n = 8;
  const cv::Point p0(70, 90), copy(110, 90);
  const int r = 20;
  std::vector<cv::Mat> frames;
  for (int f = 0; f < n; ++f) {
    cv::Mat img = tex.clone();
    if (f >= 4) {
      const cv::Rect own(p0.x - r, p0.y - r, 2 * r + 1, 2 * r + 1);
      cv::addWeighted(tex(own), 0.55, other(own), 0.45, 0.0, img(own));
      tex(own).copyTo(img(cv::Rect(copy.x - r, copy.y - r, 2 * r + 1, 2 * r + 1)));
    }
    frames.push_back(img);
  }
  Sequence s(frames, 4);
  s.set_motion_prior(false);
  const Eigen::Vector2f start(static_cast<float>(p0.x), static_cast<float>(p0.y));
  const std::vector<std::vector<Eigen::Vector2f>> still{std::vector<Eigen::Vector2f>(n, start)};
  // The re-locking search at full resolution only (its coarse levels would
  // see mostly the unchanged scene around the small copy).
  HandOptions o;
  o.relock = {21, 56, 1, UpdatePolicy::Fixed};
  auto worst = [&](const HandOptions& opt, const std::vector<std::vector<Eigen::Vector2f>>* prior) {
    auto pass = track_hand_pass(s, {start}, 0, n - 1, opt, prior);
    float w = 0;
    for (int f = 0; f < n; ++f) w = std::max(w, (pass[0].px[f] - start).norm());
    return w;
  };
  HandOptions never = o;
  never.relock.search_radius = 0;
  const float alone = worst(o, nullptr), guided = worst(o, &still), unlocked = worst(never, &still);
  INFO("worst distance from the true place: no prior " << alone << " px, with the prior " << guided
                                                       << " px, never re-locking " << unlocked
                                                       << " px");
  CHECK(alone > 30.0f);
  // The mixed-in texture moves the best fit a little (2.3 px); re-locking
  // adds nothing to that.
  CHECK(guided < 3.0f);
  CHECK(std::abs(guided - unlocked) < 0.05f);
}
