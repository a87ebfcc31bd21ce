#include "model/track/ncc.h"

#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <tuple>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "model/core/bilinear.h"
#include "model/core/error.h"

namespace hf::track {

cv::Mat to_grey_u8(const cv::Mat& frame) {
  cv::Mat g;
  if (frame.channels() == 3)
    cv::cvtColor(frame, g, cv::COLOR_BGR2GRAY);
  else if (frame.channels() == 4)
    cv::cvtColor(frame, g, cv::COLOR_BGRA2GRAY);
  else
    g = frame;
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
  reset_motion();  // the motion prior is computed again on first use
}

namespace {

// A template ready for matching. z: its pixels made zero-mean with unit
// norm (the sub-pixel refinement's model), only when a refinement first
// needs them (normalise: most templates are only searched with). q: the
// pixels in fixed point (1/8 of a grey level), each row zero-padded to a
// multiple of 8, for the integer search: NCC(T, W) = (sum q W - sum q sum W
// / n) / sqrt(var q * (sum W^2 - (sum W)^2 / n)), every sum exact.
struct Templ {
  int t = 0;             // side
  std::vector<float> z;  // t*t pixels, row-major: raw, then normalised
  bool normalised = false;
  bool flat = true;             // set when normalised
  int tp = 0;                   // padded row length of q
  std::vector<int16_t> q;       // t rows of tp
  double q_sum = 0, q_var = 0;  // sum q, sum q^2 - (sum q)^2 / n
};

constexpr float kFixedScale = 8.0f;  // the template's fixed point: 2040 * 255 * 2 fits int32 lanes

// Fills T from the t x t pixels px, in place (its buffers reused: a tracker
// cuts one every frame).
void fill_templ(Templ& T, const float* px, int t) {
  T.t = t;
  const int n = t * t;
  T.z.assign(px, px + n);
  // The fixed-point pixels, from the raw values.
  T.tp = (t + 7) / 8 * 8;
  T.q.assign(static_cast<size_t>(t) * T.tp, 0);
  std::int64_t s1 = 0, s2 = 0;
  for (int y = 0; y < t; ++y)
    for (int x = 0; x < t; ++x) {
      // Rounded to nearest (the value is non-negative; lround is a call).
      const float v = std::clamp(px[y * t + x], 0.0f, 255.0f);
      const auto q = static_cast<int16_t>(v * kFixedScale + 0.5f);
      T.q[static_cast<size_t>(y) * T.tp + x] = q;
      s1 += q, s2 += static_cast<std::int64_t>(q) * q;
    }
  T.q_sum = static_cast<double>(s1);
  T.q_var = static_cast<double>(s2) - static_cast<double>(s1) * static_cast<double>(s1) / n;
  T.normalised = false;
}

// Makes T's pixels zero-mean with unit norm, once.
void normalise(Templ& T) {
  if (T.normalised) return;
  T.normalised = true;
  const int n = T.t * T.t;
  double m = 0;
  for (float v : T.z) m += v;
  m /= n;
  double ss = 0;
  for (float& v : T.z) {
    v = static_cast<float>(v - m);
    ss += static_cast<double>(v) * v;
  }
  T.flat = ss < 1e-6 * n;
  const float inv = T.flat ? 0.0f : static_cast<float>(1.0 / std::sqrt(ss));
  for (float& v : T.z) v *= inv;
}

Templ make_templ(const float* px, int t) {
  Templ T;
  fill_templ(T, px, t);
  return T;
}

// Copies the w x h block of a CV_8UC1 image whose top-left pixel is (x0, y0)
// into out (float or int16_t), replicating the border outside the image.
template <class T>
void int_block(const cv::Mat& img, int x0, int y0, int w, int h, T* out) {
  const bool inside = x0 >= 0 && y0 >= 0 && x0 + w <= img.cols && y0 + h <= img.rows;
  for (int y = 0; y < h; ++y) {
    const int yy = inside ? y0 + y : std::clamp(y0 + y, 0, img.rows - 1);
    const uchar* row = img.ptr<uchar>(yy);
    T* o = out + static_cast<size_t>(y) * w;
    if (inside) {
      for (int x = 0; x < w; ++x) o[x] = row[x0 + x];
    } else {
      for (int x = 0; x < w; ++x) o[x] = row[std::clamp(x0 + x, 0, img.cols - 1)];
    }
  }
}

// The w x h block centred at (cx, cy) (getRectSubPix's convention: its
// top-left pixel is at centre - (size - 1) / 2), bilinearly interpolated.
// The fraction is the same for every pixel, so this is one blend of four
// integer blocks.
void sub_block(const cv::Mat& img, float cx, float cy, int w, int h, float* out,
               std::vector<float>& scratch) {
  const float xs = cx - 0.5f * (w - 1), ys = cy - 0.5f * (h - 1);
  const int ix = static_cast<int>(std::floor(xs)), iy = static_cast<int>(std::floor(ys));
  const float fx = xs - ix, fy = ys - iy;
  const int W = w + 1, H = h + 1;
  scratch.resize(static_cast<size_t>(W) * H);
  int_block(img, ix, iy, W, H, scratch.data());
  const float a = (1 - fx) * (1 - fy), b = fx * (1 - fy), c = (1 - fx) * fy, d = fx * fy;
  for (int y = 0; y < h; ++y) {
    const float* r0 = scratch.data() + static_cast<size_t>(y) * W;
    const float* r1 = r0 + W;
    float* o = out + static_cast<size_t>(y) * w;
    for (int x = 0; x < w; ++x) o[x] = a * r0[x] + b * r0[x + 1] + c * r1[x] + d * r1[x + 1];
  }
}

void extract_templ(Templ& T, const cv::Mat& img, const Eigen::Vector2f& p, int t,
                   std::vector<float>& buf, std::vector<float>& scratch) {
  buf.resize(static_cast<size_t>(t) * t);
  sub_block(img, p.x(), p.y(), t, t, buf.data(), scratch);
  fill_templ(T, buf.data(), t);
}

// acc[ox] = sum_{y,x} q(y, x) win(oy + y, ox + x) for ox < side, exactly:
// int16 products summed in int32 lanes (SSE2's pmaddwd, eight at a time;
// plain loops elsewhere), each lane moved to int64 before it could
// overflow. The window rows are read tp wide (past their end by at most 7
// samples, multiplied by the template's zero padding), so the window buffer
// has 8 samples to spare.
#if defined(__SSE2__)
// M offsets from o0 in one pass, each in its own register (a fixed count,
// so that the compiler keeps them there: an array indexed by a variable
// count lived on the stack, a quarter of the search's time).
template <int M>
void correlate_block(const Templ& T, const int16_t* win, int ws, int oy, int o0,
                     std::int64_t* acc) {
  const int t = T.t, tp = T.tp, chunks = tp / 8;
  // Rows a lane may sum before it leaves int32: chunks * rows * 2 * 2040 * 255 < 2^31.
  const int rows_per_flush = std::max(1, 2000 / chunks);
  std::int64_t total[M] = {};
  for (int y0 = 0; y0 < t; y0 += rows_per_flush) {
    __m128i a[M];
    for (int j = 0; j < M; ++j) a[j] = _mm_setzero_si128();
    const int y1 = std::min(t, y0 + rows_per_flush);
    for (int y = y0; y < y1; ++y) {
      const int16_t* qrow = T.q.data() + static_cast<size_t>(y) * tp;
      const int16_t* wrow = win + static_cast<size_t>(oy + y) * ws + o0;
      for (int c = 0; c < chunks; ++c) {
        const __m128i qv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(qrow + 8 * c));
        for (int j = 0; j < M; ++j) {
          const __m128i wv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(wrow + j + 8 * c));
          a[j] = _mm_add_epi32(a[j], _mm_madd_epi16(qv, wv));
        }
      }
    }
    for (int j = 0; j < M; ++j) {
      alignas(16) std::int32_t lane[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(lane), a[j]);
      total[j] += static_cast<std::int64_t>(lane[0]) + lane[1] + lane[2] + lane[3];
    }
  }
  for (int j = 0; j < M; ++j) acc[o0 + j] = total[j];
}
#endif

void correlate_row(const Templ& T, const int16_t* win, int ws, int oy, int side,
                   std::int64_t* acc) {
#if defined(__SSE2__)
  // Passes of 8 offsets (8 accumulators, the template's chunk and the
  // window's: 10 of the 16 registers), the rest in one last pass.
  int o0 = 0;
  for (; o0 + 8 <= side; o0 += 8) correlate_block<8>(T, win, ws, oy, o0, acc);
  using Block = void (*)(const Templ&, const int16_t*, int, int, int, std::int64_t*);
  static constexpr Block kLast[8] = {nullptr,
                                     &correlate_block<1>,
                                     &correlate_block<2>,
                                     &correlate_block<3>,
                                     &correlate_block<4>,
                                     &correlate_block<5>,
                                     &correlate_block<6>,
                                     &correlate_block<7>};
  if (o0 < side) kLast[side - o0](T, win, ws, oy, o0, acc);
#else
  const int t = T.t, tp = T.tp;
  for (int ox = 0; ox < side; ++ox) {
    std::int64_t total = 0;
    for (int y = 0; y < t; ++y) {
      const int16_t* qrow = T.q.data() + static_cast<size_t>(y) * tp;
      const int16_t* wrow = win + static_cast<size_t>(oy + y) * ws + ox;
      std::int32_t sum = 0;
      for (int x = 0; x < t; ++x) sum += static_cast<std::int32_t>(qrow[x]) * wrow[x];
      total += sum;
    }
    acc[ox] = total;
  }
#endif
}

// NCC of T against every offset of a (t + 2r)^2 window (int16 grey values,
// 8 samples to spare at the end): scores (2r+1)^2, row-major. The window's
// sums and sums of squares under each offset come from running sums, so only
// the correlation itself costs t^2 per offset. Every sum is an exact
// integer: the scores are the same whatever the compiler or vector width.
void ncc_scores(const Templ& T, const int16_t* win, int r, float* scores,
                std::vector<std::int64_t>& sums, std::vector<std::int64_t>& row) {
  const int t = T.t, ws = t + 2 * r, n = t * t, side = 2 * r + 1;
  // The window's sums and sums of squares under every offset, by running
  // sums: along each row over t columns (h1, h2: ws x side), then down the
  // columns of those over t rows (b1, b2: side x side).
  sums.assign(static_cast<size_t>(2) * (ws + side) * side, 0);
  std::int64_t* h1 = sums.data();
  std::int64_t* h2 = h1 + static_cast<size_t>(ws) * side;
  std::int64_t* b1 = h2 + static_cast<size_t>(ws) * side;
  std::int64_t* b2 = b1 + static_cast<size_t>(side) * side;
  for (int y = 0; y < ws; ++y) {
    const int16_t* w = win + static_cast<size_t>(y) * ws;
    std::int64_t s1 = 0, s2 = 0;
    for (int x = 0; x < t; ++x) s1 += w[x], s2 += static_cast<std::int32_t>(w[x]) * w[x];
    std::int64_t* o1 = h1 + static_cast<size_t>(y) * side;
    std::int64_t* o2 = h2 + static_cast<size_t>(y) * side;
    o1[0] = s1, o2[0] = s2;
    for (int ox = 1; ox < side; ++ox) {
      const std::int32_t in = w[ox + t - 1], out = w[ox - 1];
      o1[ox] = s1 += in - out;
      o2[ox] = s2 += in * in - out * out;
    }
  }
  for (int ox = 0; ox < side; ++ox) {
    std::int64_t s1 = 0, s2 = 0;
    for (int y = 0; y < t; ++y) s1 += h1[y * side + ox], s2 += h2[y * side + ox];
    b1[ox] = s1, b2[ox] = s2;
    for (int oy = 1; oy < side; ++oy) {
      s1 += h1[(oy + t - 1) * side + ox] - h1[(oy - 1) * side + ox];
      s2 += h2[(oy + t - 1) * side + ox] - h2[(oy - 1) * side + ox];
      b1[oy * side + ox] = s1, b2[oy * side + ox] = s2;
    }
  }
  row.resize(side);
  for (int oy = 0; oy < side; ++oy) {
    correlate_row(T, win, ws, oy, side, row.data());
    for (int ox = 0; ox < side; ++ox) {
      const double s1 = static_cast<double>(b1[oy * side + ox]);
      const double s2 = static_cast<double>(b2[oy * side + ox]);
      const double var = s2 - s1 * s1 / n;
      const double num = static_cast<double>(row[ox]) - T.q_sum * s1 / n;
      scores[oy * side + ox] = (var < 1e-3 * n || !(T.q_var > 0))
                                   ? 0.0f
                                   : static_cast<float>(num / std::sqrt(T.q_var * var));
    }
  }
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

// Four floats in one vector register (GCC and Clang vector extensions: SSE on
// x86-64, NEON on ARM), for the sums of the sub-pixel refinements.
typedef float F4 __attribute__((vector_size(16)));
inline F4 load4(const float* p) {
  F4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline float hsum4(F4 v) { return (v[0] + v[1]) + (v[2] + v[3]); }
// sum a[k] b[k] over k < n4, n4 a multiple of 4 (the arrays zero-padded to it).
inline float dot_padded(const float* a, const float* b, int n4) {
  F4 acc = {};
  for (int k = 0; k < n4; k += 4) acc += load4(a + k) * load4(b + k);
  return hsum4(acc);
}

// The sub-pixel refinement's steps in the automatic tracker's passes. Most
// matches converge (steps under 0.005 px) in 2-4; along an edge (the
// aperture problem) a quarter of them slid on for all 8 that were allowed,
// taking 40 % of the refinement's work to a place the affine refinement
// (track_round_trip) registers afresh anyway. 3 steps, measured on nine
// realistic seeds (120 frames at 512^2): the tracker 1.2 times faster,
// survival -1.3 to +4.8 points, AUC -0.014 to +0.017 (4 steps: no better;
// docs/tracking.md). A single step (track_step: the hand tracker's starts,
// which nothing registers afterwards) keeps all 8.
constexpr int kLkSteps = 3, kLkStepsAlone = 8;
// A refinement whose last step still moved more than this (px) has not
// settled: it slides along an edge, and the parabola's peak is kept. With 8
// steps most such runs ended over a pixel from the integer peak and were
// dropped for that; cut at 3 they stayed near and were taken, which cost the
// gentle performance's seed 1001 its AUC (0.912 -> 0.888; with this test
// 0.914; docs/tracking.md).
constexpr float kLkSettledPx = 0.2f;

struct Scratch {
  std::vector<float> win, scores, sub, buf;
  std::vector<int16_t> win16;           // the integer search's window
  std::vector<std::int64_t> sums, row;  // the search's window sums and correlations
};

// Gauss-Newton on |P(p + d) - (a T + b)|^2 over the shift d and a gain a and
// bias b, P the image patch at p: the local optimum of NCC, without the
// parabola's pull toward whole pixels, `steps` steps at most. Returns the
// refined position, the NCC there in *score and the last step's length
// (largest coordinate, px) in *last_step.
Eigen::Vector2f refine_lk(const cv::Mat& image, Templ& T, Eigen::Vector2f pos, int steps,
                          float* score, float* last_step, Scratch& sc) {
  normalise(T);  // its model, the template zero-mean with unit norm
  const int t = T.t, w = t + 2, n = t * t;
  float ncc = -1.0f;
  *last_step = 0.0f;
  sc.win.resize(static_cast<size_t>(w) * w);
  for (int it = 0; it < steps; ++it) {
    sub_block(image, pos.x(), pos.y(), w, w, sc.win.data(), sc.sub);
    // Normal equations of [gx gy -T -1] [dx dy a b]^T = -P (symmetric 4x4).
    // Float sums over at most a few thousand pixels of 0..255 values are exact
    // enough for a 2-parameter step; T is zero-mean with unit norm, so its own
    // sums (sum T^2 = 1, sum T = 0) need no accumulating.
    // Sums in four lanes (pixel x of a row's whole groups of four goes to lane
    // x % 4, the rest to lane 0), added up at the end: vector registers. In
    // two passes over the rows (the Hessian's sums, then the right-hand
    // side's), each with few enough accumulators to stay in registers (in one
    // pass they spilled to the stack, a fifth of the search's time); every
    // sum is added in the same order either way.
    enum { A00, A01, A02, A03, A11, A12, A13, R0, R1, R2, R3, SPP, kSums };
    F4 lane[kSums] = {};
    for (int pass = 0; pass < 2; ++pass) {
      F4 l0 = {}, l1 = {}, l2 = {}, l3 = {}, l4 = {}, l5 = {}, l6 = {};
      for (int y = 0; y < t; ++y) {
        const float* wm = sc.win.data() + static_cast<size_t>(y) * w;
        const float* w0 = wm + w;
        const float* wp = w0 + w;
        const float* tr = T.z.data() + static_cast<size_t>(y) * t;
        int x = 0;
        for (; x + 4 <= t; x += 4) {
          const F4 p = load4(w0 + x + 1);
          const F4 gx = 0.5f * (load4(w0 + x + 2) - load4(w0 + x));
          const F4 gy = 0.5f * (load4(wp + x + 1) - load4(wm + x + 1));
          const F4 tv = load4(tr + x);
          if (pass == 0) {
            l0 += gx * gx, l1 += gx * gy, l2 -= gx * tv, l3 -= gx;
            l4 += gy * gy, l5 -= gy * tv, l6 -= gy;
          } else {
            l0 -= gx * p, l1 -= gy * p, l2 += tv * p, l3 += p, l4 += p * p;
          }
        }
        for (; x < t; ++x) {
          const float p = w0[x + 1];
          const float gx = 0.5f * (w0[x + 2] - w0[x]);
          const float gy = 0.5f * (wp[x + 1] - wm[x + 1]);
          const float tv = tr[x];
          if (pass == 0) {
            l0[0] += gx * gx, l1[0] += gx * gy, l2[0] -= gx * tv, l3[0] -= gx;
            l4[0] += gy * gy, l5[0] -= gy * tv, l6[0] -= gy;
          } else {
            l0[0] -= gx * p, l1[0] -= gy * p, l2[0] += tv * p, l3[0] += p, l4[0] += p * p;
          }
        }
      }
      if (pass == 0) {
        lane[A00] = l0, lane[A01] = l1, lane[A02] = l2, lane[A03] = l3;
        lane[A11] = l4, lane[A12] = l5, lane[A13] = l6;
      } else {
        lane[R0] = l0, lane[R1] = l1, lane[R2] = l2, lane[R3] = l3, lane[SPP] = l4;
      }
    }
    float sum[kSums];
    for (int k = 0; k < kSums; ++k) sum[k] = hsum4(lane[k]);
    const float a00 = sum[A00], a01 = sum[A01], a02 = sum[A02], a03 = sum[A03];
    const float a11 = sum[A11], a12 = sum[A12], a13 = sum[A13];
    const float r0 = sum[R0], r1 = sum[R1], r2 = sum[R2], r3 = sum[R3], spp = sum[SPP];
    Eigen::Matrix4d A;
    A << a00, a01, a02, a03, a01, a11, a12, a13, a02, a12, 1.0, 0.0, a03, a13, 0.0, n;
    Eigen::Vector4d rhs(r0, r1, r2, r3);
    const double sp = r3, spt = r2;
    double vp = spp - sp * sp / n;
    ncc = (vp > 1e-3 * n && !T.flat) ? static_cast<float>(spt / std::sqrt(vp)) : 0.0f;
    Eigen::Vector4d sol = A.ldlt().solve(rhs);
    if (!sol.allFinite()) break;
    Eigen::Vector2f d(static_cast<float>(sol[0]), static_cast<float>(sol[1]));
    if (d.lpNorm<Eigen::Infinity>() > 1.0f) d *= 1.0f / d.lpNorm<Eigen::Infinity>();
    pos = clamp_to(image, pos + d);
    *last_step = d.lpNorm<Eigen::Infinity>();
    if (*last_step < 0.005f) break;
  }
  if (score) *score = ncc;
  return pos;
}

// Integer NCC search over +-radius around round(centre) (searching again
// around a peak that lands on the window's edge, `attempts` times at most;
// with on_border, a peak still on the edge is returned at once and flagged),
// then, with lk_steps > 0 (sub-pixel), a parabola through the 3x3 scores and
// LK in that many steps at most (kLkSteps, kLkStepsAlone), taken where it
// settles (kLkSettledPx) within a pixel of the integer peak, scoring no worse.
Eigen::Vector2f register_templ(const cv::Mat& image, Templ& T, const Eigen::Vector2f& centre,
                               int radius, float* score, int lk_steps, Scratch& sc,
                               int attempts = 3, bool* on_border = nullptr) {
  const int t = T.t;
  const int r = std::max(radius, 1);
  const int side = 2 * r + 1, ws = t + 2 * r;
  Eigen::Vector2f pos = clamp_to(image, centre);
  int cx = static_cast<int>(std::lround(pos.x())), cy = static_cast<int>(std::lround(pos.y()));
  sc.win16.resize(static_cast<size_t>(ws) * ws + 8);  // 8 to spare: correlate_row
  sc.scores.resize(static_cast<size_t>(side) * side);
  int bx = r, by = r;
  float best = -2.0f;
  bool border = false;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    int_block(image, cx - t / 2 - r, cy - t / 2 - r, ws, ws, sc.win16.data());
    ncc_scores(T, sc.win16.data(), r, sc.scores.data(), sc.sums, sc.row);
    best = -2.0f;
    for (int k = 0; k < side * side; ++k)
      if (sc.scores[k] > best) best = sc.scores[k], bx = k % side, by = k / side;
    border = bx == 0 || by == 0 || bx == 2 * r || by == 2 * r;
    cx = std::clamp(cx + bx - r, 0, image.cols - 1);
    cy = std::clamp(cy + by - r, 0, image.rows - 1);
    if (!border) break;
  }
  if (on_border) *on_border = border;
  if (border && on_border) {  // the caller searches wider
    if (score) *score = best;
    return Eigen::Vector2f(static_cast<float>(cx), static_cast<float>(cy));
  }
  pos = Eigen::Vector2f(static_cast<float>(cx), static_cast<float>(cy));
  float s = best;
  if (lk_steps > 0) {
    auto at = [&](int dx, int dy) {
      int x = std::clamp(bx + dx, 0, side - 1), y = std::clamp(by + dy, 0, side - 1);
      return sc.scores[y * side + x];
    };
    const Eigen::Vector2f integer_peak = pos;
    pos = clamp_to(image, pos + Eigen::Vector2f(parabola_peak(at(-1, 0), at(0, 0), at(1, 0)),
                                                parabola_peak(at(0, -1), at(0, 0), at(0, 1))));
    float s_lk = -1.0f, last_step = 0.0f;
    Eigen::Vector2f q = refine_lk(image, T, pos, lk_steps, &s_lk, &last_step, sc);
    if (last_step <= kLkSettledPx && (q - integer_peak).lpNorm<Eigen::Infinity>() <= 1.0f &&
        s_lk >= s - 0.02f) {
      pos = q;
      s = s_lk;
    }
  }
  if (score) *score = s;
  return pos;
}

}  // namespace

Eigen::Vector2f register_template(const cv::Mat& image, const cv::Mat& templ,
                                  const Eigen::Vector2f& centre, int radius, float* score,
                                  bool subpixel) {
  assert(templ.cols == templ.rows && templ.cols % 2 == 1 && templ.type() == CV_32F);
  cv::Mat c = templ.isContinuous() ? templ : templ.clone();
  Scratch sc;
  Templ T = make_templ(c.ptr<float>(0), c.cols);
  return register_templ(image, T, centre, radius, score, subpixel ? kLkStepsAlone : 0, sc);
}

namespace {

// A match of the finest level alone around the dense motion's prediction is
// taken (match_predicted) when it scores at least this (tuned on six realistic
// seeds: survival +2 to +7 points, the AUCs within 0.003, 1.5 times faster).
constexpr float kQuickNcc = 0.95f;

// A point's templates, one per pyramid level. The finest is cut at once;
// the coarser ones only when a search needs them (most steps take the finest
// level's match alone: match_predicted). move_to cuts them anew elsewhere,
// in the same buffers.
struct Templates {
  const Sequence* seq = nullptr;
  int frame = 0, size = 0;
  Eigen::Vector2f p = Eigen::Vector2f::Zero();
  std::vector<Templ> level;
  std::vector<char> ready;

  Templates(const Sequence& s, int f, const Eigen::Vector2f& q, int side, int levels, Scratch& sc)
      : seq(&s), size(side), level(static_cast<size_t>(levels)), ready(level.size(), 0) {
    move_to(f, q, sc);
  }
  void move_to(int f, const Eigen::Vector2f& q, Scratch& sc) {
    frame = f, p = q;
    std::fill(ready.begin(), ready.end(), 0);
    at(0, sc);
  }
  Templ& at(int l, Scratch& sc) {
    Templ& T = level[static_cast<size_t>(l)];
    if (!ready[static_cast<size_t>(l)]) {
      extract_templ(T, seq->level(frame, l), p / static_cast<float>(1 << l), size, sc.buf, sc.sub);
      ready[static_cast<size_t>(l)] = 1;
    }
    return T;
  }
};

// Coarse to fine: the full search radius at the coarsest level, +-2 below
// (the coarser level's estimate is within a pixel or two), sub-pixel at level 0
// in lk_steps at most.
Eigen::Vector2f match(const Sequence& seq, int frame, Templates& t, const Eigen::Vector2f& pred,
                      const TrackerParams& p, int lk_steps, float* score, Scratch& sc) {
  const int top = p.levels - 1;
  Eigen::Vector2f pos = pred / static_cast<float>(1 << top);
  for (int l = top; l >= 0; --l) {
    int r = l == top ? p.search_radius : 2;
    pos =
        register_templ(seq.level(frame, l), t.at(l, sc), pos, r, score, l == 0 ? lk_steps : 0, sc);
    if (l > 0) pos *= 2.0f;
  }
  return pos;
}

// match, first trying the finest level alone: the dense motion's prediction
// is most often within a pixel, so a search +-2 around it is taken when its
// peak lies inside that window and matches well; the full search otherwise.
// (The automatic tracker's step: kLkSteps.)
Eigen::Vector2f match_predicted(const Sequence& seq, int frame, Templates& t,
                                const Eigen::Vector2f& pred, const TrackerParams& p, float* score,
                                Scratch& sc) {
  if (p.levels > 1) {
    bool border = true;
    float s = -1.0f;
    const Eigen::Vector2f q =
        register_templ(seq.level(frame, 0), t.level[0], pred, 2, &s, kLkSteps, sc, 1, &border);
    if (!border && s >= kQuickNcc) {
      if (score) *score = s;
      return q;
    }
  }
  return match(seq, frame, t, pred, p, kLkSteps, score, sc);
}

// One point's pass, a frame at a time (track_pass steps a block of points
// through each frame together).
struct PointPass {
  Templates anchor, current;
  Eigen::Vector2f pos;
  PassTrack out;
  PointPass(const Sequence& seq, const Eigen::Vector2f& start, int from, int steps,
            const TrackerParams& p, Scratch& sc)
      : anchor(seq, from, start, p.template_size, p.levels, sc), current(anchor), pos(start) {
    out.px.reserve(steps + 1);
    out.score.reserve(steps + 1);
    out.px.push_back(start);
    out.score.push_back(1.0f);
  }
  // Matches frame f, reached from f - dir.
  void step(const Sequence& seq, int f, int dir, const TrackerParams& p, Scratch& sc) {
    float s = -1.0f;
    pos = seq.predict(f - dir, f, pos);
    switch (p.update) {
      case UpdatePolicy::Fixed:
        pos = match_predicted(seq, f, anchor, pos, p, &s, sc);
        break;
      case UpdatePolicy::Previous:
        pos = match_predicted(seq, f, current, pos, p, &s, sc);
        current.move_to(f, pos, sc);
        break;
      case UpdatePolicy::Anchored: {
        Eigen::Vector2f q = match_predicted(seq, f, current, pos, p, &s, sc);
        float s0 = -1.0f;
        Eigen::Vector2f r =
            register_templ(seq.level(f, 0), anchor.level[0], q, 1, &s0, kLkSteps, sc);
        // Correct the drift back to the anchor's template when both agree.
        // Only a peak within a pixel is taken, so +-1 is searched (re-centred
        // where the peak lands on its edge): the tracker 4 % faster, the nine
        // realistic seeds' figures within their chaos (docs/tracking.md).
        if ((r - q).norm() <= 1.0f && s0 >= 0.5f) {
          q = r;
          s = s0;
        }
        pos = q;
        current.move_to(f, pos, sc);
        break;
      }
    }
    out.px.push_back(pos);
    out.score.push_back(s);
  }
};

// The points of a pass in blocks of nearby ones (bands of kBandRows rows,
// along each band by x), each block stepped through the frames together:
// the frame's rows that one point's search reads are still in the cache for
// its neighbours'. Every point's track is the same as alone.
constexpr int kBlock = 16, kBandRows = 32;
std::vector<size_t> nearby_order(const std::vector<Eigen::Vector2f>& pts) {
  std::vector<size_t> order(pts.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto band = [&](size_t i) { return static_cast<int>(std::floor(pts[i].y() / kBandRows)); };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return std::make_tuple(band(a), pts[a].x(), a) < std::make_tuple(band(b), pts[b].x(), b);
  });
  return order;
}

}  // namespace

Eigen::Vector2f track_step(const Sequence& seq, int from, const Eigen::Vector2f& p_from, int to,
                           const Eigen::Vector2f& pred, const TrackerParams& params, float* score) {
  Scratch sc;
  Templates t(seq, from, p_from, params.template_size, params.levels, sc);
  return match(seq, to, t, pred, params, kLkStepsAlone, score, sc);
}

std::vector<PassTrack> track_pass(const Sequence& seq, const std::vector<Eigen::Vector2f>& start,
                                  int from, int to, const TrackerParams& params) {
  assert(params.levels >= 1 && params.levels <= seq.max_levels());
  assert(from >= 0 && from < seq.num_frames() && to >= 0 && to < seq.num_frames());
  assert(params.template_size % 2 == 1);
  const std::vector<size_t> order = nearby_order(start);
  const int dir = to >= from ? 1 : -1, steps = std::abs(to - from);
  std::vector<PassTrack> out(start.size());
  const size_t blocks = (order.size() + kBlock - 1) / kBlock;
  tbb::parallel_for(size_t(0), blocks, [&](size_t b) {
    Scratch sc;
    std::vector<PointPass> block;
    const size_t lo = b * kBlock, hi = std::min(order.size(), lo + kBlock);
    block.reserve(hi - lo);
    for (size_t k = lo; k < hi; ++k)
      block.emplace_back(seq, start[order[k]], from, steps, params, sc);
    for (int k = 1; k <= steps; ++k)
      for (PointPass& p : block) p.step(seq, from + k * dir, dir, params, sc);
    for (size_t k = lo; k < hi; ++k) out[order[k]] = std::move(block[k - lo].out);
  });
  return out;
}

namespace {

// The frame-0 patch prepared for inverse-compositional affine registration
// (Baker & Matthews 2004) with gain and bias projected out: its steepest-
// descent images and Hessian depend on the patch only, so they are computed
// once per track and reused in every frame of both passes.
struct AffinePatch {
  int t = 0;
  std::vector<float> tz;       // t*t zero-mean pixels
  std::vector<float> tz_pad;   // the same, zero-padded to a multiple of 4
  float tt = 0;                // sum tz^2
  std::vector<float> sd_rows;  // 6 rows of t*t (zero-padded to a multiple of 4): the
                               // steepest-descent images, orthogonal to the patch and to 1
  Eigen::Matrix<float, 6, 6> h_inv;
  bool ok = false;
};

// p is the patch centre in `img` (CV_8UC1); t odd.
AffinePatch make_affine_patch(const cv::Mat& img, const Eigen::Vector2f& p, int t, Scratch& sc) {
  AffinePatch P;
  P.t = t;
  const int h = t / 2, w = t + 2, n = t * t;
  const float inv_h = 1.0f / static_cast<float>(std::max(h, 1));
  sc.buf.resize(static_cast<size_t>(w) * w);
  sub_block(img, p.x(), p.y(), w, w, sc.buf.data(), sc.sub);
  P.tz.resize(n);
  double mean = 0;
  for (int y = 0; y < t; ++y)
    for (int x = 0; x < t; ++x) mean += P.tz[y * t + x] = sc.buf[(y + 1) * w + x + 1];
  mean /= n;
  double tt = 0;
  for (float& v : P.tz) v = static_cast<float>(v - mean), tt += static_cast<double>(v) * v;
  P.tt = static_cast<float>(tt);
  P.tz_pad.assign(static_cast<size_t>((n + 3) / 4 * 4), 0.0f);
  std::copy(P.tz.begin(), P.tz.end(), P.tz_pad.begin());
  if (tt < 1e-6 * n) return P;
  std::vector<Eigen::Matrix<float, 6, 1>> sd(n);
  Eigen::Matrix<double, 6, 1> sd_sum = Eigen::Matrix<double, 6, 1>::Zero(), sd_t = sd_sum;
  for (int y = 0; y < t; ++y)
    for (int x = 0; x < t; ++x) {
      const float* r = sc.buf.data() + static_cast<size_t>(y + 1) * w + x + 1;
      const float gx = 0.5f * (r[1] - r[-1]), gy = 0.5f * (r[w] - r[-w]);
      const float u = (x - h) * inv_h, v = (y - h) * inv_h;
      Eigen::Matrix<float, 6, 1>& s = sd[y * t + x];
      s << gx, gy, gx * u, gx * v, gy * u, gy * v;
      sd_sum += s.cast<double>();
      sd_t += s.cast<double>() * P.tz[y * t + x];
    }
  // Project out the bias (constant) and gain (the patch) directions.
  const Eigen::Matrix<float, 6, 1> m1 = (sd_sum / n).cast<float>(), mt = (sd_t / tt).cast<float>();
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  for (int k = 0; k < n; ++k) {
    sd[k] -= m1 + mt * P.tz[k];
    H += (sd[k] * sd[k].transpose()).cast<double>();
  }
  Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(H);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-6 * H.trace())) return P;
  P.h_inv = ldlt.solve(Eigen::Matrix<double, 6, 6>::Identity()).cast<float>();
  const int n4 = (n + 3) / 4 * 4;
  P.sd_rows.assign(static_cast<size_t>(6) * n4, 0.0f);
  for (int j = 0; j < 6; ++j)
    for (int k = 0; k < n; ++k) P.sd_rows[static_cast<size_t>(j) * n4 + k] = sd[k][j];
  P.ok = P.h_inv.allFinite();
  return P;
}

// Inverse-compositional Gauss-Newton of I(A x + c) = g T(x) + b from c = start
// and the linear part *shape (identity when null; on success *shape is the
// converged one: the next frame of a pass starts from it); gain and bias are
// fitted in closed form each step.
std::optional<Eigen::Vector2f> refine_affine(const cv::Mat& image, const AffinePatch& P,
                                             Eigen::Vector2f start, float max_shift, int iterations,
                                             Scratch& sc, float* ncc_out = nullptr,
                                             Eigen::Matrix2f* shape = nullptr) {
  if (!P.ok || image.cols < 2 || image.rows < 2) return std::nullopt;
  const int t = P.t, h = t / 2, n = t * t;
  const float inv_h = 1.0f / static_cast<float>(std::max(h, 1));
  Eigen::Matrix2f A = shape ? *shape : Eigen::Matrix2f::Identity();
  Eigen::Vector2f c = start;
  const int n4 = (n + 3) / 4 * 4;
  sc.win.assign(static_cast<size_t>(n4), 0.0f);
  sc.buf.assign(static_cast<size_t>(n4), 0.0f);
  for (int it = 0; it < iterations; ++it) {
    // The map is affine: with the patch's corners well inside the image,
    // every sample is, and needs no check of its own.
    float lo_x = c.x(), hi_x = c.x(), lo_y = c.y(), hi_y = c.y();
    for (int sy : {-h, h})
      for (int sx : {-h, h}) {
        const float u = A(0, 0) * sx + A(0, 1) * sy + c.x(),
                    v = A(1, 0) * sx + A(1, 1) * sy + c.y();
        lo_x = std::min(lo_x, u), hi_x = std::max(hi_x, u), lo_y = std::min(lo_y, v);
        hi_y = std::max(hi_y, v);
      }
    const bool inside = lo_x >= 0.01f && lo_y >= 0.01f &&
                        hi_x < static_cast<float>(image.cols - 1) - 0.01f &&
                        hi_y < static_cast<float>(image.rows - 1) - 0.01f;
    for (int y = -h, k = 0; y <= h; ++y) {
      const float bx = A(0, 1) * y + c.x(), by = A(1, 1) * y + c.y();
      if (inside) {
        bilinear_line_inside_u8(image, A(0, 0), bx, A(1, 0), by, -h, t, sc.win.data() + k);
        k += t;
      } else {
        for (int x = -h; x <= h; ++x, ++k)
          sc.win[k] = bilinear_at<uchar>(image, A(0, 0) * x + bx, A(1, 0) * x + by);
      }
    }
    // Sums over the patch in four float lanes (the padding is zero).
    F4 l_p = {}, l_pp = {};
    for (int k = 0; k < n4; k += 4) {
      const F4 v = load4(sc.win.data() + k);
      l_p += v, l_pp += v * v;
    }
    const double sp = hsum4(l_p), spp = hsum4(l_pp);
    const double spt = dot_padded(sc.win.data(), P.tz_pad.data(), n4);
    if (ncc_out) {
      // NCC of the warped patch with frame 0's (tz is zero-mean): how well it matches.
      const double var = spp - sp * sp / n;
      *ncc_out = var > 1e-6 * n ? static_cast<float>(spt / std::sqrt(var * P.tt)) : 0.0f;
    }
    const double gain = spt / P.tt, bias = sp / n;
    if (!(gain > 1e-3)) return std::nullopt;  // flat or inverted: no match here
    const float ig = static_cast<float>(1.0 / gain), b = static_cast<float>(bias);
    // The residual, then its projections on the six steepest-descent images.
    float* e = sc.buf.data();
    for (int k = 0; k < n; ++k) e[k] = (sc.win[k] - b) * ig - P.tz[k];
    Eigen::Matrix<float, 6, 1> g;
    for (int j = 0; j < 6; ++j)
      g[j] = dot_padded(P.sd_rows.data() + static_cast<size_t>(j) * n4, e, n4);
    const Eigen::Matrix<float, 6, 1> dp = P.h_inv * g;
    if (!dp.allFinite()) return std::nullopt;
    // W <- W o W(dp)^-1, W(dp)(x) = (I + D) x + d.
    Eigen::Matrix2f D;
    D << dp[2], dp[3], dp[4], dp[5];
    D *= inv_h;
    Eigen::Vector2f d(dp[0], dp[1]);
    if (d.lpNorm<Eigen::Infinity>() > 1.0f) d *= 1.0f / d.lpNorm<Eigen::Infinity>();
    const Eigen::Matrix2f M = (Eigen::Matrix2f::Identity() + D).inverse();
    A = A * M;
    c -= A * d;
    const float det = A.determinant();
    if (!(det > 0.5f && det < 2.0f) || !c.allFinite()) return std::nullopt;
    if ((c - start).norm() > max_shift) return std::nullopt;
    // Converged when the centre and the patch's corners move less than 0.005 px.
    if (d.lpNorm<Eigen::Infinity>() < 0.005f && dp.tail<4>().lpNorm<Eigen::Infinity>() < 0.005f)
      break;
  }
  if (!(c.x() >= 0 && c.y() >= 0 && c.x() <= image.cols - 1 && c.y() <= image.rows - 1))
    return std::nullopt;
  if (shape) *shape = A;
  return c;
}

}  // namespace

std::optional<Eigen::Vector2f> register_affine(const cv::Mat& from, const Eigen::Vector2f& p_from,
                                               const cv::Mat& to, const Eigen::Vector2f& start,
                                               int size, float max_shift, int iterations) {
  assert(from.type() == CV_8UC1 && to.type() == CV_8UC1 && size % 2 == 1);
  Scratch sc;
  return refine_affine(to, make_affine_patch(from, p_from, size, sc), start, max_shift, iterations,
                       sc);
}

RoundTrip track_round_trip(const Sequence& seq, const std::vector<Eigen::Vector2f>& start,
                           const TrackerParams& params, const RoundTripOptions& options) {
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
  rt.round_trip_error.resize(start.size());
  rt.warp_error.assign(start.size(), 0.0f);
  rt.forward_move.assign(start.size(), std::vector<float>(n, 0.0f));
  rt.backward_move.assign(start.size(), std::vector<float>(n, 0.0f));
  for (size_t i = 0; i < start.size(); ++i)
    rt.round_trip_error[i] = (rt.backward[i].px[0] - start[i]).norm();
  if (options.refinement == Refinement::Affine) {
    // A refinement that fails (runs more than 2 px, degenerates) keeps the NCC
    // position and counts as a 2 px move: above any sensible threshold.
    constexpr float kMaxShift = 2.0f, kMinWarpNcc = 0.8f;
    const int ts = options.warp_template_size | 1;
    // In blocks of nearby points, a frame at a time, as the passes.
    const std::vector<size_t> order = nearby_order(start);
    const size_t blocks = (order.size() + kBlock - 1) / kBlock;
    tbb::parallel_for(size_t(0), blocks, [&](size_t b) {
      Scratch sc;
      const size_t lo = b * kBlock, hi = std::min(order.size(), lo + kBlock);
      std::vector<AffinePatch> patch;
      for (size_t k = lo; k < hi; ++k)
        patch.push_back(make_affine_patch(seq.level(0, 0), start[order[k]], ts, sc));
      for (const bool fwd : {true, false}) {
        // Each frame's warp starts from the previous frame's (the patch deforms
        // a little from frame to frame, so it converges in a step or two).
        std::vector<Eigen::Matrix2f> shape(hi - lo, Eigen::Matrix2f::Identity());
        // The backward pass's frame 0 too: where it came back to is refined like the rest.
        for (int f = fwd ? 1 : 0; f < n; ++f)
          for (size_t k = lo; k < hi; ++k) {
            const size_t i = order[k];
            Eigen::Vector2f& p = (fwd ? rt.forward : rt.backward)[i].px[f];
            float& m = (fwd ? rt.forward_move : rt.backward_move)[i][f];
            float ncc0 = 0.0f, raw = kMaxShift;
            if (std::optional<Eigen::Vector2f> q = refine_affine(
                    seq.level(f, 0), patch[k - lo], p, kMaxShift, 10, sc, &ncc0, &shape[k - lo])) {
              raw = (*q - p).norm();
              p = *q;
            }
            // A warp that converged but does not look like frame 0's patch (it
            // converges on anything textured) counts as failed in the per-frame moves.
            m = ncc0 < kMinWarpNcc ? kMaxShift : raw;
            if (fwd) rt.warp_error[i] = std::max(rt.warp_error[i], raw);
          }
      }
    });
  }
  rt.fb_error.resize(start.size());
  for (size_t i = 0; i < start.size(); ++i) {
    float m = 0.0f;
    for (int f = 0; f < n; ++f)
      m = std::max(m, (rt.forward[i].px[f] - rt.backward[i].px[f]).norm());
    rt.fb_error[i] = m;
  }
  return rt;
}

}  // namespace hf::track
