#include "model/geom/height.h"

#include <catch2/catch.hpp>
#include <cmath>

#include "model/geom/surface.h"
#include "tests/model/geom/fixtures.h"

using namespace hf;
using namespace hf::geom;

namespace {

struct Scene {
  test::OrthoUV ortho;
  MatX2f xy;
  CoarseTopology topo;
  TexelMap map;
  MatX3f shape3d;
};

Scene make_scene(const std::function<float(float, float)>& f, int R = 128) {
  Scene s;
  s.xy = test::jittered_disc(40, 14, 3, 11);
  TopologyOptions opt;
  opt.image_size = R;
  s.topo = triangulate_mean_shape(test::to_pixels(s.xy, s.ortho), opt);
  s.map = build_texel_map(s.topo);
  s.shape3d = test::lift_exact(s.xy, f);
  return s;
}

}  // namespace

TEST_CASE("height image: a sphere scanned as a mesh gives the analytic elevations",
          "[geom][height]") {
  auto f = [](float x, float y) { return test::sphere_z(x, y); };
  Scene s = make_scene(f);
  Mesh scan = test::height_field_mesh(f, 50, 1.f, s.ortho);
  double mean_abs[2] = {0, 0};
  for (const RayBase base : {RayBase::Linear, RayBase::PnTriangles}) {
    CAPTURE(to_string(base));
    s.topo.ray_base = base;
    HeightImage h = bake_heights(scan, s.topo, s.map, s.shape3d);
    CoarseSurface surf = make_coarse_surface(s.topo, s.shape3d);
    int inside = 0, missing = 0;
    double max_err = 0;
    for (int i = 0; i < s.map.size; ++i)
      for (int j = 0; j < s.map.size; ++j) {
        int t = s.map.triangle.at<int>(i, j);
        if (t < 0) continue;
        ++inside;
        if (h.missing.at<uint8_t>(i, j)) {
          ++missing;
          continue;
        }
        cv::Vec3f b = s.map.barycentric.at<cv::Vec3f>(i, j);
        Eigen::Vector3f p, n;
        base_and_normal(surf, t, {b[0], b[1], b[2]}, p, n);
        // |p + t n| = 80: the root nearest zero.
        double pn = p.dot(n), disc = pn * pn - p.squaredNorm() + 80.0 * 80.0;
        double t1 = -pn + std::sqrt(disc), t2 = -pn - std::sqrt(disc);
        double expect = std::abs(t1) < std::abs(t2) ? t1 : t2;
        max_err = std::max(max_err, std::abs(h.height.at<float>(i, j) - expect));
        mean_abs[base == RayBase::PnTriangles] += std::abs(h.height.at<float>(i, j));
        // The flat triangles' chords lie inside the sphere.
        if (base == RayBase::Linear) CHECK(h.height.at<float>(i, j) >= -0.01f);
      }
    CHECK(inside > 5000);
    CHECK(missing == 0);
    CHECK(max_err < 0.05);
  }
  // The PN patches stand nearer the sphere than the flat triangles.
  CHECK(mean_abs[1] < 0.8 * mean_abs[0]);  // 0.69 (ray directions smoothed 8 times)
}

TEST_CASE("height image: rebuilt points of a plane with a bump lie on the analytic surface",
          "[geom][height]") {
  auto f = [](float x, float y) { return test::bump_z(x, y); };
  Scene s = make_scene(f);
  Mesh scan = test::height_field_mesh(f, 50, 0.5f, s.ortho);
  HeightImage h = bake_heights(scan, s.topo, s.map, s.shape3d);
  cv::Mat pts = rebuild_points(s.topo, s.map, s.shape3d, h.height, h.missing);
  double max_err = 0, max_h = 0;
  int n = 0;
  for (int i = 0; i < pts.rows; ++i)
    for (int j = 0; j < pts.cols; ++j) {
      cv::Vec3f p = pts.at<cv::Vec3f>(i, j);
      if (std::isnan(p[0])) continue;
      ++n;
      max_err = std::max(max_err, static_cast<double>(std::abs(p[2] - f(p[0], p[1]))));
      max_h = std::max(max_h, static_cast<double>(std::abs(h.height.at<float>(i, j))));
    }
  CHECK(n > 5000);
  CHECK(max_err < 0.05);
  CHECK(max_h > 0.3);  // the bump is really measured, not just the coarse plane
}

TEST_CASE("height image: a hole in the scan and a surface beyond the bound are missing",
          "[geom][height]") {
  auto f = [](float x, float y) { return test::bump_z(x, y); };
  Scene s = make_scene(f);
  auto hole = [](float x, float y) { return (x - 10) * (x - 10) + (y - 8) * (y - 8) < 36; };
  Mesh scan = test::height_field_mesh(f, 50, 1.f, s.ortho, hole);
  HeightImage h = bake_heights(scan, s.topo, s.map, s.shape3d);
  cv::Mat pts =
      rebuild_points(s.topo, s.map, s.shape3d, cv::Mat(h.height.size(), CV_32FC1, cv::Scalar(0)));
  int in_hole = 0, missing_in_hole = 0, missing_elsewhere = 0;
  for (int i = 0; i < pts.rows; ++i)
    for (int j = 0; j < pts.cols; ++j) {
      cv::Vec3f p = pts.at<cv::Vec3f>(i, j);
      if (std::isnan(p[0])) continue;
      bool inh = (p[0] - 10) * (p[0] - 10) + (p[1] - 8) * (p[1] - 8) < 25;  // well inside the hole
      bool outh = (p[0] - 10) * (p[0] - 10) + (p[1] - 8) * (p[1] - 8) > 49;
      bool m = h.missing.at<uint8_t>(i, j) != 0;
      if (inh) ++in_hole, missing_in_hole += m;
      if (outh) missing_elsewhere += m;
    }
  CHECK(in_hole > 50);
  CHECK(missing_in_hole == in_hole);
  CHECK(missing_elsewhere == 0);

  HeightOptions tight;
  tight.bound_mm = 1.f;
  MatX3f shifted = s.shape3d;
  shifted.col(2).array() += 3.f;  // the coarse mesh 3 mm above the scan: nothing within 1 mm
  HeightImage none = bake_heights(scan, s.topo, s.map, shifted, tight);
  CHECK(cv::countNonZero(none.missing) == cv::countNonZero(s.map.triangle >= 0));
  HeightImage found = bake_heights(scan, s.topo, s.map, shifted);
  CHECK(cv::mean(found.height, (found.missing == 0) & (s.map.triangle >= 0))[0] ==
        Approx(-3.0).margin(0.5));
}

TEST_CASE("scan distance: point-to-surface distance to a sphere mesh is the radial distance",
          "[geom][height]") {
  auto f = [](float x, float y) { return test::sphere_z(x, y); };
  test::OrthoUV ortho;
  ScanRayCaster scan(test::height_field_mesh(f, 40, 1.f, ortho));
  for (float off : {-2.f, -0.3f, 0.f, 0.5f, 3.f}) {
    for (Eigen::Vector3f dir :
         {Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0.2f, -0.3f, 1).normalized(),
          Eigen::Vector3f(-0.35f, 0.1f, 1).normalized()}) {
      Eigen::Vector3f p = dir * (80.f + off), c;
      float d = scan.distance(p, 10.f, &c);
      CHECK(d == Approx(std::abs(off)).margin(0.01));
      CHECK(c.norm() == Approx(80.f).margin(0.01));
    }
  }
  CHECK(std::isinf(scan.distance({0, 0, 100}, 5.f)));
}
