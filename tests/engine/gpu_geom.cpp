// GPU paths of the geometry stage: the texture warp and the height baking,
// against references the tests compute (analytic surfaces, plain loops).
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "engine/gpu/bake.h"
#include "engine/gpu/warp.h"
#include "gl_fixture.h"
#include "model/core/error.h"
#include "test_face.h"

using namespace hf::engine;

namespace {

cv::Vec3f bilinear3(const cv::Mat& im, float x, float y) {
  const float fx = std::clamp(x - 0.5f, 0.f, float(im.cols - 1)),
              fy = std::clamp(y - 0.5f, 0.f, float(im.rows - 1));
  const int x0 = std::min(int(fx), im.cols - 1), y0 = std::min(int(fy), im.rows - 1);
  const int x1 = std::min(x0 + 1, im.cols - 1), y1 = std::min(y0 + 1, im.rows - 1);
  const float ax = fx - x0, ay = fy - y0;
  return (1 - ay) * ((1 - ax) * im.at<cv::Vec3f>(y0, x0) + ax * im.at<cv::Vec3f>(y0, x1)) +
         ay * ((1 - ax) * im.at<cv::Vec3f>(y1, x0) + ax * im.at<cv::Vec3f>(y1, x1));
}

double psnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& where) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  d = d.mul(d);
  const cv::Scalar s = cv::mean(d, where);
  const double mse = (s[0] + s[1] + s[2]) / 3.0;
  return mse > 0 ? 10.0 * std::log10(1.0 / mse) : 200.0;
}

// A UV sphere of radius r around c, `seg` segments around, seg/2 rings.
hf::Mesh sphere(float r, Eigen::Vector3f c, int seg) {
  hf::Mesh m;
  const int rings = seg / 2;
  m.V.resize((rings + 1) * seg, 3);
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i < seg; ++i) {
      const float th = float(M_PI) * j / rings, ph = 2 * float(M_PI) * i / seg;
      m.V.row(j * seg + i) = c + r * Eigen::Vector3f(std::sin(th) * std::cos(ph),
                                                     std::sin(th) * std::sin(ph), std::cos(th));
    }
  std::vector<Eigen::Vector3i> f;
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < seg; ++i) {
      const int a = j * seg + i, b = j * seg + (i + 1) % seg, cc = a + seg, d = b + seg;
      f.push_back({a, cc, b});
      f.push_back({b, cc, d});
    }
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t k = 0; k < f.size(); ++k) m.F.row(static_cast<Eigen::Index>(k)) = f[k].transpose();
  return m;
}

}  // namespace

TEST_CASE("gpu warp: agrees with the CPU piecewise-affine warp (PSNR >= 40 dB)", "[gpu][warp]") {
  hf::test::gl();
  const int R = 64;
  const hf::engine::FaceData d = hf::test::make_test_face(R, 4, 0);
  const hf::geom::CoarseTopology topo = hf::test::topology_of(d);
  const hf::geom::TexelMap tm = hf::geom::build_texel_map(topo);
  // A 96 x 80 source texture with a smooth pattern and landmarks at a
  // perturbed similarity of the mean shape.
  cv::Mat src(80, 96, CV_8UC3);
  for (int y = 0; y < src.rows; ++y)
    for (int x = 0; x < src.cols; ++x)
      src.at<cv::Vec3b>(y, x) = {uchar(128 + 100 * std::sin(x * 0.21)),
                                 uchar(128 + 100 * std::cos(y * 0.17)),
                                 uchar((x * 3 + y * 2) % 256)};
  std::mt19937 rng(3);
  std::normal_distribution<float> jitter(0.0f, 1.5f);
  hf::MatX2f px(topo.mean_img.rows(), 2);
  for (Eigen::Index i = 0; i < px.rows(); ++i) {
    px(i, 0) = 10 + 1.2f * topo.mean_img(i, 0) + 0.1f * topo.mean_img(i, 1) + jitter(rng);
    px(i, 1) = 5 + 0.9f * topo.mean_img(i, 1) - 0.05f * topo.mean_img(i, 0) + jitter(rng);
  }
  TextureWarper warper(R);
  const cv::Mat gpu = warper.warp(src, topo, px);
  cv::Mat srcf;
  src.convertTo(srcf, CV_32FC3, 1.0 / 255.0);
  cv::Mat cpu(R, R, CV_32FC3, cv::Scalar::all(0));
  cv::Mat both(R, R, CV_8UC1, cv::Scalar(0));
  int inside = 0;
  for (int y = 0; y < R; ++y)
    for (int x = 0; x < R; ++x) {
      const int t = tm.triangle.at<int>(y, x);
      if (t < 0) continue;
      ++inside;
      const cv::Vec3f b = tm.barycentric.at<cv::Vec3f>(y, x);
      Eigen::Vector2f s = Eigen::Vector2f::Zero();
      for (int c = 0; c < 3; ++c) s += b[c] * px.row(topo.triangles(t, c)).transpose();
      cpu.at<cv::Vec3f>(y, x) = bilinear3(srcf, s.x(), s.y());
      // Texels on the outer boundary may fall either side of the rasteriser's rule.
      if (cv::norm(gpu.at<cv::Vec3f>(y, x)) > 0) both.at<uchar>(y, x) = 255;
    }
  const int covered = cv::countNonZero(both);
  CHECK(covered > 0.97 * inside);
  const double p = psnr(gpu, cpu, both);
  INFO("PSNR " << p << " dB over " << covered << " texels");
  CHECK(p >= 40.0);
  // Outside the face the output stays black.
  CHECK(cv::norm(gpu.at<cv::Vec3f>(0, 0)) == 0);
  CHECK_THROWS_AS(warper.warp(src, topo, px.topRows(3)), hf::Error);
}

TEST_CASE(
    "gpu baking: heights of a sphere above a coarse mesh match ray casts along the face normals",
    "[gpu][bake]") {
  hf::test::gl();
  const int R = 48;
  hf::engine::FaceData d = hf::test::make_test_face(R, 4, 0);
  const hf::geom::CoarseTopology topo = hf::test::topology_of(d);
  const hf::geom::TexelMap tm = hf::geom::build_texel_map(topo);
  // Coarse landmarks on a sphere of radius 57 mm; the scan is the sphere of 60 mm.
  const float r_scan = 60.0f;
  hf::MatX3f shape(d.num_landmarks(), 3);
  for (int i = 0; i < d.num_landmarks(); ++i) {
    const glm::vec3 p = glm::normalize(d.mean_shape[i]) * 57.0f;
    shape.row(i) << p.x, p.y, p.z;
  }
  const hf::Mesh scan = sphere(r_scan, Eigen::Vector3f::Zero(), 160);
  HeightBaker baker(R);
  baker.set_scan(scan);
  const GpuHeightImage h = baker.bake(topo, tm, shape, {15.0f});
  double worst = 0, sum = 0;
  int n = 0;
  for (int y = 0; y < R; ++y)
    for (int x = 0; x < R; ++x) {
      const int t = tm.triangle.at<int>(y, x);
      if (t < 0) continue;
      CHECK(h.missing.at<uchar>(y, x) == 0);
      const cv::Vec3f b = tm.barycentric.at<cv::Vec3f>(y, x);
      const Eigen::Vector3f P0 = shape.row(topo.triangles(t, 0)),
                            P1 = shape.row(topo.triangles(t, 1)),
                            P2 = shape.row(topo.triangles(t, 2));
      const Eigen::Vector3f base = b[0] * P0 + b[1] * P1 + b[2] * P2;
      const Eigen::Vector3f nrm = (P1 - P0).cross(P2 - P0).normalized();
      // |base + s n| = r: s = -b.n + sqrt((b.n)^2 - |b|^2 + r^2), the outer root.
      const float bn = base.dot(nrm);
      const float s = -bn + std::sqrt(bn * bn - base.squaredNorm() + r_scan * r_scan);
      const double e = std::abs(h.height.at<float>(y, x) - s);
      worst = std::max(worst, e);
      sum += e;
      ++n;
    }
  INFO("mean error " << sum / n << " mm, worst " << worst << " mm over " << n << " texels");
  CHECK(n > 0.4 * R * R);
  CHECK(worst < 0.03);                      // the scan's tessellation (sagitta ~0.01 mm) dominates
  CHECK(h.height.at<float>(0, 0) == 0.0f);  // outside the face
}

TEST_CASE("gpu baking: holes and surfaces beyond the bound leave texels missing", "[gpu][bake]") {
  hf::test::gl();
  const int R = 32;
  hf::engine::FaceData d = hf::test::make_test_face(R, 3, 0);
  const hf::geom::CoarseTopology topo = hf::test::topology_of(d);
  const hf::geom::TexelMap tm = hf::geom::build_texel_map(topo);
  hf::MatX3f shape(d.num_landmarks(), 3);
  for (int i = 0; i < d.num_landmarks(); ++i)
    shape.row(i) << d.mean_shape[i].x, d.mean_shape[i].y, 0.0f;
  // A flat scan 5 mm above the (flat) coarse mesh, with a square hole.
  hf::Mesh scan;
  const int g = 40;
  scan.V.resize((g + 1) * (g + 1), 3);
  for (int j = 0; j <= g; ++j)
    for (int i = 0; i <= g; ++i)
      scan.V.row(j * (g + 1) + i) << -60.0f + 120.0f * i / g, -60.0f + 120.0f * j / g, 5.0f;
  std::vector<Eigen::Vector3i> f;
  for (int j = 0; j < g; ++j)
    for (int i = 0; i < g; ++i) {
      if (i >= 18 && i < 22 && j >= 18 && j < 22) continue;  // hole around the centre
      const int a = j * (g + 1) + i;
      f.push_back({a, a + 1, a + g + 1});
      f.push_back({a + 1, a + g + 2, a + g + 1});
    }
  scan.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t k = 0; k < f.size(); ++k) scan.F.row(static_cast<Eigen::Index>(k)) = f[k].transpose();
  HeightBaker baker(R);
  baker.set_scan(scan);
  const GpuHeightImage h = baker.bake(topo, tm, shape, {15.0f});
  // Centre texel (image centre = 3D origin) is in the hole.
  CHECK(h.missing.at<uchar>(R / 2, R / 2) == 255);
  const int y = R / 4 + 1, x = R / 4 + 1;
  REQUIRE(tm.triangle.at<int>(y, x) >= 0);
  CHECK(h.missing.at<uchar>(y, x) == 0);
  // The coarse normals of this flat mesh point to +z or -z by winding; the
  // height is +-5 mm accordingly.
  CHECK(std::abs(h.height.at<float>(y, x)) == Approx(5.0f).margin(1e-3));
  // A bound below the distance finds nothing.
  const GpuHeightImage none = baker.bake(topo, tm, shape, {4.0f});
  CHECK(cv::countNonZero(none.missing) == cv::countNonZero(tm.triangle >= 0));
}
