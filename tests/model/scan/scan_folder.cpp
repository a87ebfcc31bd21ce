// ScanFolder: a small folder written by hand, and every way it can be wrong.
#include "model/scan/scan_folder.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <numbers>
#include <opencv2/core.hpp>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/scan/mesh_io.h"
#include "tests/helpers.h"

using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

// A patch of a cylinder of radius 80 mm around the y axis, y in [y0, y1], with
// cylindrical uv for `cyl`; `shift` moves it in x so that frames differ.
hf::Mesh patch(const hf::Cylinder& cyl, float y0, float y1, float shift = 0.f) {
  const int n = 5;
  hf::Mesh m;
  m.V.resize(n * n, 3);
  m.UV.resize(n * n, 2);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      float a = -0.8f + 1.6f * c / (n - 1), y = y0 + (y1 - y0) * r / (n - 1);
      Eigen::Vector3f p(80.f * std::sin(a) + shift, y, 80.f * std::cos(a));
      m.V.row(r * n + c) = p.transpose();
      m.UV.row(r * n + c) = cyl.uv(p).transpose();
    }
  m.F.resize(2 * (n - 1) * (n - 1), 3);
  int k = 0;
  for (int r = 0; r + 1 < n; ++r)
    for (int c = 0; c + 1 < n; ++c) {
      int a = r * n + c;
      m.F.row(k++) << a, a + 1, a + n + 1;
      m.F.row(k++) << a, a + n + 1, a + n;
    }
  m.FUV = m.F;
  return m;
}

cv::Mat image(int w, int h, int value = 128) {
  return cv::Mat(h, w, CV_8UC3, cv::Scalar(value, 60, 200));
}

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const hf::Error& e) {
    return e.what();
  }
  return "";
}

// frame_0000.obj (+ .mtl naming skin_a.png), frame_0001.obj (+ frame_0001.jpg),
// scan_2.ply (+ scan_2.bmp), frame_10.obj (+ frame_10.png); 32 x 16 textures.
struct Folder {
  hf::test::TempDir dir{"scan"};
  hf::Cylinder cyl;
  std::vector<hf::Mesh> meshes;
  Folder() {
    cyl.y0 = -100.f;
    cyl.y1 = 100.f;
    for (int i = 0; i < 4; ++i) meshes.push_back(patch(cyl, -60.f, 40.f, 0.5f * i));
    hf::write_obj(dir / "frame_0000.obj", meshes[0], "skin_a.png");
    hf::write_image_atomic(dir / "skin_a.png", image(32, 16));
    hf::write_obj(dir / "frame_0001.obj", meshes[1]);
    hf::write_image_atomic(dir / "frame_0001.jpg", image(32, 16));
    hf::write_ply_binary(dir / "scan_2.ply", meshes[2]);
    hf::write_image_atomic(dir / "scan_2.bmp", image(32, 16));
    hf::write_obj(dir / "frame_10.obj", meshes[3]);
    hf::write_image_atomic(dir / "frame_10.png", image(32, 16, 7));
    dir.write("notes.txt", "not a frame");
    dir.write("frame_extra.obj", "# no number in the name: not a frame\n");
  }
};

}  // namespace

TEST_CASE("scan folder: lists frames by number and resolves their textures", "[scan_folder]") {
  Folder f;
  hf::ScanFolder s(f.dir.path());
  REQUIRE(s.num_frames() == 4);
  CHECK(s.frame_files(0).number == 0);
  CHECK(s.frame_files(1).number == 1);
  CHECK(s.frame_files(2).number == 2);
  CHECK(s.frame_files(3).number == 10);
  CHECK(s.frame_files(0).texture == f.dir / "skin_a.png");
  CHECK(s.frame_files(1).texture == f.dir / "frame_0001.jpg");
  CHECK(s.frame_files(2).mesh == f.dir / "scan_2.ply");
  CHECK(s.frame_files(2).texture == f.dir / "scan_2.bmp");
  CHECK(s.texture_size() == cv::Size(32, 16));
  CHECK_FALSE(s.landmarks().has_value());
  CHECK_FALSE(s.has_mask());
  CHECK(s.read_mask().empty());

  // Defaults without sequence.json; y range = frame 0's [-60, 40] padded by 5 mm.
  CHECK(s.info().fps == 30.0);
  CHECK(s.info().projection == hf::TextureProjection::Cylindrical);
  CHECK_FALSE(s.info().y_range_given);
  CHECK(s.info().cylinder.y0 == Approx(-65.f).margin(1e-4));
  CHECK(s.info().cylinder.y1 == Approx(45.f).margin(1e-4));

  for (int i = 0; i < 4; ++i) {
    hf::Frame fr = s.read_frame(i);
    CHECK(fr.index == i);
    CHECK(fr.mesh.V == f.meshes[i].V);
    CHECK(fr.mesh.F == f.meshes[i].F);
    REQUIRE(fr.mesh.has_uv());
    // The PLY stores uv per corner; compare the corner values.
    bool same_uv = true;
    for (int t = 0; t < fr.mesh.num_faces(); ++t)
      for (int c = 0; c < 3; ++c)
        same_uv &= fr.mesh.UV.row(fr.mesh.FUV(t, c)) == f.meshes[i].UV.row(f.meshes[i].FUV(t, c));
    CHECK(same_uv);
    CHECK(fr.texture.type() == CV_8UC3);
    CHECK(fr.texture.size() == cv::Size(32, 16));
  }
  CHECK(s.read_texture(3).at<cv::Vec3b>(0, 0)[0] == 7);
  // An error in a frame names its mesh file and its position (frame 3 is
  // the file numbered 10).
  CHECK(hf::in_frame(s.read_frame(3), "no surface") ==
        s.frame_files(3).mesh.string() + " (frame 3): no surface");
}

TEST_CASE("scan folder: reads sequence.json, landmarks and the mask", "[scan_folder]") {
  Folder f;
  f.dir.write("sequence.json",
              R"({"fps": 60, "units": "mm", "texture_projection": "atlas",
                  "cylinder": {"center": [1.5, -2], "y_range": [-120, 130]}, "future": 1})");
  f.dir.write("landmarks.json",
              R"({"image_size": [32, 16], "landmarks": [{"name": "nose", "x": 16, "y": 8}]})");
  cv::Mat mask(16, 32, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(4, 4, 8, 4)).setTo(200);
  hf::write_image_atomic(f.dir / "mask.png", mask);
  hf::ScanFolder s(f.dir.path());
  CHECK(s.info().fps == 60.0);
  CHECK(s.info().projection == hf::TextureProjection::Atlas);
  CHECK(s.info().y_range_given);
  CHECK(s.info().cylinder.cx == 1.5f);
  CHECK(s.info().cylinder.cz == -2.f);
  CHECK(s.info().cylinder.y0 == -120.f);
  CHECK(s.info().cylinder.y1 == 130.f);
  REQUIRE(s.landmarks().has_value());
  CHECK(s.landmarks()->landmarks.at(0).name == "nose");
  REQUIRE(s.has_mask());
  cv::Mat m = s.read_mask();
  REQUIRE(m.type() == CV_8UC1);
  CHECK(cv::countNonZero(m) == 32);
  CHECK(m.at<uchar>(5, 5) == 255);

  // landmarks.pts is read when there is no landmarks.json.
  fs::remove(f.dir / "landmarks.json");
  f.dir.write("landmarks.pts", "version: 1\nn_points: 2\n{\n1 2\n3 4\n}\n");
  hf::ScanFolder p(f.dir.path());
  REQUIRE(p.landmarks().has_value());
  CHECK(p.landmarks()->landmarks.size() == 2);
}

TEST_CASE("scan folder: a frame without vt gets cylindrical uv from its positions",
          "[scan_folder]") {
  Folder f;
  hf::Mesh plain = f.meshes[1];
  plain.UV.resize(0, 2);
  plain.FUV.resize(0, 3);
  hf::write_obj(f.dir / "frame_0001.obj", plain);
  f.dir.write("sequence.json", R"({"cylinder": {"y_range": [-100, 100]}})");
  hf::ScanFolder s(f.dir.path());
  hf::Frame fr = s.read_frame(1);
  REQUIRE(fr.mesh.has_uv());
  CHECK(fr.mesh.UV.isApprox(f.meshes[1].UV, 1e-6f));

  f.dir.write("sequence.json", R"({"texture_projection": "atlas"})");
  hf::ScanFolder atlas(f.dir.path());
  CHECK_THAT(error_of([&] { atlas.read_frame(1); }),
             Contains("frame_0001.obj") && Contains("no texture coordinates"));
}

TEST_CASE("scan folder: malformed folders give errors naming the file and the problem",
          "[scan_folder]") {
  SECTION("not a folder, no frames, a number used twice") {
    hf::test::TempDir empty("empty");
    CHECK_THAT(error_of([&] { hf::ScanFolder s(empty / "nope"); }),
               Contains("nope") && Contains("not a folder"));
    CHECK_THAT(error_of([&] { hf::ScanFolder s(empty.path()); }), Contains("no frames"));
    Folder f;
    hf::write_obj(f.dir / "frame_0010.obj", f.meshes[0]);
    CHECK_THAT(error_of([&] { hf::ScanFolder s(f.dir.path()); }), Contains("used twice"));
  }
  SECTION("missing texture names the expected file") {
    Folder f;
    fs::remove(f.dir / "frame_0001.jpg");
    CHECK_THAT(error_of([&] { hf::ScanFolder s(f.dir.path()); }),
               Contains((f.dir / "frame_0001.png").string()) && Contains("missing"));
    fs::remove(f.dir / "skin_a.png");
    CHECK_THAT(error_of([&] { hf::ScanFolder s(f.dir.path()); }),
               Contains("skin_a.png") && Contains("map_Kd"));
  }
  SECTION("a texture that is not an image") {
    Folder f;
    f.dir.write("frame_0001.jpg", "not a jpeg");
    hf::ScanFolder s(f.dir.path());
    CHECK_THAT(error_of([&] { s.read_frame(1); }),
               Contains("frame_0001.jpg") && Contains("cannot read"));
  }
  SECTION("truncated file, NaN coordinates and empty mesh in a frame name the file and line") {
    Folder f;
    hf::ScanFolder s(f.dir.path());
    std::string text = hf::read_file(f.dir / "frame_0001.obj");
    hf::write_file_atomic(f.dir / "frame_0001.obj", text.substr(0, text.size() - 4));
    CHECK_THAT(error_of([&] { s.read_frame(1); }),
               Contains("frame_0001.obj:") && Contains("corner"));
    hf::write_file_atomic(f.dir / "frame_0001.obj",
                          "v 0 0 0\nv 1 0 0\nv nan 1 0\nvt 0 0\nf 1/1 2/1 3/1\n");
    CHECK_THAT(error_of([&] { s.read_frame(1); }),
               Contains("frame_0001.obj:3:") && Contains("NaN"));
    hf::write_file_atomic(f.dir / "frame_0001.obj", "# nothing\nv 0 0 0\n");
    CHECK_THAT(error_of([&] { s.read_frame(1); }),
               Contains("frame_0001.obj") && Contains("frame 1") && Contains("empty mesh"));
    hf::write_file_atomic(f.dir / "frame_0001.obj", "v 0 0 0\nv 1 0 0\nv 0 1e7 0\nf 1 2 3\n");
    CHECK_THAT(error_of([&] { s.read_frame(1); }),
               Contains("frame_0001.obj") && Contains("frame 1") && Contains("millimetres"));
    std::string ply = hf::read_file(f.dir / "scan_2.ply");
    hf::write_file_atomic(f.dir / "scan_2.ply", ply.substr(0, ply.size() - 10));
    CHECK_THAT(error_of([&] { s.read_frame(2); }),
               Contains("scan_2.ply") && Contains("face 31") && Contains("ends early"));
  }
  SECTION("a frame removed after the folder was opened names the file") {
    Folder f;
    hf::ScanFolder s(f.dir.path());
    fs::remove(f.dir / "frame_0001.obj");
    CHECK_THAT(error_of([&] { s.read_frame(1); }),
               Contains("frame_0001.obj") && Contains("exists"));
    fs::remove(f.dir / "frame_10.png");
    CHECK_THAT(error_of([&] { s.read_texture(3); }),
               Contains("frame_10.png") && Contains("does not exist"));
  }
  SECTION("a texture of another size than frame 0's names the frame") {
    Folder f;
    hf::write_image_atomic(f.dir / "frame_10.png", image(16, 16));
    hf::ScanFolder s(f.dir.path());
    CHECK_THAT(error_of([&] { s.read_frame(3); }), Contains("frame_10.png") &&
                                                       Contains("frame 3") && Contains("16 x 16") &&
                                                       Contains("32 x 16"));
  }
  SECTION("bad sequence.json fields name the file and the field") {
    Folder f;
    auto seq_err = [&](const std::string& text) {
      f.dir.write("sequence.json", text);
      return error_of([&] { hf::ScanFolder s(f.dir.path()); });
    };
    CHECK_THAT(seq_err(R"({"fps": -1})"), Contains("sequence.json") && Contains("'fps'"));
    CHECK_THAT(seq_err(R"({"fps": "30"})"), Contains("'fps'") && Contains("number"));
    CHECK_THAT(seq_err(R"({"texture_projection": "spherical"})"),
               Contains("'texture_projection'") && Contains("spherical"));
    CHECK_THAT(seq_err(R"({"cylinder": {"y_range": [10, -10]}})"),
               Contains("'cylinder.y_range'") && Contains("increasing"));
    CHECK_THAT(seq_err(R"({"cylinder": {"center": [0]}})"), Contains("'cylinder.center'"));
    CHECK_THAT(seq_err(R"({"units": "cm"})"), Contains("'units'") && Contains("millimetres"));
    CHECK_THAT(seq_err("{\n  \"fps\": 30,\n  \"cylinder\": {\n}}}"), Contains("sequence.json:4:"));
  }
  SECTION("a landmark off the texture names the landmark") {
    Folder f;
    f.dir.write("landmarks.json", R"({"landmarks": [{"name": "a", "x": 3, "y": 3},
                                                    {"name": "chin", "x": 12, "y": 16.5}]})");
    CHECK_THAT(error_of([&] { hf::ScanFolder s(f.dir.path()); }),
               Contains("landmarks.json") && Contains("'chin'") && Contains("32 x 16"));
    f.dir.write("landmarks.json", R"({"image_size": [64, 32], "landmarks": []})");
    CHECK_THAT(error_of([&] { hf::ScanFolder s(f.dir.path()); }),
               Contains("landmarks.json") && Contains("64 x 32") && Contains("32 x 16"));
  }
  SECTION("a mask of the wrong size says so") {
    Folder f;
    hf::write_image_atomic(f.dir / "mask.png", cv::Mat(16, 16, CV_8UC1, cv::Scalar(255)));
    CHECK_THAT(error_of([&] { hf::ScanFolder s(f.dir.path()); }),
               Contains("mask.png") && Contains("16 x 16") && Contains("32 x 16"));
  }
}
