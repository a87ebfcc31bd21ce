#include "model/track/track.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>

#include "model/core/error.h"
#include "model/geom/mask.h"
#include "model/track/coverage.h"
#include "model/track/head_fixed.h"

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
    case ErrorMeasure::RoundTrip:
      return rt.round_trip_error[i];
    case ErrorMeasure::MaxForwardBackward:
      return rt.fb_error[i];
    case ErrorMeasure::ForwardBackwardAndWarp:
      break;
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
  if (!(p.x() >= 0 && p.y() >= 0 && p.x() <= size.width && p.y() <= size.height))
    throw Error(what + " at (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) +
                ") lies outside frame 0's " + std::to_string(size.width) + "x" +
                std::to_string(size.height) +
                " texture; place it on the texture (pixels, origin top-left, y down)");
}

}  // namespace

// A slip: a track that leaves its skin for a frame or two, both passes
// agreeing, and comes back (or stays). The round trip cannot see it; the
// track's acceleration can: p(f+1) - 2 p(f) + p(f-1) departs from the
// acceleration of the skin around it (the componentwise median of its 8
// nearest guides on frame 0 good in those frames: kept candidates, those
// kept through gaps outside their gaps) by twice the slip
// in the slipped frame. Where the skin itself moves unevenly (the guides
// across a parting lip) their accelerations spread, and a departure within
// twice their median spread counts nothing. A track's slip_error is the
// largest departure beyond it over the frames whose three positions are its
// good ones (measured on 15 generated sequences, gentle and realistic: the
// rejecting error's ROC AUC rises most with this margin for the survival it
// costs, docs/tracking.md); the rejecting error
// becomes at least slip_weight times it, and a track it rejects counts the
// frames where it does as bad (rejected_bad: a coverage landmark moves with
// its neighbours there).
void reject_slips(std::vector<Track>& tracks, std::vector<std::vector<int>>* gaps,
                  std::vector<std::vector<int>>* rejected_bad, const TrackOptions& o) {
  constexpr size_t kGuides = 8, kNearest = 32;
  constexpr float kSpread = 2.0f;
  const size_t m = tracks.size();
  const int n = m ? static_cast<int>(tracks[0].px.size()) : 0;
  if (n < 3) return;
  // good[i][f]: frame f of track i is its own (not in a gap).
  std::vector<std::vector<char>> good(m, std::vector<char>(n, 1));
  for (size_t i = 0; gaps && i < m && i < gaps->size(); ++i)
    for (int f : (*gaps)[i]) good[i][f] = 0;
  auto steady = [&](size_t i, int f) { return good[i][f - 1] && good[i][f] && good[i][f + 1]; };
  std::vector<size_t> guides;  // every kept track, in the frames it is good
  for (size_t i = 0; i < m; ++i)
    if (tracks[i].status == TrackStatus::Kept) guides.push_back(i);
  if (guides.size() < kGuides + 1) return;
  if (rejected_bad && rejected_bad->size() < m) rejected_bad->resize(m);
  auto accel = [&](size_t i, int f) -> Eigen::Vector2f {
    const auto& p = tracks[i].px;
    return p[f + 1] - 2.0f * p[f] + p[f - 1];
  };
  std::vector<float> slip(m, 0.0f);
  std::vector<std::vector<float>> depart(m);
  std::vector<std::pair<float, size_t>> near;
  std::vector<float> ax, ay, spread;
  for (size_t i = 0; i < m; ++i) {
    near.clear();
    for (size_t j : guides)
      if (j != i) near.emplace_back((tracks[j].px[0] - tracks[i].px[0]).squaredNorm(), j);
    const size_t nearest = std::min(kNearest, near.size());
    std::partial_sort(near.begin(), near.begin() + nearest, near.end());
    depart[i].assign(n, 0.0f);
    for (int f = 1; f + 1 < n; ++f) {
      if (!steady(i, f)) continue;
      ax.clear(), ay.clear();
      for (size_t k = 0; k < nearest && ax.size() < kGuides; ++k)
        if (steady(near[k].second, f)) {
          const Eigen::Vector2f a = accel(near[k].second, f);
          ax.push_back(a.x()), ay.push_back(a.y());
        }
      if (ax.size() < 3) continue;
      const Eigen::Vector2f skin(quantile(ax, 0.5), quantile(ay, 0.5));
      spread.clear();
      for (size_t k = 0; k < ax.size(); ++k)
        spread.push_back((Eigen::Vector2f(ax[k], ay[k]) - skin).norm());
      depart[i][f] = std::max(0.0f, (accel(i, f) - skin).norm() - kSpread * quantile(spread, 0.5));
      slip[i] = std::max(slip[i], depart[i][f]);
    }
  }
  const float weight = o.slip_weight;
  for (size_t i = 0; i < m; ++i) {
    Track& t = tracks[i];
    t.slip_error = slip[i];
    t.error = std::max(t.error, weight * slip[i]);
    // Kept unless the slip rejects it (a fill's uncertainty may have raised
    // a kept track's error above the threshold: that ranks it, as before).
    if (t.status == TrackStatus::Kept && weight * slip[i] <= o.max_error) continue;
    // Rejected (now or before): its bad frames, for a coverage landmark made
    // of it, are its gaps, those it had and where it slips. A departure in
    // frame f is a slip in f - 1, f or f + 1.
    t.status = TrackStatus::Rejected;
    std::vector<char> off(n, 0);
    if (rejected_bad)
      for (int f : (*rejected_bad)[i]) off[f] = 1;
    for (int f = 1; f < n; ++f) {
      off[f] = off[f] || !good[i][f];
      if (f + 1 < n && weight * depart[i][f] > o.max_error) off[f - 1] = off[f] = off[f + 1] = 1;
    }
    std::vector<int> bad;
    for (int f = 1; f < n; ++f)
      if (off[f]) bad.push_back(f);
    if (gaps && i < gaps->size()) (*gaps)[i].clear();
    if (rejected_bad) (*rejected_bad)[i] = std::move(bad);
  }
}

namespace {

constexpr int kNeighbours = 8;

// Where the neighbours' motion carries p0: their displacements d_j (at
// frame-0 offsets o_j = q_j - p0, weights w_j) fitted by a weighted affine
// field d(o) = A o + b, so a turn or a stretch of the skin around p0 is
// followed too; p0 + b. The weighted mean displacement when the neighbours
// are fewer than 3 or nearly collinear.
struct Guide {
  Eigen::Vector2f offset, disp;
  float w;
};
// Nearer guides count more, and surer ones: a track whose error is near the
// threshold (half its patch on an occluder, say) counts a tenth of a sure one.
float guide_weight(float d2, const Track& t) {
  return 1.0f / ((d2 + 25.0f) * (0.25f + t.error * t.error));
}

Eigen::Vector2f carried(const Eigen::Vector2f& p0, const std::vector<Guide>& g) {
  if (g.empty()) return p0;
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 2> R = Eigen::Matrix<double, 3, 2>::Zero();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  double wsum = 0;
  for (const Guide& k : g) {
    const Eigen::Vector3d x(k.offset.x(), k.offset.y(), 1.0);
    M += k.w * x * x.transpose();
    R += k.w * x * k.disp.cast<double>().transpose();
    mean += k.w * k.disp.cast<double>();
    wsum += k.w;
  }
  mean /= wsum;
  if (g.size() >= 3) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Vector3d sv = svd.singularValues();
    if (sv[2] > 1e-4 * sv[0]) {
      const Eigen::Matrix<double, 3, 2> X = svd.solve(R);
      return p0 + X.row(2).transpose().cast<float>();
    }
  }
  return p0 + mean.cast<float>();
}

std::vector<Track> candidates_of(const Sequence& seq, const std::vector<Eigen::Vector2f>& start,
                                 const TrackerParams& params, const TrackOptions& o,
                                 std::vector<std::vector<int>>* gaps,
                                 std::vector<std::vector<int>>* rejected_bad = nullptr) {
  RoundTrip rt = track_round_trip(seq, start, params, o.round_trip);
  const int n = seq.num_frames();
  if (gaps) gaps->assign(start.size(), {});
  if (rejected_bad) rejected_bad->assign(start.size(), {});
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
    t.status =
        error_of(rt, i, o.measure) <= o.max_error ? TrackStatus::Kept : TrackStatus::Rejected;
    t.weak_frames = weak_frames(t.confidence, o.weak_auto_score);
    if (t.status == TrackStatus::Rejected && gaps && o.max_gap_fraction > 0 &&
        o.measure == ErrorMeasure::ForwardBackwardAndWarp && n > 2) {
      // Kept through its bad frames when they are few and the rest is good.
      // A frame is bad where the forward pass's match did not re-register to
      // frame 0's patch, or where both passes did and still disagree; where
      // only the backward pass failed (it started from a forward end that
      // was lost, say) the forward match stands on its own if its NCC is
      // high (kSureScore), a weak one is bad.
      constexpr float kSureScore = 0.85f, kMatchScore = 0.6f;
      std::vector<int> bad;
      float good_max = 0.0f;
      for (int f = 1; f < n; ++f) {
        const float fm = rt.forward_move[i][f], bm = rt.backward_move[i][f];
        float e = fm;
        if (fm <= o.max_error && bm <= o.max_error)
          e = std::max(fm, (rt.forward[i].px[f] - rt.backward[i].px[f]).norm());
        else if (fm <= o.max_error && rt.forward[i].score[f] < kSureScore)
          e = std::numeric_limits<float>::infinity();
        // The refinement converges on anything textured: a match must also look like its template.
        if (rt.forward[i].score[f] < kMatchScore) e = std::numeric_limits<float>::infinity();
        if (e > o.max_error)
          bad.push_back(f);
        else
          good_max = std::max(good_max, e);
      }
      // Where the backward pass did not come back to the start, the two
      // passes may agree on a look-alike after the forward pass was lost
      // (the backward one, starting from its end, follows it): nothing after
      // the first bad frame is trusted then.
      if ((rt.backward[i].px[0] - start[i]).norm() > o.max_error && !bad.empty())
        for (int f = bad.front() + 1; f < n; ++f)
          if (!std::binary_search(bad.begin(), bad.end(), f))
            bad.insert(std::upper_bound(bad.begin(), bad.end(), f), f);
      if (rejected_bad) (*rejected_bad)[i] = bad;
      if (static_cast<float>(bad.size()) <= o.max_gap_fraction * static_cast<float>(n - 1)) {
        t.status = TrackStatus::Kept;
        t.error = good_max;
        std::vector<int> w;
        std::set_union(t.weak_frames.begin(), t.weak_frames.end(), bad.begin(), bad.end(),
                       std::back_inserter(w));
        t.weak_frames = std::move(w);
        (*gaps)[i] = std::move(bad);
      }
    }
  }
  return out;
}

}  // namespace

std::vector<Track> track_candidates(const Sequence& seq, const std::vector<Eigen::Vector2f>& start,
                                    const TrackerParams& params, const TrackOptions& o) {
  std::vector<Eigen::Vector2f> centred;
  for (const Eigen::Vector2f& p : start) centred.push_back(to_centred(p, seq.size()));
  std::vector<std::vector<int>> gaps;
  std::vector<Track> out = candidates_of(seq, centred, params, o, &gaps);
  fill_gaps(out, gaps, &seq);
  if (o.slip_weight > 0) reject_slips(out, &gaps, nullptr, o);
  for (Track& t : out)
    for (Eigen::Vector2f& p : t.px) p = from_centred(p);
  return out;
}

void fill_gaps(std::vector<Track>& tracks, const std::vector<std::vector<int>>& gaps,
               const Sequence* seq) {
  const bool flow = seq && seq->motion_prior();
  const size_t m = tracks.size();
  std::vector<std::vector<char>> usable(m);  // frame f of track j may guide others
  for (size_t j = 0; j < m; ++j) {
    const Track& t = tracks[j];
    usable[j].assign(t.px.size(), t.status == TrackStatus::Kept);
    for (int f : t.weak_frames)
      if (f < static_cast<int>(usable[j].size())) usable[j][f] = 0;
    if (j < gaps.size())
      for (int f : gaps[j]) usable[j][f] = 0;
  }
  std::vector<std::vector<Eigen::Vector2f>> filled(m);
  std::vector<float> unsure(m, 0.0f);
  for (size_t i = 0; i < m && i < gaps.size(); ++i) {
    if (gaps[i].empty()) continue;
    const Track& t = tracks[i];
    const int n = static_cast<int>(t.px.size());
    // Neighbours by distance on frame 0 (ties by index: deterministic).
    std::vector<std::pair<float, size_t>> near;
    for (size_t j = 0; j < m; ++j)
      if (j != i && tracks[j].status == TrackStatus::Kept &&
          static_cast<int>(tracks[j].px.size()) == n)
        near.emplace_back((tracks[j].px[0] - t.px[0]).squaredNorm(), j);
    std::sort(near.begin(), near.end());
    // Where the neighbours' motion puts the point in frame f (its frame-0
    // position plus their mean displacement, nearer ones weighted more).
    std::vector<Guide> g;
    auto predict = [&](int f) {
      g.clear();
      for (const auto& [d2, j] : near) {
        if (!usable[j][f]) continue;
        g.push_back({tracks[j].px[0] - t.px[0], tracks[j].px[f] - tracks[j].px[0],
                     guide_weight(d2, tracks[j])});
        if (static_cast<int>(g.size()) == kNeighbours) break;
      }
      return carried(t.px[0], g);
    };
    std::vector<char> gap(n, 0);
    for (int f : gaps[i]) gap[f] = 1;
    filled[i] = t.px;
    for (int a = 1; a < n;) {
      if (!gap[a]) {
        ++a;
        continue;
      }
      int b = a;
      while (b + 1 < n && gap[b + 1]) ++b;
      // The run a..b: the prediction's residual where the track is good on either side.
      const int l = a - 1, r = b + 1 < n ? b + 1 : -1;
      // A frame with no good neighbour at all (the whole region in the gap)
      // leaves the neighbours blind: the run is then interpolated between
      // its good ends (held after the last one), or carried by the dense motion.
      bool blind = false;
      auto seen = [&](int f) {
        const Eigen::Vector2f q = predict(f);
        blind = blind || g.empty();
        return q;
      };
      // Frame f's weight of the good frame after the run (0 without one).
      auto after = [&](int f) {
        return r >= 0 ? static_cast<float>(f - l) / static_cast<float>(r - l) : 0.0f;
      };
      const Eigen::Vector2f rl = t.px[l] - seen(l);
      const Eigen::Vector2f rr = r >= 0 ? Eigen::Vector2f(t.px[r] - seen(r)) : rl;
      for (int f = a; f <= b; ++f) filled[i][f] = seen(f) + (1 - after(f)) * rl + after(f) * rr;
      if (blind)
        for (int f = a; f <= b; ++f)
          filled[i][f] = (1 - after(f)) * t.px[l] + after(f) * (r >= 0 ? t.px[r] : t.px[l]);
      if (flow) {
        // The dense motion carries the point through the run too, forward
        // from the good frame before it and backward from the good frame
        // after it. Each fill has a forward and a backward estimate (the
        // neighbours': their prediction corrected to meet the track before
        // the run, or after it), and the one whose two estimates agree
        // better is used, the chains blended by nearness in frames: the
        // neighbours lag far behind where a whole region is in gaps at once
        // (the jaw's points as it drops fast, 30-40 px on seed 202), the
        // dense motion is lost where the texture is new every frame (an
        // occluder). Their disagreement raises the track's error. After the
        // last good frame (no estimate from behind) the neighbours fill it
        // (the chain, where they are blind), and the chain's distance from
        // their fill (or from the last good position) is the disagreement.
        std::vector<Eigen::Vector2f> fw(b - a + 1), bw(b - a + 1);
        Eigen::Vector2f p = t.px[l];
        for (int f = a; f <= b; ++f) fw[f - a] = p = seq->predict(f - 1, f, p);
        float d_flow = 0.0f;
        if (r >= 0) {
          p = t.px[r];
          for (int f = b; f >= a; --f) bw[f - a] = p = seq->predict(f + 1, f, p);
          for (int k = 0; k <= b - a; ++k) d_flow = std::max(d_flow, (fw[k] - bw[k]).norm());
          const float d_nb = blind ? std::numeric_limits<float>::infinity() : (rr - rl).norm();
          if (d_flow < d_nb)
            for (int f = a; f <= b; ++f)
              filled[i][f] = (1 - after(f)) * fw[f - a] + after(f) * bw[f - a];
          unsure[i] = std::max(unsure[i], std::min(d_flow, d_nb));
        } else {
          for (int f = a; f <= b; ++f) {
            unsure[i] = std::max(unsure[i], (fw[f - a] - filled[i][f]).norm());
            if (blind) filled[i][f] = fw[f - a];  // nothing better than the chain
          }
        }
      }
      a = b + 1;
    }
  }
  for (size_t i = 0; i < m; ++i)
    if (!filled[i].empty()) {
      tracks[i].px = std::move(filled[i]);
      tracks[i].error = std::max(tracks[i].error, unsure[i]);
    }
}

std::vector<Eigen::Vector2f> neighbour_motion(const std::vector<Track>& tracks,
                                              const Eigen::Vector2f& p0) {
  size_t n = 0;
  std::vector<std::pair<float, size_t>> near;
  for (size_t j = 0; j < tracks.size(); ++j)
    if (tracks[j].status == TrackStatus::Kept && !tracks[j].px.empty()) {
      near.emplace_back((tracks[j].px[0] - p0).squaredNorm(), j);
      n = std::max(n, tracks[j].px.size());
    }
  std::sort(near.begin(), near.end());
  std::vector<Eigen::Vector2f> out(n, p0);
  std::vector<Guide> g;
  for (size_t f = 1; f < n; ++f) {
    g.clear();
    for (const auto& [d2, j] : near) {
      const Track& t = tracks[j];
      if (t.px.size() != n ||
          std::binary_search(t.weak_frames.begin(), t.weak_frames.end(), static_cast<int>(f)))
        continue;
      g.push_back({t.px[0] - p0, t.px[f] - t.px[0], guide_weight(d2, t)});
      if (static_cast<int>(g.size()) == kNeighbours) break;
    }
    out[f] = carried(p0, g);
  }
  return out;
}

void hold_on_capture(Track& t, const Sequence& seq) {
  for (int f = 1; f < static_cast<int>(t.px.size()) && f < seq.num_frames(); ++f) {
    const cv::Mat& img = seq.level(f, 0);
    // How far the capture is searched for: 48 px at 512 px wide, in proportion
    // above (a 335-frame 1024² capture left a landmark 76 px under the chin,
    // out of a fixed 48 px's reach, and its triangle hung there as a flap).
    const int kReach = std::max(48, (48 * img.cols + 511) / 512);
    const Eigen::Vector2f p = t.px[f];
    const int x0 = cvRound(p.x()), y0 = cvRound(p.y());
    auto on = [&](int x, int y) {
      return x >= 0 && y >= 0 && x < img.cols && y < img.rows &&
             img.at<uint8_t>(y, x) > kNoDataGrey;
    };
    if (on(x0, y0)) continue;
    // The nearest texel of the capture (ties by scan order: deterministic),
    // then 2 px further in along the way there.
    float best = std::numeric_limits<float>::infinity();
    Eigen::Vector2f q = p;
    for (int y = y0 - kReach; y <= y0 + kReach; ++y)
      for (int x = x0 - kReach; x <= x0 + kReach; ++x) {
        if (!on(x, y)) continue;
        const float d = (Eigen::Vector2f(static_cast<float>(x), static_cast<float>(y)) - p).norm();
        if (d < best) best = d, q = Eigen::Vector2f(static_cast<float>(x), static_cast<float>(y));
      }
    if (!std::isfinite(best)) continue;  // nothing captured near: left where it is
    if (best > 0) q += 2.0f * (q - p) / best;
    t.px[f] = q;
    t.mark_weak(f);
  }
}

namespace {

// The grey levels of img within r px of p that hold surface (above kNoDataGrey).
std::vector<float> captured_near(const cv::Mat& img, const Eigen::Vector2f& p, int r) {
  std::vector<float> v;
  const int cx = cvRound(p.x()), cy = cvRound(p.y());
  for (int y = std::max(0, cy - r); y <= std::min(img.rows - 1, cy + r); ++y)
    for (int x = std::max(0, cx - r); x <= std::min(img.cols - 1, cx + r); ++x)
      if (const float g = img.at<uint8_t>(y, x); g > kNoDataGrey) v.push_back(g);
  return v;
}

// The darkest of them within 2 px in frame f (255 when none holds surface).
float darkest_near(const Sequence& seq, int f, const Eigen::Vector2f& p) {
  const std::vector<float> v = captured_near(seq.level(f, 0), p, 2);
  return v.empty() ? 255.0f : *std::min_element(v.begin(), v.end());
}

// The Shi-Tomasi corner strength at p: the smaller eigenvalue of the
// structure tensor of grey-level gradients (central differences) under a
// Gaussian window of `sigma` px, texels beside no surface left out. High at
// a corner or the end of a line, low along an edge and on plain skin.
float corner_strength(const cv::Mat& img, const Eigen::Vector2f& p, float sigma) {
  const int r = static_cast<int>(std::ceil(2 * sigma));
  const int cx = cvRound(p.x()), cy = cvRound(p.y());
  auto at = [&](int x, int y) { return static_cast<float>(img.at<uint8_t>(y, x)); };
  double xx = 0, xy = 0, yy = 0;
  for (int y = std::max(1, cy - r); y <= std::min(img.rows - 2, cy + r); ++y)
    for (int x = std::max(1, cx - r); x <= std::min(img.cols - 2, cx + r); ++x) {
      const float l = at(x - 1, y), rr = at(x + 1, y), u = at(x, y - 1), d = at(x, y + 1);
      if (std::min({l, rr, u, d}) <= kNoDataGrey) continue;
      const float gx = 0.5f * (rr - l), gy = 0.5f * (d - u);
      const float dx = static_cast<float>(x) - p.x(), dy = static_cast<float>(y) - p.y();
      const double w = std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
      xx += w * gx * gx, xy += w * gx * gy, yy += w * gy * gy;
    }
  const double tr = xx + yy, det = xx * yy - xy * xy;
  return static_cast<float>(0.5 * (tr - std::sqrt(std::max(0.0, tr * tr - 4 * det))));
}

}  // namespace

std::vector<int> keep_on_dark(const Sequence& seq, const Eigen::Vector2f& start,
                              const std::vector<Eigen::Vector2f>& fwd,
                              const std::vector<Eigen::Vector2f>& bwd, const HandOptions& o) {
  std::vector<int> taken;
  if (!o.keep_on_dark || seq.num_frames() < 2) return taken;
  const std::vector<float> around = captured_near(seq.level(0, 0), start, o.patch_radius);
  if (around.empty()) return taken;
  const float dark0 = darkest_near(seq, 0, start);
  const float contrast = quantile(around, 0.5) - dark0;
  if (contrast < o.dark_contrast) return taken;
  const float margin = 0.25f * contrast;
  // The corner test's window grows with the texture: 1.5 px at 512 px wide.
  const float sigma = o.corner_sigma * static_cast<float>(seq.level(0, 0).cols) / 512.0f;
  for (int f = 1; f < static_cast<int>(fwd.size()) && f < static_cast<int>(bwd.size()); ++f) {
    if ((fwd[f] - bwd[f]).norm() <= o.weak_disagreement) continue;
    const float b = darkest_near(seq, f, bwd[f]);
    if (b > dark0 + margin) continue;  // the backward pass has left it too
    if (darkest_near(seq, f, fwd[f]) > b + margin) {
      taken.push_back(f);
      continue;
    }
    // Both still beside the dark: the one at its corner, not along its edge.
    const cv::Mat& img = seq.level(f, 0);
    if (o.corner_ratio > 0 &&
        corner_strength(img, bwd[f], sigma) >= o.corner_ratio * corner_strength(img, fwd[f], sigma))
      taken.push_back(f);
  }
  return taken;
}

std::vector<Track> track_hand_landmarks(const Sequence& seq,
                                        const std::vector<Eigen::Vector2f>& start,
                                        const HandOptions& o,
                                        const std::vector<std::vector<Eigen::Vector2f>>* prior) {
  const int n = seq.num_frames();
  std::vector<HandPass> fwd = track_hand_pass(seq, start, 0, n - 1, o, prior);
  std::vector<Eigen::Vector2f> ends;
  for (const HandPass& p : fwd) ends.push_back(p.px.back());
  std::vector<HandPass> bwd = track_hand_pass(seq, ends, n - 1, 0, o, prior);
  std::vector<Track> out(start.size());
  for (size_t i = 0; i < start.size(); ++i) {
    Track& t = out[i];
    t.kind = LandmarkKind::Hand;
    t.status = TrackStatus::Kept;
    t.px = fwd[i].px;
    t.confidence = fwd[i].score;
    // Where the forward pass left the dark feature the landmark sits on and
    // the backward one did not, the backward pass's position (weak, as every
    // frame where they part).
    std::vector<Eigen::Vector2f> back(bwd[i].px.rbegin(), bwd[i].px.rend());
    for (int f : keep_on_dark(seq, start[i], t.px, back, o)) {
      t.px[f] = back[f];
      t.confidence[f] = bwd[i].score[n - 1 - f];
    }
    for (float& c : t.confidence) c = std::clamp(c, -1.0f, 1.0f);
    t.round_trip_error = (bwd[i].px.back() - start[i]).norm();
    float m = 0;
    // Weak: a low score, or the backward pass disagreeing with the forward
    // one there (the two passes start from opposite ends of the sequence).
    for (int f = 0; f < n; ++f) {
      float d = (fwd[i].px[f] - bwd[i].px[n - 1 - f]).norm();
      m = std::max(m, d);
      if (t.confidence[f] < o.weak_threshold || d > o.weak_disagreement) t.weak_frames.push_back(f);
    }
    t.fb_error = m;
    t.error = m;  // hand points are always kept; no warp check
  }
  return out;
}

namespace {

// Coverage: re-seeds from the candidates where the final set leaves part of
// the face region farther than coverage_px from every landmark on frame 0.
// The candidate nearest the emptiest spot joins (kept ones first, then the
// lowest error); a rejected one follows its neighbours in the frames where
// its own match failed, and those frames are listed weak.
void cover(Tracks& final_set, std::vector<Track>& cands,
           const std::vector<std::vector<int>>& rejected_bad, const cv::Mat& region,
           const Sequence& seq, const TrackOptions& o, TrackReport& rep) {
  // The larger of coverage_px (at 512 px) and the final set's own mean
  // spacing: coverage fills holes, it does not densify a sparse set.
  const float spacing =
      std::sqrt(static_cast<float>(cv::countNonZero(region)) / std::max(1, o.target_count));
  const float reach = std::max(coverage_reach(o.coverage_px, region.cols), spacing);
  std::vector<char> used(cands.size(), 0);
  for (const Track& t : final_set.tracks)
    for (size_t i = 0; i < cands.size(); ++i)
      if (cands[i].name == t.name) used[i] = 1;
  cv::Mat seeds(region.size(), CV_8UC1, cv::Scalar(255));
  for (const Track& t : final_set.tracks)
    cv::circle(seeds, cv::Point(cvRound(t.px[0].x()), cvRound(t.px[0].y())), 0, cv::Scalar(0), -1);
  std::vector<std::vector<int>> fill(final_set.tracks.size());
  for (int round = 0; round < 400; ++round) {
    cv::Mat dist;
    cv::distanceTransform(seeds, dist, cv::DIST_L2, 3);
    double far = 0;
    cv::Point at;
    cv::minMaxLoc(dist, nullptr, &far, nullptr, &at, region);
    if (far <= reach) break;
    const Eigen::Vector2f spot(static_cast<float>(at.x), static_cast<float>(at.y));
    int best = -1;
    auto rank = [&](size_t i) {
      return std::make_pair(cands[i].status == TrackStatus::Kept ? 0 : 1, cands[i].error);
    };
    for (size_t i = 0; i < cands.size(); ++i) {
      if (used[i] || (cands[i].px[0] - spot).norm() > 0.5f * reach) continue;
      if (best < 0 || rank(i) < rank(static_cast<size_t>(best))) best = static_cast<int>(i);
    }
    // Nothing to seed there: that spot counts as covered, the next is tried.
    if (best >= 0)
      cv::circle(seeds, cv::Point(cvRound(cands[best].px[0].x()), cvRound(cands[best].px[0].y())),
                 0, cv::Scalar(0), -1);
    else
      cv::circle(seeds, at, cvRound(0.5f * reach), cv::Scalar(0), -1);
    if (best < 0) continue;
    used[best] = 1;
    Track t = cands[best];
    std::vector<int> bad;
    if (t.status == TrackStatus::Rejected) {
      bad = rejected_bad[best];
      t.status = TrackStatus::Kept;
      std::vector<int> w;
      std::set_union(t.weak_frames.begin(), t.weak_frames.end(), bad.begin(), bad.end(),
                     std::back_inserter(w));
      t.weak_frames = std::move(w);
    }
    final_set.tracks.push_back(std::move(t));
    fill.push_back(std::move(bad));
    ++rep.coverage_added;
  }
  fill_gaps(final_set.tracks, fill, &seq);
}

// Border landmarks: seeded candidates keep their patches a template away from
// the face's edge, so the coarse mesh would stop that far inside it and the
// skin along the edge (the forehead's top, the temples, under the jaw) would
// not be modelled. Points along the edge of `edge_region` (the face, a few px
// in), `reach` apart along it and farther than reach / 2 from every landmark
// on frame 0, move with their kept neighbours (neighbour_motion, the gap
// fill's affine field) and are weak in every frame but 0. A point is taken
// only where the scan covers it in every frame (it stays `inset` px inside
// each frame's face region, geom::face_region): where the head turns away,
// the coarse mesh would reach past the scan's edge, and the surface there
// would be guessed from the inside in those frames.
void add_border(Tracks& final_set, const cv::Mat& edge_region, float reach, const Sequence& seq,
                int inset, TrackReport& rep) {
  std::vector<cv::Mat> covered(static_cast<size_t>(seq.num_frames()));
  auto inside_in = [&](int f, const Eigen::Vector2f& q) {
    cv::Mat& c = covered[static_cast<size_t>(f)];
    if (c.empty()) {
      c = geom::face_region(seq.level(f, 0));
      if (inset > 0)
        cv::erode(
            c, c,
            cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * inset + 1, 2 * inset + 1)));
    }
    const int x = cvRound(q.x()), y = cvRound(q.y());
    return x >= 0 && y >= 0 && x < c.cols && y < c.rows && c.at<uchar>(y, x) != 0;
  };
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(edge_region.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const std::vector<Track> guides = final_set.tracks;
  const int n = final_set.num_frames;
  std::vector<int> weak;
  for (int f = 1; f < n; ++f) weak.push_back(f);
  for (const auto& contour : contours) {
    float along = reach;  // the first point of a contour is a candidate
    for (size_t k = 0; k < contour.size(); ++k) {
      if (k > 0) along += static_cast<float>(cv::norm(contour[k] - contour[k - 1]));
      if (along < reach) continue;
      const Eigen::Vector2f p(static_cast<float>(contour[k].x), static_cast<float>(contour[k].y));
      bool near = false;
      for (const Track& t : final_set.tracks) near = near || (t.px[0] - p).norm() < 0.5f * reach;
      if (near) continue;
      Track t;
      char name[32];
      std::snprintf(name, sizeof name, "border_%03d", rep.border_added);
      t.name = name;
      t.kind = LandmarkKind::Auto;
      t.px = neighbour_motion(guides, p);
      if (static_cast<int>(t.px.size()) != n) continue;  // no kept neighbours
      bool covered_always = true;
      for (int f = 1; f < n && covered_always; ++f) covered_always = inside_in(f, t.px[f]);
      if (!covered_always) {
        ++rep.border_uncovered;
        continue;
      }
      t.confidence.assign(n, 0.5f);
      t.confidence[0] = 1.0f;
      t.weak_frames = weak;
      final_set.tracks.push_back(std::move(t));
      ++rep.border_added;
      along = 0.0f;
    }
  }
}

}  // namespace

namespace {

// track_sequence in the trackers' convention (pixel centres on integers).
TrackResult track_centred(const Sequence& original, const TrackInput& in, const TrackOptions& o,
                          const Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (original.num_frames() < 1) throw Error("the sequence has no frames; nothing to track");
  if (in.head_fixed && (in.head_fixed->num_frames() != original.num_frames() ||
                        in.head_fixed->sequence().size() != original.size()))
    throw Error("the head-fixed frames do not match the sequence (" +
                std::to_string(in.head_fixed->num_frames()) + " frames against " +
                std::to_string(original.num_frames()) + "); read them from the same scan folder");
  // Everything is tracked head-fixed when the frames are given, and mapped
  // back to the textures at the end.
  const Sequence& seq = in.head_fixed ? in.head_fixed->sequence() : original;
  const cv::Size size = seq.size();
  const cv::Mat& grey0 = seq.level(0, 0);
  TrackResult res;
  TrackReport& rep = res.report;

  // Candidates: given, or seeded inside the region away from its edge and
  // outside the mask.
  std::vector<Eigen::Vector2f> start;
  std::vector<std::string> names;
  cv::Mat cover_region;  // where coverage is checked (seeded candidates only)
  if (in.candidates) {
    for (const Landmark& l : *in.candidates) {
      start.push_back(l.px);
      names.push_back(l.name);
    }
  } else {
    progress.step("seeding candidates", 0.0);
    cv::Mat region =
        in.region.empty() ? cv::Mat(size, CV_8UC1, cv::Scalar(255)) : in.region.clone();
    CV_Assert(region.size() == size && region.type() == CV_8UC1);
    // Keep templates inside the scanned area: erode by the largest half-template.
    int margin = patch_margin(o.params);
    for (int t : o.search.template_sizes) margin = std::max(margin, t / 2 + 2);
    if (!in.mask.empty()) CV_Assert(in.mask.size() == size && in.mask.type() == CV_8UC1);
    region = patch_region(region, in.mask, margin);
    cover_region = region;
    start = seed_candidates(grey0, region, o.seeding);
    if (start.empty())
      throw Error(
          "no candidate landmarks could be seeded on frame 0: the scanned region (minus "
          "mask.png) is empty or too small; check frame 0's texture and mask.png");
    for (size_t i = 0; i < start.size(); ++i) names.push_back(auto_name(i));
  }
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
      progress.step("choosing tracker parameters",
                    0.02 + 0.55 * static_cast<double>(g) / grid.size());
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
  std::vector<std::vector<int>> gaps, rejected_bad;
  std::vector<Track> cands = candidates_of(seq, start, chosen, o, &gaps, &rejected_bad);
  for (size_t i = 0; i < cands.size(); ++i) cands[i].name = names[i];
  progress.step("tracking hand landmarks", 0.9);
  std::vector<Eigen::Vector2f> hand_start;
  for (const Landmark& l : in.hand) hand_start.push_back(l.px);
  // The kept automatic tracks guide the hand landmarks (one more start in
  // every frame): where the skin around a mouth corner or the chin went.
  // Those kept through gaps too, in their good frames (their gaps are weak
  // frames, which neighbour_motion skips): in a wide opening nearly every
  // track near the lips and the chin has a gap, and without them the guides
  // were the upper face's, 25-70 px off at the lower lip (seed 202).
  std::vector<std::vector<Eigen::Vector2f>> hand_prior;
  {
    std::vector<Track> guides;
    for (const Track& t : cands)
      if (t.status == TrackStatus::Kept) guides.push_back(t);
    if (!guides.empty())
      for (const Eigen::Vector2f& p : hand_start) hand_prior.push_back(neighbour_motion(guides, p));
  }
  // In the frames' own textures (TrackOptions::hand_in_texture), then
  // carried into the head-fixed frames with everything else, to be mapped
  // back with it at the end.
  const bool in_texture = in.head_fixed && o.hand_in_texture;
  if (in_texture)
    for (auto& pr : hand_prior)
      for (int f = 1; f < static_cast<int>(pr.size()); ++f)
        pr[f] = in.head_fixed->to_texture(f, pr[f]);
  std::vector<Track> hand = track_hand_landmarks(in_texture ? original : seq, hand_start, o.hand,
                                                 hand_prior.empty() ? nullptr : &hand_prior);
  // Their positions in the textures are the result; inside, where the
  // other tracks are head-fixed, they are carried there (the inverse map is
  // not exact where the head-fixed map tears: at an eye's or the capture's
  // edge).
  std::map<std::string, std::vector<Eigen::Vector2f>> hand_px;
  if (in_texture)
    for (size_t i = 0; i < hand.size(); ++i) {
      hand_px[in.hand[i].name] = hand[i].px;
      for (int f = 1; f < static_cast<int>(hand[i].px.size()); ++f)
        hand[i].px[f] = in.head_fixed->to_head_fixed(f, hand[i].px[f]);
    }
  for (size_t i = 0; i < hand.size(); ++i) {
    hand[i].name = in.hand[i].name;
    rep.weak_hand_frames += static_cast<int>(hand[i].weak_frames.size());
  }
  {
    // The gaps are filled from every kept track, hand landmarks included.
    std::vector<Track> all = hand;
    all.insert(all.end(), cands.begin(), cands.end());
    std::vector<std::vector<int>> all_gaps(hand.size());
    all_gaps.insert(all_gaps.end(), gaps.begin(), gaps.end());
    fill_gaps(all, all_gaps, &seq);
    for (size_t i = 0; i < cands.size(); ++i) {
      cands[i].px = std::move(all[hand.size() + i].px);
      cands[i].error = all[hand.size() + i].error;  // raised where the fill is unsure
    }
    for (const auto& g : gaps) rep.gapped += g.empty() ? 0 : 1;
  }
  if (o.slip_weight > 0) {
    // After the fills and the hand tracks, which it leaves as they were: a
    // track that slips in the textures is still a fair guide in the
    // head-fixed frames (without it, fills at the chin's lower edge went
    // 18-55 px off in the widest opening of seed 601, and its model's
    // surface error rose from 0.56 to 0.93 mm RMS; judged after them, still
    // to 0.85, which is why it is off by default, track.h). Judged where the tracks
    // end up, in the frames' own textures: a track
    // steady in the head-fixed frames slips there where the map magnifies
    // (skin that faced the cylinder's axis edge-on in frame 0 and square on
    // later: the chin's underside as the jaw drops, a temple as the head
    // pitches), by 1-3 px on gentle seed 1001 where its head-fixed track
    // moved 0.1-0.5 px.
    std::vector<Track> judged = cands;
    if (in.head_fixed)
      for (Track& t : judged)
        for (int f = 1; f < static_cast<int>(t.px.size()); ++f)
          t.px[f] = in.head_fixed->to_texture(f, t.px[f]);
    reject_slips(judged, &gaps, &rejected_bad, o);
    for (size_t i = 0; i < cands.size(); ++i) {
      cands[i].status = judged[i].status;
      cands[i].error = judged[i].error;
      cands[i].slip_error = judged[i].slip_error;
    }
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
      if (k >= static_cast<int>(hand.size()))
        res.tracks.tracks.push_back(cands[kept[k - hand.size()]]);
  }
  if (!cover_region.empty() && o.coverage_px > 0)
    cover(res.tracks, cands, rejected_bad, cover_region, seq, o, rep);
  if (!cover_region.empty() && o.border_px > 0 && !in.region.empty() && seq.num_frames() > 1)
    add_border(res.tracks, patch_region(in.region, in.mask, cvRound(o.border_px)),
               coverage_reach(o.coverage_px > 0 ? o.coverage_px : 24.0f, size.width), seq,
               cvRound(o.border_px), rep);
  if (in.head_fixed) {
    progress.step("mapping tracks back to the textures", 0.97);
    for (Tracks* t : {&res.tracks, &res.candidates})
      for (Track& tr : t->tracks)
        if (auto h = hand_px.find(tr.name); tr.kind == LandmarkKind::Hand && h != hand_px.end())
          tr.px = h->second;
        else
          for (int f = 1; f < static_cast<int>(tr.px.size()); ++f)
            tr.px[f] = in.head_fixed->to_texture(f, tr.px[f]);
  }
  // A point carried past the texture's edge (the chin, when the head moves
  // down past the cylinder's range) stays on the edge, its frames weak.
  for (Tracks* t : {&res.tracks, &res.candidates})
    for (Track& tr : t->tracks)
      for (int f = 1; f < static_cast<int>(tr.px.size()); ++f) {
        Eigen::Vector2f& p = tr.px[f];
        const Eigen::Vector2f c(std::clamp(p.x(), 0.0f, static_cast<float>(size.width - 1)),
                                std::clamp(p.y(), 0.0f, static_cast<float>(size.height - 1)));
        if (c == p) continue;
        p = c;
        tr.mark_weak(f);
      }
  // A landmark carried off the capture in a frame (filled from its
  // neighbours or by the dense motion while the jaw drops past the
  // capture's lower edge) goes back onto it.
  for (Track& tr : res.tracks.tracks) hold_on_capture(tr, original);
  rep.final_count = static_cast<int>(res.tracks.tracks.size());
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.step("tracking done", 1.0);
  return res;
}

}  // namespace

TrackResult track_sequence(const Sequence& original, const TrackInput& in, const TrackOptions& o,
                           const Progress& progress) {
  const cv::Size size = original.size();
  if (in.candidates)
    for (const Landmark& l : *in.candidates)
      check_inside(l.px, size, "candidate \"" + l.name + "\"");
  for (const Landmark& l : in.hand) check_inside(l.px, size, "hand landmark \"" + l.name + "\"");
  TrackInput centred = in;
  for (Landmark& l : centred.hand) l.px = to_centred(l.px, size);
  if (centred.candidates)
    for (Landmark& l : *centred.candidates) l.px = to_centred(l.px, size);
  TrackResult r = track_centred(original, centred, o, progress);
  for (Tracks* t : {&r.tracks, &r.candidates})
    for (Track& tr : t->tracks)
      for (Eigen::Vector2f& p : tr.px) p = from_centred(p);
  return r;
}

}  // namespace hf::track
