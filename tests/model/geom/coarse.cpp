#include "model/geom/coarse.h"

#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "model/core/error.h"
#include "tests/model/geom/fixtures.h"

using namespace hf;
using namespace hf::geom;

namespace {

MatX2f transform(const MatX2f& p, float s, float angle, Eigen::Vector2f t) {
  Eigen::Matrix2f R;
  R << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  MatX2f out(p.rows(), 2);
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    out.row(i) = (s * R * p.row(i).transpose() + t).transpose();
  return out;
}

std::set<std::array<int, 3>> triangle_set(const MatX3i& T) {
  std::set<std::array<int, 3>> s;
  for (Eigen::Index t = 0; t < T.rows(); ++t) s.insert({T(t, 0), T(t, 1), T(t, 2)});
  return s;
}

float cross_px(const MatX2f& P, int a, int b, int c) {
  Eigen::Vector2f u = P.row(b) - P.row(a), v = P.row(c) - P.row(a);
  return u.x() * v.y() - u.y() * v.x();
}

}  // namespace

TEST_CASE("procrustes: the mean of similarity-transformed copies is the shape in frame 0's pose",
          "[geom][coarse]") {
  MatX2f base = test::jittered_disc(50, 12, 3, 1);
  std::vector<MatX2f> frames;
  frames.push_back(transform(base, 2.f, 0.1f, {256, 250}));
  frames.push_back(transform(base, 2.2f, -0.05f, {240, 260}));
  frames.push_back(transform(base, 1.9f, 0.2f, {270, 245}));
  MatX2f mean = procrustes_mean(frames);
  REQUIRE(mean.rows() == base.rows());
  CHECK((mean - frames[0]).cwiseAbs().maxCoeff() < 1e-3f);
}

TEST_CASE("procrustes: lost landmarks do not bias the mean", "[geom][coarse]") {
  MatX2f base = test::jittered_disc(50, 12, 3, 2);
  const Eigen::Index L = base.rows();
  std::vector<MatX2f> frames;
  std::vector<ValidMask> valid;
  std::mt19937 rng(3);
  for (int f = 0; f < 6; ++f) {
    MatX2f p = transform(base, 2.f + 0.05f * f, 0.03f * f, {250.f + f, 250.f - 2 * f});
    ValidMask v = ValidMask::Constant(L, true);
    if (f > 0)
      for (int k = 0; k < 4; ++k) {
        Eigen::Index i = rng() % L;
        v(i) = false;
        p.row(i) << -1000.f, 5000.f;  // garbage where lost
      }
    frames.push_back(p);
    valid.push_back(v);
  }
  MatX2f mean = procrustes_mean(frames, valid);
  CHECK((mean - frames[0]).cwiseAbs().maxCoeff() < 1e-3f);
}

TEST_CASE("procrustes: frames of different landmark counts are an error", "[geom][coarse]") {
  std::vector<MatX2f> frames{MatX2f::Zero(5, 2), MatX2f::Zero(6, 2)};
  CHECK_THROWS_AS(procrustes_mean(frames), hf::Error);
  CHECK_THROWS_AS(procrustes_mean({}), hf::Error);
}

namespace {

// Whether every triangle's circumcircle in the plane of P is empty of the other
// points (Delaunay there); counts the violations.
int delaunay_violations(const MatX2f& P, const MatX3i& T) {
  int bad = 0;
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    Eigen::Vector2d a = P.row(T(t, 0)).cast<double>(), b = P.row(T(t, 1)).cast<double>(),
                    c = P.row(T(t, 2)).cast<double>();
    double d = 2 * (a.x() * (b.y() - c.y()) + b.x() * (c.y() - a.y()) + c.x() * (a.y() - b.y()));
    Eigen::Vector2d o((a.squaredNorm() * (b.y() - c.y()) + b.squaredNorm() * (c.y() - a.y()) +
                       c.squaredNorm() * (a.y() - b.y())) /
                          d,
                      (a.squaredNorm() * (c.x() - b.x()) + b.squaredNorm() * (a.x() - c.x()) +
                       c.squaredNorm() * (b.x() - a.x())) /
                          d);
    double r = (a - o).norm();
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      if (i == T(t, 0) || i == T(t, 1) || i == T(t, 2)) continue;
      bad += (P.row(i).cast<double>().transpose() - o).norm() <= r * (1 - 1e-5);
    }
  }
  return bad;
}

}  // namespace

TEST_CASE("coarse topology: Delaunay, consistently oriented, placed in the image with a margin",
          "[geom][coarse]") {
  // Narrow like a face in a cylindrical texture: half as wide as tall.
  MatX2f px = test::jittered_disc(100, 20, 5, 4);
  px.col(0) *= 0.5f;
  px.array() += 300.f;
  TopologyOptions opt;
  opt.image_size = 256;
  CoarseTopology topo = triangulate_mean_shape(px, opt);
  REQUIRE(topo.num_triangles() > 30);
  const MatX3i& T = topo.triangles;
  std::map<std::pair<int, int>, int> edges;
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    CHECK(cross_px(px, T(t, 0), T(t, 1), T(t, 2)) < 0);
    for (int e = 0; e < 3; ++e) {
      // Consistent orientation: each directed edge appears once.
      CHECK(++edges[{T(t, e), T(t, (e + 1) % 3)}] == 1);
    }
  }
  // Delaunay in the image (Fill stretches x twice as much as y), not in the texture.
  CHECK(delaunay_violations(topo.mean_img, T) == 0);
  CHECK(delaunay_violations(px, T) > 0);
  for (Eigen::Index i = 0; i < px.rows(); ++i) CHECK(topo.used(i));
  const float m = opt.margin_fraction * opt.image_size;
  CHECK(topo.mean_img.minCoeff() >= m - 1e-3f);
  CHECK(topo.mean_img.maxCoeff() <= opt.image_size - m + 1e-3f);
  // Fill (the default): both width and height span the free extent.
  Eigen::Vector2f span = topo.mean_img.colwise().maxCoeff() - topo.mean_img.colwise().minCoeff();
  CHECK(span.x() == Approx(opt.image_size - 2 * m).margin(1e-2));
  CHECK(span.y() == Approx(opt.image_size - 2 * m).margin(1e-2));
  // Uniform keeps the aspect: one of them does, with a single scale, and the
  // image is the texture scaled, so Delaunay in both.
  opt.placement = TopologyOptions::Placement::Uniform;
  CoarseTopology uni = triangulate_mean_shape(px, opt);
  span = uni.mean_img.colwise().maxCoeff() - uni.mean_img.colwise().minCoeff();
  CHECK(span.maxCoeff() == Approx(opt.image_size - 2 * m).margin(1e-2));
  CHECK(uni.img_scale.x() == uni.img_scale.y());
  CHECK(delaunay_violations(px, uni.triangles) == 0);
  CHECK(delaunay_violations(uni.mean_img, uni.triangles) == 0);
}

TEST_CASE("coarse topology: edges flipped to the face's Delaunay where the texture foreshortens it",
          "[geom][coarse]") {
  // The lower half of the face stands 4 times taller than the texture shows
  // it (a chin's underside seen from the cylinder's axis): the image's
  // Delaunay triangles there are obtuse slivers on the face.
  MatX2f px = test::jittered_disc(100, 20, 5, 4);
  px.array() += 300.f;
  TopologyOptions opt;
  opt.image_size = 256;
  opt.placement = TopologyOptions::Placement::Uniform;
  const CoarseTopology before = triangulate_mean_shape(px, opt);
  const float cy = 300.f;
  MatX2f face = px;  // the face, flat, in mm
  for (Eigen::Index i = 0; i < px.rows(); ++i)
    if (px(i, 1) > cy) face(i, 1) = cy + 4.f * (px(i, 1) - cy);
  MatX3f surface = MatX3f::Zero(px.rows(), 3);
  surface.leftCols(2) = face;
  // The largest sum of the two angles opposite an interior edge, on the face
  // (more than 180 degrees: not Delaunay there).
  // Over the edges of T not in `old` (all when it is empty), in the plane P.
  auto worst_opposite_in = [&](const MatX3i& T, const MatX2f& P, const MatX3i& old) {
    std::set<std::pair<int, int>> kept;
    for (Eigen::Index t = 0; t < old.rows(); ++t)
      for (int e = 0; e < 3; ++e)
        kept.insert(
            {std::min(old(t, e), old(t, (e + 1) % 3)), std::max(old(t, e), old(t, (e + 1) % 3))});
    std::map<std::pair<int, int>, int> apex;  // directed edge -> the third corner
    for (Eigen::Index t = 0; t < T.rows(); ++t)
      for (int e = 0; e < 3; ++e) apex[{T(t, e), T(t, (e + 1) % 3)}] = T(t, (e + 2) % 3);
    auto angle = [&](int o, int p, int q) {
      const Eigen::Vector2f u = P.row(p) - P.row(o), v = P.row(q) - P.row(o);
      return std::acos(u.normalized().dot(v.normalized())) * 57.29578f;
    };
    float worst = 0;
    for (const auto& [e, c] : apex)
      if (const auto it = apex.find({e.second, e.first});
          it != apex.end() &&
          !kept.count({std::min(e.first, e.second), std::max(e.first, e.second)}))
        worst = std::max(worst, angle(c, e.first, e.second) + angle(it->second, e.first, e.second));
    return worst;
  };
  auto worst_opposite = [&](const MatX3i& T) { return worst_opposite_in(T, face, MatX3i()); };
  REQUIRE(delaunay_violations(face, before.triangles) > 10);
  REQUIRE(worst_opposite(before.triangles) > 240.f);

  CoarseTopology topo = before;
  const int flips = flip_to_surface(topo, {surface});
  CHECK(flips > 10);
  // Still a triangulation of the same landmarks, oriented as before, every
  // triangle a face in the image.
  REQUIRE(topo.num_triangles() == before.num_triangles());
  CHECK((topo.used.array() == before.used.array()).all());
  std::map<std::pair<int, int>, int> edges;
  for (Eigen::Index t = 0; t < topo.triangles.rows(); ++t) {
    const MatX3i& T = topo.triangles;
    CHECK(cross_px(topo.mean_img, T(t, 0), T(t, 1), T(t, 2)) < 0);
    for (int e = 0; e < 3; ++e) CHECK(++edges[{T(t, e), T(t, (e + 1) % 3)}] == 1);
  }
  // No edge left whose opposite angles sum to more than 180 + 20 degrees
  // (the default's margin), and with a margin of 5 degrees, nearly Delaunay.
  CHECK(worst_opposite(topo.triangles) <= 200.f + 1e-3f);
  CoarseTopology finer = before;
  SurfaceFlipOptions fine;
  fine.min_gain_deg = 5.f;
  CHECK(flip_to_surface(finer, {surface}, fine) > flips);
  CHECK(worst_opposite(finer.triangles) <= 185.f + 1e-3f);
  // A frame where the edges are fine does not outvote two where they fail
  // (the median decides)...
  MatX3f image = MatX3f::Zero(px.rows(), 3);
  image.leftCols(2) = px;
  CoarseTopology voted = before;
  CHECK(flip_to_surface(voted, {image, surface, image}) == 0);
  // ... but no edge is made that fails by more than 40 degrees in any frame:
  // in the image's own plane some of the face's edges would, and only the
  // others are flipped.
  voted = before;
  const int agreed = flip_to_surface(voted, {surface, image, surface});
  CHECK(agreed > 0);
  CHECK(agreed < flips);
  CHECK(worst_opposite_in(voted.triangles, px, before.triangles) <= 220.f + 1e-3f);
  CHECK(worst_opposite_in(topo.triangles, px, before.triangles) > 220.f);
  // The upper half, where the image is the face, is left alone.
  const auto upper = [&](const MatX3i& T) {
    std::set<std::array<int, 3>> out;
    for (Eigen::Index t = 0; t < T.rows(); ++t)
      if (px(T(t, 0), 1) < cy - 25 && px(T(t, 1), 1) < cy - 25 && px(T(t, 2), 1) < cy - 25)
        out.insert({T(t, 0), T(t, 1), T(t, 2)});
    return out;
  };
  CHECK(!upper(before.triangles).empty());
  CHECK(upper(topo.triangles) == upper(before.triangles));

  // Where the image is the face everywhere, nothing flips.
  CoarseTopology same = before;
  CHECK(flip_to_surface(same, {image}) == 0);
  CHECK(same.triangles == before.triangles);
  // A surface of the wrong size is an error.
  CHECK_THROWS_AS(flip_to_surface(same, {MatX3f::Zero(3, 3)}), Error);
}

TEST_CASE("coarse topology: boundary slivers are peeled, the interior is kept", "[geom][coarse]") {
  // A sheared grid plus a bottom row whose odd points sit 1 px inside the
  // line of the even ones: Delaunay puts flat slivers (even, odd, even) on the hull.
  std::vector<Eigen::Vector2f> pts;
  for (int i = 0; i <= 5; ++i)
    for (int j = 0; j <= 6; ++j)
      pts.emplace_back(100.f + 20.f * j + 0.3f * i, 100.f + 20.f * i + 0.2f * j);
  const int first = static_cast<int>(pts.size());
  for (int j = 0; j <= 6; ++j) pts.emplace_back(101.f + 20.f * j, 216.f - (j % 2 ? 1.f : 0.f));
  MatX2f px(static_cast<Eigen::Index>(pts.size()), 2);
  for (size_t i = 0; i < pts.size(); ++i) px.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  TopologyOptions keep_all;
  keep_all.min_angle_deg = 0;
  keep_all.max_angle_deg = 180;
  keep_all.max_edge_factor = 1e9f;
  auto all = triangle_set(triangulate_mean_shape(px, keep_all).triangles);
  CoarseTopology topo = triangulate_mean_shape(px);
  auto kept = triangle_set(topo.triangles);
  std::vector<std::array<int, 3>> removed;
  for (const auto& t : all)
    if (!kept.count(t)) removed.push_back(t);
  for (const auto& t : kept) CHECK(all.count(t));
  // Angles in the image, where the triangulation is made and judged.
  const MatX2f& img = topo.mean_img;
  auto angles = [&](const std::array<int, 3>& t) {
    float lo = 180, hi = 0;
    for (int e = 0; e < 3; ++e) {
      Eigen::Vector2f u = img.row(t[(e + 1) % 3]) - img.row(t[e]),
                      v = img.row(t[(e + 2) % 3]) - img.row(t[e]);
      const float a = std::acos(u.dot(v) / (u.norm() * v.norm())) * 57.2958f;
      lo = std::min(lo, a);
      hi = std::max(hi, a);
    }
    return std::pair<float, float>(lo, hi);
  };
  auto min_angle = [&](const std::array<int, 3>& t) { return angles(t).first; };
  // The flat (even, odd, even) triangles of the bottom row are among the removed.
  int bottom_slivers = 0;
  for (const auto& t : removed) {
    CHECK((min_angle(t) < 12.f || angles(t).second > 135.f));
    int odd = 0, even = 0;
    for (int v : t)
      if (v >= first) ((v - first) % 2 ? odd : even)++;
    bottom_slivers += odd == 1 && even == 2;
  }
  CHECK(bottom_slivers >= 1);
  CHECK(removed.size() <= 5);
  for (Eigen::Index i = 0; i < px.rows(); ++i) CHECK(topo.used(i));
  // No sliver is left on the boundary.
  std::map<std::pair<int, int>, int> count;
  for (const auto& t : kept)
    for (int e = 0; e < 3; ++e)
      count[{std::min(t[e], t[(e + 1) % 3]), std::max(t[e], t[(e + 1) % 3])}]++;
  for (const auto& t : kept) {
    bool boundary = false;
    for (int e = 0; e < 3; ++e)
      boundary |= count[{std::min(t[e], t[(e + 1) % 3]), std::max(t[e], t[(e + 1) % 3])}] == 1;
    if (boundary) CHECK(min_angle(t) >= 12.f);
  }
}

TEST_CASE("coarse topology: triangles off the coverage mask are removed", "[geom][coarse]") {
  MatX2f px = test::jittered_disc(100, 20, 5, 5).array() + 150.f;
  CoarseTopology full = triangulate_mean_shape(px);
  TopologyOptions opt;
  opt.coverage = cv::Mat(300, 300, CV_8UC1, cv::Scalar(255));
  cv::rectangle(opt.coverage, cv::Rect(120, 120, 60, 60), cv::Scalar(0), cv::FILLED);  // a "mouth"
  CoarseTopology cut = triangulate_mean_shape(px, opt);
  int removed = 0;
  auto cut_set = triangle_set(cut.triangles);
  for (Eigen::Index t = 0; t < full.triangles.rows(); ++t) {
    Eigen::Vector2f c =
        (px.row(full.triangles(t, 0)) + px.row(full.triangles(t, 1)) + px.row(full.triangles(t, 2)))
            .transpose() /
        3.f;
    bool inside = c.x() >= 120 && c.x() < 180 && c.y() >= 120 && c.y() < 180;
    bool kept =
        cut_set.count({full.triangles(t, 0), full.triangles(t, 1), full.triangles(t, 2)}) > 0;
    CHECK(kept == !inside);
    removed += inside;
  }
  CHECK(removed >= 4);
}

namespace {

std::vector<MatX2f> noisy_frames(const MatX2f& shape, const std::vector<int>& ids) {
  // Several frames with a per-landmark wobble (keyed by the landmark's id, so
  // the same landmark moves the same way whatever the list), so the
  // Procrustes mean moves a little too.
  std::vector<MatX2f> frames;
  for (int f = 0; f < 4; ++f) {
    MatX2f p = transform(shape, 1.f + 0.02f * f, 0.01f * f, {3.f * f, -2.f * f});
    for (Eigen::Index i = 0; i < p.rows(); ++i) {
      p(i, 0) += 0.2f * std::sin(1.3f * ids[i] + f);
      p(i, 1) += 0.2f * std::cos(0.7f * ids[i] + f);
    }
    frames.push_back(p);
  }
  return frames;
}

// Every triangle of `a` (ids via a_ids) well away from `where` is in `b`.
void check_local_change(const CoarseTopology& a, const std::vector<int>& a_ids,
                        const CoarseTopology& b, const std::vector<int>& b_ids, const MatX2f& a_px,
                        const Eigen::Vector2f& where) {
  std::set<std::array<int, 3>> bs;
  for (Eigen::Index t = 0; t < b.triangles.rows(); ++t) {
    std::array<int, 3> k{b_ids[b.triangles(t, 0)], b_ids[b.triangles(t, 1)],
                         b_ids[b.triangles(t, 2)]};
    std::rotate(k.begin(), std::min_element(k.begin(), k.end()), k.end());
    bs.insert(k);
  }
  int far = 0, near_changed = 0, kept = 0;
  for (Eigen::Index t = 0; t < a.triangles.rows(); ++t) {
    std::array<int, 3> k{a_ids[a.triangles(t, 0)], a_ids[a.triangles(t, 1)],
                         a_ids[a.triangles(t, 2)]};
    std::rotate(k.begin(), std::min_element(k.begin(), k.end()), k.end());
    Eigen::Vector2f c = Eigen::Vector2f::Zero();
    for (int e = 0; e < 3; ++e) c += a_px.row(a.triangles(t, e)).transpose() / 3.f;
    bool in_b = bs.count(k) > 0;
    kept += in_b;
    if ((c - where).norm() > 45.f) {
      ++far;
      CHECK(in_b);
    } else {
      near_changed += !in_b;
    }
  }
  CHECK(far > 30);
  CHECK(near_changed > 0);
  CHECK(a.triangles.rows() - kept < 12);
}

}  // namespace

TEST_CASE("coarse topology: adding or removing a landmark changes only triangles near it",
          "[geom][coarse]") {
  MatX2f base = test::jittered_disc(100, 16, 4, 6).array() + 200.f;
  const int L = static_cast<int>(base.rows());
  std::vector<int> ids(L);
  for (int i = 0; i < L; ++i) ids[i] = i;
  CoarseTopology before = build_coarse_topology(noisy_frames(base, ids));

  SECTION("adding") {
    const Eigen::Vector2f added(207.f, 195.f);
    MatX2f more(L + 1, 2);
    more.topRows(L) = base;
    more.row(L) = added.transpose();
    std::vector<int> more_ids = ids;
    more_ids.push_back(L);
    CoarseTopology after = build_coarse_topology(noisy_frames(more, more_ids));
    check_local_change(before, ids, after, more_ids, base, added);
    CHECK(after.used(L));
  }
  SECTION("removing") {
    // The landmark nearest the centre goes; the others keep their ids.
    int r = 0;
    for (int i = 0; i < L; ++i)
      if ((base.row(i).array() - 200.f).matrix().norm() <
          (base.row(r).array() - 200.f).matrix().norm())
        r = i;
    MatX2f fewer(L - 1, 2);
    std::vector<int> fewer_ids;
    for (int i = 0, k = 0; i < L; ++i)
      if (i != r) fewer.row(k++) = base.row(i), fewer_ids.push_back(i);
    CoarseTopology after = build_coarse_topology(noisy_frames(fewer, fewer_ids));
    check_local_change(before, ids, after, fewer_ids, base, base.row(r).transpose());
  }
}

TEST_CASE("texel map: every texel centre inside the mesh knows its triangle and barycentrics",
          "[geom][texelmap]") {
  MatX2f px = test::jittered_disc(100, 25, 5, 9).array() + 150.f;
  TopologyOptions opt;
  opt.image_size = 128;
  CoarseTopology topo = triangulate_mean_shape(px, opt);
  TexelMap map = build_texel_map(topo);
  REQUIRE(map.size == 128);
  double area = 0;
  for (Eigen::Index t = 0; t < topo.triangles.rows(); ++t)
    area += -0.5 * cross_px(topo.mean_img, topo.triangles(t, 0), topo.triangles(t, 1),
                            topo.triangles(t, 2));
  int inside = 0;
  for (int i = 0; i < 128; ++i)
    for (int j = 0; j < 128; ++j) {
      int t = map.triangle.at<int>(i, j);
      if (t < 0) continue;
      ++inside;
      cv::Vec3f b = map.barycentric.at<cv::Vec3f>(i, j);
      CHECK(b[0] + b[1] + b[2] == Approx(1.f).margin(1e-5));
      Eigen::Vector2f p = Eigen::Vector2f::Zero();
      for (int k = 0; k < 3; ++k) {
        CHECK(b[k] >= 0.f);
        p += b[k] * topo.mean_img.row(topo.triangles(t, k)).transpose();
      }
      CHECK((p - Eigen::Vector2f(j + 0.5f, i + 0.5f)).norm() < 1e-3f);
    }
  // The texel count is the mesh area, up to the boundary texels.
  CHECK(std::abs(inside - area) < 0.02 * area);
  CHECK(map.triangle.at<int>(0, 0) == -1);
}

TEST_CASE("scan coverage: the scan's texture footprint with its inner holes filled",
          "[geom][coarse]") {
  test::OrthoUV ortho;
  ortho.size = 256;
  auto hole = [](float x, float y) { return x * x + y * y < 100.f; };
  Mesh scan = test::height_field_mesh([](float, float) { return 0.f; }, 30, 1.f, ortho, hole);
  cv::Mat cov = scan_coverage(scan, 256, 256);
  // [-30, 30] mm of the [-60, 60] mm texture: the middle half, 128 x 128 px.
  CHECK(std::abs(cv::countNonZero(cov) - 128 * 128) < 2 * 128 * 2);
  CHECK(cov.at<uint8_t>(128, 128) == 255);  // the hole is inside
  CHECK(cov.at<uint8_t>(10, 10) == 0);
}

TEST_CASE("coarse topology: filled landmarks that turn triangles over are moved back",
          "[geom][coarse]") {
  MatX2f mean = test::jittered_disc(60, 20, 5, 9).array() + 200.f;
  const CoarseTopology topo = triangulate_mean_shape(mean);
  REQUIRE(topo.num_triangles() > 30);
  // A frame: the mean under an affine map (the face turned and stretched).
  Eigen::Matrix2f A;
  A << 1.1f, 0.2f, -0.1f, 0.9f;
  MatX2f truth(topo.mean_px.rows(), 2);
  for (Eigen::Index i = 0; i < truth.rows(); ++i)
    truth.row(i) = (A * topo.mean_px.row(i).transpose() + Eigen::Vector2f(5.f, -3.f)).transpose();
  // An interior landmark (the one nearest the centre) thrown across its
  // neighbours, as a fill from the wrong neighbours would.
  Eigen::Index mid = 0;
  const Eigen::RowVector2f centre = topo.mean_px.colwise().mean();
  for (Eigen::Index i = 0; i < truth.rows(); ++i)
    if ((topo.mean_px.row(i) - centre).norm() < (topo.mean_px.row(mid) - centre).norm()) mid = i;
  MatX2f px = truth;
  px.row(mid) += Eigen::RowVector2f(60.f, 40.f);
  std::vector<char> movable(static_cast<std::size_t>(px.rows()), 0);
  // Not movable (matched or placed by a person): left as it is, reported.
  MatX2f fixed = px;
  CHECK(unfold_coarse_frame(fixed, topo, movable) > 0);
  CHECK(fixed == px);
  // Filled in this frame: moved back to where its neighbours put it (here
  // exactly its place, the frame being affine), nothing else moves.
  movable[static_cast<std::size_t>(mid)] = 1;
  CHECK(unfold_coarse_frame(px, topo, movable) == 0);
  CHECK((px.row(mid) - truth.row(mid)).norm() < 0.05f);
  for (Eigen::Index i = 0; i < px.rows(); ++i)
    if (i != mid) CHECK(px.row(i) == truth.row(i));
  // A frame with nothing folded is left exactly as it is.
  MatX2f same = truth;
  std::fill(movable.begin(), movable.end(), 1);
  CHECK(unfold_coarse_frame(same, topo, movable) == 0);
  CHECK(same == truth);
  CHECK_THROWS_AS(unfold_coarse_frame(same, topo, std::vector<char>(3, 1)), hf::Error);
}
