// Atlas reprojection (model/ingest/atlas.h) and the atlas layout of the rig
// simulation (model/ingest/rig_sim.h), on the analytic head of fixture.h.
#include "model/ingest/atlas.h"

#include <catch2/catch.hpp>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "model/core/error.h"
#include "model/ingest/image_ops.h"
#include "model/ingest/rig_sim.h"
#include "tests/model/ingest/fixture.h"

using namespace hf;
using namespace hf::ingest;

TEST_CASE("atlas: reprojection recovers the true cylindrical texture", "[ingest][atlas]") {
  const auto head = test_ingest::make_test_head(256, 60, 90, 2.6f, true);
  AtlasLayoutOptions lo;
  lo.size = 512;
  const AtlasFrame atlas = make_atlas(head.mesh, head.texture, head.cylinder, lo);
  REQUIRE(atlas.mesh.has_uv());
  CHECK(atlas.charts >= 3);  // front and both sides at least
  // The atlas really is another parametrisation: its UVs are not the cylindrical ones.
  const Mesh cyl = with_cylindrical_uv(head.mesh, head.cylinder);
  double moved = 0;
  for (int f = 0; f < 50; ++f)
    moved += (atlas.mesh.UV.row(atlas.mesh.FUV(f, 0)) - cyl.UV.row(cyl.FUV(f, 0))).norm();
  CHECK(moved / 50 > 0.05);

  AtlasOptions o;
  o.fill = HoleFill::None;
  const CylindricalFrame back =
      reproject_atlas(atlas.mesh, atlas.texture, head.cylinder, {256, 256}, o);
  const double covered = cv::countNonZero(back.covered) / double(256 * 256);
  // theta span 2.6 rad of 2 pi, y 200 of 220 mm, minus three small holes.
  CHECK(covered == Approx(2.6 / (2 * std::numbers::pi) * 200.0 / 220.0).epsilon(0.05));
  const double db = psnr(back.texture, head.texture, back.covered);
  INFO("atlas -> cylindrical PSNR " << db << " dB over " << cv::countNonZero(back.covered)
                                    << " texels");
  CHECK(db >= 35.0);
  // The cylindrical vt of the result are those of the cylindrical projection.
  REQUIRE(back.mesh.UV.rows() == cyl.UV.rows());
  CHECK((back.mesh.UV - cyl.UV).cwiseAbs().maxCoeff() < 1e-6f);
  // Holes are left black without filling.
  cv::Mat uncovered = back.covered == 0;
  CHECK(cv::mean(back.texture, uncovered)[1] == 0.0);
}

TEST_CASE("atlas: triangles straddling the u seam are rasterised on both sides",
          "[ingest][atlas]") {
  const auto head = test_ingest::make_test_head(256, 40, 120, 2 * std::numbers::pi_v<float>, false);
  const Mesh cyl = with_cylindrical_uv(head.mesh, head.cylinder);
  REQUIRE(cyl.UV.rows() > cyl.V.rows());  // some corners were unwrapped past u = 1
  AtlasLayoutOptions lo;
  lo.size = 768;
  const AtlasFrame atlas = make_atlas(head.mesh, head.texture, head.cylinder, lo);
  const CylindricalFrame back =
      reproject_atlas(atlas.mesh, atlas.texture, head.cylinder, {256, 256}, {HoleFill::None});
  // The surface goes all the way round: every column is covered on the rows
  // within its y range, the first and the last (at the seam) included.
  const int r0 = static_cast<int>(std::ceil((1 - (100.f + 110.f) / 220.f) * 256)) + 2;
  const int r1 = static_cast<int>((1 - (-100.f + 110.f) / 220.f) * 256) - 2;
  for (int x : {0, 1, 128, 254, 255}) {
    int n = 0;
    for (int y = r0; y <= r1; ++y) n += back.covered.at<uchar>(y, x) != 0;
    INFO("column " << x);
    CHECK(n == r1 - r0 + 1);
  }
  cv::Mat seam = cv::Mat::zeros(256, 256, CV_8UC1);
  seam.colRange(0, 6).setTo(255);
  seam.colRange(250, 256).setTo(255);
  seam &= back.covered;
  const double db_seam = psnr(back.texture, head.texture, seam);
  INFO("PSNR at the seam " << db_seam << " dB, overall "
                           << psnr(back.texture, head.texture, back.covered));
  CHECK(db_seam >= 35.0);
}

TEST_CASE("atlas: the outermost layer wins where the surface folds", "[ingest][atlas]") {
  // Two parallel quads at radius 50 and 80 mm, in front of the axis, with
  // different plain colours in their atlas halves.
  Mesh m;
  m.V.resize(8, 3);
  m.V << -20, -20, 50, 20, -20, 50, 20, 20, 50, -20, 20, 50,  //
      -20, -20, 80, 20, -20, 80, 20, 20, 80, -20, 20, 80;
  m.F.resize(4, 3);
  m.F << 0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7;
  m.UV.resize(8, 2);
  m.UV << 0.05, 0.05, 0.45, 0.05, 0.45, 0.95, 0.05, 0.95,  //
      0.55, 0.05, 0.95, 0.05, 0.95, 0.95, 0.55, 0.95;
  m.FUV = m.F;
  cv::Mat atlas(64, 64, CV_8UC3, cv::Scalar(0, 0, 255));
  atlas.colRange(32, 64).setTo(cv::Scalar(255, 0, 0));
  Cylinder cyl;
  cyl.y0 = -30;
  cyl.y1 = 30;
  const CylindricalFrame c = reproject_atlas(m, atlas, cyl, {128, 64}, {HoleFill::None});
  // Straight ahead (u = 0.5, v = 0.5) both quads overlap; the outer one (blue) shows.
  const cv::Vec3b centre = c.texture.at<cv::Vec3b>(32, 64);
  CHECK(centre == cv::Vec3b(255, 0, 0));
  // The inner quad spans a wider angle: at its edge only it is there (red).
  const float u_inner_only = 0.5f + std::atan2(19.f, 50.f) / (2 * std::numbers::pi_v<float>);
  const cv::Vec3b side = c.texture.at<cv::Vec3b>(32, static_cast<int>(u_inner_only * 128));
  CHECK(side == cv::Vec3b(0, 0, 255));
}

TEST_CASE("atlas: to_cylindrical converts atlas frames only, and fills holes", "[ingest][atlas]") {
  const auto head = test_ingest::make_test_head(128, 30, 40, 2.4f, true);
  const AtlasFrame atlas = make_atlas(head.mesh, head.texture, head.cylinder, {256, 4, 0.2f});
  SequenceInfo info;
  info.cylinder = head.cylinder;
  Frame frame;
  frame.mesh = atlas.mesh;
  frame.texture = atlas.texture.clone();
  to_cylindrical(frame, info);  // cylindrical sequence: untouched
  CHECK(frame.texture.size() == cv::Size(256, 256));
  info.projection = TextureProjection::Atlas;
  to_cylindrical(frame, info, {128, 128});
  CHECK(frame.texture.size() == cv::Size(128, 128));
  const CylindricalRaster r = rasterise_cylindrical(frame.mesh, head.cylinder, {128, 128});
  CHECK(psnr(frame.texture, head.texture, r.covered()) >= 33.0);
  // Holes take colours near the surrounding skin, not black.
  cv::Mat holes = r.covered() == 0;
  const cv::Scalar mean_hole = cv::mean(frame.texture, holes);
  CHECK(mean_hole[2] > 100.0);

  Frame bare;
  bare.files.mesh = "scan/frame_0007.obj";
  bare.index = 7;
  bare.mesh.V = head.mesh.V;
  bare.mesh.F = head.mesh.F;
  bare.texture = atlas.texture;
  CHECK_THROWS_WITH(to_cylindrical(bare, info),
                    Catch::Contains("frame_0007.obj") && Catch::Contains("no texture coordinates"));
}
