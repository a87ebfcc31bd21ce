#include "model/pca/report.h"

#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "model/pca/build.h"
#include "model/pca/model_io.h"
#include "model/pca/plot.h"
#include "tests/model/pca/fixtures.h"

using namespace hf;
using namespace hf::pca;
namespace fs = std::filesystem;

TEST_CASE("plot: nice ticks are round numbers covering the range", "[pca][plot]") {
  std::vector<double> t = nice_ticks(0.0, 1.0, 5);
  REQUIRE(t.size() == 6);
  CHECK(t[1] == Approx(0.2));
  t = nice_ticks(1.0, 30.0, 6);
  CHECK(t.front() == Approx(5.0));
  CHECK(t.back() == Approx(30.0));
  t = nice_ticks(31.7, 38.2, 6);
  CHECK(t.front() == Approx(32.0));
  CHECK(t[1] - t[0] == Approx(2.0));  // 6.5 / 6 rounds up to a step of 2
}

TEST_CASE("plot: curves are drawn inside the axes in their colour", "[pca][plot]") {
  PlotPanel p{"t", "x", "y", {}, true};
  p.series.push_back({"line", {0, 1, 2}, {0, 1, 2}, cv::Scalar(0, 0, 255)});
  cv::Mat img = draw_plot({p}, 400, 300);
  REQUIRE(img.type() == CV_8UC3);
  // The diagonal's midpoint (x = 1, y = 1) is red.
  int left = 80, top = 40, w = 400 - 80 - 20, h = 300 - 40 - 60;
  cv::Vec3b c = img.at<cv::Vec3b>(top + h / 2, left + w / 2);
  CHECK(c[2] > 200);
  CHECK(c[0] < 80);
}

TEST_CASE("cli eval: prints the curves as JSON and writes the plots", "[pca][cli]") {
  test::SetOptions so;
  so.frames = 10;
  so.noise = 0.01;
  test::SyntheticSet s = test::make_set(so);
  AppearanceModel m = build_model(s.topology, s.mask, s.frames, BuildOptions{});
  fs::path dir = fs::path(HEIGHTFACE_TEST_TMP) / "cli_eval_model";
  fs::remove_all(dir);
  save_model(dir, m);
  std::string cmd = std::string(HEIGHTFACE_CLI_PATH) + " eval " + dir.string() +
                    " --json --max-modes 5 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p);
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  CHECK(pclose(p) == 0);
  nlohmann::json j = nlohmann::json::parse(out);
  CHECK(j["modes"].size() == 5);
  CHECK(j["compactness"][4].get<double>() <= 1.0);
  CHECK(j["generalisation"][2]["texture_psnr_db"].get<double>() > 30.0);
  for (const char* f :
       {"compactness.png", "generalisation.png", "specificity.png", "reconstruction.png"}) {
    cv::Mat img = cv::imread((dir / "eval" / f).string());
    CHECK(img.rows == 480);
    CHECK(img.cols == (std::string(f) == "compactness.png" ? 640 : 1280));
  }
  // A folder that is not a model: exit status 1 and a message.
  std::string bad = std::string(HEIGHTFACE_CLI_PATH) + " eval " + (dir / "nope").string() + " 2>&1";
  p = popen(bad.c_str(), "r");
  out.clear();
  while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  CHECK(WEXITSTATUS(pclose(p)) == 1);
  CHECK(out.find("no such model folder") != std::string::npos);
}
