#include "model/pca/model_io.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/pca/build.h"
#include "model/pca/synthesis.h"
#include "tests/model/pca/fixtures.h"

using namespace hf;
using namespace hf::pca;
namespace fs = std::filesystem;

namespace {

AppearanceModel small_model(int modes = 4) {
  test::SetOptions so;
  so.frames = 12;
  so.noise = 0.01;
  test::SyntheticSet s = test::make_set(so);
  BuildOptions o;
  o.modes = modes;
  return build_model(s.topology, s.mask, s.frames, o);
}

fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::path(HEIGHTFACE_TEST_TMP) / name;
  fs::remove_all(d);
  return d;
}

void edit_json(const fs::path& dir, const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j = nlohmann::json::parse(read_file(dir / "model.json"));
  edit(j);
  write_file_atomic(dir / "model.json", j.dump());
}

}  // namespace

TEST_CASE("model folder: save and load round trip within 16-bit quantisation", "[pca][model_io]") {
  AppearanceModel m = small_model();
  fs::path dir = fresh_dir("model_roundtrip");
  save_model(dir, m);
  CHECK(fs::exists(dir / "model.json"));
  CHECK(fs::exists(dir / "modes/texture_003.png"));
  CHECK(fs::exists(dir / "gram.bin"));
  // No temporary sibling left behind.
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    CHECK(e.path().filename().string().find("model_roundtrip.tmp") == std::string::npos);

  AppearanceModel l = load_model(dir);
  REQUIRE(l.num_modes() == m.num_modes());
  REQUIRE(l.num_texels() == m.num_texels());
  CHECK(l.texels == m.texels);
  CHECK((l.eigenvalues - m.eigenvalues).norm() == 0.0);
  CHECK((l.mean_shape - m.mean_shape).norm() == 0.f);
  CHECK((l.shape_modes - m.shape_modes).norm() == 0.f);
  CHECK(l.weights.texture == m.weights.texture);
  CHECK((l.gram.texture - m.gram.texture).norm() == 0.0);
  for (int i = 0; i < m.num_frames(); ++i) {
    CHECK((l.frames[i].params - m.frames[i].params).norm() == 0.f);
    CHECK((l.frames[i].pose.R - m.frames[i].pose.R).norm() == 0.0);
  }
  // Images: quantisation step is range / 65535; errors within half a step.
  auto within = [](const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
    for (int k = 0; k < a.cols(); ++k) {
      float range = 2.f * b.col(k).cwiseAbs().maxCoeff();
      REQUIRE((a.col(k) - b.col(k)).cwiseAbs().maxCoeff() <= 0.51f * range / 65535.f + 1e-7f);
    }
  };
  within(l.texture_modes, m.texture_modes);
  within(l.height_modes, m.height_modes);
  float hr = m.mean_height.maxCoeff() - m.mean_height.minCoeff();
  CHECK((l.mean_height - m.mean_height).cwiseAbs().maxCoeff() <= 0.51f * hr / 65535.f + 1e-6f);
  // A synthesis from the loaded model matches the original closely.
  Eigen::VectorXf b = m.frames[3].params;
  CHECK((synthesize_texture(l, b) - synthesize_texture(m, b)).cwiseAbs().maxCoeff() < 1e-3f);

  // Saving again replaces the folder.
  AppearanceModel m2 = small_model(2);
  save_model(dir, m2);
  CHECK(load_model(dir).num_modes() == 2);
  CHECK_FALSE(fs::exists(dir / "modes/texture_003.png"));
}

TEST_CASE("model folder: read in steps (the mean, then mode by mode) equals load_model",
          "[pca][model_io]") {
  AppearanceModel m = small_model(3);
  fs::path dir = fresh_dir("model_steps");
  save_model(dir, m);
  const AppearanceModel whole = load_model(dir);
  ModelReading r = read_model_start(dir);
  REQUIRE(r.model.num_modes() == 3);
  CHECK(r.model.height_modes.size() == 0);
  CHECK(r.model.texture_modes.size() == 0);
  CHECK(r.model.texels == whole.texels);
  CHECK((r.model.mean_height - whole.mean_height).cwiseAbs().maxCoeff() == 0.0f);
  CHECK((r.model.mean_texture - whole.mean_texture).cwiseAbs().maxCoeff() == 0.0f);
  CHECK((r.model.shape_modes - whole.shape_modes).cwiseAbs().maxCoeff() == 0.0f);
  CHECK(r.model.frames.size() == whole.frames.size());
  const Eigen::Index M = r.model.num_texels();
  for (int k : {2, 0, 1}) {  // any order
    Eigen::VectorXf t(3 * M), h(M);
    read_model_mode(r, k, t.data(), h.data());
    CHECK((t - whole.texture_modes.col(k)).cwiseAbs().maxCoeff() == 0.0f);
    CHECK((h - whole.height_modes.col(k)).cwiseAbs().maxCoeff() == 0.0f);
  }
  fs::remove(dir / "modes/height_001.png");
  Eigen::VectorXf h(M);
  CHECK_THROWS_WITH(read_model_mode(r, 1, nullptr, h.data()), Catch::Contains("height_001.png"));
}

TEST_CASE("model folder: the images open as 16-bit pictures with zero at mid-grey",
          "[pca][model_io]") {
  AppearanceModel m = small_model(2);
  fs::path dir = fresh_dir("model_images");
  save_model(dir, m);
  cv::Mat t = cv::imread((dir / "modes/texture_000.png").string(), cv::IMREAD_UNCHANGED);
  CHECK(t.type() == CV_16UC3);
  CHECK(t.rows == m.image_size());
  CHECK(std::abs(t.at<cv::Vec3w>(0, 0)[0] - 32767.5) <= 0.5);  // masked corner shows the value 0
  cv::Mat mask = cv::imread((dir / "mask.png").string(), cv::IMREAD_UNCHANGED);
  CHECK(mask.type() == CV_8UC1);
  CHECK(mask.at<uchar>(0, 0) == 255);
}

TEST_CASE("model folder: landmark names round-trip, a wrong count is rejected, none is allowed",
          "[pca][model_io]") {
  AppearanceModel m = small_model(2);
  for (int l = 0; l < m.num_landmarks(); ++l) m.landmark_names.push_back("p" + std::to_string(l));
  fs::path dir = fresh_dir("model_names");
  save_model(dir, m);
  CHECK(load_model(dir).landmark_names == m.landmark_names);
  edit_json(dir, [](nlohmann::json& j) { j["landmark_names"].erase(0); });
  CHECK_THROWS_WITH(load_model(dir),
                    Catch::Contains("landmark_names has") && Catch::Contains("model.json"));
  edit_json(dir, [](nlohmann::json& j) { j["landmark_names"].push_back(7); });
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("must be a string"));
  edit_json(dir, [](nlohmann::json& j) { j.erase("landmark_names"); });
  CHECK(load_model(dir).landmark_names.empty());
  m.landmark_names.pop_back();
  CHECK_THROWS_WITH(save_model(fresh_dir("model_names2"), m), Catch::Contains("landmark names"));
}

TEST_CASE("model folder: malformed model.json is rejected with a clear message",
          "[pca][model_io]") {
  AppearanceModel m = small_model(3);
  fs::path dir = fresh_dir("model_bad");
  auto fresh = [&] {
    fs::remove_all(dir);
    save_model(dir, m);
  };

  fresh();
  edit_json(dir, [](nlohmann::json& j) { j["version"] = 2; });
  CHECK_THROWS_WITH(load_model(dir),
                    Catch::Contains("version 2 is not supported") && Catch::Contains("model.json"));

  fresh();
  edit_json(dir, [](nlohmann::json& j) { j["eigenvalues"].erase(0); });
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("eigenvalues has 2 entries, expected 3"));

  fresh();
  edit_json(dir, [](nlohmann::json& j) { j["mean_shape"].erase(0); });
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("mean_shape has"));

  fresh();
  edit_json(dir, [](nlohmann::json& j) { j["frames"][1]["params"].push_back(1.0); });
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("frames[1].params has 4 entries, expected 3"));

  fresh();
  edit_json(dir, [](nlohmann::json& j) { j["num_texels"] = j["num_texels"].get<int>() + 1; });
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("mask leaves"));

  fresh();
  edit_json(dir, [](nlohmann::json& j) { j["topology"]["triangles"][0][1] = 99; });
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("outside 0.."));

  fresh();
  edit_json(dir, [](nlohmann::json& j) { j.erase("fps"); });
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("\"fps\" is missing"));

  fresh();
  edit_json(dir, [](nlohmann::json& j) {
    j["images"]["modes"][0]["texture"]["file"] = "../../etc/passwd";
  });
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("relative path inside the model folder"));

  fresh();
  fs::remove(dir / "modes/height_001.png");
  CHECK_THROWS_WITH(load_model(dir),
                    Catch::Contains("height_001.png") && Catch::Contains("missing"));

  fresh();
  write_image_atomic(dir / "mean_height.png", cv::Mat::zeros(5, 5, CV_16UC1));
  CHECK_THROWS_WITH(load_model(dir),
                    Catch::Contains("mean_height.png") && Catch::Contains("16-bit image"));

  fresh();
  write_file_atomic(dir / "gram.bin", "HFGRAM1");
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("gram.bin"));

  fresh();
  write_file_atomic(dir / "model.json", "{\"format\": \"heightface-model\", ");
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("not valid JSON"));

  CHECK_THROWS_WITH(load_model(fresh_dir("model_none")), Catch::Contains("no such model folder"));
  CHECK_THROWS_AS(parse_model_json("[1, 2]", "x.json"), Error);
  CHECK_THROWS_AS(
      parse_model_json("{\"format\": \"heightface-model\", \"version\": \"1\"}", "x.json"), Error);
}

TEST_CASE(
    "model folder: the source record (scan folder, tracks) round-trips, strictly, and is optional",
    "[pca][model_io]") {
  AppearanceModel m = small_model(2);
  fs::path dir = fresh_dir("model_source");
  // Without a record (older folders): no "source" key, an empty record back.
  save_model(dir, m);
  CHECK_FALSE(nlohmann::json::parse(read_file(dir / "model.json")).contains("source"));
  CHECK(load_model(dir).source.empty());

  m.source.scan_dir = "../scan";
  m.source.tracks = "/data/tracks.json";
  fs::remove_all(dir);
  save_model(dir, m);
  const nlohmann::json j = nlohmann::json::parse(read_file(dir / "model.json"));
  CHECK(j["source"] == nlohmann::json({{"scan_dir", "../scan"}, {"tracks", "/data/tracks.json"}}));
  const AppearanceModel l = load_model(dir);
  CHECK(l.source.scan_dir == "../scan");
  CHECK(l.source.tracks == "/data/tracks.json");

  edit_json(dir, [](nlohmann::json& e) { e["source"] = "../scan"; });
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("\"source\" must be an object") &&
                                         Catch::Contains("model.json"));
  edit_json(dir, [](nlohmann::json& e) { e["source"] = {{"scan", "../scan"}}; });
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("source.scan is not a known key"));
  edit_json(dir, [](nlohmann::json& e) { e["source"] = {{"tracks", 3}}; });
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("source.tracks must be a string"));
  edit_json(dir, [](nlohmann::json& e) { e["source"] = {{"scan_dir", ""}}; });
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("source.scan_dir must be a non-empty path"));
}
