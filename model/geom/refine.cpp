#include "model/geom/refine.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "model/core/error.h"
#include "model/geom/mask.h"

namespace hf::geom {
namespace {

float median_edge_img(const CoarseTopology& topo) {
  std::vector<float> len;
  len.reserve(3 * static_cast<std::size_t>(topo.num_triangles()));
  for (int t = 0; t < topo.num_triangles(); ++t)
    for (int k = 0; k < 3; ++k)
      len.push_back((topo.mean_img.row(topo.triangles(t, k)) -
                     topo.mean_img.row(topo.triangles(t, (k + 1) % 3)))
                        .norm());
  if (len.empty()) return 0.f;
  std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
  return len[len.size() / 2];
}

// Per texel, the median over the samples of |height| (CV_32FC1, R x R; 0
// outside the face).
cv::Mat median_abs_height(const std::vector<cv::Mat>& heights) {
  const int R = heights[0].rows;
  cv::Mat out(R, R, CV_32FC1, cv::Scalar(0));
  std::vector<float> v(heights.size());
  for (int y = 0; y < R; ++y)
    for (int x = 0; x < R; ++x) {
      for (std::size_t s = 0; s < heights.size(); ++s) v[s] = std::abs(heights[s].at<float>(y, x));
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      out.at<float>(y, x) = v[v.size() / 2];
    }
  return out;
}

struct Candidate {
  float score;
  int x, y;
};

}  // namespace

Refinement refine_coarse_vertices(const std::vector<MatX2f>& px,
                                  const std::vector<RefineSample>& samples,
                                  const cv::Mat& scan_mask, const TopologyOptions& topology,
                                  const EncodeOptions& encode, const RefineOptions& options) {
  Refinement r;
  r.px = px;
  const int L0 = px.empty() ? 0 : static_cast<int>(px[0].rows());
  // Every coarse vertex as weights over the landmarks (identity for them).
  Eigen::MatrixXf w = Eigen::MatrixXf::Identity(L0, L0);
  r.weights.resize(0, L0);
  if (samples.empty() || px.empty()) return r;
  TopologyOptions to = topology;
  to.image_size = options.image_size;

  for (int round = 0; round <= options.rounds; ++round) {
    const CoarseTopology topo = build_coarse_topology(r.px, {}, to);
    const TexelMap tm = build_texel_map(topo);
    EncodeOptions eo = encode;
    eo.mask = scan_mask.empty() ? cv::Mat() : carry_mask(scan_mask, tm, topo, r.px[0]);
    std::vector<cv::Mat> heights;
    for (const RefineSample& s : samples)
      heights.push_back(
          encode_frame(*s.scan, *s.texture, r.px[static_cast<std::size_t>(s.frame)], topo, tm, eo)
              .height);
    const cv::Mat score = median_abs_height(heights);

    // Where a vertex may go: inside the face, away from the border and the
    // masked regions (lips and eyelids move apart there, and a vertex tied to
    // a triangle across them would not follow either).
    const float edge = median_edge_img(topo);
    const float spacing = std::max(2.f, options.spacing * edge);
    cv::Mat inside = (tm.triangle >= 0);
    if (!eo.mask.empty()) inside &= (eo.mask == 0);
    cv::Mat dist;
    cv::distanceTransform(inside, dist, cv::DIST_L2, 3);

    std::vector<Candidate> cand;
    float max_score = 0;
    const int R = tm.size;
    for (int y = 0; y < R; ++y)
      for (int x = 0; x < R; ++x) {
        if (tm.triangle.at<int>(y, x) < 0) continue;
        if (eo.mask.empty() || eo.mask.at<uchar>(y, x) == 0)
          max_score = std::max(max_score, score.at<float>(y, x));
        if (dist.at<float>(y, x) < 0.5f * spacing) continue;
        const float s = score.at<float>(y, x);
        if (s >= options.min_height_mm) cand.push_back({s, x, y});
      }
    if (round == 0) r.max_height_before_mm = max_score;
    r.max_height_after_mm = max_score;
    if (round == options.rounds || r.added >= options.max_vertices || cand.empty()) break;

    std::sort(cand.begin(), cand.end(),
              [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
    std::vector<Eigen::Vector2f> taken;
    for (int v = 0; v < topo.num_landmarks(); ++v)
      if (topo.used[v]) taken.push_back(topo.mean_img.row(v).transpose());
    const std::size_t before = taken.size();
    std::vector<std::pair<int, Eigen::Vector3f>> added;  // coarse triangle, barycentric
    for (const Candidate& c : cand) {
      if (static_cast<int>(added.size()) >= options.per_round ||
          r.added + static_cast<int>(added.size()) >= options.max_vertices)
        break;
      const Eigen::Vector2f p(c.x + 0.5f, c.y + 0.5f);
      // The farther the surface stands off, the closer a new vertex may come
      // to the others (down to a third of the spacing).
      const float d = spacing * std::clamp(std::sqrt(options.min_height_mm / c.score), 0.35f, 1.f);
      bool free = true;
      for (const Eigen::Vector2f& q : taken)
        if ((p - q).squaredNorm() < d * d) {
          free = false;
          break;
        }
      if (!free) continue;
      const cv::Vec3f b = tm.barycentric.at<cv::Vec3f>(c.y, c.x);
      added.push_back({tm.triangle.at<int>(c.y, c.x), Eigen::Vector3f(b[0], b[1], b[2])});
      taken.push_back(p);
    }
    if (taken.size() == before) break;

    // Each new vertex: the same barycentric combination of its triangle's
    // corners in every frame.
    const int L = static_cast<int>(r.px[0].rows()), S = static_cast<int>(added.size());
    Eigen::MatrixXf grown_w(L + S, L0);
    grown_w.topRows(L) = w;
    for (int s = 0; s < S; ++s) {
      const auto& [t, b] = added[static_cast<std::size_t>(s)];
      grown_w.row(L + s).setZero();
      for (int k = 0; k < 3; ++k) grown_w.row(L + s) += b[k] * w.row(topo.triangles(t, k));
    }
    w = std::move(grown_w);
    for (MatX2f& f : r.px) {
      MatX2f grown(L + S, 2);
      grown.topRows(L) = f;
      for (int s = 0; s < S; ++s) {
        const auto& [t, b] = added[static_cast<std::size_t>(s)];
        Eigen::RowVector2f q = Eigen::RowVector2f::Zero();
        for (int k = 0; k < 3; ++k) q += b[k] * f.row(topo.triangles(t, k));
        grown.row(L + s) = q;
      }
      f = std::move(grown);
    }
    r.added += S;
    r.rounds = round + 1;
  }
  r.weights = w.bottomRows(r.added);
  return r;
}

std::vector<MatX2f> apply_steiner(const std::vector<MatX2f>& px, const Eigen::MatrixXf& weights) {
  std::vector<MatX2f> out;
  out.reserve(px.size());
  for (std::size_t f = 0; f < px.size(); ++f) {
    if (px[f].rows() != weights.cols())
      throw Error("Steiner vertices: defined over " + std::to_string(weights.cols()) +
                  " landmarks, frame " + std::to_string(f) + " has " +
                  std::to_string(px[f].rows()));
    MatX2f g(px[f].rows() + weights.rows(), 2);
    g.topRows(px[f].rows()) = px[f];
    if (weights.rows() > 0) g.bottomRows(weights.rows()) = weights * px[f];
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace hf::geom
