#include "model/track/track.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "model/core/error.h"

namespace hf::track {

float quantile(std::vector<float> v, double q) {
  if (v.empty()) return 0.0f;
  size_t k = std::min(v.size() - 1, static_cast<size_t>(std::floor(q * (v.size() - 1) + 0.5)));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

namespace {

float error_of(const RoundTrip& rt, size_t i, ErrorMeasure m) {
  switch (m) {
    case ErrorMeasure::RoundTrip: return rt.round_trip_error[i];
    case ErrorMeasure::MaxForwardBackward: return rt.fb_error[i];
    case ErrorMeasure::ForwardBackwardAndWarp: break;
  }
  return std::max(rt.fb_error[i], rt.warp_error[i]);
}

std::vector<int> weak_frames(const std::vector<float>& score, float threshold) {
  std::vector<int> w;
  for (size_t f = 0; f < score.size(); ++f)
    if (score[f] < threshold) w.push_back(static_cast<int>(f));
  return w;
}

std::string auto_name(size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "a%04zu", i);
  return buf;
}

void check_inside(const Eigen::Vector2f& p, cv::Size size, const std::string& what) {
  if (!(p.x() >= 0 && p.y() >= 0 && p.x() <= size.width - 1 && p.y() <= size.height - 1))
    throw Error(what + " at (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) +
                ") lies outside frame 0's " + std::to_string(size.width) + "x" +
                std::to_string(size.height) +
                " texture; place it on the texture (pixels, origin top-left, y down)");
}

}  // namespace

std::vector<Track> track_candidates(const Sequence& seq, const std::vector<Eigen::Vector2f>& start,
                                    const TrackerParams& params, const TrackOptions& o) {
  RoundTrip rt = track_round_trip(seq, start, params, o.round_trip);
  std::vector<Track> out(start.size());
  for (size_t i = 0; i < start.size(); ++i) {
    Track& t = out[i];
    t.name = auto_name(i);
    t.kind = LandmarkKind::Auto;
    t.px = rt.forward[i].px;
    t.confidence = rt.forward[i].score;
    for (float& c : t.confidence) c = std::clamp(c, -1.0f, 1.0f);
    t.round_trip_error = rt.round_trip_error[i];
    t.fb_error = rt.fb_error[i];
    t.warp_error = rt.warp_error[i];
    t.error = error_of(rt, i, o.measure);
    t.status = error_of(rt, i, o.measure) <= o.max_error ? TrackStatus::Kept : TrackStatus::Rejected;
    t.weak_frames = weak_frames(t.confidence, o.weak_auto_score);
  }
  return out;
}

std::vector<Track> track_hand_landmarks(const Sequence& seq, const std::vector<Eigen::Vector2f>& start,
                                        const HandOptions& o) {
  const int n = seq.num_frames();
  std::vector<HandPass> fwd = track_hand_pass(seq, start, 0, n - 1, o);
  std::vector<Eigen::Vector2f> ends;
  for (const HandPass& p : fwd) ends.push_back(p.px.back());
  std::vector<HandPass> bwd = track_hand_pass(seq, ends, n - 1, 0, o);
  std::vector<Track> out(start.size());
  for (size_t i = 0; i < start.size(); ++i) {
    Track& t = out[i];
    t.kind = LandmarkKind::Hand;
    t.status = TrackStatus::Kept;
    t.px = fwd[i].px;
    t.confidence = fwd[i].score;
    for (float& c : t.confidence) c = std::clamp(c, -1.0f, 1.0f);
    t.round_trip_error = (bwd[i].px.back() - start[i]).norm();
    float m = 0;
    // Weak: a low score, or the backward pass disagreeing with the forward
    // one there (the two passes start from opposite ends of the sequence).
    for (int f = 0; f < n; ++f) {
      float d = (fwd[i].px[f] - bwd[i].px[n - 1 - f]).norm();
      m = std::max(m, d);
      if (t.confidence[f] < o.weak_threshold || d > o.weak_disagreement)
        t.weak_frames.push_back(f);
    }
    t.fb_error = m;
    t.error = m;  // hand points are always kept; no warp check
  }
  return out;
}

TrackResult track_sequence(const Sequence& seq, const TrackInput& in, const TrackOptions& o,
                           const Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (seq.num_frames() < 1) throw Error("the sequence has no frames; nothing to track");
  const cv::Size size = seq.size();
  const cv::Mat& grey0 = seq.level(0, 0);
  TrackResult res;
  TrackReport& rep = res.report;

  // Candidates: given, or seeded inside the region away from its edge and
  // outside the mask.
  std::vector<Eigen::Vector2f> start;
  std::vector<std::string> names;
  if (in.candidates) {
    for (const Landmark& l : *in.candidates) {
      check_inside(l.px, size, "candidate \"" + l.name + "\"");
      start.push_back(l.px);
      names.push_back(l.name);
    }
  } else {
    progress.step("seeding candidates", 0.0);
    cv::Mat region = in.region.empty() ? cv::Mat(size, CV_8UC1, cv::Scalar(255)) : in.region.clone();
    CV_Assert(region.size() == size && region.type() == CV_8UC1);
    // Keep templates inside the scanned area: erode by the largest half-template.
    int margin = o.params.template_size / 2 + 2;
    for (int t : o.search.template_sizes) margin = std::max(margin, t / 2 + 2);
    cv::rectangle(region, cv::Rect(0, 0, size.width, size.height), cv::Scalar(0), 1);
    cv::erode(region, region, cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                                        cv::Size(2 * margin + 1, 2 * margin + 1)));
    if (!in.mask.empty()) {
      CV_Assert(in.mask.size() == size && in.mask.type() == CV_8UC1);
      cv::Mat m;
      cv::dilate(in.mask, m, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(9, 9)));
      region.setTo(0, m);
    }
    start = seed_candidates(grey0, region, o.seeding);
    if (start.empty())
      throw Error("no candidate landmarks could be seeded on frame 0: the scanned region (minus "
                  "mask.png) is empty or too small; check frame 0's texture and mask.png");
    for (size_t i = 0; i < start.size(); ++i) names.push_back(auto_name(i));
  }
  for (const Landmark& l : in.hand) check_inside(l.px, size, "hand landmark \"" + l.name + "\"");
  rep.candidates = static_cast<int>(start.size());
  rep.hand = static_cast<int>(in.hand.size());

  // Parameter search on an even subset of the candidates.
  TrackerParams chosen = o.params;
  chosen.levels = std::min(chosen.levels, seq.max_levels());
  if (o.search.enabled && !start.empty() && seq.num_frames() > 1) {
    std::vector<Eigen::Vector2f> subset;
    size_t want = std::min<size_t>(start.size(), std::max(1, o.search.subset));
    for (size_t k = 0; k < want; ++k) subset.push_back(start[k * start.size() / want]);
    std::vector<TrackerParams> grid;
    for (UpdatePolicy u : o.search.policies)
      for (int t : o.search.template_sizes)
        for (auto [levels, radius] : o.search.levels_and_radius)
          if (levels <= seq.max_levels()) grid.push_back({t, radius, levels, u});
    double best = std::numeric_limits<double>::infinity();
    for (size_t g = 0; g < grid.size(); ++g) {
      progress.step("choosing tracker parameters", 0.02 + 0.55 * static_cast<double>(g) / grid.size());
      RoundTrip rt = track_round_trip(seq, subset, grid[g], o.round_trip);
      std::vector<float> e;
      for (size_t i = 0; i < subset.size(); ++i) e.push_back(error_of(rt, i, o.measure));
      double stat = quantile(e, o.search.quantile);
      rep.search.push_back({grid[g], stat});
      if (stat < best) best = stat, chosen = grid[g];
    }
  }
  rep.chosen = chosen;

  progress.step("tracking candidates", 0.57);
  std::vector<Track> cands = track_candidates(seq, start, chosen, o);
  for (size_t i = 0; i < cands.size(); ++i) cands[i].name = names[i];
  progress.step("tracking hand landmarks", 0.9);
  std::vector<Eigen::Vector2f> hand_start;
  for (const Landmark& l : in.hand) hand_start.push_back(l.px);
  std::vector<Track> hand = track_hand_landmarks(seq, hand_start, o.hand);
  for (size_t i = 0; i < hand.size(); ++i) {
    hand[i].name = in.hand[i].name;
    rep.weak_hand_frames += static_cast<int>(hand[i].weak_frames.size());
  }
  // An auto name that collides with a hand name gets a suffix (names are unique in the file).
  for (Track& c : cands)
    while (std::any_of(hand.begin(), hand.end(), [&](const Track& h) { return h.name == c.name; }))
      c.name += "_auto";

  std::vector<float> errs;
  for (const Track& c : cands) {
    errs.push_back(c.error);
    if (c.status == TrackStatus::Kept) ++rep.survivors;
  }
  rep.error_p50 = quantile(errs, 0.5);
  rep.error_p80 = quantile(errs, 0.8);
  rep.error_p95 = quantile(errs, 0.95);

  auto header = [&](Tracks& t) {
    t.num_frames = seq.num_frames();
    t.image_width = size.width;
    t.image_height = size.height;
    t.params = chosen;
    t.max_round_trip_error = o.max_error;
    t.candidate_errors = errs;
  };
  header(res.candidates);
  header(res.tracks);
  res.candidates.tracks = hand;
  res.candidates.tracks.insert(res.candidates.tracks.end(), cands.begin(), cands.end());

  // Final set: hand points always, survivors thinned by spacing on frame 0.
  res.tracks.tracks = hand;
  std::vector<int> kept;
  for (size_t i = 0; i < cands.size(); ++i)
    if (cands[i].status == TrackStatus::Kept) kept.push_back(static_cast<int>(i));
  if (o.thinning == Thinning::None) {
    for (int i : kept) res.tracks.tracks.push_back(cands[i]);
  } else {
    std::vector<Eigen::Vector2f> pts;
    std::vector<float> prio;
    std::vector<int> keep;
    for (size_t h = 0; h < hand.size(); ++h) {
      keep.push_back(static_cast<int>(pts.size()));
      pts.push_back(hand[h].px[0]);
      prio.push_back(0.0f);
    }
    for (int i : kept) {
      pts.push_back(cands[i].px[0]);
      prio.push_back(errs[i]);
    }
    for (int k : thin_by_spacing(pts, prio, keep, o.target_count))
      if (k >= static_cast<int>(hand.size())) res.tracks.tracks.push_back(cands[kept[k - hand.size()]]);
  }
  rep.final_count = static_cast<int>(res.tracks.tracks.size());
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.step("tracking done", 1.0);
  return res;
}

}  // namespace hf::track
