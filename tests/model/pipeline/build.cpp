#include "model/pipeline/build.h"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "model/core/atomic_file.h"
#include "model/pca/evaluate.h"
#include "model/pca/model_io.h"
#include "model/pca/surface_eval.h"
#include "model/pipeline/project_paths.h"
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
  Progress progress(
      [&](std::string_view st, double) {
        if (stages.empty() || stages.back() != st) stages.emplace_back(st);
      },
      &cancel);
  pipeline::BuildSummary s = pipeline::build_model(scan, tmp / "model", o, progress);
  CHECK(s.frames == seq.frames);
  CHECK(s.landmarks == xy.rows());
  CHECK(s.image_size == 64);
  // Two bumps of known amplitudes: two modes carry the variance.
  CHECK(s.modes >= 2);
  CHECK(s.modes <= 4);
  // Landmarks given for every frame: nothing filled, nothing unfolded or left folded.
  for (const auto* u : {&s.unfolded_2d, &s.unfolded_3d}) {
    CHECK(u->frames_moved == 0);
    CHECK(u->triangles_left == 0);
    CHECK(u->frames_left.empty());
  }
  // An orthographic texture of a nearly flat face: the image's triangles are
  // the face's Delaunay already, and no edge is flipped (flip_to_folder).
  CHECK(s.surface_flips == 0);
  CHECK(std::find(stages.begin(), stages.end(), "encoding") != stages.end());
  CHECK(std::find(stages.begin(), stages.end(), "Gram matrix") != stages.end());
  CHECK(std::find(stages.begin(), stages.end(), "renderer data") != stages.end());

  pca::AppearanceModel m = pca::load_model(tmp / "model");
  CHECK(m.num_frames() == seq.frames);
  // The renderer's masked fill is prepared by the build (no mask.png here: no
  // mouth or eyes, so no texels), so opening the model does not compute it.
  CHECK(fs::exists(tmp / "model" / "masked_fill.bin"));
  CHECK_FALSE(m.masked_fill.empty());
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

  // The folder records its sources relative to itself (model.json "source"),
  // so they are found after the three move together.
  CHECK(m.source.scan_dir == "../scan");
  CHECK(m.source.tracks == "../tracks.json");
  fs::create_directories(tmp / "moved");
  for (const char* f : {"scan", "model", "tracks.json"}) fs::rename(tmp / f, tmp / "moved" / f);
  const pipeline::ModelSources src = pipeline::model_sources(tmp / "moved" / "model");
  CHECK(src.recorded);
  CHECK(src.scan_dir == (tmp / "moved" / "scan").lexically_normal());
  CHECK(src.tracks == (tmp / "moved" / "tracks.json").lexically_normal());
  for (const char* f : {"scan", "model", "tracks.json"}) fs::rename(tmp / "moved" / f, tmp / f);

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
  CHECK_THROWS_WITH(pipeline::build_model(scan, tmp / "model", o),
                    Catch::Contains("cover 9 frames"));
}

namespace {

// The dome sequence with known tracks, at small sizes for the rebuild tests.
struct SmallScan {
  hf::test::TempDir tmp{"pipeline_rebuild"};
  OrthoUV ortho;
  fs::path scan, tracks;
  Sequence seq;
  MatX2f px;
  SmallScan() {
    ortho.size = 128;
    scan = tmp / "scan";
    seq = write_sequence(scan, ortho);
    px = geom::test::to_pixels(geom::test::jittered_disc(30.f, 10.f, 1.5f, 3), ortho);
    tracks = tmp / "tracks.json";
    write_known_tracks(tracks, seq.frames, px, ortho);
  }
  pipeline::BuildOptions options() const {
    pipeline::BuildOptions o;
    o.tracks_file = tracks;
    o.topology.image_size = 48;
    o.pca.modes = 3;
    return o;
  }
};

double max_rel_diff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-12, a.cwiseAbs().maxCoeff());
}

}  // namespace

TEST_CASE(
    "pipeline: a rebuild with nothing changed encodes nothing, a corrected landmark re-encodes its "
    "frame",
    "[pipeline][rebuild]") {
  SmallScan s;
  const fs::path model = s.tmp / "model";
  pipeline::BuildSummary a = pipeline::build_model(s.scan, model, s.options());
  CHECK(a.frames_encoded == s.seq.frames);
  CHECK(a.frames_from_cache == 0);
  CHECK_FALSE(a.topology_from_cache);
  CHECK(fs::exists(s.tmp / "model.cache" / "frames" / "000009.bin"));
  const pca::AppearanceModel ma = pca::load_model(model);

  // Nothing changed: every frame from the cache, the same model.
  pipeline::BuildSummary b = pipeline::build_model(s.scan, model, s.options());
  CHECK(b.frames_encoded == 0);
  CHECK(b.frames_from_cache == s.seq.frames);
  CHECK(b.topology_from_cache);
  const pca::AppearanceModel mb = pca::load_model(model);
  CHECK(max_rel_diff(ma.eigenvalues, mb.eigenvalues) < 1e-9);
  CHECK((ma.frames[4].params - mb.frames[4].params).norm() <= 1e-6 * ma.frames[4].params.norm());

  // A person moves landmark 3 of frame 4 by 0.4 px: that frame only is
  // re-encoded (the mean moves by 0.04 px, so the topology is kept).
  track::Tracks t = track::read_tracks(s.tracks);
  t.tracks[3].px[4] += Eigen::Vector2f(0.4f, -0.2f);
  t.tracks[3].locks = {4};
  track::write_tracks(s.tracks, t);
  pipeline::BuildSummary c = pipeline::build_model(s.scan, model, s.options());
  CHECK(c.frames_encoded == 1);
  CHECK(c.frames_from_cache == s.seq.frames - 1);
  CHECK(c.topology_from_cache);
  const pca::AppearanceModel mc = pca::load_model(model);
  // Frame 4's coarse shape follows the corrected landmark.
  CHECK((mc.frames[4].params - mb.frames[4].params).norm() > 0);

  // The same as building from scratch (which makes a topology from the new
  // mean, 0.04 px away: the models agree to that order).
  pipeline::BuildOptions off = s.options();
  off.cache = pipeline::CacheMode::Off;
  pipeline::BuildSummary d = pipeline::build_model(s.scan, s.tmp / "model_full", off);
  CHECK(d.frames_encoded == s.seq.frames);
  CHECK_FALSE(fs::exists(s.tmp / "model_full.cache"));
  const pca::AppearanceModel md = pca::load_model(s.tmp / "model_full");
  CHECK(max_rel_diff(md.eigenvalues, mc.eigenvalues) < 0.02);

  // A frame's scan replaced on disk (new mtime and size) is re-encoded too.
  {
    const fs::path mesh = s.scan / "frame_0007.obj";
    std::string text = read_file(mesh);
    write_file_atomic(mesh, text + "\n# touched\n");
  }
  pipeline::BuildSummary e = pipeline::build_model(s.scan, model, s.options());
  CHECK(e.frames_encoded == 1);
  CHECK(e.frames_from_cache == s.seq.frames - 1);
  const pca::AppearanceModel me = pca::load_model(model);

  // A damaged cache file (one flipped byte in frame 2's data) is a miss:
  // that frame is encoded again, never read wrong.
  {
    const fs::path f2 = s.tmp / "model.cache" / "frames" / "000002.bin";
    std::string bytes = read_file(f2);
    bytes[bytes.size() / 2] ^= 0x40;
    write_file_atomic(f2, bytes);
  }
  pipeline::BuildSummary g = pipeline::build_model(s.scan, model, s.options());
  CHECK(g.frames_encoded == 1);
  CHECK(g.frames_from_cache == s.seq.frames - 1);
  // The same model as before the damage (frame 2 encoded again from the same inputs).
  CHECK(max_rel_diff(me.eigenvalues, pca::load_model(model).eigenvalues) < 1e-6);
}

TEST_CASE("pipeline: a second build without a tracks file reuses the tracking",
          "[pipeline][rebuild]") {
  SmallScan s;
  pipeline::BuildOptions o = s.options();
  o.tracks_file.clear();
  o.track.search.enabled = false;
  o.track.target_count = 30;
  const fs::path model = s.tmp / "model";
  pipeline::BuildSummary a = pipeline::build_model(s.scan, model, o);
  CHECK(a.tracked);
  CHECK_FALSE(a.tracks_from_cache);
  // No tracks file given or saved: the tracks go into the model folder, which records them.
  {
    const pca::AppearanceModel m = pca::load_model(model);
    CHECK(m.source.tracks == "tracks.json");
    CHECK(track::read_tracks(model / "tracks.json").num_frames == s.seq.frames);
    const pipeline::ModelSources src = pipeline::model_sources(model);
    CHECK(src.tracks == (model / "tracks.json").lexically_normal());
    CHECK(src.scan_dir == fs::absolute(s.scan).lexically_normal());
  }
  std::vector<std::string> stages;
  Progress progress([&](std::string_view st, double) {
    if (stages.empty() || stages.back() != st) stages.emplace_back(st);
  });
  pipeline::BuildSummary b = pipeline::build_model(s.scan, model, o, progress);
  CHECK_FALSE(b.tracked);
  CHECK(b.tracks_from_cache);
  CHECK(b.frames_encoded == 0);
  CHECK(std::find(stages.begin(), stages.end(), "tracking") == stages.end());
  CHECK(std::find(stages.begin(), stages.end(), "encoding") != stages.end());
  // Other track options: tracked again.
  o.track.max_error = 0.9f;
  pipeline::BuildSummary c = pipeline::build_model(s.scan, model, o);
  CHECK(c.tracked);
  // Where the hand landmarks are tracked is a track option too.
  o.track.hand_in_texture = !o.track.hand_in_texture;
  CHECK(pipeline::build_model(s.scan, model, o).tracked);
}

TEST_CASE(
    "pipeline: mask_edited.png overrides mask.png without re-encoding and stays with the model",
    "[pipeline][rebuild][mask]") {
  SmallScan s;
  // mask.png: a disc in frame 0's texture (the scan's inner mouth).
  cv::Mat scan_mask = cv::Mat::zeros(s.ortho.size, s.ortho.size, CV_8UC1);
  const cv::Point2f c0(s.px(0, 0), s.px(0, 1));
  cv::circle(scan_mask, c0, 12, cv::Scalar(255), cv::FILLED);
  write_image_atomic(s.scan / "mask.png", scan_mask);
  const fs::path model = s.tmp / "model";
  pipeline::build_model(s.scan, model, s.options());
  const pca::AppearanceModel ma = pca::load_model(model);
  const geom::TexelMap tm = geom::build_texel_map(ma.topology);
  const cv::Mat inside = tm.triangle >= 0;
  const int carried = cv::countNonZero(ma.mask & inside);
  REQUIRE(carried > 20);

  // The mask editor (app/gui/panel_images.cpp) saves the whole model mask,
  // edited: here mask.png's disc erased and another one painted.
  cv::Mat edited = ma.mask.clone();
  edited.setTo(0, inside);
  const cv::Point paint(30, 20);
  REQUIRE(tm.triangle.at<int>(paint.y, paint.x) >= 0);
  cv::circle(edited, paint, 4, cv::Scalar(255), cv::FILLED);
  write_image_atomic(model / "mask_edited.png", edited);

  pipeline::BuildSummary b = pipeline::build_model(s.scan, model, s.options());
  CHECK(b.mask_edited);
  CHECK(b.frames_encoded == 0);  // the encoding does not depend on the mask
  const pca::AppearanceModel mb = pca::load_model(model);
  const cv::Mat inner = mb.mask & inside;
  CHECK(cv::countNonZero(inner) == cv::countNonZero(edited & inside));
  CHECK(cv::countNonZero(inner != (edited & inside)) == 0);
  CHECK(mb.num_texels() == ma.num_texels() + carried - cv::countNonZero(edited & inside));
  // Saved again with the new model (same topology: the same image), so the
  // next rebuild keeps the edit.
  REQUIRE(fs::exists(model / "mask_edited.png"));
  const cv::Mat again = cv::imread((model / "mask_edited.png").string(), cv::IMREAD_UNCHANGED);
  CHECK(cv::countNonZero(again != mb.mask) == 0);
  pipeline::BuildSummary c = pipeline::build_model(s.scan, model, s.options());
  CHECK(c.mask_edited);
  CHECK(pca::load_model(model).num_texels() == mb.num_texels());

  // A mask of another size is refused with the file's name.
  write_image_atomic(model / "mask_edited.png", cv::Mat::zeros(20, 20, CV_8UC1));
  CHECK_THROWS_WITH(pipeline::build_model(s.scan, model, s.options()),
                    Catch::Contains("mask_edited.png") && Catch::Contains("48 x 48"));
}

TEST_CASE("pipeline: an edited mask follows the mean shape when the topology moves",
          "[pipeline][mask]") {
  // The old model's mean shape sits 3 texels right of the new one: a disc
  // painted in the old image comes back 3 texels left.
  geom::CoarseTopology t;
  t.image_size = 40;
  t.mean_img.resize(4, 2);
  t.mean_img << 4, 4, 36, 4, 4, 36, 36, 36;
  t.mean_px = t.mean_img;
  t.triangles.resize(2, 3);
  t.triangles << 0, 2, 3, 0, 3, 1;
  geom::CoarseTopology old = t;
  old.mean_img.col(0).array() += 3.f;
  const geom::TexelMap tm = geom::build_texel_map(t);
  REQUIRE(cv::countNonZero(tm.triangle >= 0) > 900);
  cv::Mat painted = cv::Mat::zeros(40, 40, CV_8UC1);
  cv::circle(painted, cv::Point(23, 20), 5, cv::Scalar(255), cv::FILLED);
  const cv::Mat out = pipeline::carry_edited_mask(painted, old, t, tm, "mask_edited.png");
  cv::Mat want = cv::Mat::zeros(40, 40, CV_8UC1);
  cv::circle(want, cv::Point(20, 20), 5, cv::Scalar(255), cv::FILLED);
  const double inter = cv::countNonZero(out & want), uni = cv::countNonZero(out | want);
  CHECK(inter / uni > 0.9);
  old.mean_img.conservativeResize(3, 2);
  old.mean_px.conservativeResize(3, 2);
  old.triangles.resize(1, 3);
  old.triangles << 0, 2, 1;
  CHECK_THROWS_WITH(pipeline::carry_edited_mask(painted, old, t, tm, "mask_edited.png"),
                    Catch::Contains("3 landmarks"));
}
