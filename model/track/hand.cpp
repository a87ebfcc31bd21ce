#include "model/track/hand.h"

#include <tbb/parallel_for.h>

#include <Eigen/LU>
#include <algorithm>
#include <cassert>
#include <cmath>

#include "model/core/bilinear.h"

namespace hf::track {

namespace {

struct Warp {
  Eigen::Vector2f c;
  Eigen::Matrix2f A;
  Eigen::Vector2f g = Eigen::Vector2f::Zero();  // the seam's gap (sides at -+g/2)
};

// The patch grid: offsets x in [-r, r]^2 and Gaussian weights (sigma 0.6 r)
// that favour the centre, where the landmark is.
struct Grid {
  std::vector<Eigen::Vector2f> x;
  std::vector<float> w, wf;  // wide and narrow (fine) weights
  Grid(int r, float fine_sigma) {
    float s = 0.6f * r, sf = std::max(fine_sigma, 0.5f);
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        x.emplace_back(static_cast<float>(dx), static_cast<float>(dy));
        w.push_back(std::exp(-(dx * dx + dy * dy) / (2 * s * s)));
        wf.push_back(std::exp(-(dx * dx + dy * dy) / (2 * sf * sf)));
      }
  }
};

// side[i]: -1, 0 or +1, which side of the seam patch sample i lies on (all 0 without a seam).
std::vector<float> sample_patch(const cv::Mat& img, const Grid& g, const Warp& w,
                                const std::vector<float>& side) {
  std::vector<float> v(g.x.size());
  for (size_t i = 0; i < g.x.size(); ++i) {
    Eigen::Vector2f p = w.c + w.A * g.x[i] + (0.5f * side[i]) * w.g;
    v[i] = bilinear_at<uchar>(img, p.x(), p.y());
  }
  return v;
}

// The seam test: the ray from p (direction angle a, `len` px) whose mean grey
// is darkest relative to the two parallel rays `off` px to either side.
// Returns the contrast (grey levels, min over the two sides) and the ray's
// unit normal in *normal.
float seam_test(const cv::Mat& img, const Eigen::Vector2f& p, float len, float off,
                Eigen::Vector2f* normal) {
  float best = -1e9f;
  constexpr int kAngles = 48;
  for (int k = 0; k < kAngles; ++k) {
    const float a = 2.0f * 3.14159265f * k / kAngles;
    const Eigen::Vector2f u(std::cos(a), std::sin(a)), n(-u.y(), u.x());
    float line = 0, s1 = 0, s2 = 0;
    int m = 0;
    for (float t = 1.0f; t <= len; t += 1.0f, ++m) {
      const Eigen::Vector2f q = p + t * u;
      line += bilinear_at<uchar>(img, q.x(), q.y());
      s1 += bilinear_at<uchar>(img, q.x() + off * n.x(), q.y() + off * n.y());
      s2 += bilinear_at<uchar>(img, q.x() - off * n.x(), q.y() - off * n.y());
    }
    const float c = (std::min(s1, s2) - line) / std::max(m, 1);
    if (c > best) best = c, *normal = n;
  }
  return best;
}

// Zero-mean, unit weighted norm: then NCC(t, s) = sum w t s / norm_w(s - mean_w(s)).
struct Normalised {
  std::vector<float> v;
  bool flat = false;
};
Normalised normalise(const std::vector<float>& v, const std::vector<float>& w) {
  double sw = 0, m = 0;
  for (size_t i = 0; i < v.size(); ++i) sw += w[i], m += w[i] * v[i];
  m /= sw;
  double ss = 0;
  for (size_t i = 0; i < v.size(); ++i) ss += w[i] * (v[i] - m) * (v[i] - m);
  Normalised n;
  n.v.resize(v.size());
  n.flat = ss < 1e-6;
  double inv = n.flat ? 0.0 : 1.0 / std::sqrt(ss);
  for (size_t i = 0; i < v.size(); ++i) n.v[i] = static_cast<float>((v[i] - m) * inv);
  return n;
}
float ncc(const Normalised& t, const Normalised& s, const std::vector<float>& w) {
  if (t.flat || s.flat) return 0.0f;
  double acc = 0;
  for (size_t i = 0; i < w.size(); ++i) acc += w[i] * t.v[i] * s.v[i];
  return static_cast<float>(acc);
}

int num_params(HandWarp k) {
  return k == HandWarp::Translation ? 2 : k == HandWarp::Similarity ? 4 : 6;
}
constexpr int kGapParams = 2;

// Parameters are relative to a base warp (the previous frame's): centre
// offset, and (similarity) log-scale and angle or (affine) additive matrix
// entries applied as A = (I + D) A_base.
// With a seam, the last two parameters add to the gap.
Warp to_warp(const Eigen::VectorXd& q, const Warp& base, HandWarp k, bool seam) {
  Warp w{base.c + Eigen::Vector2f(static_cast<float>(q[0]), static_cast<float>(q[1])), base.A,
         base.g};
  if (seam) {
    const Eigen::Index j = q.size() - kGapParams;
    w.g += Eigen::Vector2f(static_cast<float>(q[j]), static_cast<float>(q[j + 1]));
  }
  if (k == HandWarp::Similarity) {
    float s = std::exp(static_cast<float>(q[2])), a = static_cast<float>(q[3]);
    Eigen::Matrix2f R;
    R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
    w.A = s * R * base.A;
  } else if (k == HandWarp::Affine) {
    Eigen::Matrix2f D;
    D << static_cast<float>(q[2]), static_cast<float>(q[3]), static_cast<float>(q[4]),
        static_cast<float>(q[5]);
    w.A = (Eigen::Matrix2f::Identity() + D) * base.A;
  }
  return w;
}

// A patch normalised under both weightings.
struct Patch {
  Normalised wide, fine;
};
Patch make_patch(const std::vector<float>& v, const Grid& g, const std::vector<float>& wf) {
  return {normalise(v, g.w), normalise(v, wf)};
}

// Texels at or below kNoDataGrey (hand.h) take no part in a patch's score,
// so a chin point near the bottom edge of the capture follows the skin
// instead of the edge.
bool has_no_data(const std::vector<float>& v) {
  return std::any_of(v.begin(), v.end(), [](float x) { return x <= kNoDataGrey; });
}

HandPass track_one(const Sequence& seq, const Eigen::Vector2f& start, int from, int to,
                   const std::vector<Eigen::Vector2f>* prior, const HandOptions& o, const Grid& g) {
  const int dir = to >= from ? 1 : -1;
  const int steps = std::abs(to - from);
  HandPass out;
  Warp cur{start, Eigen::Matrix2f::Identity()};
  // The seam (frame `from`): the patch's samples split by the line through
  // the landmark along the seam; those on it (within half a pixel) are the crack.
  std::vector<float> side(g.x.size(), 0.0f);
  Eigen::Vector2f seam_n(0.0f, 1.0f);
  out.seam_contrast = seam_test(seq.level(from, 0), start, o.seam_length, o.seam_offset, &seam_n);
  out.seam = o.seam == HandSeam::Auto && out.seam_contrast >= o.seam_contrast;
  if (out.seam)
    for (size_t i = 0; i < g.x.size(); ++i) {
      const float d = seam_n.dot(g.x[i]);
      side[i] = d > 0.5f ? 1.0f : d < -0.5f ? -1.0f : 0.0f;
    }
  const int np = num_params(o.warp) + (out.seam ? kGapParams : 0);
  out.px.push_back(start);
  out.score.push_back(1.0f);
  out.warp.push_back(cur.A);
  out.gap.push_back(cur.g);
  const std::vector<float> anchor_px = sample_patch(seq.level(from, 0), g, cur, side);
  std::vector<float> wfine = g.wf;
  if (o.fine_grey_sigma > 0) {
    // The landmark's own grey level: the centre pixel (the grid is odd, centred).
    const float c = anchor_px[anchor_px.size() / 2];
    const float k = 1.0f / (2.0f * o.fine_grey_sigma * o.fine_grey_sigma);
    for (size_t i = 0; i < wfine.size(); ++i)
      wfine[i] *= std::exp(-(anchor_px[i] - c) * (anchor_px[i] - c) * k);
  }
  const Patch anchor = make_patch(anchor_px, g, wfine);
  // The narrow weighting keeps a one-piece patch on the right side of an
  // edge; with a crack each side has its own offset, and the narrow weights
  // would look at little more than the seam's dark middle, which is the same
  // however far the lips part: off.
  const float wf = o.fine_sigma > 0 && !out.seam ? o.fine_weight : 0.0f;
  auto similarity = [&](const Patch& a, const Patch& b) {
    float s = (1.0f - wf) * ncc(a.wide, b.wide, g.w);
    if (wf > 0) s += wf * ncc(a.fine, b.fine, wfine);
    return s;
  };
  const bool anchor_gaps = has_no_data(anchor_px);
  // The score of samples s against the anchor and the previous frame's
  // patch (raw grey levels prev_px, normalised prev): over the texels that
  // hold a surface in all three.
  auto score_of = [&](const std::vector<float>& prev_px, const Patch& prev,
                      const std::vector<float>& s_px) {
    const float wa = o.anchor_weight;
    if (!anchor_gaps && !has_no_data(prev_px) && !has_no_data(s_px)) {
      const Patch s = make_patch(s_px, g, wfine);
      return wa * similarity(anchor, s) + (1.0f - wa) * similarity(prev, s);
    }
    std::vector<float> w = g.w, w_fine = wfine;
    for (size_t i = 0; i < w.size(); ++i)
      if (anchor_px[i] <= kNoDataGrey || prev_px[i] <= kNoDataGrey || s_px[i] <= kNoDataGrey)
        w[i] = w_fine[i] = 0.0f;
    auto sim = [&](const std::vector<float>& a, const std::vector<float>& b) {
      float r = (1.0f - wf) * ncc(normalise(a, w), normalise(b, w), w);
      if (wf > 0) r += wf * ncc(normalise(a, w_fine), normalise(b, w_fine), w_fine);
      return r;
    };
    return wa * sim(anchor_px, s_px) + (1.0f - wa) * sim(prev_px, s_px);
  };
  for (int k = 1; k <= steps; ++k) {
    const int f = from + k * dir, fp = f - dir;
    const cv::Mat& img = seq.level(f, 0);
    const std::vector<float> prev_px = sample_patch(seq.level(fp, 0), g, cur, side);
    const Patch prev = make_patch(prev_px, g, wfine);
    auto cost = [&](const Eigen::VectorXd& q) -> double {
      Warp w = to_warp(q, cur, o.warp, out.seam);
      float det = w.A.determinant();
      if (!(det > 0.4f && det < 2.5f)) return std::numeric_limits<double>::infinity();
      const double score = score_of(prev_px, prev, sample_patch(img, g, w, side));
      return -score + o.smoothness * (w.A - cur.A).squaredNorm();
    };
    Eigen::VectorXd step(np);
    step.setConstant(0.05);
    step[0] = step[1] = 0.75;
    if (out.seam) step[np - 2] = step[np - 1] = 1.5;
    // Start 1: where the previous frame's warp was. Start 2: where the
    // sequence's dense motion carries it. Start 4: an NCC translation search
    // with the previous frame's patch from there (large motion).
    Eigen::VectorXd q0 = Eigen::VectorXd::Zero(np);
    NelderMeadResult best = nelder_mead(cost, q0, step, o.simplex);
    const Eigen::Vector2f pred = seq.predict(fp, f, cur.c);
    // The simplex started with the centre at c (the rest of the warp as in
    // the previous frame).
    auto simplex_from = [&](const Eigen::Vector2f& c) {
      Eigen::VectorXd q1 = q0;
      q1[0] = c.x() - cur.c.x();
      q1[1] = c.y() - cur.c.y();
      return nelder_mead(cost, q1, step, o.simplex);
    };
    auto try_start = [&](const Eigen::Vector2f& c) {
      NelderMeadResult r = simplex_from(c);
      if (r.f < best.f) best = r;
    };
    if ((pred - cur.c).norm() > 0.5f) try_start(pred);
    // Start 3: where the neighbouring automatic tracks' motion puts it.
    if (prior && f < static_cast<int>(prior->size()) && ((*prior)[f] - cur.c).norm() > 0.5f &&
        ((*prior)[f] - pred).norm() > 0.5f)
      try_start((*prior)[f]);
    float s_coarse = -1.0f;
    Eigen::Vector2f c2 = track_step(seq, fp, cur.c, f, pred, o.coarse, &s_coarse);
    if ((c2 - cur.c).norm() > 0.5f && (c2 - pred).norm() > 0.5f) try_start(c2);
    if (out.seam) {
      // Start 3: the lips part or close fast (the gap changes by many pixels a
      // frame): the best of a coarse grid of gap changes along the seam's
      // normal, the centre moving by half of it either way.
      const Eigen::Vector2f nn = (cur.A * seam_n).normalized();
      double fb = best.f;
      Eigen::VectorXd qb;
      for (float dg = -16.0f; dg <= 16.0f; dg += 2.0f)
        for (float dc = -10.0f; dc <= 10.0f; dc += 2.0f) {
          if (dg == 0.0f && dc == 0.0f) continue;
          Eigen::VectorXd q = Eigen::VectorXd::Zero(np);
          q[0] = dc * nn.x(), q[1] = dc * nn.y();
          q[np - 2] = dg * nn.x(), q[np - 1] = dg * nn.y();
          const double c = cost(q);
          if (c < fb) fb = c, qb = q;
        }
      if (qb.size()) {
        NelderMeadResult r = nelder_mead(cost, qb, step, o.simplex);
        if (r.f < best.f) best = r;
      }
    }
    Warp w = to_warp(best.x, cur, o.warp, out.seam);
    if (o.relock.search_radius > 0) {
      // Re-locking: frame `from`'s patch searched for over a wide range. The
      // previous frame's patch holds a track that has slipped where it is
      // (it matches itself); when frame `from`'s patch alone fits a place
      // clearly better than where the track went, the track moves there.
      TrackerParams relock = o.relock;
      relock.levels = std::min(relock.levels, seq.max_levels());
      const Eigen::Vector2f c3 = track_step(seq, from, start, f, pred, relock, nullptr);
      if ((c3 - w.c).norm() > 2.0f) {
        auto anchor_fit = [&](const Warp& x) {
          const std::vector<float> v = sample_patch(img, g, x, side);
          return has_no_data(v) ? -1.0f : similarity(anchor, make_patch(v, g, wfine));
        };
        const NelderMeadResult r = simplex_from(c3);
        const Warp w3 = to_warp(r.x, cur, o.warp, out.seam);
        // ... but only toward where the neighbouring tracks' motion puts it:
        // a nose ala's patch, its lighting changed by a fast nod, matched
        // the start frame 46 px away better than its true place, where the
        // dense motion, the coarse search and the neighbours all agreed
        // (realistic seed 401, frame 83; it stayed there to the end).
        const bool toward_prior = !prior || f >= static_cast<int>(prior->size()) ||
                                  ((*prior)[f] - w3.c).norm() < ((*prior)[f] - w.c).norm();
        const float fit3 = anchor_fit(w3);
        if (toward_prior && fit3 >= o.relock_min_fit && fit3 > anchor_fit(w) + o.relock_margin) {
          best = r;
          w = w3;
        }
      }
    }
    const float score = score_of(prev_px, prev, sample_patch(img, g, w, side));
    cur = w;
    out.px.push_back(cur.c);
    out.score.push_back(score);
    out.warp.push_back(cur.A);
    out.gap.push_back(cur.g);
  }
  return out;
}

}  // namespace

std::vector<HandPass> track_hand_pass(const Sequence& seq,
                                      const std::vector<Eigen::Vector2f>& start, int from, int to,
                                      const HandOptions& options,
                                      const std::vector<std::vector<Eigen::Vector2f>>* prior) {
  assert(options.coarse.levels <= seq.max_levels());
  const Grid g(options.patch_radius, options.fine_sigma);
  std::vector<HandPass> out(start.size());
  tbb::parallel_for(size_t(0), start.size(), [&](size_t i) {
    out[i] = track_one(seq, start[i], from, to, prior && i < prior->size() ? &(*prior)[i] : nullptr,
                       options, g);
  });
  return out;
}

}  // namespace hf::track
