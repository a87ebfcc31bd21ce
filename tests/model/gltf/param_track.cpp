// Parameter track files: golden, round trip and malformed cases.
#include "model/gltf/param_track.h"

#include <catch2/catch.hpp>

#include "model/core/error.h"
#include "tests/helpers.h"

using namespace hf;
using Catch::Matchers::Contains;

namespace {

std::string track_error(const std::string& text) {
  try {
    gltf::parse_param_track(text, "t.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("param track: reads the documented example", "[gltf][params]") {
  const gltf::ParamTrack t = gltf::parse_param_track(R"({
    "format": "heightface-params", "version": 1, "units": "sd",
    "frames": [
      {"time": 0.0, "params": [0.5, -1.2], "pose": {"rotation": [0, 0, 0, 1], "translation": [1, 2, 3]}},
      {"time": 0.04, "params": [1.0, 0.0], "pose": {"rotation": [0, 0.7071068, 0, 0.7071068], "translation": [0, 0, 0]}}
    ]})",
                                                     "golden.json");
  REQUIRE(t.num_frames() == 2);
  CHECK(t.units == gltf::ParamUnits::StdDev);
  CHECK(t.params.cols() == 2);
  CHECK(t.params(0, 1) == Approx(-1.2f));
  CHECK(t.times[1] == Approx(0.04f));
  REQUIRE(t.has_pose());
  CHECK(t.rotation[1].y() == Approx(0.7071068f));
  CHECK(t.translation(0, 2) == 3.0f);
  CHECK(t.scale.empty());
}

TEST_CASE("param track: round-trips through its file", "[gltf][params]") {
  gltf::ParamTrack t;
  t.units = gltf::ParamUnits::Model;
  t.times = {0.0f, 0.5f, 1.25f};
  t.params = Eigen::MatrixXf::Random(3, 4);
  t.rotation.assign(3, Eigen::Quaternionf(Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitX())));
  t.translation = MatX3f::Random(3, 3);
  t.scale = {1.0f, 1.1f, 0.9f};
  test::TempDir dir("params");
  gltf::write_param_track(dir / "t.json", t);
  const gltf::ParamTrack b = gltf::read_param_track(dir / "t.json");
  CHECK(b.units == gltf::ParamUnits::Model);
  CHECK(b.times == t.times);
  CHECK((b.params - t.params).cwiseAbs().maxCoeff() < 1e-6f);
  CHECK((b.translation - t.translation).cwiseAbs().maxCoeff() < 1e-6f);
  CHECK(b.scale[1] == Approx(1.1f));
  CHECK(b.rotation[2].angularDistance(t.rotation[2]) < 1e-5f);
}

TEST_CASE("param track: malformed files name the frame and the problem", "[gltf][params]") {
  const std::string head = R"({"format": "heightface-params", "version": 1, "frames": )";
  CHECK_THAT(track_error("{"), Contains("invalid JSON"));
  CHECK_THAT(track_error(R"({"format": "x", "version": 1, "frames": []})"),
             Contains("heightface-params"));
  CHECK_THAT(track_error(R"({"format": "heightface-params", "version": 2, "frames": []})"),
             Contains("version 1"));
  CHECK_THAT(track_error(head + "[]}"), Contains("non-empty"));
  CHECK_THAT(
      track_error(head + R"([{"time": 0, "params": [1]}, {"time": 0, "params": [1]}])" + "}"),
      Contains("frames[1].time"));
  CHECK_THAT(
      track_error(head + R"([{"time": 0, "params": [1]}, {"time": 1, "params": [1, 2]}])" + "}"),
      Contains("frames[1].params"));
  CHECK_THAT(
      track_error(head + R"([{"time": 0, "params": [1], "pose": {"rotation": [0, 0, 0, 2]}}])" +
                  "}"),
      Contains("unit quaternion"));
  CHECK_THAT(
      track_error(head + R"([{"time": 0, "params": [1], "pose": {"rotation": [0, 0, 0, 1]}},)" +
                  R"({"time": 1, "params": [1]}])" + "}"),
      Contains("every frame or in none"));
  CHECK_THAT(track_error(head + R"([{"time": 0, "parms": [1]}])" + "}"),
             Contains("unknown key \"parms\""));
  CHECK_THAT(track_error(head + R"([{"time": 0, "params": ["a"]}])" + "}"),
             Contains("frames[0].params[0]"));
}
