// landmarks.json and iBUG .pts: golden, round-trip and malformed cases.
#include "model/scan/landmarks.h"

#include <catch2/catch.hpp>

#include "model/core/error.h"
#include "tests/helpers.h"

using Catch::Matchers::Contains;

namespace {

template <typename Fn>
std::string error_of(Fn fn) {
  try {
    fn();
  } catch (const hf::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("landmarks: reads landmarks.json in pixels", "[landmarks]") {
  hf::LandmarkSet s = hf::parse_landmarks_json(R"({
    "image_size": [1024, 512],
    "landmarks": [
      { "name": "mouth_left", "x": 540.5, "y": 410.0 },
      { "name": "mouth_right", "x": 482, "y": 411.5 }
    ]})",
                                               "landmarks.json");
  CHECK(s.image_width == 1024);
  CHECK(s.image_height == 512);
  REQUIRE(s.landmarks.size() == 2);
  CHECK(s.landmarks[0].name == "mouth_left");
  CHECK(s.landmarks[0].px == Eigen::Vector2f(540.5f, 410.f));
  CHECK(s.landmarks[1].px == Eigen::Vector2f(482.f, 411.5f));
  hf::LandmarkSet no_size = hf::parse_landmarks_json(R"({"landmarks": []})", "l.json");
  CHECK(no_size.image_width == 0);
  CHECK(no_size.landmarks.empty());
}

TEST_CASE("landmarks: reads iBUG .pts with names p1..pN", "[landmarks]") {
  hf::LandmarkSet s = hf::parse_pts(
      "version: 1\r\nn_points:  3\r\n{\r\n10.5 20\r\n  30 40.25\n\n1e2 7\n}\n", "face.pts");
  REQUIRE(s.landmarks.size() == 3);
  CHECK(s.landmarks[0].name == "p1");
  CHECK(s.landmarks[2].name == "p3");
  CHECK(s.landmarks[0].px == Eigen::Vector2f(10.5f, 20.f));
  CHECK(s.landmarks[1].px == Eigen::Vector2f(30.f, 40.25f));
  CHECK(s.landmarks[2].px == Eigen::Vector2f(100.f, 7.f));
}

TEST_CASE("landmarks: json and pts writers round-trip exactly", "[landmarks]") {
  hf::test::TempDir dir("lm");
  hf::LandmarkSet s;
  s.image_width = 640;
  s.image_height = 480;
  s.landmarks = {
      {"brow_left", {100.123f, 50.5f}}, {"chin", {320.f, 479.99f}}, {"x", {0.1f, 1e-3f}}};
  hf::write_landmarks_json(dir / "landmarks.json", s);
  hf::LandmarkSet j = hf::read_landmarks(dir / "landmarks.json");
  CHECK(j.image_width == 640);
  CHECK(j.image_height == 480);
  REQUIRE(j.landmarks.size() == 3);
  for (int i = 0; i < 3; ++i) {
    CHECK(j.landmarks[i].name == s.landmarks[i].name);
    CHECK(j.landmarks[i].px == s.landmarks[i].px);
  }
  hf::write_pts(dir / "face.pts", s);
  hf::LandmarkSet p = hf::read_landmarks(dir / "face.pts");
  REQUIRE(p.landmarks.size() == 3);
  for (int i = 0; i < 3; ++i) CHECK(p.landmarks[i].px == s.landmarks[i].px);
  CHECK(p.landmarks[1].name == "p2");
}

TEST_CASE("landmarks: malformed files name the file, the line or landmark, and the problem",
          "[landmarks]") {
  auto json_err = [](const std::string& t) {
    return error_of([&] { hf::parse_landmarks_json(t, "landmarks.json"); });
  };
  auto pts_err = [](const std::string& t) { return error_of([&] { hf::parse_pts(t, "f.pts"); }); };
  CHECK_THAT(json_err("{\n \"landmarks\": [\n  {\"name\": \"a\", \"x\": 1, \"y\": }\n]}"),
             Contains("landmarks.json:3:") && Contains("invalid JSON"));
  // Found by fuzzing: nlohmann reports a too-large number as out_of_range, not parse_error.
  CHECK_THAT(json_err("{\n\"landmarks\": [1e999999]}"),
             Contains("landmarks.json:2:") && Contains("number overflow"));
  CHECK_THAT(json_err("[1, 2]"), Contains("landmarks.json") && Contains("object"));
  CHECK_THAT(json_err(R"({"landmarks": [{"name": "a", "x": "1", "y": 2}]})"),
             Contains("landmarks[0] ('a').x") && Contains("number"));
  CHECK_THAT(json_err(R"({"landmarks": [{"name": "a", "x": 1}]})"), Contains("('a') has no \"y\""));
  CHECK_THAT(json_err(R"({"landmarks": [{"x": 1, "y": 1}]})"),
             Contains("landmarks[0]") && Contains("name"));
  CHECK_THAT(
      json_err(R"({"landmarks": [{"name": "a", "x": 1, "y": 1}, {"name": "a", "x": 2, "y": 2}]})"),
      Contains("landmarks[1] ('a')") && Contains("twice"));
  CHECK_THAT(
      json_err(R"({"image_size": [100, 100], "landmarks": [{"name": "nose", "x": 50, "y": 150}]})"),
      Contains("landmarks.json") && Contains("'nose'") && Contains("off the 100 x 100 texture"));
  CHECK_THAT(json_err(R"({"image_size": [100], "landmarks": []})"), Contains("image_size"));
  CHECK_THAT(json_err(R"({"image_size": [100, 0.5], "landmarks": []})"), Contains("image_size"));

  CHECK_THAT(pts_err("version: 1\nn_points: 2\n{\n1 2\n3\n}\n"),
             Contains("f.pts:5:") && Contains("point 2"));
  CHECK_THAT(pts_err("version: 1\nn_points: 3\n{\n1 2\n3 4\n}\n"),
             Contains("f.pts:6:") && Contains("n_points"));
  CHECK_THAT(pts_err("version: 1\nn_points: 1\n{\n1 2\n"),
             Contains("f.pts") && Contains("truncated"));
  CHECK_THAT(pts_err("version: 1\nn_points: 1\n{\nnan 2\n}\n"),
             Contains("f.pts:4:") && Contains("finite"));
  CHECK_THAT(pts_err("hello\n"), Contains("f.pts:1:") && Contains("not an iBUG"));
  CHECK_THAT(pts_err("version: 1\nn_points: x\n"), Contains("f.pts:2:"));
  CHECK_THAT(pts_err("n_points: 1\n{\n1 2 3\n}\n"),
             Contains("f.pts:3:") && Contains("more than two"));

  hf::LandmarkSet s;
  s.landmarks = {{"a", {1, 1}}, {"chin", {20, -0.5f}}};
  CHECK_THAT(error_of([&] { hf::check_landmarks_on_image(s, 64, 64, "lm.json"); }),
             Contains("lm.json") && Contains("landmark 2 ('chin')"));
  CHECK(error_of([&] { hf::check_landmarks_on_image(s, 64, 64, "lm.json"); }).find("'a'") ==
        std::string::npos);
}
