#include "model/track/ncc.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include "model/core/error.h"

namespace hf::track {

cv::Mat to_grey_u8(const cv::Mat& frame) {
  cv::Mat g;
  if (frame.channels() == 3) cv::cvtColor(frame, g, cv::COLOR_BGR2GRAY);
  else if (frame.channels() == 4) cv::cvtColor(frame, g, cv::COLOR_BGRA2GRAY);
  else g = frame;
  if (g.depth() != CV_8U) {
    cv::Mat u;
    g.convertTo(u, CV_8U);
    return u;
  }
  return g.clone();
}

Sequence::Sequence(const std::vector<cv::Mat>& frames, int max_levels) : max_levels_(max_levels) {
  for (const cv::Mat& f : frames) add_frame(f);
}

void Sequence::add_frame(const cv::Mat& frame) {
  cv::Mat g = to_grey_u8(frame);
  if (!pyr_.empty() && g.size() != size())
    throw Error("frame " + std::to_string(pyr_.size()) + " is " + std::to_string(g.cols) + "x" +
                std::to_string(g.rows) + " but frame 0 is " + std::to_string(size().width) + "x" +
                std::to_string(size().height) +
                "; all textures of a sequence must have the same size");
  std::vector<cv::Mat> levels{g};
  for (int l = 1; l < max_levels_; ++l) {
    cv::Mat d;
    cv::pyrDown(levels.back(), d);
    levels.push_back(d);
  }
  pyr_.push_back(std::move(levels));
}

namespace {

cv::Point2f cvp(const Eigen::Vector2f& p) { return {p.x(), p.y()}; }

cv::Mat patch(const cv::Mat& image, int size, const Eigen::Vector2f& centre) {
  cv::Mat out;
  cv::getRectSubPix(image, cv::Size(size, size), cvp(centre), out, CV_32F);
  return out;
}

// Vertex offset of the parabola through (-1, a), (0, b), (1, c), within [-0.5, 0.5].
float parabola_peak(float a, float b, float c) {
  float den = a - 2.0f * b + c;
  if (!(den < -1e-9f)) return 0.0f;
  return std::clamp(0.5f * (a - c) / den, -0.5f, 0.5f);
}

Eigen::Vector2f clamp_to(const cv::Mat& image, Eigen::Vector2f p) {
  p.x() = std::clamp(p.x(), 0.0f, static_cast<float>(image.cols - 1));
  p.y() = std::clamp(p.y(), 0.0f, static_cast<float>(image.rows - 1));
  return p;
}

float finite_or(float v, float fallback) { return std::isfinite(v) ? v : fallback; }

// Gauss-Newton on |P(p + d) - (a T + b)|^2 over the shift d and a gain a and
// bias b, P the image patch at p: the local optimum of NCC, without the
// parabola's pull toward whole pixels. Returns the refined position and the
// NCC there in *score.
Eigen::Vector2f refine_lk(const cv::Mat& image, const cv::Mat& templ, Eigen::Vector2f pos,
                          float* score) {
  const int t = templ.cols;
  const int n = t * t;
  cv::Mat win;
  float ncc = -1.0f;
  for (int it = 0; it < 8; ++it) {
    cv::getRectSubPix(image, cv::Size(t + 2, t + 2), cvp(pos), win, CV_32F);
    Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
    Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
    double sp = 0, spp = 0, st = 0, stt = 0, spt = 0;
    for (int y = 0; y < t; ++y) {
      const float* wm = win.ptr<float>(y);
      const float* w0 = win.ptr<float>(y + 1);
      const float* wp = win.ptr<float>(y + 2);
      const float* tr = templ.ptr<float>(y);
      for (int x = 0; x < t; ++x) {
        double p = w0[x + 1];
        double gx = 0.5 * (w0[x + 2] - w0[x]);
        double gy = 0.5 * (wp[x + 1] - wm[x + 1]);
        double tv = tr[x];
        Eigen::Vector4d j(gx, gy, -tv, -1.0);
        A.noalias() += j * j.transpose();
        rhs -= j * p;
        sp += p, spp += p * p, st += tv, stt += tv * tv, spt += p * tv;
      }
    }
    double vp = spp - sp * sp / n, vt = stt - st * st / n;
    ncc = (vp > 1e-9 && vt > 1e-9) ? static_cast<float>((spt - sp * st / n) / std::sqrt(vp * vt))
                                   : -1.0f;
    Eigen::Vector4d sol = A.ldlt().solve(rhs);
    if (!sol.allFinite()) break;
    Eigen::Vector2f d(static_cast<float>(sol[0]), static_cast<float>(sol[1]));
    if (d.lpNorm<Eigen::Infinity>() > 1.0f) d *= 1.0f / d.lpNorm<Eigen::Infinity>();
    pos = clamp_to(image, pos + d);
    if (d.lpNorm<Eigen::Infinity>() < 0.003f) break;
  }
  if (score) *score = ncc;
  return pos;
}

}  // namespace

Eigen::Vector2f register_template(const cv::Mat& image, const cv::Mat& templ,
                                  const Eigen::Vector2f& centre, int radius, float* score,
                                  bool subpixel) {
  assert(templ.cols == templ.rows && templ.cols % 2 == 1 && templ.type() == CV_32F);
  const int t = templ.cols;
  Eigen::Vector2f pos = clamp_to(image, centre);
  cv::Mat win, res;
  double best = -1.0;
  // Integer search; when the peak sits on the window's border, search again
  // around it (a bounded number of times) rather than accept a cut-off peak.
  for (int attempt = 0; attempt < 3; ++attempt) {
    cv::getRectSubPix(image, cv::Size(t + 2 * radius, t + 2 * radius), cvp(pos), win, CV_32F);
    cv::matchTemplate(win, templ, res, cv::TM_CCOEFF_NORMED);
    cv::Point at;
    cv::minMaxLoc(res, nullptr, &best, nullptr, &at);
    pos += Eigen::Vector2f(static_cast<float>(at.x - radius), static_cast<float>(at.y - radius));
    pos = clamp_to(image, pos);
    bool border = at.x == 0 || at.y == 0 || at.x == 2 * radius || at.y == 2 * radius;
    if (!border || radius == 0) break;
  }
  float s = finite_or(static_cast<float>(best), -1.0f);
  if (subpixel) {
    // Parabola through the 3x3 NCC values for a first sub-pixel estimate
    // (biased toward whole pixels), then Lucas-Kanade with gain and bias to
    // remove that bias.
    cv::getRectSubPix(image, cv::Size(t + 2, t + 2), cvp(pos), win, CV_32F);
    cv::matchTemplate(win, templ, res, cv::TM_CCOEFF_NORMED);
    const float* r0 = res.ptr<float>(0);
    const float* r1 = res.ptr<float>(1);
    const float* r2 = res.ptr<float>(2);
    Eigen::Vector2f integer_peak = pos;
    pos = clamp_to(image, pos + Eigen::Vector2f(parabola_peak(r1[0], r1[1], r1[2]),
                                                parabola_peak(r0[1], r1[1], r2[1])));
    float s_lk = -1.0f;
    Eigen::Vector2f q = refine_lk(image, templ, pos, &s_lk);
    if ((q - integer_peak).lpNorm<Eigen::Infinity>() <= 1.0f && s_lk >= s - 0.02f) {
      pos = q;
      s = s_lk;
    }
  }
  if (score) *score = s;
  return pos;
}

namespace {

struct Templates {
  std::vector<cv::Mat> level;  // one per pyramid level
};

Templates extract(const Sequence& seq, int frame, const Eigen::Vector2f& p, int size, int levels) {
  Templates t;
  for (int l = 0; l < levels; ++l)
    t.level.push_back(patch(seq.level(frame, l), size, p / static_cast<float>(1 << l)));
  return t;
}

// Coarse to fine: the full search radius at the coarsest level, +-2 below
// (the coarser level's estimate is within a pixel or two), sub-pixel at level 0.
Eigen::Vector2f match(const Sequence& seq, int frame, const Templates& t,
                      const Eigen::Vector2f& pred, const TrackerParams& p, float* score) {
  const int top = p.levels - 1;
  Eigen::Vector2f pos = pred / static_cast<float>(1 << top);
  for (int l = top; l >= 0; --l) {
    int r = l == top ? p.search_radius : 2;
    pos = register_template(seq.level(frame, l), t.level[l], pos, r, score, l == 0);
    if (l > 0) pos *= 2.0f;
  }
  return pos;
}

PassTrack track_one(const Sequence& seq, const Eigen::Vector2f& start, int from, int to,
                    const TrackerParams& p) {
  const int dir = to >= from ? 1 : -1;
  const int steps = std::abs(to - from);
  PassTrack out;
  out.px.reserve(steps + 1);
  out.score.reserve(steps + 1);
  out.px.push_back(start);
  out.score.push_back(1.0f);
  const Templates anchor = extract(seq, from, start, p.template_size, p.levels);
  Templates current = anchor;
  Eigen::Vector2f pos = start;
  for (int k = 1; k <= steps; ++k) {
    const int f = from + k * dir;
    float s = -1.0f;
    switch (p.update) {
      case UpdatePolicy::Fixed:
        pos = match(seq, f, anchor, pos, p, &s);
        break;
      case UpdatePolicy::Previous:
        pos = match(seq, f, current, pos, p, &s);
        current = extract(seq, f, pos, p.template_size, p.levels);
        break;
      case UpdatePolicy::Anchored: {
        Eigen::Vector2f q = match(seq, f, current, pos, p, &s);
        float s0 = -1.0f;
        Eigen::Vector2f r = register_template(seq.level(f, 0), anchor.level[0], q, 2, &s0);
        // Correct the drift back to the anchor's template when both agree.
        if ((r - q).norm() <= 1.0f && s0 >= 0.5f) {
          q = r;
          s = s0;
        }
        pos = q;
        current = extract(seq, f, pos, p.template_size, p.levels);
        break;
      }
    }
    out.px.push_back(pos);
    out.score.push_back(s);
  }
  return out;
}

}  // namespace

Eigen::Vector2f track_step(const Sequence& seq, int from, const Eigen::Vector2f& p_from, int to,
                           const Eigen::Vector2f& pred, const TrackerParams& params, float* score) {
  Templates t = extract(seq, from, p_from, params.template_size, params.levels);
  return match(seq, to, t, pred, params, score);
}

std::vector<PassTrack> track_pass(const Sequence& seq, const std::vector<Eigen::Vector2f>& start,
                                  int from, int to, const TrackerParams& params) {
  assert(params.levels >= 1 && params.levels <= seq.max_levels());
  assert(from >= 0 && from < seq.num_frames() && to >= 0 && to < seq.num_frames());
  assert(params.template_size % 2 == 1);
  std::vector<PassTrack> out(start.size());
  tbb::parallel_for(size_t(0), start.size(), [&](size_t i) {
    out[i] = track_one(seq, start[i], from, to, params);
  });
  return out;
}

RoundTrip track_round_trip(const Sequence& seq, const std::vector<Eigen::Vector2f>& start,
                           const TrackerParams& params) {
  const int n = seq.num_frames();
  RoundTrip rt;
  rt.forward = track_pass(seq, start, 0, n - 1, params);
  std::vector<Eigen::Vector2f> ends;
  ends.reserve(start.size());
  for (const PassTrack& t : rt.forward) ends.push_back(t.px.back());
  rt.backward = track_pass(seq, ends, n - 1, 0, params);
  for (PassTrack& t : rt.backward) {
    std::reverse(t.px.begin(), t.px.end());
    std::reverse(t.score.begin(), t.score.end());
  }
  for (size_t i = 0; i < start.size(); ++i) {
    rt.round_trip_error.push_back((rt.backward[i].px[0] - start[i]).norm());
    float m = 0.0f;
    for (int f = 0; f < n; ++f) m = std::max(m, (rt.forward[i].px[f] - rt.backward[i].px[f]).norm());
    rt.fb_error.push_back(m);
  }
  return rt;
}

}  // namespace hf::track
