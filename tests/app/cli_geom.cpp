// heightface-cli encode and regen on a small generated folder: the encoded
// folder's files, the regenerated mesh against the frame's clean surface
// (point-to-surface), and usage / input errors.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "model/core/atomic_file.h"
#include "model/scan/ground_truth.h"
#include "model/scan/mesh_io.h"
#include "model/scan/scan_folder.h"
#include "model/track/tracks.h"
#include "tests/app/cli_run.h"
#include "tests/helpers.h"
#include "tests/model/geom/surface_error.h"
#include "tests/model/gltf/node_tools.h"

namespace {

using Run = hf::test::CliRun;
using hf::test::run_cli;

// The generator's material points seen in every frame, as a tracks file.
void write_true_tracks(const std::filesystem::path& scan, const std::filesystem::path& file) {
  const hf::GroundTruthPoints gt =
      hf::read_ground_truth_points(scan / "ground_truth" / "points.json");
  const hf::ScanFolder folder(scan);
  hf::track::Tracks t;
  t.num_frames = folder.num_frames();
  t.image_width = folder.texture_size().width;
  t.image_height = folder.texture_size().height;
  for (size_t p = 0; p < gt.names.size(); ++p) {
    hf::track::Track tr;
    tr.name = gt.names[p];
    bool all = true;
    for (int f = 0; f < t.num_frames && all; ++f) {
      all = gt.uv_px[f][p].has_value();
      if (all) tr.px.push_back(*gt.uv_px[f][p]);
    }
    if (!all) continue;
    tr.confidence.assign(static_cast<size_t>(t.num_frames), 1.0f);
    t.tracks.push_back(tr);
  }
  hf::track::write_tracks(file, t);
}

}  // namespace

TEST_CASE("cli encode + regen: the regenerated frame lies on its clean surface", "[cli][geom]") {
  const auto& scan = hf::test::small_synth_sequence();
  hf::test::TempDir dir("cli_geom");
  write_true_tracks(scan, dir / "tracks.json");
  const std::string q = hf::test::shell_quote(dir.path().string());
  const std::string s = hf::test::shell_quote(scan.string());
  Run r = run_cli("--json encode " + s + " --tracks " + q + "/tracks.json --resolution 256 -o " +
                  q + "/enc");
  INFO(r.out);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  CHECK(j["frames"] == 6);
  CHECK(j["image_size"] == 256);
  CHECK(j["triangles"].get<int>() > 100);
  CHECK(j["missing_texels"].get<long long>() > 0);
  CHECK(r.out.find("encoding") != std::string::npos);  // the progress lines

  // Every frame's files; the height PNG is 16-bit.
  for (const char* f : {"frame_0000", "frame_0005"})
    for (const char* suffix :
         {".json", "_coarse.obj", "_texture.png", "_height.png", "_missing.png"})
      CHECK(std::filesystem::exists(dir / "enc" / (std::string(f) + suffix)));
  CHECK(std::filesystem::exists(dir / "enc" / "mask.png"));
  const cv::Mat h16 =
      cv::imread((dir / "enc" / "frame_0003_height.png").string(), cv::IMREAD_UNCHANGED);
  CHECK(h16.type() == CV_16UC1);
  CHECK(h16.rows == 256);
  const hf::Mesh coarse = hf::read_obj(dir / "enc" / "frame_0003_coarse.obj").mesh;
  CHECK(coarse.num_faces() == j["triangles"].get<int>());

  r = run_cli("--json regen " + q + "/enc --frame 3 --lod 8 -o " + q + "/out/f3.obj");
  INFO(r.out);
  REQUIRE(r.status == 0);
  const hf::Mesh m = hf::read_obj(dir / "out" / "f3.obj").mesh;
  CHECK(m.num_faces() == 64 * coarse.num_faces());
  REQUIRE(m.has_uv());
  // Point-to-surface against the clean frame, in the scan's coordinates.
  const hf::geom::ScanRayCaster clean(
      hf::read_obj(scan / "ground_truth" / "frame_0003_clean.obj").mesh);
  const cv::Mat mask = cv::imread((dir / "enc" / "mask.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat missing =
      cv::imread((dir / "enc" / "frame_0003_missing.png").string(), cv::IMREAD_GRAYSCALE);
  const hf::geom::test::RegenError e = hf::geom::test::regen_error(m, mask, missing, clean);
  const double scan_rms = hf::geom::test::rms(
      hf::geom::test::scan_distances(hf::ScanFolder(scan).read_frame(3).mesh, clean));
  const double rms = hf::geom::test::rms(e.measured), holes = hf::geom::test::rms(e.holes);
  INFO("regen RMS " << rms << " mm (scan " << scan_rms << "), in holes " << holes << " over "
                    << e.holes.size() << " faces, p95 "
                    << hf::geom::test::percentile(e.all(), 0.95));
  REQUIRE(e.measured.size() > 5000);
  CHECK(rms <= 1.5 * scan_rms);  // about 1.4 at this small size (256^2, 8k vertices); 1.0 at 512^2
  CHECK(holes <= 1.0);
  CHECK(hf::geom::test::percentile(e.all(), 0.95) <= 0.6);
  // PLY output: the same grid.
  r = run_cli("--quiet regen " + q + "/enc --frame 0 --lod 8 -o " + q + "/out/f0.ply");
  REQUIRE(r.status == 0);
  CHECK(hf::read_ply(dir / "out" / "f0.ply").num_faces() == m.num_faces());
}

TEST_CASE("cli encode + regen: bad input exits non-zero with a clear message", "[cli][geom]") {
  hf::test::TempDir dir("cli_geom_err");
  const std::string q = hf::test::shell_quote(dir.path().string());
  Run r = run_cli("encode " + q + "/nothing -o " + q + "/enc");
  CHECK(r.status == 1);
  CHECK(r.out.find("nothing") != std::string::npos);
  r = run_cli("encode " + q);  // no -o
  CHECK(r.status == 2);
  r = run_cli("regen " + q + " --frame 0 -o " + q + "/m.obj");  // not an encoded folder
  CHECK(r.status == 1);
  CHECK(r.out.find("encoding.json") != std::string::npos);
  r = run_cli("regen " + q + " --frame 0 --lod 0 -o " + q + "/m.obj");
  CHECK(r.status == 2);
  r = run_cli("regen " + q + " --frame 0 -o " + q + "/m.stl");
  CHECK(r.status == 2);
  // A tracks file for another folder.
  const auto& scan = hf::test::small_synth_sequence();
  hf::track::Tracks t;
  t.num_frames = 2;
  t.image_width = t.image_height = 256;
  hf::track::write_tracks(dir / "tracks.json", t);
  r = run_cli("encode " + hf::test::shell_quote(scan.string()) + " --tracks " + q +
              "/tracks.json -o " + q + "/enc");
  CHECK(r.status == 1);
  CHECK(r.out.find("frames") != std::string::npos);
  // An encoded folder without the requested frame.
  hf::write_file_atomic(dir / "encoding.json", R"({"frames": [0, 1]})");
  r = run_cli("regen " + q + " --frame 7 -o " + q + "/m.obj");
  CHECK(r.status == 1);
  CHECK(r.out.find("frame 7") != std::string::npos);
}

TEST_CASE("cli encode + regen: with the landmarks tracked on the textures", "[cli][geom]") {
  // No --tracks: encode tracks the sequence itself (hand landmarks from
  // landmarks.json plus automatic ones); the surface must still come back.
  const auto& scan = hf::test::small_synth_sequence();
  hf::test::TempDir dir("cli_geom_track");
  const std::string q = hf::test::shell_quote(dir.path().string());
  Run r = run_cli("--json --quiet encode " + hf::test::shell_quote(scan.string()) +
                  " --resolution 256 -o " + q + "/enc");
  INFO(r.out);
  REQUIRE(r.status == 0);
  CHECK(nlohmann::json::parse(r.out.substr(r.out.find('{')))["landmarks"].get<int>() >= 20);
  r = run_cli("--quiet regen " + q + "/enc --frame 5 --lod 8 -o " + q + "/f5.obj");
  REQUIRE(r.status == 0);
  const hf::Mesh m = hf::read_obj(dir / "f5.obj").mesh;
  const hf::geom::ScanRayCaster clean(
      hf::read_obj(scan / "ground_truth" / "frame_0005_clean.obj").mesh);
  const cv::Mat mask = cv::imread((dir / "enc" / "mask.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat missing =
      cv::imread((dir / "enc" / "frame_0005_missing.png").string(), cv::IMREAD_GRAYSCALE);
  const hf::geom::test::RegenError e = hf::geom::test::regen_error(m, mask, missing, clean);
  const double rms = hf::geom::test::rms(e.measured);
  INFO("tracked: regen RMS " << rms << " mm over " << e.measured.size() << " faces, in holes "
                             << hf::geom::test::rms(e.holes) << ", p95 "
                             << hf::geom::test::percentile(e.all(), 0.95));
  REQUIRE(e.measured.size() > 3000);
  CHECK(rms < 0.3);
  CHECK(hf::geom::test::percentile(e.all(), 0.95) <= 0.6);
}

TEST_CASE("cli encode: an atlas folder is converted to cylindrical textures first", "[cli][geom]") {
  hf::test::TempDir dir("cli_geom_atlas");
  const std::string q = hf::test::shell_quote(dir.path().string());
  Run r = run_cli("--quiet synth " + q +
                  "/scan --frames 3 --texture-size 256 --vertices 6000 --seed 4 --atlas");
  REQUIRE(r.status == 0);
  r = run_cli("--json --quiet encode " + q + "/scan --resolution 128 -o " + q + "/enc");
  INFO(r.out);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  CHECK(j["converted"] == true);
  CHECK(j["frames"] == 3);
  CHECK(j["height_scale_mm"].get<double>() == 0.001);
  CHECK(j["height_offset_mm"].get<double>() == -32.768);
  r = run_cli("--quiet regen " + q + "/enc --frame 2 --lod 8 -o " + q + "/f2.obj");
  REQUIRE(r.status == 0);
  const hf::Mesh m = hf::read_obj(dir / "f2.obj").mesh;
  const hf::geom::ScanRayCaster clean(
      hf::read_obj(dir / "scan" / "ground_truth" / "frame_0002_clean.obj").mesh);
  const cv::Mat mask = cv::imread((dir / "enc" / "mask.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat missing =
      cv::imread((dir / "enc" / "frame_0002_missing.png").string(), cv::IMREAD_GRAYSCALE);
  const hf::geom::test::RegenError e = hf::geom::test::regen_error(m, mask, missing, clean);
  INFO("atlas: regen RMS " << hf::geom::test::rms(e.measured) << " mm over " << e.measured.size()
                           << " faces, p95 " << hf::geom::test::percentile(e.all(), 0.95));
  REQUIRE(e.measured.size() > 3000);
  // 0.337 mm over 11.9k faces without border landmarks (track --border 0); the
  // border's 2.9k faces along the scan's edge, where the atlas resamples the
  // grazing sides, bring it to 0.412 mm (p95 0.44 -> 0.78 mm).
  CHECK(hf::geom::test::rms(e.measured) < 0.45);
  CHECK(hf::geom::test::percentile(e.all(), 0.95) <= 0.9);
}
