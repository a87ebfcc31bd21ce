#include "model/geom/mask.h"

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include "model/geom/coarse.h"
#include "tests/model/geom/fixtures.h"

using namespace hf;
using namespace hf::geom;

namespace {

struct Face {
  CoarseTopology topo;
  TexelMap map;
  MatX2f px0;
};

// A face-sized landmark set over a 512 px texture, frame 0 = the mean shape.
Face make_face() {
  Face f;
  f.px0 = test::jittered_disc(200, 30, 5, 51).array() + 256.f;
  TopologyOptions opt;
  opt.image_size = 256;
  f.topo = triangulate_mean_shape(f.px0, opt);
  f.map = build_texel_map(f.topo);
  return f;
}

cv::Mat face_mask() {
  cv::Mat m(512, 512, CV_8UC1, cv::Scalar(0));
  cv::circle(m, {190, 200}, 22, cv::Scalar(255), cv::FILLED);  // eye (subject's right)
  cv::circle(m, {322, 200}, 22, cv::Scalar(255), cv::FILLED);  // eye
  cv::ellipse(m, {256, 350}, {50, 16}, 0, 0, 360, cv::Scalar(255), cv::FILLED);  // inner mouth
  return m;
}

}  // namespace

TEST_CASE("mask: mask.png is carried to the mean shape through frame 0's warp", "[geom][mask]") {
  Face f = make_face();
  cv::Mat m = carry_mask(face_mask(), f.map, f.topo, f.px0);
  REQUIRE(m.size() == cv::Size(256, 256));
  // The mean image is the texture scaled by img_scale: areas scale by its product.
  const double s2 = f.topo.img_scale.prod();
  const double expect = (2 * 3.14159 * 22 * 22 + 3.14159 * 50 * 16) * s2;
  CHECK(std::abs(cv::countNonZero(m) - expect) < 0.05 * expect);
  // The eye's centre lands where the mean-shape placement puts it.
  Eigen::Vector2f c =
      Eigen::Vector2f(190.5f, 200.5f).cwiseProduct(f.topo.img_scale) + f.topo.img_offset;
  CHECK(m.at<uint8_t>(static_cast<int>(c.y()), static_cast<int>(c.x())) == 255);
  CHECK(carry_mask(cv::Mat(), f.map, f.topo, f.px0).empty());
}

TEST_CASE("mask: regions are told apart as two eyes and a mouth", "[geom][mask]") {
  Face f = make_face();
  auto regions = mask_regions(carry_mask(face_mask(), f.map, f.topo, f.px0), f.map);
  REQUIRE(regions.size() == 3);
  int eyes = 0, mouths = 0;
  for (const auto& r : regions) {
    if (r.kind == MaskRegionKind::Eye) {
      ++eyes;
      CHECK(r.centre.y() < 128);
      CHECK(r.radius == Approx(22 * std::sqrt(f.topo.img_scale.prod())).epsilon(0.1));
    } else {
      ++mouths;
      CHECK(r.centre.y() > 128);
    }
  }
  CHECK(eyes == 2);
  CHECK(mouths == 1);
}

TEST_CASE("mask: substitutes set the mouth back and dark, and draw bulging eyes with pupils",
          "[geom][mask]") {
  Face f = make_face();
  auto regions = mask_regions(carry_mask(face_mask(), f.map, f.topo, f.px0), f.map);
  cv::Mat height(256, 256, CV_32FC1, cv::Scalar(2.0));
  cv::Mat tex(256, 256, CV_32FC3, cv::Scalar(0.6, 0.6, 0.7));
  SubstituteOptions o;
  substitute_masked(height, tex, regions, 0.5f, o);
  for (const auto& r : regions) {
    cv::Point c(static_cast<int>(r.centre.x()), static_cast<int>(r.centre.y()));
    if (r.kind == MaskRegionKind::Mouth) {
      // Set back, at most by the depth, and never steeper than max_slope (the
      // lips' fill is flat here: 0.5 mm a texel).
      CHECK(height.at<float>(c) < 2.0f - 1.0f);
      CHECK(height.at<float>(c) >= 2.0f - o.mouth_depth_mm - 1e-4f);
      float steepest = 0;
      for (int y = r.box.y; y < r.box.y + r.box.height; ++y)
        for (int x = r.box.x; x + 1 < r.box.x + r.box.width; ++x)
          steepest =
              std::max({steepest, std::abs(height.at<float>(y, x + 1) - height.at<float>(y, x)),
                        std::abs(height.at<float>(y + 1, x) - height.at<float>(y, x))});
      CHECK(steepest / 0.5f <= o.max_slope * 1.05f);
      CHECK(cv::norm(tex.at<cv::Vec3f>(c) - o.mouth_colour) < 0.02);
    } else {
      // Spherical cap over the lids: highest in the middle, zero bulge at the border.
      const float r0 = r.radius * 0.5f;
      const float cap =
          o.eyeball_radius_mm - std::sqrt(o.eyeball_radius_mm * o.eyeball_radius_mm - r0 * r0);
      CHECK(height.at<float>(c) == Approx(2.0f + cap).margin(0.1));
      CHECK(cv::norm(tex.at<cv::Vec3f>(c)) < 0.1);  // the pupil
      // Between iris and lids: sclera (bright).
      cv::Point s(static_cast<int>(r.centre.x() + 0.75f * r.radius), c.y);
      CHECK(tex.at<cv::Vec3f>(s)[2] > 0.6f);
    }
  }
  // Outside the mask nothing changed.
  cv::Mat any_mask = cv::Mat::zeros(256, 256, CV_8UC1);
  for (const auto& r : regions) any_mask |= r.pixels;
  CHECK(cv::norm(height, cv::Mat(256, 256, CV_32FC1, cv::Scalar(2.0)), cv::NORM_INF, ~any_mask) ==
        0.0);
}
