// cameras.json, the lens model and the CPU camera raster (model/ingest/cameras.h).
#include "model/ingest/cameras.h"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <filesystem>
#include <opencv2/calib3d.hpp>

#include "model/core/error.h"
#include "model/ingest/rig_sim.h"

using namespace hf;
using namespace hf::ingest;

namespace {

const char* kGolden = R"({
  "convention": "opencv", "units": "mm",
  "cameras": [
    { "name": "left", "image_size": [640, 480],
      "K": [[800, 0, 319.5], [0, 805, 239.5], [0, 0, 1]],
      "distortion": [-0.1, 0.02, 0.001, -0.002, 0.003],
      "R": [[1, 0, 0], [0, -1, 0], [0, 0, -1]], "t": [1, 2, 500], "colour_reference": true },
    { "image_size": [320, 240], "K": [400, 0, 160, 0, 400, 120, 0, 0, 1],
      "distortion": [0.01, 0, 0, 0], "R": [1, 0, 0, 0, 1, 0, 0, 0, 1], "t": [0, 0, 0] }
  ]
})";

}  // namespace

TEST_CASE("cameras.json: golden file", "[ingest][cameras]") {
  const auto cams = parse_cameras_json(kGolden, "cameras.json");
  REQUIRE(cams.size() == 2);
  CHECK(cams[0].name == "left");
  CHECK(cams[0].image_size == cv::Size(640, 480));
  CHECK(cams[0].K(1, 1) == 805);
  CHECK(cams[0].distortion[4] == Approx(0.003));
  CHECK(cams[0].colour_reference);
  CHECK((cams[0].centre() - Eigen::Vector3d(-1, 2, 500)).norm() < 1e-9);
  CHECK(cams[1].name == "cam1");
  CHECK(cams[1].K(0, 2) == 160);
  CHECK(cams[1].distortion[0] == Approx(0.01));
  CHECK(cams[1].distortion[4] == 0);
  CHECK_FALSE(cams[1].colour_reference);
}

TEST_CASE("cameras.json: malformed input names the file, camera and field", "[ingest][cameras]") {
  auto bad = [](const std::string& camera_fields, const char* expect) {
    const std::string text =
        R"({"cameras": [{"name": "c", "image_size": [64, 48], )" + camera_fields + "}]}";
    INFO(text);
    CHECK_THROWS_WITH(parse_cameras_json(text, "rig/cameras.json"),
                      Catch::Contains("rig/cameras.json") && Catch::Contains(expect));
  };
  const std::string K = R"("K": [[50, 0, 32], [0, 50, 24], [0, 0, 1]], )";
  const std::string R = R"("R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], )";
  bad(R"("R": [[1,0,0],[0,1,0],[0,0,1]], "t": [0, 0, 0])", "missing \"K\"");
  bad(R"("K": [[50, 0, 32], [0, 50, 24]], )" + R + R"("t": [0, 0, 0])", "\"K\" must be a 3x3");
  bad(R"("K": [[-5, 0, 32], [0, 50, 24], [0, 0, 1]], )" + R + R"("t": [0, 0, 0])", "fx, fy > 0");
  bad(K + R"("R": [[1, 0, 0], [0, 1, 0], [0, 0, 2]], "t": [0, 0, 0])", "not a rotation");
  bad(K + R"("R": [[1, 0, 0], [0, 1, 0], [0, 0, -1]], "t": [0, 0, 0])", "not a rotation");
  bad(K + R + R"("t": [0, 0])", "\"t\" must be");
  bad(K + R + R"("t": [0, 0, 0], "distortion": [0.1, 0.2])", "\"distortion\" must be");
  bad(K + R + R"("t": [0, 0, 0], "distortion": [0, 0, 0, 0, 0, 0.5, 0, 0])", "not supported");
  CHECK_THROWS_WITH(parse_cameras_json(R"({"cameras": []})", "x.json"),
                    Catch::Contains("non-empty"));
  CHECK_THROWS_WITH(parse_cameras_json("{", "x.json"), Catch::Contains("not valid JSON"));
  CHECK_THROWS_WITH(
      parse_cameras_json(R"({"cameras": [{"name": "a", "image_size": [0, 1]}]})", "x.json"),
      Catch::Contains("\"a\"") && Catch::Contains("image_size"));
  const std::string one =
      R"({"name": "a", "image_size": [8, 8], "K": [1,0,0,0,1,0,0,0,1], "R": [1,0,0,0,1,0,0,0,1], "t": [0,0,0]})";
  CHECK_THROWS_WITH(parse_cameras_json("{\"cameras\": [" + one + "," + one + "]}", "x.json"),
                    Catch::Contains("used twice"));
}

TEST_CASE("cameras.json: write then read gives the same rig", "[ingest][cameras]") {
  const auto rig = frontal_rig(Eigen::Vector3f(0, 10, 40), RigOptions{});
  std::vector<Camera> cams;
  for (const auto& r : rig) cams.push_back(r.camera);
  const auto path = std::filesystem::path(HEIGHTFACE_TEST_TMP) / "ingest" / "cameras.json";
  write_cameras_json(path, cams);
  const auto back = read_cameras_json(path);
  REQUIRE(back.size() == cams.size());
  for (size_t i = 0; i < cams.size(); ++i) {
    CHECK(back[i].name == cams[i].name);
    CHECK((back[i].K - cams[i].K).norm() < 1e-9);
    CHECK((back[i].R - cams[i].R).norm() < 1e-9);
    CHECK((back[i].t - cams[i].t).norm() < 1e-9);
    CHECK((back[i].distortion - cams[i].distortion).norm() < 1e-12);
    CHECK(back[i].colour_reference == cams[i].colour_reference);
  }
}

TEST_CASE("cameras: projection matches cv::projectPoints", "[ingest][cameras]") {
  const auto cams = parse_cameras_json(kGolden, "cameras.json");
  const Camera& c = cams[0];
  cv::Mat K(3, 3, CV_64F), R(3, 3, CV_64F), dist(1, 5, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) {
      K.at<double>(r, k) = c.K(r, k);
      R.at<double>(r, k) = c.R(r, k);
    }
  for (int k = 0; k < 5; ++k) dist.at<double>(0, k) = c.distortion[k];
  cv::Mat rvec;
  cv::Rodrigues(R, rvec);
  cv::Mat tvec = (cv::Mat_<double>(3, 1) << c.t[0], c.t[1], c.t[2]);
  std::vector<cv::Point3d> pts{{0, 0, 0}, {80, -60, 30}, {-100, 90, -20}, {10, 120, 50}};
  std::vector<cv::Point2d> ref;
  cv::projectPoints(pts, rvec, tvec, K, dist, ref);
  for (size_t i = 0; i < pts.size(); ++i) {
    double depth = 0;
    const Eigen::Vector2d p = c.project({pts[i].x, pts[i].y, pts[i].z}, &depth);
    CHECK(p.x() == Approx(ref[i].x).margin(1e-6));
    CHECK(p.y() == Approx(ref[i].y).margin(1e-6));
    CHECK(depth == Approx(500 - pts[i].z));
  }
}

TEST_CASE("cameras: the CPU raster gives depth and the nearest surface", "[ingest][cameras]") {
  // A square at z = 0 seen from z = +400 by a camera looking toward -z.
  Camera c;
  c.image_size = {100, 100};
  c.K << 200, 0, 49.5, 0, 200, 49.5, 0, 0, 1;
  c.R << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  c.t = -c.R * Eigen::Vector3d(0, 0, 400);
  Mesh m;
  m.V.resize(8, 3);
  m.V << -50, -50, 0, 50, -50, 0, 50, 50, 0, -50, 50, 0,  //
      -10, -10, 100, 10, -10, 100, 10, 10, 100, -10, 10, 100;
  m.F.resize(4, 3);
  m.F << 0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7;
  const CameraRaster r = rasterise_camera(m, c);
  // Centre: the near square at depth 300; off-centre: the far one at 400.
  CHECK(r.depth.at<float>(50, 50) == Approx(300).epsilon(1e-4));
  CHECK(r.face.at<int>(50, 50) >= 2);
  CHECK(r.depth.at<float>(50, 30) == Approx(400).epsilon(1e-4));
  CHECK(r.face.at<int>(50, 30) < 2);
  // The far square spans +-50 mm at 400 mm: +-25 px around the centre.
  CHECK(r.face.at<int>(50, 23) == -1);
  CHECK(r.face.at<int>(50, 26) >= 0);
  CHECK(std::isinf(r.depth.at<float>(5, 5)));
  // Perspective-correct barycentrics reproduce the 3D point.
  const int f = r.face.at<int>(40, 60);
  const cv::Vec3f b = r.bary.at<cv::Vec3f>(40, 60);
  Eigen::Vector3f p = Eigen::Vector3f::Zero();
  for (int k = 0; k < 3; ++k) p += b[k] * m.V.row(m.F(f, k)).transpose();
  const Eigen::Vector2d q = c.project(p.cast<double>());
  CHECK(q.x() == Approx(60).margin(1e-3));
  CHECK(q.y() == Approx(40).margin(1e-3));
}
