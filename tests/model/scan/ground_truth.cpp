// ground_truth/points.json: round trip with hidden points, malformed cases.
#include "model/scan/ground_truth.h"

#include <catch2/catch.hpp>

#include "model/core/error.h"
#include "tests/helpers.h"

using Catch::Matchers::Contains;

TEST_CASE("ground truth: points.json round-trips with hidden points as null", "[ground_truth]") {
  hf::test::TempDir dir("gt");
  hf::GroundTruthPoints gt;
  gt.names = {"nose_tip", "m0", "m1"};
  gt.uv_px = {{Eigen::Vector2f(256.25f, 100.1f), std::nullopt, Eigen::Vector2f(1.f, 2.f)},
              {Eigen::Vector2f(257.f, 101.f), Eigen::Vector2f(3.5f, 4.5f), std::nullopt}};
  gt.xyz = {{Eigen::Vector3f(0.123f, 45.6f, 98.7f), std::nullopt, Eigen::Vector3f(-1.f, 2.f, 3.f)},
            {Eigen::Vector3f(0.2f, 45.f, 99.f), Eigen::Vector3f(4.f, 5.f, 6.f), std::nullopt}};
  hf::write_ground_truth_points(dir / "ground_truth/points.json", gt);
  hf::GroundTruthPoints r = hf::read_ground_truth_points(dir / "ground_truth/points.json");
  CHECK(r.names == gt.names);
  REQUIRE(r.uv_px.size() == 2);
  REQUIRE(r.xyz.size() == 2);
  for (int f = 0; f < 2; ++f)
    for (int p = 0; p < 3; ++p) {
      CHECK(r.uv_px[f][p].has_value() == gt.uv_px[f][p].has_value());
      CHECK(r.xyz[f][p].has_value() == gt.xyz[f][p].has_value());
      if (gt.uv_px[f][p]) CHECK(*r.uv_px[f][p] == *gt.uv_px[f][p]);
      if (gt.xyz[f][p]) CHECK(*r.xyz[f][p] == *gt.xyz[f][p]);
    }
}

TEST_CASE("ground truth: malformed points.json names the file and the entry", "[ground_truth]") {
  hf::test::TempDir dir("gtbad");
  auto err = [&](const std::string& text) {
    auto p = dir.write("points.json", text);
    try {
      hf::read_ground_truth_points(p);
    } catch (const hf::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(err(R"({"names": ["a"], "frames": [{"uv_px": [[1, 2]], "xyz": [[1, 2]]}]})"),
             Contains("points.json") && Contains("frames[0].xyz[0]"));
  CHECK_THAT(err(R"({"names": ["a", "b"], "frames": [{"uv_px": [[1, 2]], "xyz": [null, null]}]})"),
             Contains("frames[0].uv_px") && Contains("2 entries"));
  CHECK_THAT(err(R"({"names": ["a"]})"), Contains("points.json"));
  CHECK_THAT(err("{\"names\": [\"a\"],\n\"frames\": [}"), Contains("points.json:2:"));
}
