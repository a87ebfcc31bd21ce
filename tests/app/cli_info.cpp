// heightface-cli info on a small folder written by hand: the --json summary
// holds what the folder holds; a broken folder exits 1 naming the problem.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "model/core/atomic_file.h"
#include "model/scan/mesh_io.h"
#include "tests/app/cli_run.h"
#include "tests/app/small_scan.h"
#include "tests/helpers.h"

namespace {

using Run = hf::test::CliRun;
using hf::test::run_cli;

hf::Mesh triangle_fan(int n, float y0) {
  hf::Mesh m;
  m.V.resize(n + 1, 3);
  m.UV.resize(n + 1, 2);
  m.V.row(0) << 0.f, y0, 90.f;
  m.UV.row(0) << 0.5f, 0.5f;
  for (int i = 0; i < n; ++i) {
    float a = 6.2831853f * i / n;
    m.V.row(i + 1) << 20.f * std::cos(a), y0 + 20.f * std::sin(a), 88.f;
    m.UV.row(i + 1) << 0.5f + 0.1f * std::cos(a), 0.5f + 0.1f * std::sin(a);
  }
  m.F.resize(n, 3);
  for (int i = 0; i < n; ++i) m.F.row(i) << 0, i + 1, (i + 1) % n + 1;
  m.FUV = m.F;
  return m;
}

}  // namespace

TEST_CASE("cli info: summarises a scan folder as json", "[cli][info]") {
  hf::test::TempDir dir("info");
  hf::write_obj(dir / "frame_0000.obj", triangle_fan(8, 0.f));
  hf::write_obj(dir / "frame_0001.obj", triangle_fan(12, 5.f));
  for (const char* t : {"frame_0000.png", "frame_0001.png"})
    hf::write_image_atomic(dir / t, cv::Mat(24, 48, CV_8UC3, cv::Scalar(1, 2, 3)));
  dir.write("sequence.json", R"({"fps": 25, "cylinder": {"y_range": [-50, 50]}})");
  dir.write("landmarks.json",
            R"({"landmarks": [{"name": "a", "x": 1, "y": 2}, {"name": "b", "x": 3, "y": 4}]})");

  Run r = run_cli("--json info " + dir.path().string(), hf::test::Stderr::Drop);
  REQUIRE(r.status == 0);
  nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j["frames"] == 2);
  CHECK(j["fps"] == 25.0);
  CHECK(j["texture_projection"] == "cylindrical");
  CHECK(j["texture_size"] == nlohmann::json({48, 24}));
  CHECK(j["landmarks"] == 2);
  CHECK(j["mask"] == false);
  CHECK(j["cylinder"]["y_range"] == nlohmann::json({-50.0, 50.0}));
  REQUIRE(j["frame_details"].size() == 2);
  CHECK(j["frame_details"][0]["vertices"] == 9);
  CHECK(j["frame_details"][1]["faces"] == 12);

  Run one = run_cli("--json info " + dir.path().string() + " --frame 1", hf::test::Stderr::Drop);
  REQUIRE(one.status == 0);
  nlohmann::json k = nlohmann::json::parse(one.out);
  REQUIRE(k["frame_details"].size() == 1);
  CHECK(k["frame_details"][0]["index"] == 1);
  CHECK(k["frame_details"][0]["vertices"] == 13);

  CHECK(run_cli("info " + dir.path().string() + " --frame 2", hf::test::Stderr::Drop).status == 2);

  hf::write_file_atomic(dir / "frame_0001.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
  Run bad = run_cli("info " + dir.path().string());
  CHECK(bad.status == 1);
  CHECK_THAT(bad.out, Catch::Matchers::Contains("frame_0001.obj:3:"));
}

#include "model/pca/model_io.h"
#include "tests/model/gltf/node_tools.h"
#include "tests/model/gltf/test_model.h"

TEST_CASE("cli info: summarises a model folder and names its scan folder and tracks",
          "[cli][info]") {
  hf::test::TempDir dir("info_model");
  hf::pca::AppearanceModel m = hf::test::make_model();
  m.source.scan_dir = "../../captures/scan";
  m.source.tracks = "../tracks.json";
  hf::pca::save_model(dir / "models" / "face", m);
  dir.write("captures/scan/sequence.json", "{}");
  dir.write("models/tracks.json", "{}");
  const std::string q = hf::test::shell_quote(dir.path().string());
  Run r = run_cli("--json info " + q + "/models/face --lod 4", hf::test::Stderr::Drop);
  INFO(r.out);
  REQUIRE(r.status == 0);
  nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j["frames"] == 20);
  CHECK(j["modes"] == 3);
  CHECK(j["variance_kept"].get<double>() == Approx(1.0));
  CHECK(j["landmarks"] == m.num_landmarks());
  CHECK(j["coarse_triangles"] == m.topology.num_triangles());
  CHECK(j["lod"]["level"] == 4);
  CHECK(j["lod"]["triangles"] == 16 * m.topology.num_triangles());
  CHECK(j["scan_dir"] == (dir / "captures" / "scan").lexically_normal().string());
  CHECK(j["tracks"] == (dir / "models" / "tracks.json").lexically_normal().string());
  CHECK(j["sources_from"] == "model.json");

  // Not recorded, and no layout to tell: both null; the text names them "not found".
  m.source = {};
  hf::pca::save_model(dir / "lone", m);
  r = run_cli("--json info " + q + "/lone", hf::test::Stderr::Drop);
  REQUIRE(r.status == 0);
  j = nlohmann::json::parse(r.out);
  CHECK(j["scan_dir"].is_null());
  CHECK(j["tracks"].is_null());
  r = run_cli("info " + q + "/lone");
  CHECK(r.out.find("scan folder   (not found)") != std::string::npos);
  CHECK(r.out.find("variance") != std::string::npos);
  r = run_cli("info " + q + "/lone --frame 2");
  CHECK(r.status == 2);
}

TEST_CASE("cli demo: --dir names the demo folder ($HEIGHTFACE_DEMO_DIR) and makes nothing",
          "[cli][demo]") {
  hf::test::TempDir dir("demo_dir");
  const std::string where = (dir / "d").string();
  const char* before = std::getenv("HEIGHTFACE_DEMO_DIR");
  const std::string saved = before ? before : "";
  ::setenv("HEIGHTFACE_DEMO_DIR", where.c_str(), 1);
  const Run r = run_cli("demo --dir", hf::test::Stderr::Drop);
  if (before)
    ::setenv("HEIGHTFACE_DEMO_DIR", saved.c_str(), 1);
  else
    ::unsetenv("HEIGHTFACE_DEMO_DIR");
  REQUIRE(r.status == 0);
  CHECK(r.out == where + "\n");
  CHECK_FALSE(std::filesystem::exists(where));
}

TEST_CASE(
    "cli eval: against a generated folder, the truth coverage and folds per frame and their plots",
    "[cli][eval]") {
  const std::filesystem::path scan = hf::test::gui::small_scan();
  hf::test::TempDir dir("cli_eval_scan");
  const std::string q = hf::test::shell_quote(dir.path().string());
  const Run r = run_cli("--json --quiet eval " +
                            hf::test::shell_quote((scan / ".heightface" / "model").string()) + " " +
                            hf::test::shell_quote(scan.string()) + " -o " + q +
                            "/plots --max-modes 3 --samples 5 --lod 4 --coverage-lod 4",
                        hf::test::Stderr::Drop);
  INFO(r.out);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  const auto& frames = j["truth_coverage"]["frames"];
  REQUIRE(frames.size() == 6);
  int above = 0;
  for (const auto& f : frames) {
    CHECK(f["truth_folded_edges"].get<int>() >= 0);  // the clean surface was counted
    above += f["folded_edges"].get<int>() > f["truth_folded_edges"].get<int>() ? 1 : 0;
  }
  CHECK(j["truth_coverage"]["frames_above_truth_folds"] == above);
  for (const char* f : {"truth_coverage.png", "folds.png"}) {
    const cv::Mat img = cv::imread((dir / "plots" / f).string());
    CHECK(img.cols == 640);
    CHECK(img.rows == 480);
  }
}
