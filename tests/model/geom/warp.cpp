#include "model/geom/warp.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "model/geom/coarse.h"
#include "tests/model/geom/fixtures.h"

using namespace hf;
using namespace hf::geom;

namespace {

// A smooth colour pattern over texture pixels.
cv::Vec3f pattern(float x, float y) {
  return {0.5f + 0.4f * std::sin(x * 0.05f), 0.5f + 0.4f * std::cos(y * 0.043f),
          0.5f + 0.3f * std::sin((x + y) * 0.031f)};
}

cv::Mat pattern_image(int size) {
  cv::Mat img(size, size, CV_8UC3);
  for (int i = 0; i < size; ++i)
    for (int j = 0; j < size; ++j) {
      cv::Vec3f c = pattern(j + 0.5f, i + 0.5f) * 255.f;
      img.at<cv::Vec3b>(i, j) =
          cv::Vec3b(cv::saturate_cast<uint8_t>(c[0]), cv::saturate_cast<uint8_t>(c[1]),
                    cv::saturate_cast<uint8_t>(c[2]));
    }
  return img;
}

}  // namespace

TEST_CASE("texture warp: each texel samples the frame texture at its piecewise-affine source",
          "[geom][warp]") {
  MatX2f mean = test::jittered_disc(150, 40, 8, 31).array() + 256.f;
  TopologyOptions opt;
  opt.image_size = 128;
  CoarseTopology topo = triangulate_mean_shape(mean, opt);
  TexelMap map = build_texel_map(topo);
  // The frame: the landmarks moved non-rigidly.
  MatX2f px = mean;
  for (Eigen::Index i = 0; i < px.rows(); ++i)
    px(i, 0) += 6 * std::sin(0.02f * mean(i, 1)), px(i, 1) += 4 * std::cos(0.03f * mean(i, 0));
  cv::Mat tex = pattern_image(512);
  cv::Mat src = source_pixel_map(map, topo, px);
  cv::Mat warped = warp_to_mean(tex, map, topo, px);
  REQUIRE(warped.type() == CV_32FC3);
  REQUIRE(warped.rows == 128);
  double max_err = 0;
  int n = 0;
  for (int i = 0; i < 128; ++i)
    for (int j = 0; j < 128; ++j) {
      const int t = map.triangle.at<int>(i, j);
      if (t < 0) {
        CHECK(warped.at<cv::Vec3f>(i, j) == cv::Vec3f(0, 0, 0));
        continue;
      }
      cv::Vec2f s = src.at<cv::Vec2f>(i, j);
      // The source is the barycentric combination of the frame's landmarks.
      cv::Vec3f b = map.barycentric.at<cv::Vec3f>(i, j);
      Eigen::Vector2f e = Eigen::Vector2f::Zero();
      for (int k = 0; k < 3; ++k) e += b[k] * px.row(topo.triangles(t, k)).transpose();
      CHECK(std::abs(s[0] - e.x()) < 1e-3f);
      CHECK(std::abs(s[1] - e.y()) < 1e-3f);
      cv::Vec3f d = warped.at<cv::Vec3f>(i, j) - pattern(s[0], s[1]);
      max_err = std::max(max_err, static_cast<double>(cv::norm(d, cv::NORM_INF)));
      ++n;
    }
  CHECK(n > 8000);
  CHECK(max_err < 0.01);  // 8-bit quantisation plus bilinear on a smooth pattern
}

TEST_CASE("texture warp: to the mean shape and back reproduces the frame texture", "[geom][warp]") {
  MatX2f mean = test::jittered_disc(150, 40, 8, 32).array() + 256.f;
  TopologyOptions opt;
  opt.image_size = 512;
  CoarseTopology topo = triangulate_mean_shape(mean, opt);
  TexelMap map = build_texel_map(topo);
  MatX2f px = mean;
  for (Eigen::Index i = 0; i < px.rows(); ++i) px(i, 0) += 5 * std::sin(0.02f * mean(i, 1));
  cv::Mat tex = pattern_image(512), texf;
  tex.convertTo(texf, CV_32FC3, 1 / 255.0);
  cv::Mat there = warp_to_mean(tex, map, topo, px);
  cv::Mat back = warp_from_mean(there, topo, px, tex.size());
  TexelMap frame_map = rasterise_triangles(topo.triangles, px, 512, 512);
  // Compare away from the face's border (bilinear mixes in the black outside there).
  cv::Mat inner;
  cv::erode(frame_map.triangle >= 0, inner, cv::Mat(), cv::Point(-1, -1), 3);
  cv::Mat diff;
  cv::absdiff(back, texf, diff);
  cv::Scalar mse = cv::mean(diff.mul(diff), inner);
  double psnr = 10 * std::log10(1.0 / ((mse[0] + mse[1] + mse[2]) / 3));
  CHECK(cv::countNonZero(inner) > 50000);
  CHECK(psnr > 35.0);
}
