#include "model/track/track.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include "model/core/error.h"
#include "model/geom/mask.h"
#include "model/track/preview.h"
#include "model/track/scan_input.h"
#include "tests/model/track/synthetic_warp.h"

using namespace hf::track;

TEST_CASE("tracking stage: seeds in the region, rejects occluded points, thins, keeps hand points",
          "[track][pipeline]") {
  cv::Mat base = testing::random_texture(192, 17);
  auto seq = testing::warp_sequence(base, 8, {1.2, 0.5}, 0.6, 1.0);
  // An occluder flickering over one corner in frames 3..5: points there must be rejected.
  cv::Rect box(120, 20, 50, 50);
  for (int f = 3; f <= 5; ++f) testing::random_texture(192, 50 + f)(box).copyTo(seq.frames[f](box));
  Sequence s(seq.frames, 5);
  TrackInput in;
  in.region = cv::Mat(192, 192, CV_8UC1, cv::Scalar(0));
  cv::circle(in.region, {96, 96}, 85, cv::Scalar(255), cv::FILLED);
  in.mask = cv::Mat(192, 192, CV_8UC1, cv::Scalar(0));
  cv::rectangle(in.mask, cv::Rect(40, 120, 30, 30), cv::Scalar(255), cv::FILLED);
  in.hand = {{"corner", {70.0f, 60.0f}}, {"chin", {100.0f, 140.0f}}};
  TrackOptions o;
  o.seeding.count = 200;
  o.target_count = 40;
  o.search.template_sizes = {11, 15};
  o.search.policies = {UpdatePolicy::Fixed, UpdatePolicy::Previous};
  o.search.subset = 40;
  o.border_px = 0.0f;  // the thinned set alone first; border landmarks below
  TrackResult r = track_sequence(s, in, o);

  CHECK(r.report.candidates >= 180);
  CHECK(r.report.search.size() == 2 * 2 * 2);
  REQUIRE(r.candidates.tracks.size() == static_cast<size_t>(r.report.candidates) + 2);
  int in_box = 0, in_box_kept = 0, kept = 0;
  std::vector<float> err;
  for (const Track& t : r.candidates.tracks) {
    if (t.kind == LandmarkKind::Hand) continue;
    const Eigen::Vector2f p0 = t.px[0];
    CHECK(in.region.at<uchar>(cvRound(p0.y()), cvRound(p0.x())) == 255);
    CHECK(in.mask.at<uchar>(cvRound(p0.y()), cvRound(p0.x())) == 0);
    bool covered = false;
    for (int f = 3; f <= 5; ++f) {
      Eigen::Vector2f q = seq.apply(f, p0);
      covered |= box.contains(cv::Point(cvRound(q.x()), cvRound(q.y())));
    }
    if (covered) {
      ++in_box;
      in_box_kept += t.status == TrackStatus::Kept;
    }
    if (t.status == TrackStatus::Kept) {
      ++kept;
      for (int f = 0; f < 8; ++f) err.push_back((t.px[f] - seq.apply(f, p0)).norm());
    }
  }
  CHECK(in_box > 5);
  CHECK(in_box_kept <= in_box / 5);
  CHECK(kept == r.report.survivors);
  CHECK(kept > 0.75 * (r.report.candidates - in_box));
  CHECK(quantile(err, 0.5) < 0.2f);
  CHECK(quantile(err, 0.95) < 0.6f);

  // Final set: the hand points first, then about target_count well spread.
  REQUIRE(r.tracks.tracks.size() >= 40);
  CHECK(r.tracks.tracks.size() <= 48);
  CHECK(r.tracks.tracks[0].name == "corner");
  CHECK(r.tracks.tracks[1].name == "chin");
  CHECK(r.tracks.tracks[0].kind == LandmarkKind::Hand);
  for (int f = 0; f < 8; ++f)
    CHECK((r.tracks.tracks[0].px[f] - seq.apply(f, {70.0f, 60.0f})).norm() < 0.5f);
  for (size_t i = 2; i < r.tracks.tracks.size(); ++i)
    CHECK(r.tracks.tracks[i].status == TrackStatus::Kept);

  // Border landmarks: along the region's edge (3 px in), off the mask, weak
  // after frame 0, carried by their neighbours' motion close to the truth.
  TrackOptions ob = o;
  ob.border_px = 3.0f;
  const TrackResult rb = track_sequence(s, in, ob);
  CHECK(rb.report.border_added >= 10);
  CHECK(rb.tracks.tracks.size() == r.tracks.tracks.size() + rb.report.border_added);
  cv::Mat inside, off_mask;
  cv::distanceTransform(in.region, inside, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::distanceTransform(255 - in.mask, off_mask, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  std::vector<float> border_err;
  for (const Track& t : rb.tracks.tracks) {
    if (t.name.rfind("border_", 0) != 0) continue;
    const Eigen::Vector2f p0 = t.px[0];
    INFO(t.name << " at " << p0.transpose());
    // The texel it lies on (pixel (c, r) covers [c, c+1) x [r, r+1)).
    const int col = static_cast<int>(std::floor(p0.x())),
              row = static_cast<int>(std::floor(p0.y()));
    const float d = inside.at<float>(row, col);
    const float m = off_mask.at<float>(row, col);
    CHECK(d >= 3.0f);
    CHECK((d <= 5.5f || m <= 7.0f));  // on the edge, or where the mask cuts into it
    CHECK(m >= 4.0f);
    CHECK(static_cast<int>(t.weak_frames.size()) == 7);
    for (int f = 1; f < 8; ++f) border_err.push_back((t.px[f] - seq.apply(f, p0)).norm());
  }
  CHECK(quantile(border_err, 0.5) < 0.5f);
  CHECK(quantile(border_err, 0.95) < 3.0f);  // carried outward from the tracks inside: 2.05 px

  // The file round-trips.
  Tracks back = parse_tracks_json(tracks_to_json(r.tracks), "t.json");
  CHECK(back.tracks.size() == r.tracks.tracks.size());
  CHECK(back.params == r.report.chosen);

  // The preview has one tile per drawn frame and draws in colour.
  cv::Mat sheet = draw_preview(r.candidates, [&](int f) {
    cv::Mat c;
    cv::cvtColor(seq.frames[f], c, cv::COLOR_GRAY2BGR);
    return c;
  });
  CHECK(sheet.type() == CV_8UC3);
  CHECK(sheet.cols == 2 * 512);
  CHECK(sheet.rows == 2 * 512);
  std::vector<cv::Mat> ch;
  cv::split(sheet, ch);
  CHECK(cv::countNonZero(ch[1] - ch[2] > 100) > 200);  // green markers
}

TEST_CASE("tracking stage: given candidates are tracked as given, bad input is refused",
          "[track][pipeline]") {
  cv::Mat base = testing::random_texture(128, 2);
  auto seq = testing::warp_sequence(base, 4, {1.0, 1.0}, 0.0, 1.0);
  Sequence s(seq.frames, 5);
  TrackInput in;
  in.candidates = std::vector<hf::Landmark>{{"p1", {40.0f, 50.0f}}, {"p2", {80.0f, 60.0f}}};
  TrackOptions o;
  o.search.enabled = false;
  TrackResult r = track_sequence(s, in, o);
  REQUIRE(r.candidates.tracks.size() == 2);
  CHECK(r.candidates.tracks[1].name == "p2");
  CHECK((r.candidates.tracks[1].px[3] - Eigen::Vector2f(83.0f, 63.0f)).norm() < 0.2f);
  CHECK(r.report.chosen == o.params);

  in.candidates->push_back({"off", {200.0f, 10.0f}});
  CHECK_THROWS_WITH(track_sequence(s, in, o),
                    Catch::Contains("\"off\"") && Catch::Contains("outside"));
  TrackInput empty;
  empty.region = cv::Mat(128, 128, CV_8UC1, cv::Scalar(0));
  CHECK_THROWS_AS(track_sequence(s, empty, o), hf::Error);
}

TEST_CASE("face region: the texels not of the background colour, without specks",
          "[track][pipeline]") {
  // The generator's background is (10, 10, 10), not black.
  cv::Mat tex(100, 100, CV_8UC3, cv::Scalar(10, 10, 10));
  cv::circle(tex, {50, 50}, 30, cv::Scalar(10, 80, 200), cv::FILLED);
  tex.at<cv::Vec3b>(5, 5) = cv::Vec3b(200, 200, 200);  // a speck
  tex.at<cv::Vec3b>(50, 50) = cv::Vec3b(10, 10, 10);   // a background-coloured pixel inside
  cv::Mat m = hf::geom::face_region(tex);
  CHECK(m.at<uchar>(50, 50) == 255);
  CHECK(m.at<uchar>(5, 5) == 0);
  CHECK(m.at<uchar>(50, 25) == 255);
  CHECK(m.at<uchar>(50, 85) == 0);
  CHECK(std::abs(cv::countNonZero(m) - 3.14159 * 900) < 150);
  // A texture without background is face everywhere.
  cv::Mat full = testing::random_texture(64, 1);
  CHECK(cv::countNonZero(hf::geom::face_region(full)) == 64 * 64);
}

TEST_CASE(
    "tracking stage: coverage re-seeds where every track was lost, and those move with their "
    "neighbours",
    "[track][pipeline][coverage]") {
  cv::Mat base = testing::random_texture(192, 23);
  auto seq = testing::warp_sequence(base, 12, {1.0, 0.6}, 0.4, 1.0);
  // From frame 2 on, a band across the middle shows new texture every
  // frame: nothing seeded there can be tracked.
  cv::Rect band(30, 76, 130, 40);
  for (int f = 2; f < 12; ++f)
    testing::random_texture(192, 90 + f)(band).copyTo(seq.frames[f](band));
  Sequence s(seq.frames, 5);
  TrackInput in;
  in.region = cv::Mat(192, 192, CV_8UC1, cv::Scalar(0));
  cv::rectangle(in.region, cv::Rect(20, 20, 152, 150), cv::Scalar(255), cv::FILLED);
  TrackOptions o;
  o.seeding.count = 300;
  o.target_count = 40;
  o.search.enabled = false;
  TrackResult r = track_sequence(s, in, o);
  CHECK(r.report.coverage_added > 0);
  // Every texel of the region (eroded as the seeding erodes it) is within
  // reach of a final landmark on frame 0.
  cv::Mat seeds(192, 192, CV_8UC1, cv::Scalar(255)), dist;
  for (const Track& t : r.tracks.tracks)
    cv::circle(seeds, cv::Point(cvRound(t.px[0].x()), cvRound(t.px[0].y())), 0, 0, -1);
  cv::distanceTransform(seeds, dist, cv::DIST_L2, 3);
  cv::Mat inner;
  cv::erode(in.region, inner, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(25, 25)));
  double far = 0;
  cv::minMaxLoc(dist, nullptr, &far, nullptr, nullptr, inner);
  const float spacing = std::sqrt(static_cast<float>(cv::countNonZero(inner)) / o.target_count);
  CHECK(far <= std::max(o.coverage_px * 192.0f / 512.0f, spacing) + 1.0);
  int in_band = 0;
  std::vector<float> filled_err;
  // Inside the band (a template away from its edges, where part of a patch still sees the texture).
  const cv::Rect inside(band.x + 8, band.y + 8, band.width - 16, band.height - 16);
  for (const Track& t : r.tracks.tracks) {
    if (!inside.contains(cv::Point(cvRound(t.px[0].x()), cvRound(t.px[0].y())))) continue;
    ++in_band;
    INFO(t.name << " at (" << t.px[0].x() << ", " << t.px[0].y() << "), error " << t.error
                << ", weak frames " << t.weak_frames.size());
    CHECK(t.weak_frames.size() >= 8);  // its own match failed there; filled from the neighbours
    // As good as the neighbours it follows (those at the band's edges are
    // themselves up to 2 px off: half their patch sees the new texture).
    for (int f = 0; f < 12; ++f) {
      const float e = (t.px[f] - seq.apply(f, t.px[0])).norm();
      INFO("frame " << f
                    << (std::binary_search(t.weak_frames.begin(), t.weak_frames.end(), f) ? " weak"
                                                                                          : ""));
      CHECK(e < 2.0f);
      filled_err.push_back(e);
    }
  }
  CHECK(in_band >= 3);
  CHECK(quantile(filled_err, 0.5) < 1.0f);
}

TEST_CASE(
    "gap fill: where every neighbour is in the gap, the dense motion carries the tracks through "
    "it; their error says how sure the fill is",
    "[track]") {
  // The texture accelerates (x = 0.25 f^2, y = 0.15 f^2 px): a fill that
  // interpolates between the gap's ends misses the middle by about 6 px.
  const cv::Mat base = testing::random_texture(256, 17);
  const int n = 16;
  std::vector<cv::Mat> frames;
  auto shift = [](int f) { return Eigen::Vector2f(0.25f * f * f, 0.15f * f * f); };
  for (int f = 0; f < n; ++f) {
    const cv::Matx23d m(1, 0, shift(f).x(), 0, 1, shift(f).y());
    cv::Mat out;
    cv::warpAffine(base, out, cv::Mat(m), base.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
    frames.push_back(out);
  }
  const Sequence seq(frames, 3);
  std::vector<Track> truth;
  for (int y = 80; y <= 150; y += 35)
    for (int x = 50; x <= 120; x += 35) {
      Track t;
      for (int f = 0; f < n; ++f)
        t.px.push_back(Eigen::Vector2f(static_cast<float>(x), static_cast<float>(y)) + shift(f));
      truth.push_back(t);
    }
  // Every track loses frames 4-11 (the whole region at once).
  std::vector<std::vector<int>> gaps(truth.size());
  for (auto& g : gaps)
    for (int f = 4; f <= 11; ++f) g.push_back(f);
  auto worst = [&](const std::vector<Track>& tracks) {
    float w = 0;
    for (size_t i = 0; i < tracks.size(); ++i)
      for (int f = 0; f < n; ++f) w = std::max(w, (tracks[i].px[f] - truth[i].px[f]).norm());
    return w;
  };
  std::vector<Track> by_neighbours = truth, by_motion = truth;
  fill_gaps(by_neighbours, gaps);
  fill_gaps(by_motion, gaps, &seq);
  WARN("worst filled frame: neighbours " << worst(by_neighbours) << " px, dense motion "
                                         << worst(by_motion) << " px");
  CHECK(worst(by_neighbours) > 3.0f);
  CHECK(worst(by_motion) < 1.0f);
  // The chains forward and backward agree, so the errors stay small.
  for (const Track& t : by_motion) CHECK(t.error < 1.0f);
  // After the last good frame (no chain backward) the neighbours are blind
  // too: the forward chain carries the tracks, and their error is how far
  // it took them from the last good position.
  std::vector<std::vector<int>> open_end(truth.size());
  for (auto& g : open_end)
    for (int f = 8; f < n; ++f) g.push_back(f);
  std::vector<Track> open = truth;
  fill_gaps(open, open_end, &seq);
  CHECK(worst(open) < 1.5f);
  for (size_t i = 0; i < open.size(); ++i)
    CHECK(open[i].error == Approx((open[i].px[n - 1] - open[i].px[7]).norm()).margin(0.5));
}

TEST_CASE(
    "slips: a track off its skin for one frame is rejected by its acceleration; uneven skin and "
    "gaps are not",
    "[track]") {
  // A 10 x 10 grid of tracks, 10 px apart, on skin that accelerates and
  // turns; its lower half (a jaw) starts to drop at frame 6, faster and
  // faster. Track 23 (upper half) slips 1.2 px for frame 5 and comes back,
  // track 45 0.3 px; track 67 (lower half) has frames 7-9 in a gap and is
  // wild there.
  const int n = 12;
  std::vector<Track> tracks;
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 10; ++c) {
      Track t;
      t.status = TrackStatus::Kept;
      const Eigen::Vector2f p0(100.0f + 10.0f * c, 100.0f + 10.0f * r);
      for (int f = 0; f < n; ++f) {
        const float a = 0.01f * f;  // the turn, radians
        const Eigen::Vector2f q = p0 - Eigen::Vector2f(150, 150);
        Eigen::Vector2f p = Eigen::Vector2f(150, 150) +
                            Eigen::Vector2f(std::cos(a) * q.x() - std::sin(a) * q.y(),
                                            std::sin(a) * q.x() + std::cos(a) * q.y()) +
                            Eigen::Vector2f(0.8f * f + 0.1f * f * f, 0.3f * f);
        if (r >= 5 && f > 6) p.y() += 0.9f * (f - 6) * (f - 6);
        t.px.push_back(p);
      }
      t.error = 0.2f;
      tracks.push_back(t);
    }
  tracks[23].px[5].x() += 1.2f;
  tracks[45].px[5] += Eigen::Vector2f(0.2f, 0.22f);
  std::vector<std::vector<int>> gaps(tracks.size());
  gaps[67] = {7, 8, 9};
  for (int f : gaps[67]) tracks[67].px[f] += Eigen::Vector2f(6.0f * f, -4.0f);
  const std::vector<Track> before = tracks;
  const std::vector<std::vector<int>> gaps_before = gaps;
  std::vector<std::vector<int>> rejected_bad;
  TrackOptions o;
  o.slip_weight = 1.0f;
  reject_slips(tracks, &gaps, &rejected_bad, o);

  CHECK(tracks[23].slip_error == Approx(2.4f).margin(0.05f));  // twice the slip, in frame 5
  CHECK(tracks[23].status == TrackStatus::Rejected);
  CHECK(rejected_bad[23] == std::vector<int>{4, 5, 6});  // where it may have slipped
  CHECK(tracks[45].slip_error == Approx(0.6f).margin(0.05f));
  CHECK(tracks[45].status == TrackStatus::Kept);
  CHECK(tracks[45].error == Approx(0.6f).margin(0.05f));
  // The gap's frames are neither judged nor followed.
  CHECK(tracks[67].status == TrackStatus::Kept);
  CHECK(gaps[67] == std::vector<int>{7, 8, 9});
  // The rest, both sides of the jaw's edge included, move as their skin does.
  float worst = 0.0f;
  int rejected = 0;
  for (size_t i = 0; i < tracks.size(); ++i) {
    if (i == 23 || i == 45) continue;
    worst = std::max(worst, tracks[i].slip_error);
    rejected += tracks[i].status == TrackStatus::Rejected;
  }
  CHECK(rejected == 0);
  CHECK(worst < 0.3f);

  // A weight of 0.6 (a departure of 2.5 px at the threshold of 1.5 px):
  // track 23's departure of 2.4 px ranks it above the steady tracks but keeps
  // it; track 34 slipping 1.5 px (a departure of 3 px) is rejected.
  std::vector<Track> d = before;
  std::vector<std::vector<int>> dgaps = gaps_before;
  d[34].px[5].y() += 1.5f;
  TrackOptions o6;
  o6.slip_weight = 0.6f;
  REQUIRE(o6.max_error == Approx(1.5f));
  reject_slips(d, &dgaps, nullptr, o6);
  CHECK(d[23].status == TrackStatus::Kept);
  CHECK(d[23].error == Approx(0.6f * 2.4f).margin(0.05f));
  CHECK(d[34].status == TrackStatus::Rejected);
  CHECK(d[34].error == Approx(0.6f * 3.0f).margin(0.05f));
  CHECK(d[45].error == Approx(0.36f).margin(0.05f));
  CHECK(d[12].error == Approx(0.2f));  // steady: as it was
}

TEST_CASE("hold on capture: a landmark carried off the capture goes back onto it, weak there",
          "[track]") {
  // Captured texture above row 100, nothing (black) below.
  cv::Mat frame = testing::random_texture(160, 3);
  frame.rowRange(100, 160).setTo(0);
  cv::max(frame.rowRange(0, 100), 40, frame.rowRange(0, 100));
  const Sequence seq({frame, frame, frame}, 2);
  Track t;
  t.px = {{80, 90}, {80, 90}, {70, 120}};  // frame 2: 20 px below the capture
  t.weak_frames = {1};
  hold_on_capture(t, seq);
  CHECK(t.px[1] == Eigen::Vector2f(80, 90));  // on the capture: as it was
  CHECK(t.px[2].x() == Approx(70.0f));
  CHECK(t.px[2].y() == Approx(99.0f - 2.0f));  // the nearest captured row, 2 px in
  CHECK(t.weak_frames == std::vector<int>{1, 2});
  // The reach grows with the texture: 76 px below the capture of a 1024 px
  // wide one (48 px at 512, 96 here) still goes back onto it.
  cv::Mat wide = testing::random_texture(1024, 5);
  wide.rowRange(500, 1024).setTo(0);
  cv::max(wide.rowRange(0, 500), 40, wide.rowRange(0, 500));
  const Sequence big({wide, wide}, 1);
  Track u;
  u.px = {{300, 450}, {300, 575}};
  hold_on_capture(u, big);
  CHECK(u.px[1].x() == Approx(300.0f));
  CHECK(u.px[1].y() == Approx(499.0f - 2.0f));
  CHECK(u.weak_frames == std::vector<int>{1});
}

TEST_CASE("hand landmarks: a landmark on a dark feature keeps to it where its passes part",
          "[track][hand]") {
  // A mouth opening: a dark ellipse on light skin (grey 160, texture +-10),
  // its size as at 512 px wide (the corner test's window is in proportion to
  // the texture); the landmark sits at its left end. Frames 1-6 are the same
  // picture.
  cv::Mat skin = testing::random_texture(512, 5);
  cv::Mat frame;
  skin.convertTo(frame, CV_8UC1, 20.0 / 255.0, 150.0);
  cv::ellipse(frame, {256, 256}, {24, 6}, 0.0, 0.0, 360.0, cv::Scalar(40), cv::FILLED);
  Sequence s(std::vector<cv::Mat>(7, frame), 3);
  const Eigen::Vector2f corner(232.0f, 256.0f);
  // On the opening's upper edge, 12 px along it from the corner.
  const Eigen::Vector2f edge(244.0f, 256.0f - 6.0f * std::sqrt(1.0f - 0.25f));
  std::vector<Eigen::Vector2f> fwd(7, corner), bwd(7, corner);
  fwd[2] = corner + Eigen::Vector2f(0.0f, 12.0f);  // carried onto the skin below: taken back
  fwd[3] = corner + Eigen::Vector2f(-1.0f, 0.0f);  // the passes agree within 1.5 px
  fwd[4] = edge;  // slid along the opening's edge, beside dark: taken back to the corner
  fwd[5] = corner + Eigen::Vector2f(0.0f, 12.0f);
  bwd[5] = corner + Eigen::Vector2f(0.0f, -12.0f);  // both on the skin: the forward pass kept
  bwd[6] = edge;  // the backward pass slid, the forward one at the corner: kept
  HandOptions o;
  CHECK(keep_on_dark(s, corner, fwd, bwd, o) == std::vector<int>{2, 4});
  o.corner_ratio = 0.0f;  // no corner test: an edge beside dark is kept
  CHECK(keep_on_dark(s, corner, fwd, bwd, o) == std::vector<int>{2});
  o.keep_on_dark = false;
  CHECK(keep_on_dark(s, corner, fwd, bwd, o).empty());
  // A landmark on the skin, away from the opening, is on no dark feature.
  o = HandOptions();
  const Eigen::Vector2f cheek(256.0f, 292.0f);
  std::vector<Eigen::Vector2f> f2(7, cheek), b2(7, cheek);
  f2[2] = cheek + Eigen::Vector2f(0.0f, 12.0f);
  b2[2] = corner;
  CHECK(keep_on_dark(s, cheek, f2, b2, o).empty());
}
