#include "model/geom/coarse.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>

#include "model/core/error.h"

namespace hf::geom {

Eigen::Matrix<float, 2, 3> fit_similarity(const MatX2f& from, const MatX2f& to,
                                          const Eigen::VectorXf& weight) {
  // 2D least-squares similarity in closed form: with centred points x, y the
  // optimum s*R has a = sum w x.y / sum w |x|^2 on the diagonal and
  // b = sum w (x cross y) / sum w |x|^2 off it.
  double W = 0;
  Eigen::Vector2d mf = Eigen::Vector2d::Zero(), mt = Eigen::Vector2d::Zero();
  for (Eigen::Index i = 0; i < from.rows(); ++i) {
    if (weight(i) <= 0) continue;
    W += weight(i);
    mf += weight(i) * from.row(i).transpose().cast<double>();
    mt += weight(i) * to.row(i).transpose().cast<double>();
  }
  Eigen::Matrix<float, 2, 3> T;
  T.setZero();
  T(0, 0) = T(1, 1) = 1.f;
  if (W <= 0) return T;
  mf /= W;
  mt /= W;
  double sxx = 0, dot = 0, crs = 0;
  for (Eigen::Index i = 0; i < from.rows(); ++i) {
    if (weight(i) <= 0) continue;
    Eigen::Vector2d x = from.row(i).transpose().cast<double>() - mf;
    Eigen::Vector2d y = to.row(i).transpose().cast<double>() - mt;
    sxx += weight(i) * x.squaredNorm();
    dot += weight(i) * x.dot(y);
    crs += weight(i) * (x.x() * y.y() - x.y() * y.x());
  }
  double a = 1, b = 0;
  if (sxx > 1e-12) {
    a = dot / sxx;
    b = crs / sxx;
  }
  Eigen::Matrix2d A;
  A << a, -b, b, a;
  Eigen::Vector2d t = mt - A * mf;
  T.leftCols<2>() = A.cast<float>();
  T.col(2) = t.cast<float>();
  return T;
}

namespace {

MatX2f apply(const Eigen::Matrix<float, 2, 3>& T, const MatX2f& p) {
  MatX2f out(p.rows(), 2);
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    out.row(i) = (T.leftCols<2>() * p.row(i).transpose() + T.col(2)).transpose();
  return out;
}

Eigen::Matrix<float, 2, 3> fit_transform(const MatX2f& from, const MatX2f& to,
                                         const Eigen::VectorXf& w,
                                         ProcrustesOptions::Transform kind) {
  Eigen::Matrix<float, 2, 3> T = fit_similarity(from, to, w);
  if (kind == ProcrustesOptions::Transform::ScaleTranslation) {
    // Drop the rotation, keep the scale: refit s and t alone.
    double W = 0, sxx = 0, dot = 0;
    Eigen::Vector2d mf = Eigen::Vector2d::Zero(), mt = Eigen::Vector2d::Zero();
    for (Eigen::Index i = 0; i < from.rows(); ++i) {
      if (w(i) <= 0) continue;
      W += w(i);
      mf += w(i) * from.row(i).transpose().cast<double>();
      mt += w(i) * to.row(i).transpose().cast<double>();
    }
    if (W <= 0) return T;
    mf /= W;
    mt /= W;
    for (Eigen::Index i = 0; i < from.rows(); ++i) {
      if (w(i) <= 0) continue;
      Eigen::Vector2d x = from.row(i).transpose().cast<double>() - mf;
      Eigen::Vector2d y = to.row(i).transpose().cast<double>() - mt;
      sxx += w(i) * x.squaredNorm();
      dot += w(i) * x.dot(y);
    }
    double s = sxx > 1e-12 ? dot / sxx : 1.0;
    T.setZero();
    T(0, 0) = T(1, 1) = static_cast<float>(s);
    T.col(2) = (mt - s * mf).cast<float>();
  }
  return T;
}

bool is_valid(const std::vector<ValidMask>& valid, size_t f, Eigen::Index i) {
  if (valid.empty() || valid[f].size() == 0) return true;
  return valid[f](i);
}

float cross2(const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// The angle between u and v, degrees (both non-zero).
template <int D>
float angle_deg(const Eigen::Matrix<float, D, 1>& u, const Eigen::Matrix<float, D, 1>& v) {
  return std::acos(std::clamp(u.dot(v) / (u.norm() * v.norm()), -1.f, 1.f)) * 180.f /
         std::numbers::pi_v<float>;
}

// The smallest and the largest angle of triangle abc, degrees; a degenerate
// triangle (a corner on another) is {0, 180}, a sliver by either measure.
std::pair<float, float> angle_range_deg(const Eigen::Vector2f& a, const Eigen::Vector2f& b,
                                        const Eigen::Vector2f& c) {
  const Eigen::Vector2f P[3] = {a, b, c};
  std::pair<float, float> range{180.f, 0.f};
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2f u = P[(k + 1) % 3] - P[k], v = P[(k + 2) % 3] - P[k];
    if (u.norm() <= 0 || v.norm() <= 0) return {0.f, 180.f};
    const float ang = angle_deg(u, v);
    range.first = std::min(range.first, ang);
    range.second = std::max(range.second, ang);
  }
  return range;
}

// Each triangle rotated to start at its smallest index, the list sorted.
void canonical_order(std::vector<Eigen::Vector3i>& tris) {
  for (auto& t : tris) {
    int m = 0;
    if (t[1] < t[m]) m = 1;
    if (t[2] < t[m]) m = 2;
    t = Eigen::Vector3i(t[m], t[(m + 1) % 3], t[(m + 2) % 3]);
  }
  std::sort(tris.begin(), tris.end(), [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
}

}  // namespace

MatX2f procrustes_mean(const std::vector<MatX2f>& frames, const std::vector<ValidMask>& valid,
                       const ProcrustesOptions& options) {
  if (frames.empty()) throw Error("procrustes_mean: no frames given; track at least one frame.");
  const Eigen::Index L = frames[0].rows();
  for (size_t f = 0; f < frames.size(); ++f) {
    if (frames[f].rows() != L)
      throw Error("procrustes_mean: frame " + std::to_string(f) + " has " +
                  std::to_string(frames[f].rows()) + " landmarks, frame 0 has " +
                  std::to_string(L) + "; every frame needs the same landmark list.");
    if (!valid.empty() && valid[f].size() != 0 && valid[f].size() != L)
      throw Error("procrustes_mean: validity mask of frame " + std::to_string(f) +
                  " has the wrong size.");
  }
  if (!valid.empty() && valid.size() != frames.size())
    throw Error("procrustes_mean: one validity mask per frame is needed.");

  // Reference: the frame with the most valid landmarks (its pose is the gauge).
  size_t ref = 0;
  Eigen::Index best = -1;
  for (size_t f = 0; f < frames.size(); ++f) {
    Eigen::Index n = 0;
    for (Eigen::Index i = 0; i < L; ++i) n += is_valid(valid, f, i);
    if (n > best) best = n, ref = f;
  }
  MatX2f mean = frames[ref];
  Eigen::VectorXf known(L);
  for (Eigen::Index i = 0; i < L; ++i) known(i) = is_valid(valid, ref, i) ? 1.f : 0.f;
  Eigen::VectorXf ref_w = known;

  for (int it = 0; it < std::max(1, options.iterations); ++it) {
    MatX2f sum = MatX2f::Zero(L, 2);
    Eigen::VectorXf cnt = Eigen::VectorXf::Zero(L);
    for (size_t f = 0; f < frames.size(); ++f) {
      Eigen::VectorXf w(L);
      for (Eigen::Index i = 0; i < L; ++i)
        w(i) = (is_valid(valid, f, i) && known(i) > 0) ? 1.f : 0.f;
      if (w.sum() < 2) continue;
      MatX2f aligned = apply(fit_transform(frames[f], mean, w, options.transform), frames[f]);
      for (Eigen::Index i = 0; i < L; ++i)
        if (is_valid(valid, f, i)) sum.row(i) += aligned.row(i), cnt(i) += 1;
    }
    for (Eigen::Index i = 0; i < L; ++i) {
      if (cnt(i) > 0) {
        mean.row(i) = sum.row(i) / cnt(i);
        known(i) = 1.f;
      }
    }
    // Keep the gauge: express the mean in the reference frame's pose, so it
    // neither drifts nor shrinks over the iterations.
    Eigen::VectorXf w = ref_w.cwiseProduct(known);
    if (w.sum() >= 2) mean = apply(fit_transform(mean, frames[ref], w, options.transform), mean);
  }
  return mean;
}

CoarseTopology triangulate_mean_shape(const MatX2f& mean_px, const TopologyOptions& options,
                                      const ValidMask& include) {
  const int L = static_cast<int>(mean_px.rows());
  if (L < 3)
    throw Error("coarse topology: need at least 3 landmarks, got " + std::to_string(L) + ".");
  if (include.size() != 0 && include.size() != L)
    throw Error("coarse topology: the include mask has the wrong size.");
  auto included = [&](int i) { return include.size() == 0 || include(i); };
  if (options.image_size < 8) throw Error("coarse topology: image size must be at least 8 texels.");
  Eigen::Vector2f lo = Eigen::Vector2f::Constant(1e30f), hi = Eigen::Vector2f::Constant(-1e30f);
  for (int i = 0; i < L; ++i)
    if (included(i)) {
      lo = lo.cwiseMin(mean_px.row(i).transpose());
      hi = hi.cwiseMax(mean_px.row(i).transpose());
    }
  if (lo.x() > hi.x()) throw Error("coarse topology: no landmark was ever tracked.");
  // Triangulated in the R x R image's space, not the source texture's: with
  // Fill placement a face, narrow in a cylindrical texture, is stretched
  // across it, and triangles well shaped in the texture become obtuse slivers
  // in the image. Their level-of-detail grids are slivers too (the grid
  // subdivides each triangle into copies of itself), and slivers fold over
  // the least bump of the heights (docs/geometry.md, "Topology"). The stretch
  // is the placement's, from the included landmarks' bounding box (before any
  // triangle is peeled off).
  Eigen::Vector2f stretch = Eigen::Vector2f::Ones();
  if (options.placement == TopologyOptions::Placement::Fill) {
    const Eigen::Vector2f span = (hi - lo).cwiseMax(1e-6f);
    stretch = Eigen::Vector2f(span.maxCoeff() / span.x(), span.maxCoeff() / span.y());
  }
  lo = lo.cwiseProduct(stretch);
  hi = hi.cwiseProduct(stretch);
  const float pad = 10.f + 0.1f * (hi - lo).maxCoeff();
  cv::Rect rect(static_cast<int>(std::floor(lo.x() - pad)),
                static_cast<int>(std::floor(lo.y() - pad)),
                static_cast<int>(std::ceil(hi.x() - lo.x() + 2 * pad)) + 1,
                static_cast<int>(std::ceil(hi.y() - lo.y() + 2 * pad)) + 1);
  cv::Subdiv2D subdiv(rect);
  std::map<std::pair<float, float>, int> index_of;
  for (int i = 0; i < L; ++i) {
    if (!included(i)) continue;
    std::pair<float, float> key{mean_px(i, 0) * stretch.x(), mean_px(i, 1) * stretch.y()};
    if (index_of.count(key)) continue;  // a duplicate position: the first landmark keeps it
    index_of[key] = i;
    subdiv.insert(cv::Point2f(key.first, key.second));
  }
  if (index_of.size() < 3)
    throw Error("coarse topology: need at least 3 distinct landmark positions.");

  std::vector<cv::Vec6f> list;
  subdiv.getTriangleList(list);
  auto P = [&](int i) { return Eigen::Vector2f(mean_px(i, 0), mean_px(i, 1)); };
  // The same in the triangulation's space (shapes, angles and lengths).
  auto Q = [&](int i) { return Eigen::Vector2f(P(i).cwiseProduct(stretch)); };
  std::vector<Eigen::Vector3i> tris;
  for (const cv::Vec6f& t : list) {
    int id[3];
    bool ok = true;
    for (int k = 0; k < 3 && ok; ++k) {
      auto it = index_of.find({t[2 * k], t[2 * k + 1]});
      if (it == index_of.end())
        ok = false;  // a triangle on Subdiv2D's virtual outer vertices
      else
        id[k] = it->second;
    }
    if (!ok) continue;
    float c = cross2(P(id[1]) - P(id[0]), P(id[2]) - P(id[0]));
    if (c == 0.f) continue;
    if (c > 0) std::swap(id[1], id[2]);  // counter-clockwise as viewed, y down (see header)
    tris.emplace_back(id[0], id[1], id[2]);
  }
  // Canonical order, so that the result does not depend on Subdiv2D's internals.
  canonical_order(tris);

  std::vector<char> keep(tris.size(), 1);
  // Coverage: a triangle whose centroid is off the face goes, wherever it is.
  if (!options.coverage.empty()) {
    cv::Mat cov;
    options.coverage.convertTo(cov, CV_8U);
    for (size_t k = 0; k < tris.size(); ++k) {
      Eigen::Vector2f c = (P(tris[k][0]) + P(tris[k][1]) + P(tris[k][2])) / 3.f;
      int x = static_cast<int>(std::floor(c.x())), y = static_cast<int>(std::floor(c.y()));
      if (x < 0 || y < 0 || x >= cov.cols || y >= cov.rows || cov.at<uint8_t>(y, x) == 0)
        keep[k] = 0;
    }
  }
  // Median edge length of the Delaunay triangulation, the scale of "too long".
  std::vector<float> lengths;
  for (size_t k = 0; k < tris.size(); ++k)
    for (int e = 0; e < 3; ++e) lengths.push_back((Q(tris[k][e]) - Q(tris[k][(e + 1) % 3])).norm());
  float median = 0;
  if (!lengths.empty()) {
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
    median = lengths[lengths.size() / 2];
  }
  // Peel from the boundary inward: never opens a hole inside the mesh, and
  // only triangles near the hull are affected, which keeps the topology local.
  auto edge_key = [](int a, int b) { return std::pair<int, int>(std::min(a, b), std::max(a, b)); };
  for (bool changed = true; changed;) {
    changed = false;
    std::map<std::pair<int, int>, int> count;
    for (size_t k = 0; k < tris.size(); ++k)
      if (keep[k])
        for (int e = 0; e < 3; ++e) count[edge_key(tris[k][e], tris[k][(e + 1) % 3])]++;
    for (size_t k = 0; k < tris.size(); ++k) {
      if (!keep[k]) continue;
      const Eigen::Vector3i& t = tris[k];
      float len[3];
      int longest = 0;
      for (int e = 0; e < 3; ++e) {
        len[e] = (Q(t[e]) - Q(t[(e + 1) % 3])).norm();
        if (len[e] > len[longest]) longest = e;
      }
      const auto [ang, wide] = angle_range_deg(Q(t[0]), Q(t[1]), Q(t[2]));
      bool drop = false;
      int boundary_edges = 0;
      for (int e = 0; e < 3; ++e) {
        if (count[edge_key(t[e], t[(e + 1) % 3])] != 1) continue;  // interior edge
        ++boundary_edges;
        if (median > 0 && len[e] > options.max_edge_factor * median) drop = true;
        // A hull sliver: flat against its boundary edge (which is its longest),
        // thin at a corner or obtuse over the edge's middle.
        if (e == longest && (ang < options.min_angle_deg || wide > options.max_angle_deg))
          drop = true;
      }
      // An ear (two boundary edges) that is a sliver: its apex sticks out.
      if (boundary_edges >= 2 && ang < options.min_angle_deg) drop = true;
      if (drop) keep[k] = 0, changed = true;
    }
  }

  CoarseTopology topo;
  topo.mean_px = mean_px;
  topo.image_size = options.image_size;
  topo.ray_smoothing = options.ray_smoothing;
  topo.ray_base = options.ray_base;
  int n = static_cast<int>(std::count(keep.begin(), keep.end(), 1));
  topo.triangles.resize(n, 3);
  topo.used = ValidMask::Constant(L, false);
  int r = 0;
  for (size_t k = 0; k < tris.size(); ++k) {
    if (!keep[k]) continue;
    topo.triangles.row(r++) = tris[k].transpose();
    for (int e = 0; e < 3; ++e) topo.used(tris[k][e]) = true;
  }
  if (n == 0)
    throw Error(
        "coarse topology: every triangle was removed as off the face or a sliver; "
        "check the landmarks and the coverage mask.");
  // Place the used landmarks' bounding box in the R x R image with a margin.
  Eigen::Vector2f ulo = Eigen::Vector2f::Constant(1e30f), uhi = Eigen::Vector2f::Constant(-1e30f);
  for (int i = 0; i < L; ++i) {
    if (!topo.used(i)) continue;
    ulo = ulo.cwiseMin(P(i));
    uhi = uhi.cwiseMax(P(i));
  }
  const float R = static_cast<float>(options.image_size);
  const float free_span = R * (1.f - 2.f * options.margin_fraction);
  const Eigen::Vector2f span = (uhi - ulo).cwiseMax(1e-6f);
  if (options.placement == TopologyOptions::Placement::Uniform)
    topo.img_scale = Eigen::Vector2f::Constant(free_span / span.maxCoeff());
  else
    topo.img_scale = Eigen::Vector2f(free_span / span.x(), free_span / span.y());
  topo.img_offset = Eigen::Vector2f::Constant(R / 2) - topo.img_scale.cwiseProduct((ulo + uhi) / 2);
  topo.mean_img.resize(L, 2);
  for (int i = 0; i < L; ++i)
    topo.mean_img.row(i) = (P(i).cwiseProduct(topo.img_scale) + topo.img_offset).transpose();
  return topo;
}

int flip_to_surface(CoarseTopology& topology, const std::vector<MatX3f>& surface,
                    const SurfaceFlipOptions& options) {
  const int V = topology.num_landmarks();
  for (std::size_t s = 0; s < surface.size(); ++s)
    if (surface[s].rows() != V)
      throw Error("flip_to_surface: surface " + std::to_string(s) + " has " +
                  std::to_string(surface[s].rows()) + " vertices, the topology " +
                  std::to_string(V));
  if (surface.empty() || topology.triangles.rows() == 0) return 0;
  auto img = [&](int i) { return Eigen::Vector2f(topology.mean_img.row(i).transpose()); };
  // The angle at o in the 3D triangle (o, p, q) of frame X, deg.
  auto angle_at = [&](const MatX3f& X, int o, int p, int q) {
    const Eigen::Vector3f u = X.row(p) - X.row(o), v = X.row(q) - X.row(o);
    return u.norm() > 0 && v.norm() > 0 ? angle_deg(u, v) : 180.f;
  };
  // The median over the frames of the angles opposite edge (a, b), at c and
  // d: an edge is flipped where it fails on the face in most frames (the
  // widest openings' filled landmarks are guesses, and a few frames must not
  // decide).
  std::vector<float> sums(surface.size());
  auto opposite_angles = [&](int a, int b, int c, int d) {
    for (std::size_t f = 0; f < surface.size(); ++f)
      sums[f] = angle_at(surface[f], c, a, b) + angle_at(surface[f], d, b, a);
    const std::size_t m = sums.size() / 2;
    std::nth_element(sums.begin(), sums.begin() + static_cast<std::ptrdiff_t>(m), sums.end());
    return sums[m];
  };
  std::vector<Eigen::Vector3i> tris(static_cast<std::size_t>(topology.triangles.rows()));
  for (std::size_t t = 0; t < tris.size(); ++t)
    tris[t] = topology.triangles.row(static_cast<Eigen::Index>(t)).transpose();
  // The image's orientation of the triangles (all share it).
  float sign = 0;
  for (const auto& t : tris) {
    const float a = cross2(img(t[1]) - img(t[0]), img(t[2]) - img(t[0]));
    if (a != 0) {
      sign = a > 0 ? 1.f : -1.f;
      break;
    }
  }
  if (sign == 0) return 0;
  auto valid_in_image = [&](int a, int b, int c) {
    if (sign * cross2(img(b) - img(a), img(c) - img(a)) <= 0) return false;
    return angle_range_deg(img(a), img(b), img(c)).first >= options.min_image_angle_deg;
  };
  int flips = 0;
  // A bound on the flips, never reached in practice: each one makes the
  // mesh more Delaunay on the median face.
  const int max_flips = 4 * static_cast<int>(tris.size());
  while (flips < max_flips) {
    // Interior edges: directed edge (a, b) of triangle t -> t.
    std::map<std::pair<int, int>, int> directed;
    for (std::size_t t = 0; t < tris.size(); ++t)
      for (int e = 0; e < 3; ++e)
        directed[{tris[t][e], tris[t][(e + 1) % 3]}] = static_cast<int>(t);
    float worst = 180.f + options.min_gain_deg;
    int best_t1 = -1, best_t2 = -1, best_e1 = 0, best_e2 = 0;
    for (const auto& [edge, t1] : directed) {
      const auto [a, b] = edge;
      if (a > b) continue;  // each undirected edge once
      const auto it = directed.find({b, a});
      if (it == directed.end()) continue;  // on the boundary
      const int t2 = it->second;
      int e1 = 0, e2 = 0;
      while (tris[static_cast<std::size_t>(t1)][e1] != a) ++e1;
      while (tris[static_cast<std::size_t>(t2)][e2] != b) ++e2;
      const int c = tris[static_cast<std::size_t>(t1)][(e1 + 2) % 3];
      const int d = tris[static_cast<std::size_t>(t2)][(e2 + 2) % 3];
      const float opposite = opposite_angles(a, b, c, d);
      if (opposite <= worst) continue;
      // The new triangles (a, d, c) and (d, b, c) must be faces in the image.
      if (!valid_in_image(a, d, c) || !valid_in_image(d, b, c)) continue;
      // ... and the new edge (c, d) must not fail badly in any frame.
      bool fails = false;
      for (const MatX3f& X : surface)
        fails = fails || angle_at(X, a, d, c) + angle_at(X, b, c, d) > 180.f + options.max_new_deg;
      if (fails) continue;
      worst = opposite;
      best_t1 = t1, best_t2 = t2, best_e1 = e1, best_e2 = e2;
    }
    if (best_t1 < 0) break;
    Eigen::Vector3i& T1 = tris[static_cast<std::size_t>(best_t1)];
    Eigen::Vector3i& T2 = tris[static_cast<std::size_t>(best_t2)];
    const int a = T1[best_e1], b = T1[(best_e1 + 1) % 3], c = T1[(best_e1 + 2) % 3];
    const int d = T2[(best_e2 + 2) % 3];
    T1 = Eigen::Vector3i(a, d, c);
    T2 = Eigen::Vector3i(d, b, c);
    ++flips;
  }
  if (flips == 0) return 0;
  canonical_order(tris);
  for (std::size_t t = 0; t < tris.size(); ++t)
    topology.triangles.row(static_cast<Eigen::Index>(t)) = tris[t].transpose();
  return flips;
}

std::vector<std::vector<int>> vertex_rings(const MatX3i& triangles, int num_vertices) {
  std::vector<std::vector<int>> ring(static_cast<std::size_t>(num_vertices));
  for (Eigen::Index t = 0; t < triangles.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      auto& r = ring[static_cast<std::size_t>(triangles(t, k))];
      for (int j = 1; j < 3; ++j) {
        const int u = triangles(t, (k + j) % 3);
        if (std::find(r.begin(), r.end(), u) == r.end()) r.push_back(u);
      }
    }
  for (auto& r : ring) std::sort(r.begin(), r.end());
  return ring;
}

bool predict_from_ring(const MatX2f& mean_px, const MatX2f& px, const std::vector<int>& ring, int i,
                       Eigen::Vector2f& out) {
  if (ring.size() < 3) return false;
  const MatX2f& M = mean_px;
  Eigen::MatrixXd A(static_cast<Eigen::Index>(ring.size()), 3);
  Eigen::MatrixXd B(static_cast<Eigen::Index>(ring.size()), 2);
  for (std::size_t k = 0; k < ring.size(); ++k) {
    const Eigen::Index row = static_cast<Eigen::Index>(k);
    A(row, 0) = M(ring[k], 0) - M(i, 0);
    A(row, 1) = M(ring[k], 1) - M(i, 1);
    A(row, 2) = 1.0;
    B(row, 0) = px(ring[k], 0);
    B(row, 1) = px(ring[k], 1);
  }
  const Eigen::Matrix3d AtA = A.transpose() * A;
  if (std::abs(AtA.determinant()) < 1e-9 * std::pow(AtA.trace(), 3)) return false;  // a line
  const Eigen::MatrixXd X = AtA.ldlt().solve(A.transpose() * B);                    // 3 x 2
  out = Eigen::Vector2f(static_cast<float>(X(2, 0)), static_cast<float>(X(2, 1)));
  return true;  // the map at the vertex's own mean position
}

int unfold_coarse_frame(MatX2f& px, const CoarseTopology& topology,
                        const std::vector<char>& movable, float min_area_fraction, int rounds,
                        std::vector<int>* left) {
  const MatX3i& T = topology.triangles;
  const MatX2f& M = topology.mean_px;
  const Eigen::Index L = M.rows();
  if (px.rows() != L || static_cast<Eigen::Index>(movable.size()) != L)
    throw Error("unfold coarse frame: " + std::to_string(px.rows()) + " positions and " +
                std::to_string(movable.size()) + " flags for " + std::to_string(L) + " landmarks");
  auto area = [](const MatX2f& P, int a, int b, int c) {
    return cross2(P.row(b).transpose() - P.row(a).transpose(),
                  P.row(c).transpose() - P.row(a).transpose());
  };
  const std::vector<std::vector<int>> ring = vertex_rings(T, static_cast<int>(L));
  // How folded a configuration is: the folded triangles, and how far below
  // the bound they are (fractions of their mean area), to break ties.
  auto badness = [&](const MatX2f& P, std::vector<char>& folded) {
    std::pair<int, double> b{0, 0.0};
    for (Eigen::Index t = 0; t < T.rows(); ++t) {
      const float a0 = area(M, T(t, 0), T(t, 1), T(t, 2));
      const float f = a0 == 0.f ? 1.f : area(P, T(t, 0), T(t, 1), T(t, 2)) / a0;
      const bool bad = f < min_area_fraction;
      folded[static_cast<std::size_t>(t)] = bad;
      if (bad) ++b.first, b.second += min_area_fraction - f;
    }
    return b;
  };
  // Each moved corner where the least-squares affine map of its ring (mean
  // shape -> frame) puts it. (The ring's matched members alone, tried: more
  // folds left on seeds 7501 and 7601.)
  auto by_ring = [&](const MatX2f& P, int i, Eigen::Vector2f& out) {
    return predict_from_ring(M, P, ring[static_cast<std::size_t>(i)], i, out);
  };
  std::vector<char> folded;
  const int n = unfold_rounds(px, T, movable, badness, {by_ring}, rounds, folded);
  if (left) {
    left->clear();
    for (Eigen::Index t = 0; t < T.rows(); ++t)
      if (folded[static_cast<std::size_t>(t)]) left->push_back(static_cast<int>(t));
  }
  return n;
}

int unfold_rounds(MatX2f& px, const MatX3i& T, const std::vector<char>& movable,
                  const UnfoldBadness& badness, const std::vector<UnfoldProposal>& proposals,
                  int rounds, std::vector<char>& bad) {
  const Eigen::Index L = px.rows();
  bad.assign(static_cast<std::size_t>(T.rows()), 0);
  std::pair<int, double> best = badness(px, bad);
  std::vector<char> next_bad(bad.size()), pick_bad(bad.size());
  for (int round = 0; round < rounds && best.first > 0; ++round) {
    // The movable corners of the bad triangles.
    std::vector<char> move(static_cast<std::size_t>(L), 0);
    for (Eigen::Index t = 0; t < T.rows(); ++t)
      if (bad[static_cast<std::size_t>(t)])
        for (int k = 0; k < 3; ++k)
          if (movable[static_cast<std::size_t>(T(t, k))])
            move[static_cast<std::size_t>(T(t, k))] = 1;
    MatX2f pick;
    std::pair<int, double> pick_b = best;
    for (const UnfoldProposal& propose : proposals) {
      MatX2f next = px;
      bool moved = false;
      for (Eigen::Index i = 0; i < L; ++i) {
        Eigen::Vector2f p;
        if (!move[static_cast<std::size_t>(i)] || !propose(px, static_cast<int>(i), p)) continue;
        next.row(i) = p.transpose();
        moved = true;
      }
      if (!moved) continue;  // the frame as it is: no better
      const std::pair<int, double> b = badness(next, next_bad);
      if (b < pick_b) pick_b = b, pick = std::move(next), pick_bad.swap(next_bad);
    }
    if (pick.size() == 0) break;
    px = std::move(pick);
    bad.swap(pick_bad);
    best = pick_b;
  }
  return best.first;
}

CoarseTopology build_coarse_topology(const std::vector<MatX2f>& frames,
                                     const std::vector<ValidMask>& valid,
                                     const TopologyOptions& options) {
  // Landmarks tracked in no frame have no position to triangulate.
  ValidMask ever;
  if (!valid.empty()) {
    ever = ValidMask::Constant(frames.empty() ? 0 : frames[0].rows(), false);
    for (const ValidMask& v : valid) {
      if (v.size() == 0)
        ever.setConstant(true);
      else if (v.size() == ever.size())
        ever = ever || v;
    }
  }
  return triangulate_mean_shape(procrustes_mean(frames, valid, options.procrustes), options, ever);
}

bool barycentric_2d(const Eigen::Vector2f& p, const Eigen::Vector2f& a, const Eigen::Vector2f& b,
                    const Eigen::Vector2f& c, Eigen::Vector3f& out) {
  const double d = static_cast<double>(b.x() - a.x()) * (c.y() - a.y()) -
                   static_cast<double>(c.x() - a.x()) * (b.y() - a.y());
  if (std::abs(d) < 1e-12) return false;
  const double l1 = (static_cast<double>(p.x() - a.x()) * (c.y() - a.y()) -
                     static_cast<double>(c.x() - a.x()) * (p.y() - a.y())) /
                    d;
  const double l2 = (static_cast<double>(b.x() - a.x()) * (p.y() - a.y()) -
                     static_cast<double>(p.x() - a.x()) * (b.y() - a.y())) /
                    d;
  out = Eigen::Vector3f(static_cast<float>(1.0 - l1 - l2), static_cast<float>(l1),
                        static_cast<float>(l2));
  return true;
}

TexelMap rasterise_triangles(const MatX3i& triangles, const MatX2f& pos, int width, int height) {
  TexelMap map;
  map.size = width;
  map.triangle = cv::Mat(height, width, CV_32SC1, cv::Scalar(-1));
  map.barycentric = cv::Mat(height, width, CV_32FC3, cv::Scalar(0, 0, 0));
  constexpr float kEps = -1e-5f;  // texel centres on an edge belong to the first triangle
  for (int t = 0; t < triangles.rows(); ++t) {
    Eigen::Vector2f a = pos.row(triangles(t, 0)).transpose();
    Eigen::Vector2f b = pos.row(triangles(t, 1)).transpose();
    Eigen::Vector2f c = pos.row(triangles(t, 2)).transpose();
    Eigen::Vector3f probe;
    if (!barycentric_2d(a, a, b, c, probe)) continue;  // degenerate: covers no texel
    Eigen::Vector2f lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    int j0 = std::max(0, static_cast<int>(std::floor(lo.x() - 0.5f)));
    int j1 = std::min(width - 1, static_cast<int>(std::ceil(hi.x() - 0.5f)));
    int i0 = std::max(0, static_cast<int>(std::floor(lo.y() - 0.5f)));
    int i1 = std::min(height - 1, static_cast<int>(std::ceil(hi.y() - 0.5f)));
    for (int i = i0; i <= i1; ++i) {
      int* tri_row = map.triangle.ptr<int>(i);
      cv::Vec3f* bar_row = map.barycentric.ptr<cv::Vec3f>(i);
      for (int j = j0; j <= j1; ++j) {
        if (tri_row[j] >= 0) continue;
        Eigen::Vector3f w;
        barycentric_2d({j + 0.5f, i + 0.5f}, a, b, c, w);
        if (w.minCoeff() < kEps) continue;
        w = w.cwiseMax(0.f);
        w /= w.sum();
        tri_row[j] = t;
        bar_row[j] = cv::Vec3f(w[0], w[1], w[2]);
      }
    }
  }
  return map;
}

cv::Mat scan_coverage(const Mesh& scan, int width, int height) {
  cv::Mat cov(height + 2, width + 2, CV_8UC1, cv::Scalar(0));  // 1 px frame for the flood fill
  if (!scan.has_uv()) throw Error("scan coverage: the scan mesh has no texture coordinates.");
  for (Eigen::Index f = 0; f < scan.F.rows(); ++f) {
    cv::Point pts[3];
    float lo = 1e30f, hi = -1e30f;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector2f uv = scan.UV.row(scan.FUV(f, k)).transpose();
      float x = uv.x() * width, y = (1.f - uv.y()) * height;
      lo = std::min(lo, x), hi = std::max(hi, x);
      pts[k] = cv::Point(static_cast<int>(std::lround(x * 16)) + 16,
                         static_cast<int>(std::lround(y * 16)) + 16);
    }
    if (hi - lo > 0.5f * width) continue;  // across the seam
    cv::fillConvexPoly(cov, pts, 3, cv::Scalar(255), cv::LINE_8, 4);
  }
  // Holes: whatever the outside cannot reach is inside the face.
  cv::Mat outside = cov.clone();
  cv::floodFill(outside, cv::Point(0, 0), cv::Scalar(128));
  cv::Mat filled = outside != 128;
  return filled(cv::Rect(1, 1, width, height)).clone();
}

TexelMap build_texel_map(const CoarseTopology& topology) {
  return rasterise_triangles(topology.triangles, topology.mean_img, topology.image_size,
                             topology.image_size);
}

}  // namespace hf::geom
