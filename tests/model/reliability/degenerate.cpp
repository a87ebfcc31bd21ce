// Degenerate sequences (issue 9 item 3): each case ends in a clear hf::Error
// naming the file or frame and what to do, or in the fallback documented in
// docs/reliability.md -- never a crash or a silently wrong model.
#include <catch2/catch.hpp>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/pca/model_io.h"
#include "model/pipeline/build.h"
#include "model/scan/mesh_io.h"
#include "model/scan/scan_folder.h"
#include "model/track/tracks.h"
#include "tests/helpers.h"
#include "tests/model/reliability/fixtures.h"

using namespace hf;
namespace fs = std::filesystem;
using hf::test::Dome;
using hf::test::frame_stem;
using hf::test::varied;
using hf::test::write_dome;

namespace {

pipeline::BuildOptions small_options(const Dome& d) {
  pipeline::BuildOptions o;
  o.tracks_file = d.tracks;
  o.topology.image_size = 48;
  return o;
}

// The message of the hf::Error `fn` throws ("" when it does not throw one).
template <class Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void replace_in_file(const fs::path& p, const std::string& from, const std::string& to,
                     int max_count = 1) {
  std::string s = read_file(p);
  std::size_t at = 0;
  for (int n = 0; n < max_count; ++n) {
    at = s.find(from, at);
    if (at == std::string::npos) break;
    s.replace(at, from.size(), to);
    at += to.size();
  }
  write_file_atomic(p, s);
}

// Copies the shared generated sequence (6 frames, 256^2) without ground truth.
fs::path copy_synth(const fs::path& to) {
  fs::create_directories(to);
  for (const auto& e : fs::directory_iterator(hf::test::small_synth_sequence()))
    if (e.is_regular_file()) fs::copy_file(e.path(), to / e.path().filename());
  return to;
}

}  // namespace

TEST_CASE("degenerate: a single frame is refused with the folder and the count", "[reliability]") {
  hf::test::TempDir tmp("deg1");
  Dome d = write_dome(tmp.path(), {1.0});
  std::string msg =
      error_of([&] { pipeline::build_model(d.scan, tmp / "model", small_options(d)); });
  CHECK_THAT(msg, Catch::Contains(d.scan.string()) && Catch::Contains("at least 2 frames") &&
                      Catch::Contains("has 1"));
  CHECK_FALSE(fs::exists(tmp / "model"));
}

TEST_CASE("degenerate: two frames give a one-mode model that loads", "[reliability]") {
  hf::test::TempDir tmp("deg2");
  Dome d = write_dome(tmp.path(), {-2.0, 2.5});
  pipeline::BuildSummary s = pipeline::build_model(d.scan, tmp / "model", small_options(d));
  CHECK(s.frames == 2);
  CHECK(s.rank == 1);
  CHECK(s.modes == 1);
  CHECK(std::isfinite(s.variance_kept));
  pca::AppearanceModel m = pca::load_model(tmp / "model");
  REQUIRE(m.num_modes() == 1);
  // The two frames sit symmetrically about the mean on the single mode.
  CHECK(m.frames[0].params[0] == Approx(-m.frames[1].params[0]).epsilon(1e-3));
  CHECK(m.eigenvalues.allFinite());
}

TEST_CASE("degenerate: identical frames are refused (zero variance), no division by zero",
          "[reliability]") {
  hf::test::TempDir tmp("degsame");
  Dome d = write_dome(tmp.path(), {1.5, 1.5, 1.5, 1.5});
  std::string msg =
      error_of([&] { pipeline::build_model(d.scan, tmp / "model", small_options(d)); });
  CHECK_THAT(msg, Catch::Contains("identical"));
  CHECK_THAT(msg, Catch::Contains(d.scan.string()));
  CHECK_FALSE(fs::exists(tmp / "model"));
}

TEST_CASE("degenerate: a frame with an empty mesh names the file", "[reliability]") {
  hf::test::TempDir tmp("degempty");
  Dome d = write_dome(tmp.path(), varied(4));
  fs::path obj = d.scan / (frame_stem(2) + ".obj");
  write_file_atomic(obj, "mtllib " + frame_stem(2) + ".mtl\n");
  std::string msg =
      error_of([&] { pipeline::build_model(d.scan, tmp / "model", small_options(d)); });
  CHECK_THAT(msg,
             Catch::Contains(obj.string()) && (Catch::Contains("empty") || Catch::Contains("no ")));
  CHECK_FALSE(fs::exists(tmp / "model"));
}

TEST_CASE("degenerate: NaN and huge coordinates name the file", "[reliability]") {
  hf::test::TempDir tmp("degnan");
  Dome d = write_dome(tmp.path(), varied(4));
  fs::path obj = d.scan / (frame_stem(1) + ".obj");
  std::string text = read_file(obj);
  std::size_t v = text.find("\nv ");
  REQUIRE(v != std::string::npos);
  SECTION("NaN") {
    replace_in_file(obj, text.substr(v, text.find('\n', v + 1) - v), "\nv nan 0 nan");
  }
  SECTION("infinite") {
    replace_in_file(obj, text.substr(v, text.find('\n', v + 1) - v), "\nv inf 0 1");
  }
  SECTION("huge") {
    replace_in_file(obj, text.substr(v, text.find('\n', v + 1) - v), "\nv 1e30 0 1");
  }
  std::string msg =
      error_of([&] { pipeline::build_model(d.scan, tmp / "model", small_options(d)); });
  CHECK_THAT(msg, Catch::Contains(obj.string()));
  CHECK_FALSE(fs::exists(tmp / "model"));
}

TEST_CASE("degenerate: a texture of another size names the file and both sizes", "[reliability]") {
  hf::test::TempDir tmp("degtex");
  Dome d = write_dome(tmp.path(), varied(4));
  fs::path png = d.scan / (frame_stem(3) + ".png");
  write_image_atomic(png, cv::Mat(64, 96, CV_8UC3, cv::Scalar(90, 90, 90)));
  std::string msg =
      error_of([&] { pipeline::build_model(d.scan, tmp / "model", small_options(d)); });
  CHECK_THAT(msg, Catch::Contains(png.string()) && Catch::Contains("96") && Catch::Contains("128"));
  CHECK_FALSE(fs::exists(tmp / "model"));
}

TEST_CASE("degenerate: a landmark off the texture is refused", "[reliability]") {
  hf::test::TempDir tmp("degoff");
  SECTION("in landmarks.json") {
    fs::path scan = copy_synth(tmp / "scan");
    write_file_atomic(
        scan / "landmarks.json",
        R"({"image_size": [256, 256], "landmarks": [{"name": "nose", "x": 128, "y": 120},)"
        R"( {"name": "stray", "x": 400.5, "y": -20}]})");
    std::string msg = error_of([&] {
      ScanFolder f(scan);
      pipeline::build_model(scan, tmp / "model");
    });
    CHECK_THAT(msg, Catch::Contains("landmarks.json") && Catch::Contains("stray"));
  }
  SECTION("in a tracks file") {
    Dome d = write_dome(tmp.path(), varied(4));
    track::Tracks t = track::read_tracks(d.tracks);
    t.tracks[1].px[2] = {-300.f, 40.f};
    track::write_tracks(d.tracks, t);
    std::string msg =
        error_of([&] { pipeline::build_model(d.scan, tmp / "model", small_options(d)); });
    CHECK_THAT(msg, Catch::Contains(d.tracks.string()) && Catch::Contains("frame 2"));
  }
  CHECK_FALSE(fs::exists(tmp / "model"));
}

TEST_CASE("degenerate: every track lost halfway is refused, not modelled", "[reliability]") {
  hf::test::TempDir tmp("deglost");
  fs::path scan = copy_synth(tmp / "scan");
  ScanFolder folder(scan);
  cv::RNG rng(5);
  for (int f = 3; f < folder.num_frames(); ++f) {
    cv::Mat noise(folder.texture_size(), CV_8UC3);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
    write_image_atomic(folder.frame_files(f).texture, noise);
  }
  pipeline::BuildOptions o;
  o.topology.image_size = 48;
  std::string msg = error_of([&] { pipeline::build_model(scan, tmp / "model", o); });
  CHECK_THAT(msg, Catch::Contains(scan.string()) && Catch::Contains("landmarks"));
  CHECK_FALSE(fs::exists(tmp / "model"));
}

TEST_CASE("degenerate: a scan folder that changes while it is read names the frame",
          "[reliability]") {
  hf::test::TempDir tmp("degchange");
  Dome d = write_dome(tmp.path(), varied(5));
  ScanFolder folder(d.scan);
  const fs::path obj = folder.frame_files(3).mesh;
  SECTION("a frame deleted after open") {
    fs::remove(obj);
    std::string msg = error_of([&] { folder.read_frame(3); });
    CHECK_THAT(msg, Catch::Contains(obj.string()));
  }
  SECTION("a frame truncated after open") {
    std::string text = read_file(obj);
    write_file_atomic(obj, text.substr(0, text.size() / 3));
    // Cut in the middle of the vertex list: no faces left, or a broken line.
    std::string msg = error_of([&] { folder.read_frame(3); });
    CHECK_THAT(msg, Catch::Contains(obj.string()));
  }
  SECTION("a texture deleted after open") {
    fs::remove(folder.frame_files(3).texture);
    std::string msg = error_of([&] { folder.read_frame(3); });
    CHECK_THAT(msg, Catch::Contains(folder.frame_files(3).texture.string()));
  }
  SECTION("a frame deleted during the build") {
    // The build has listed the frames; the last one disappears while frame 0 is encoded.
    bool removed = false;
    Progress progress([&](std::string_view stage, double) {
      if (stage == "encoding" && !removed) removed = fs::remove(folder.frame_files(4).mesh);
    });
    std::string msg =
        error_of([&] { pipeline::build_model(d.scan, tmp / "model", small_options(d), progress); });
    CHECK(removed);
    CHECK_THAT(msg, Catch::Contains(folder.frame_files(4).mesh.string()));
    CHECK_FALSE(fs::exists(tmp / "model"));
  }
}
