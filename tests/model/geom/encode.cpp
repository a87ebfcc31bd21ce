#include "model/geom/encode.h"

#include <catch2/catch.hpp>
#include <cmath>

#include "model/core/error.h"
#include "model/geom/coarse.h"
#include "model/geom/lod.h"
#include "model/geom/warp.h"
#include "tests/model/geom/fixtures.h"

using namespace hf;
using namespace hf::geom;

TEST_CASE("encode: a bumpy scan with a hole and a lost landmark encodes to the analytic surface",
          "[geom][encode]") {
  auto f = [](float x, float y) { return test::bump_z(x, y) + 0.002f * x * x; };
  test::OrthoUV ortho;
  auto hole = [](float x, float y) { return (x + 12) * (x + 12) + (y - 6) * (y - 6) < 16.f; };
  Mesh scan = test::height_field_mesh(f, 50, 0.8f, ortho, hole);
  cv::Mat tex(ortho.size, ortho.size, CV_8UC3);
  cv::randu(tex, cv::Scalar::all(0), cv::Scalar::all(255));
  MatX2f xy = test::jittered_disc(40, 12, 3, 61);
  MatX2f px = test::to_pixels(xy, ortho);
  TopologyOptions topt;
  topt.image_size = 128;
  CoarseTopology topo = triangulate_mean_shape(px, topt);
  TexelMap map = build_texel_map(topo);

  ValidMask valid = ValidMask::Constant(px.rows(), true);
  const int lost = 5;
  valid(lost) = false;
  MatX2f tracked = px;
  tracked.row(lost) << 0.f, 0.f;
  EncodeTimings t;
  EncodedFrame enc = encode_frame(scan, tex, tracked, topo, map, {}, valid, &t);

  REQUIRE(enc.shape3d.rows() == px.rows());
  CHECK(enc.status[lost] == LiftStatus::NotTracked);
  CHECK((enc.px.row(lost) - px.row(lost)).norm() < 1.f);  // the motion is the identity here
  for (Eigen::Index i = 0; i < px.rows(); ++i) {
    if (i == lost) continue;
    // On the scan: the exact barycentric lift (facet error only). In the
    // hole: a least-squares fit of the bumpy surface around it, which lands
    // 0.063 mm off in the clang (sanitizer) build and within 0.03 mm with gcc.
    const float tol = enc.status[i] == LiftStatus::InHole ? 0.1f : 0.03f;
    INFO("landmark " << i << (enc.status[i] == LiftStatus::InHole ? " (in the hole)" : ""));
    CHECK(std::abs(enc.shape3d(i, 2) - f(xy(i, 0), xy(i, 1))) < tol);
  }
  CHECK(enc.texture.type() == CV_32FC3);
  CHECK(enc.height.type() == CV_32FC1);
  CHECK(cv::countNonZero(enc.missing) > 5);  // the hole
  CHECK(t.total_ms > 0);
  CHECK(t.bake_ms > 0);

  // The regenerated surface lies on the analytic one; in the hole, close to it.
  LodGrid grid = build_lod_grid(topo, 8);
  Mesh m = regenerate_mesh(grid, topo, enc.shape3d, enc.height);
  double worst_surface = 0, worst_hole = 0;
  for (int p = 0; p < m.num_vertices(); ++p) {
    const float x = m.V(p, 0), y = m.V(p, 1);
    const double e = std::abs(m.V(p, 2) - f(x, y));
    const bool near_border = std::hypot(x, y) > 30.f;
    if (near_border) continue;
    if ((x + 12) * (x + 12) + (y - 6) * (y - 6) < 25.f)
      worst_hole = std::max(worst_hole, e);
    else
      worst_surface = std::max(worst_surface, e);
  }
  CHECK(worst_surface < 0.06);
  CHECK(worst_hole < 0.3);

  // Mismatched inputs are errors, not crashes.
  CHECK_THROWS_AS(encode_frame(scan, tex, px.topRows(3), topo, map), hf::Error);
  CHECK_THROWS_AS(encode_frame(scan, cv::Mat(), px, topo, map), hf::Error);
}
