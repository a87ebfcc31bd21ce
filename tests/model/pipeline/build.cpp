#include "model/pipeline/build.h"

#include <random>

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "model/core/atomic_file.h"
#include "model/pca/evaluate.h"
#include "model/pca/model_io.h"
#include "model/pca/surface_eval.h"
#include "model/scan/mesh_io.h"
#include "model/track/tracks.h"
#include "tests/helpers.h"
#include "tests/model/geom/fixtures.h"

using namespace hf;
namespace fs = std::filesystem;
using geom::test::OrthoUV;

namespace {

// A generated scan folder: a dome (80 mm sphere cap) whose two bumps grow and
// shrink with known coefficients, seen orthographically, so every material
// point keeps its texture pixel and the landmarks' tracks are known exactly.
struct Sequence {
  int frames = 10;
  std::vector<double> a, b;  // the two bumps' amplitudes per frame, mm
};

float surface_z(float x, float y, double a, double b) {
  float base = geom::test::sphere_z(x, y);
  float g1 = std::exp(-((x - 10) * (x - 10) + (y - 5) * (y - 5)) / (2 * 8.f * 8.f));
  float g2 = std::exp(-((x + 12) * (x + 12) + (y + 8) * (y + 8)) / (2 * 10.f * 10.f));
  return base + static_cast<float>(a) * g1 + static_cast<float>(b) * g2;
}

Sequence write_sequence(const fs::path& dir, const OrthoUV& ortho) {
  Sequence s;
  std::mt19937 rng(17);
  std::normal_distribution<double> g(0.0, 1.0);
  // A texture with features everywhere (smooth random blobs), shared by all frames.
  cv::Mat noise(ortho.size / 8, ortho.size / 8, CV_8UC3);
  cv::randu(noise, 30, 225);
  cv::Mat tex;
  cv::resize(noise, tex, {ortho.size, ortho.size}, 0, 0, cv::INTER_CUBIC);
  for (int f = 0; f < s.frames; ++f) {
    s.a.push_back(3.0 * g(rng));
    s.b.push_back(1.5 * g(rng));
    auto z = [&](float x, float y) { return surface_z(x, y, s.a[f], s.b[f]); };
    Mesh m = geom::test::height_field_mesh(z, 45.f, 1.5f, ortho);
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04d", f);
    write_obj(dir / (std::string(name) + ".obj"), m, std::string(name) + ".png");
    write_image_atomic(dir / (std::string(name) + ".png"), tex);
    write_obj(dir / "ground_truth" / (std::string(name) + "_clean.obj"), m);
  }
  return s;
}

void write_known_tracks(const fs::path& path, int frames, const MatX2f& px, const OrthoUV& ortho) {
  track::Tracks t;
  t.num_frames = frames;
  t.image_width = t.image_height = ortho.size;
  for (Eigen::Index i = 0; i < px.rows(); ++i) {
    track::Track tr;
    tr.name = std::string("p").append(std::to_string(i));
    tr.kind = track::LandmarkKind::Hand;
    tr.px.assign(frames, px.row(i).transpose());
    tr.confidence.assign(frames, 1.f);
    t.tracks.push_back(tr);
  }
  track::write_tracks(path, t);
}

}  // namespace

TEST_CASE("pipeline: builds a model from a scan folder and known tracks", "[pca][pipeline]") {
  hf::test::TempDir tmp("pipeline");
  OrthoUV ortho;
  ortho.size = 256;
  fs::path scan = tmp / "scan";
  Sequence seq = write_sequence(scan, ortho);
  MatX2f xy = geom::test::jittered_disc(30.f, 10.f, 1.5f, 3);
  write_known_tracks(tmp / "tracks.json", seq.frames, geom::test::to_pixels(xy, ortho), ortho);

  pipeline::BuildOptions o;
  o.tracks_file = tmp / "tracks.json";
  o.topology.image_size = 64;
  o.pca.variance_fraction = 0.999;
  std::vector<std::string> stages;
  std::atomic<bool> cancel{false};
  Progress progress([&](std::string_view st, double) {
    if (stages.empty() || stages.back() != st) stages.emplace_back(st);
  }, &cancel);
  pipeline::BuildSummary s = pipeline::build_model(scan, tmp / "model", o, progress);
  CHECK(s.frames == seq.frames);
  CHECK(s.landmarks == xy.rows());
  CHECK(s.image_size == 64);
  // Two bumps of known amplitudes: two modes carry the variance.
  CHECK(s.modes >= 2);
  CHECK(s.modes <= 4);
  CHECK(std::find(stages.begin(), stages.end(), "encoding") != stages.end());
  CHECK(std::find(stages.begin(), stages.end(), "Gram matrix") != stages.end());

  pca::AppearanceModel m = pca::load_model(tmp / "model");
  CHECK(m.num_frames() == seq.frames);
  // The first two modes' parameters follow the bumps' amplitudes (a linear map).
  Eigen::MatrixXd P(seq.frames, 2), A(seq.frames, 3);
  for (int f = 0; f < seq.frames; ++f) {
    P.row(f) << m.frames[f].params[0], m.frames[f].params[1];
    A.row(f) << seq.a[f], seq.b[f], 1.0;
  }
  Eigen::MatrixXd fit = A.colPivHouseholderQr().solve(P);
  double rel = (A * fit - P).norm() / P.norm();
  CHECK(rel < 0.05);

  // The training frames regenerate close to their clean surfaces.
  pca::SurfaceEvalOptions so;
  so.lod_level = 6;
  so.modes = {0, m.num_modes()};
  std::vector<pca::SurfaceError> e = pca::surface_errors(m, pca::clean_surface_files(scan), so);
  CHECK(e[1].rms_mm < 0.1);
  CHECK(e[1].rms_mm < 0.5 * e[0].rms_mm);

  // Cancelling stops the build with hf::Cancelled.
  cancel = true;
  CHECK_THROWS_AS(pipeline::build_model(scan, tmp / "model2", o, progress), Cancelled);
  CHECK_FALSE(fs::exists(tmp / "model2"));
}

TEST_CASE("pipeline: tracks of another length are refused", "[pca][pipeline]") {
  hf::test::TempDir tmp("pipeline_bad");
  OrthoUV ortho;
  ortho.size = 128;
  fs::path scan = tmp / "scan";
  Sequence seq = write_sequence(scan, ortho);
  MatX2f xy = geom::test::jittered_disc(30.f, 10.f, 1.5f, 3);
  write_known_tracks(tmp / "tracks.json", seq.frames - 1, geom::test::to_pixels(xy, ortho), ortho);
  pipeline::BuildOptions o;
  o.tracks_file = tmp / "tracks.json";
  CHECK_THROWS_WITH(pipeline::build_model(scan, tmp / "model", o), Catch::Contains("cover 9 frames"));
}
