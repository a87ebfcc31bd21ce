// Moving points and images between UV layouts (model/ingest/layout.h).
#include "model/ingest/layout.h"

#include <catch2/catch.hpp>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "model/ingest/cylindrical.h"
#include "model/ingest/rig_sim.h"
#include "tests/model/ingest/fixture.h"

using namespace hf;
using namespace hf::ingest;

TEST_CASE("layout: a point of the cylindrical map is found in the atlas at the same surface point",
          "[ingest][layout]") {
  const auto head = test_ingest::make_test_head(128, 30, 60, 2 * std::numbers::pi_v<float>, false);
  const AtlasFrame atlas = make_atlas(head.mesh, head.texture, head.cylinder, {512, 4, 0.2f});
  for (const Eigen::Vector2f& uv : {Eigen::Vector2f(0.5f, 0.5f), Eigen::Vector2f(0.37f, 0.8f),
                                    Eigen::Vector2f(0.999f, 0.3f), Eigen::Vector2f(0.001f, 0.6f)}) {
    const auto where = locate_uv(head.mesh, uv);
    REQUIRE(where);
    Eigen::Vector2f back = uv_at(head.mesh, *where);
    back.x() -= std::floor(back.x());
    CHECK((back - uv).norm() < 1e-4f);
    // Through the atlas and back.
    const Eigen::Vector2f a = uv_at(atlas.mesh, *where);
    const auto w2 = locate_uv(atlas.mesh, a);
    REQUIRE(w2);
    Eigen::Vector3f p1 = Eigen::Vector3f::Zero(), p2 = Eigen::Vector3f::Zero();
    for (int k = 0; k < 3; ++k) {
      p1 += where->bary[k] * head.mesh.V.row(head.mesh.F(where->face, k)).transpose();
      p2 += w2->bary[k] * head.mesh.V.row(head.mesh.F(w2->face, k)).transpose();
    }
    CHECK((p1 - p2).norm() < 0.05f);
  }
  CHECK_FALSE(locate_uv(atlas.mesh, Eigen::Vector2f(2.f, 2.f)));
}

TEST_CASE("layout: a mask moves to the atlas and back", "[ingest][layout]") {
  const auto head = test_ingest::make_test_head(128, 40, 60, 2.6f, false);
  cv::Mat mask(128, 128, CV_8UC1, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(56, 40, 16, 20), cv::Scalar(255), cv::FILLED);
  const AtlasFrame atlas = make_atlas(head.mesh, head.texture, head.cylinder, {256, 4, 0.2f});
  const cv::Mat in_atlas = transfer_image(head.mesh, mask, true, atlas.mesh, {256, 256}) >= 128;
  const cv::Mat back = transfer_image(atlas.mesh, in_atlas, false, head.mesh, {128, 128}) >= 128;
  cv::Mat diff;
  cv::bitwise_xor(back, mask, diff);
  // Only the outline may move, by about a texel.
  CHECK(cv::countNonZero(diff) < 2 * (16 + 20) * 2);
  CHECK(cv::countNonZero(back) == Approx(16 * 20).epsilon(0.15));
}
