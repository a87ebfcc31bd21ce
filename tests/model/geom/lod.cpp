#include "model/geom/lod.h"

#include <catch2/catch.hpp>
#include <map>
#include <set>
#include <tuple>

#include "model/core/error.h"
#include "model/geom/height.h"
#include "model/geom/surface.h"
#include "tests/model/geom/fixtures.h"

using namespace hf;
using namespace hf::geom;

namespace {

CoarseTopology small_topology(int R = 128) {
  TopologyOptions opt;
  opt.image_size = R;
  return triangulate_mean_shape(test::to_pixels(test::jittered_disc(40, 14, 3, 11), {}), opt);
}

std::map<std::pair<int, int>, int> undirected_edges(const MatX3i& F) {
  std::map<std::pair<int, int>, int> e;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      int a = F(f, k), b = F(f, (k + 1) % 3);
      e[{std::min(a, b), std::max(a, b)}]++;
    }
  return e;
}

}  // namespace

TEST_CASE("lod grid: counts, shared edges and no cracks at every level", "[geom][lod]") {
  CoarseTopology topo = small_topology();
  const int T = topo.num_triangles();
  auto coarse_edges = undirected_edges(topo.triangles);
  int V = 0;
  for (Eigen::Index i = 0; i < topo.used.size(); ++i) V += topo.used(i);
  const int E = static_cast<int>(coarse_edges.size());
  int coarse_boundary = 0;
  for (auto& [k, c] : coarse_edges) coarse_boundary += c == 1;
  for (int L : {1, 2, 3, 8}) {
    LodGrid g = build_lod_grid(topo, L);
    CHECK(g.num_faces() == T * L * L);
    CHECK(g.num_points() == V + E * (L - 1) + T * (L - 1) * (L - 2) / 2);
    // Watertight inside: every grid edge has 1 or 2 faces, and exactly the
    // coarse boundary (subdivided) has one.
    auto edges = undirected_edges(g.faces);
    int boundary = 0;
    for (auto& [k, c] : edges) {
      CHECK(c <= 2);
      boundary += c == 1;
    }
    CHECK(boundary == coarse_boundary * L);
    // Orientation is kept: each directed edge once.
    std::set<std::pair<int, int>> directed;
    for (Eigen::Index f = 0; f < g.faces.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        bool fresh = directed.insert(std::make_pair(g.faces(f, k), g.faces(f, (k + 1) % 3))).second;
        CHECK(fresh);
      }
    // The uv is the barycentric image of the owner triangle.
    for (int p = 0; p < g.num_points(); ++p) {
      CHECK(g.bary.row(p).sum() == Approx(1.f).margin(1e-5));
      Eigen::Vector2f x = Eigen::Vector2f::Zero();
      for (int k = 0; k < 3; ++k)
        x += g.bary(p, k) * topo.mean_img.row(topo.triangles(g.triangle(p), k)).transpose();
      CHECK((x / topo.image_size - g.uv.row(p).transpose()).norm() < 1e-5f);
    }
  }
  CHECK_THROWS_AS(build_lod_grid(topo, 0), hf::Error);
  CHECK_THROWS_AS(build_lod_grid(topo, 65), hf::Error);
}

TEST_CASE("lod regeneration: a zero height image gives the subdivided coarse mesh", "[geom][lod]") {
  CoarseTopology topo = small_topology();
  MatX3f shape3d = test::lift_exact(test::jittered_disc(40, 14, 3, 11),
                                    [](float x, float y) { return test::sphere_z(x, y); });
  LodGrid g = build_lod_grid(topo, 4);
  cv::Mat zero(128, 128, CV_32FC1, cv::Scalar(0));
  // Flat triangles: the subdivided coarse mesh itself.
  topo.ray_base = RayBase::Linear;
  Mesh m = regenerate_mesh(g, topo, shape3d, zero);
  REQUIRE(m.num_vertices() == g.num_points());
  REQUIRE(m.has_uv());
  for (int p = 0; p < g.num_points(); ++p) {
    Eigen::Vector3f x = Eigen::Vector3f::Zero();
    for (int k = 0; k < 3; ++k)
      x += g.bary(p, k) * shape3d.row(topo.triangles(g.triangle(p), k)).transpose();
    CHECK((m.V.row(p).transpose() - x).norm() < 1e-4f);
    CHECK(m.UV(p, 1) == Approx(1.f - g.uv(p, 1)));
  }
  // PN triangles: their points, through the corners; the grid's points on a
  // coarse edge, which two triangles share, are one point (no crack), and on
  // this sphere they stand nearer it than the flat triangles.
  topo.ray_base = RayBase::PnTriangles;
  const Mesh pn = regenerate_mesh(g, topo, shape3d, zero);
  const MatX3f N = ray_normals(topo, shape3d);
  double off_flat = 0, off_sphere_flat = 0, off_sphere_pn = 0;
  for (int p = 0; p < g.num_points(); ++p) {
    Eigen::Vector3f P[3], Nk[3], b = g.bary.row(p).transpose();
    for (int k = 0; k < 3; ++k) {
      P[k] = shape3d.row(topo.triangles(g.triangle(p), k)).transpose();
      Nk[k] = N.row(topo.triangles(g.triangle(p), k)).transpose();
    }
    const Eigen::Vector3f x = pn_triangle_point(P, Nk, b);
    CHECK((pn.V.row(p).transpose() - x).norm() < 1e-4f);
    for (int k = 0; k < 3; ++k)
      if (b[k] > 1.f - 1e-6f) CHECK((pn.V.row(p).transpose() - P[k]).norm() < 1e-4f);
    off_flat = std::max(off_flat, static_cast<double>((pn.V.row(p) - m.V.row(p)).norm()));
    const Eigen::Vector3f q = pn.V.row(p).transpose(), l = m.V.row(p).transpose();
    off_sphere_pn += std::abs(q.norm() - 80.0);
    off_sphere_flat += std::abs(l.norm() - 80.0);
  }
  CHECK(off_flat > 0.1);
  CHECK(off_sphere_pn < 0.8 * off_sphere_flat);  // 0.69 (ray directions smoothed 8 times)
  // Shared edges: regenerate_mesh welds the grid's shared points, so any two
  // vertices at one place would be a crack.
  std::map<std::tuple<int, int, int>, int> at;
  int cracks = 0;
  for (int p = 0; p < pn.num_vertices(); ++p) {
    const auto key = std::make_tuple(static_cast<int>(std::lround(g.uv(p, 0) * 1e5)),
                                     static_cast<int>(std::lround(g.uv(p, 1) * 1e5)), 0);
    auto [it, fresh] = at.emplace(key, p);
    if (!fresh && (pn.V.row(p) - pn.V.row(it->second)).norm() > 1e-4f) ++cracks;
  }
  CHECK(cracks == 0);
}

TEST_CASE("lod regeneration: a baked sphere comes back on the sphere at high levels",
          "[geom][lod]") {
  auto f = [](float x, float y) { return test::sphere_z(x, y); };
  test::OrthoUV ortho;
  MatX2f xy = test::jittered_disc(40, 14, 3, 11);
  CoarseTopology topo = small_topology(256);
  TexelMap map = build_texel_map(topo);
  MatX3f shape3d = test::lift_exact(xy, f);
  HeightImage h = bake_heights(test::height_field_mesh(f, 50, 1.f, ortho), topo, map, shape3d);
  REQUIRE(cv::countNonZero(h.missing) == 0);
  std::vector<double> facet_rms;
  for (int L : {1, 4, 16}) {
    LodGrid g = build_lod_grid(topo, L);
    Mesh m = regenerate_mesh(g, topo, shape3d, h.height);
    // Radial error over the nodes whose bilinear footprint is inside the face.
    std::vector<char> interior(m.num_vertices(), 1);
    double sum = 0, mx = 0;
    int n = 0;
    for (int p = 0; p < m.num_vertices(); ++p) {
      int tx = static_cast<int>(g.uv(p, 0) * 256), ty = static_cast<int>(g.uv(p, 1) * 256);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) interior[p] &= map.triangle.at<int>(ty + dy, tx + dx) >= 0;
      if (!interior[p]) continue;
      double e = std::abs(m.V.row(p).norm() - 80.0);
      sum += e * e, mx = std::max(mx, e), ++n;
    }
    CHECK(n > 0);
    CHECK(std::sqrt(sum / std::max(n, 1)) < 0.05);  // the nodes are on the sphere at every level
    CHECK(mx < 0.1);
    // Between the nodes the flat faces approach the sphere as L grows.
    double fs = 0;
    int fn = 0;
    for (int f = 0; f < m.num_faces(); ++f) {
      if (!interior[m.F(f, 0)] || !interior[m.F(f, 1)] || !interior[m.F(f, 2)]) continue;
      Eigen::Vector3f c =
          (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))).transpose() / 3.f;
      double e = c.norm() - 80.0;
      fs += e * e, ++fn;
    }
    REQUIRE(fn > 0);
    facet_rms.push_back(std::sqrt(fs / fn));
  }
  CHECK(facet_rms[0] > facet_rms[1]);
  CHECK(facet_rms[1] > facet_rms[2]);
  CHECK(facet_rms[2] < 0.02);
}

TEST_CASE("surface: mm per texel per axis of an image filled per axis", "[geom][lod]") {
  TopologyOptions opt;
  opt.image_size = 128;
  MatX2f xy = test::jittered_disc(40, 14, 3, 11);
  xy.col(1) *= 0.5f;  // a wide shape: Fill stretches y more than x
  test::OrthoUV ortho;
  CoarseTopology topo = triangulate_mean_shape(test::to_pixels(xy, ortho), opt);
  MatX3f flat = test::lift_exact(xy, [](float, float) { return 0.f; });
  const float px_per_mm = ortho.size / (2 * ortho.half);
  Eigen::Vector2f s = mm_per_texel_xy(topo, flat);
  CHECK(s.x() == Approx(1 / (px_per_mm * topo.img_scale.x())).epsilon(1e-3));
  CHECK(s.y() == Approx(1 / (px_per_mm * topo.img_scale.y())).epsilon(1e-3));
  CHECK(s.x() > 1.5f * s.y());
}
