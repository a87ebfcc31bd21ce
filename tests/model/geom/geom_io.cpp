#include "model/geom/geom_io.h"

#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "model/core/error.h"
#include "model/geom/coarse.h"
#include "tests/helpers.h"
#include "tests/model/geom/fixtures.h"

using namespace hf;
using namespace hf::geom;

TEST_CASE("geom io: topology and encoded frames survive a round trip", "[geom][io]") {
  hf::test::TempDir dir("geom_io");
  TopologyOptions opt;
  opt.image_size = 64;
  CoarseTopology topo =
      triangulate_mean_shape(geom::test::jittered_disc(50, 20, 4, 71).array() + 100.f, opt);
  write_topology(dir / "topology.json", topo);
  CoarseTopology back = read_topology(dir / "topology.json");
  CHECK(back.triangles == topo.triangles);
  CHECK((back.mean_px - topo.mean_px).cwiseAbs().maxCoeff() < 1e-4f);
  CHECK((back.mean_img - topo.mean_img).cwiseAbs().maxCoeff() < 1e-4f);
  CHECK(back.image_size == 64);
  CHECK((back.used == topo.used).all());
  CHECK(back.ray_smoothing == topo.ray_smoothing);
  CHECK(topo.ray_base == kDefaultRayBase);  // new topologies
  CHECK(back.ray_base == kDefaultRayBase);
  topo.ray_base = RayBase::PnTriangles;
  write_topology(dir / "pn.json", topo);
  CHECK(read_topology(dir / "pn.json").ray_base == RayBase::PnTriangles);
  topo.ray_base = RayBase::Linear;
  write_topology(dir / "linear.json", topo);
  CHECK(read_topology(dir / "linear.json").ray_base == RayBase::Linear);
  {
    // Written before the ray base was kept: no "ray_base", the flat triangles.
    std::ifstream in(dir / "linear.json");
    nlohmann::json j = nlohmann::json::parse(in);
    j.erase("ray_base");
    dir.write("old.json", j.dump());
    CHECK(read_topology(dir / "old.json").ray_base == RayBase::Linear);
    j["ray_base"] = "loop";
    dir.write("unknown.json", j.dump());
    CHECK_THROWS_WITH(read_topology(dir / "unknown.json"),
                      Catch::Contains("ray_base") && Catch::Contains("loop"));
  }

  EncodedFrame enc;
  enc.frame = 7;
  enc.shape3d = MatX3f::Random(topo.num_landmarks(), 3) * 50.f;
  enc.px = topo.mean_px;
  enc.status.assign(topo.num_landmarks(), LiftStatus::OnSurface);
  enc.status[2] = LiftStatus::InHole;
  enc.status[3] = LiftStatus::NotTracked;
  enc.status[4] = LiftStatus::OffScan;
  enc.texture = cv::Mat(64, 64, CV_32FC3);
  cv::randu(enc.texture, 0.0, 1.0);
  enc.height = cv::Mat(64, 64, CV_32FC1);
  cv::randu(enc.height, -15.0, 15.0);
  enc.missing = cv::Mat(64, 64, CV_8UC1, cv::Scalar(0));
  enc.missing.at<uint8_t>(5, 6) = 255;
  write_encoded_frame(dir.path(), enc);
  EncodedFrame r = read_encoded_frame(dir.path(), 7);
  CHECK((r.shape3d - enc.shape3d).cwiseAbs().maxCoeff() < 1e-4f);
  CHECK(r.status == enc.status);
  CHECK(cv::norm(r.height, enc.height, cv::NORM_INF) <= 0.0006);  // 1 um steps
  CHECK(cv::norm(r.texture, enc.texture, cv::NORM_INF) <= 0.5 / 255 + 1e-6);
  CHECK(cv::norm(r.missing, enc.missing, cv::NORM_INF) == 0);
  CHECK(r.mask.empty());

  CHECK_THROWS_AS(read_encoded_frame(dir.path(), 8), hf::Error);
  dir.write("bad.json", "{\"image_size\": 64, \"triangles\": [[0, 1]]}");
  CHECK_THROWS_AS(read_topology(dir / "bad.json"), hf::Error);
}
