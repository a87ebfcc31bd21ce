// Accuracy of the geometry stage against ground truth (issue 4, "Done when"):
// regenerated meshes of generated frames (model/synth) measured point-to-
// surface against the frame's clean surface, in the scan's holes and on the
// static LeePerrySmith head (frame 0 of a sequence is its neutral rest pose;
// with --noise 0 the scan is noise-free). The landmarks are the generator's
// true material-point pixels. The hidden "[.report]" case prints the tables
// of docs/geometry.md at full size (HF_ACCURACY_* environment variables).
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "model/geom/coarse.h"
#include "model/geom/encode.h"
#include "model/geom/lod.h"
#include "model/geom/mask.h"
#include "model/scan/ground_truth.h"
#include "model/scan/mesh_io.h"
#include "model/scan/scan_folder.h"
#include "tests/helpers.h"
#include "tests/model/geom/surface_error.h"

using namespace hf;
using namespace hf::geom;
using hf::geom::test::percentile;
using hf::geom::test::rms;

namespace {

struct Row {
  int level = 0, triangles = 0;
  double rms_measured = 0, rms_holes = 0, rms_all = 0, median = 0, p95 = 0, p95_holes = 0;
  size_t n_measured = 0, n_holes = 0;
};

struct Measured {
  double scan_rms = 0;            // the raw scan's vertices
  double scan_rms_centroids = 0;  // the raw scan's face centroids
  std::vector<Row> rows;
};

// Encodes frame `frame` of a generated folder at R x R with the true point
// pixels as landmarks and measures the regenerated mesh at each level.
Measured measure(const std::filesystem::path& dir, int frame, int R,
                 const std::vector<int>& levels) {
  ScanFolder folder(dir);
  const GroundTruthPoints gt = read_ground_truth_points(dir / "ground_truth" / "points.json");
  const int F = folder.num_frames();
  const int P = static_cast<int>(gt.names.size());
  std::vector<MatX2f> px(F, MatX2f::Zero(P, 2));
  std::vector<ValidMask> valid(F, ValidMask::Constant(P, false));
  for (int f = 0; f < F; ++f)
    for (int p = 0; p < P; ++p)
      if (gt.uv_px[f][p]) {
        valid[f](p) = true;
        px[f].row(p) = gt.uv_px[f][p]->transpose();
      }
  Frame f0 = folder.read_frame(0);
  TopologyOptions topt;
  topt.image_size = R;
  topt.coverage = scan_coverage(f0.mesh, f0.texture.cols, f0.texture.rows);
  const CoarseTopology topo = build_coarse_topology(px, valid, topt);
  const TexelMap map = build_texel_map(topo);
  EncodeOptions eo;
  eo.mask =
      carry_mask(folder.read_mask(), map, topo, complete_landmarks(px[0], valid[0], topo.mean_px));

  Frame fr = folder.read_frame(frame);
  const EncodedFrame enc =
      encode_frame(fr.mesh, fr.texture, px[frame], topo, map, eo, valid[frame]);
  char name[64];
  std::snprintf(name, sizeof name, "frame_%04d_clean.obj", fr.files.number);
  const ScanRayCaster clean(read_obj(dir / "ground_truth" / name).mesh);
  Measured out;
  out.scan_rms = rms(geom::test::scan_distances(fr.mesh, clean));
  out.scan_rms_centroids = rms(geom::test::scan_centroid_distances(fr.mesh, clean));
  for (int L : levels) {
    const Mesh m = regenerate_mesh(build_lod_grid(topo, L), topo, enc.shape3d, enc.height);
    const geom::test::RegenError e = geom::test::regen_error(m, eo.mask, enc.missing, clean);
    const std::vector<float> all = e.all();
    Row r;
    r.level = L;
    r.triangles = m.num_faces();
    r.rms_measured = rms(e.measured);
    r.rms_holes = rms(e.holes);
    r.rms_all = rms(all);
    r.median = percentile(all, 0.5);
    r.p95 = percentile(all, 0.95);
    r.p95_holes = percentile(e.holes, 0.95);
    r.n_measured = e.measured.size();
    r.n_holes = e.holes.size();
    out.rows.push_back(r);
  }
  return out;
}

std::filesystem::path generate(const hf::test::TempDir& dir, int frames, int texture, int vertices,
                               float noise, std::uint64_t seed) {
  synth::Options o;
  o.frames = frames;
  o.texture_size = texture;
  o.vertices = vertices;
  o.noise_mm = noise;
  o.seed = seed;
  synth::generate(dir.path(), o);
  return dir.path();
}

void print(const char* title, const Measured& m) {
  std::printf("%s (raw scan RMS %.3f mm at its vertices, %.3f mm at its face centroids)\n", title,
              m.scan_rms, m.scan_rms_centroids);
  std::printf(
      "| L | triangles | RMS measured (mm) | ratio to scan (vertices / centroids) | RMS in holes "
      "(mm) | "
      "p95 in holes (mm) | RMS all (mm) | median (mm) | p95 (mm) | hole faces |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : m.rows) {
    char ratio[64];
    if (m.scan_rms > 1e-3)
      std::snprintf(ratio, sizeof ratio, "%.2f / %.2f", r.rms_measured / m.scan_rms,
                    r.rms_measured / m.scan_rms_centroids);
    else
      std::snprintf(ratio, sizeof ratio, "- / %.2f", r.rms_measured / m.scan_rms_centroids);
    std::printf("| %d | %d | %.3f | %s | %.3f | %.3f | %.3f | %.3f | %.3f | %zu |\n", r.level,
                r.triangles, r.rms_measured, ratio, r.rms_holes, r.p95_holes, r.rms_all, r.median,
                r.p95, r.n_holes);
  }
  std::fflush(stdout);
}

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

}  // namespace

TEST_CASE("regenerated mesh: the scan's holes are filled within 1 mm of the clean surface",
          "[geom][accuracy][synth]") {
  // Holes, drop-outs and 0.15 mm scanner noise (the shared small sequence).
  const Measured m = measure(hf::test::small_synth_sequence(), 3, 256, {16});
  const Row& r = m.rows[0];
  INFO("holes: " << r.n_holes << " faces, RMS " << r.rms_holes << " mm, p95 " << r.p95_holes
                 << "; measured RMS " << r.rms_measured << " vs scan " << m.scan_rms
                 << " (vertices), " << m.scan_rms_centroids << " (face centroids)");
  REQUIRE(r.n_holes > 200);  // the scan has holes the face covers
  CHECK(r.rms_holes <= 1.0);
  // At this small size (256^2 texture and image, 8k vertices) the scan's own
  // facets are farther from the truth than its vertices; against its vertices
  // the ratio is 1.42, against its face centroids (measured the same way as
  // the regenerated mesh) 1.29. At 512^2 and 12k vertices both are about 1.0
  // (docs/geometry.md).
  CHECK(r.rms_measured <= 1.5 * m.scan_rms);
  CHECK(r.rms_measured <= 1.35 * m.scan_rms_centroids);
}

TEST_CASE("regenerated mesh: the static LeePerrySmith head, noise-free and with scanner noise",
          "[geom][accuracy][synth]") {
  SECTION("noise-free scan: absolute RMS and p95 within 0.6 mm") {
    hf::test::TempDir dir("static_head");
    const Measured m = measure(generate(dir, 1, 256, 8000, 0.0f, 5), 0, 256, {4, 16});
    const Row& coarse = m.rows[0];
    const Row& fine = m.rows[1];
    INFO("L 16: RMS " << fine.rms_all << " p95 " << fine.p95 << " holes " << fine.rms_holes << " ("
                      << fine.n_holes << " faces); L 4: RMS " << coarse.rms_all << "; scan "
                      << m.scan_rms);
    CHECK(m.scan_rms < 0.1);  // the scan itself is exact up to its facets
    CHECK(fine.rms_all < 0.3);
    CHECK(fine.p95 <= 0.6);
    CHECK(fine.rms_holes <= 1.0);
    CHECK(fine.rms_all < coarse.rms_all);  // refinement converges
  }
  SECTION("0.15 mm noise: RMS at most 1.3 times the raw scan's") {
    hf::test::TempDir dir("static_head_noisy");
    const Measured m = measure(generate(dir, 1, 256, 8000, 0.15f, 6), 0, 256, {16});
    const Row& r = m.rows[0];
    INFO("L 16: RMS measured " << r.rms_measured << " vs scan " << m.scan_rms << ", p95 " << r.p95);
    CHECK(m.scan_rms == Approx(0.15).margin(0.03));
    CHECK(r.rms_measured <= 1.3 * m.scan_rms);
    CHECK(r.p95 <= 0.6);
  }
}

TEST_CASE("accuracy report: the tables of docs/geometry.md", "[.report]") {
  // HF_ACCURACY_TEXTURE (512), HF_ACCURACY_VERTICES (12000), HF_ACCURACY_R (512).
  const int tex = env_int("HF_ACCURACY_TEXTURE", 512);
  const int verts = env_int("HF_ACCURACY_VERTICES", 12000);
  const int R = env_int("HF_ACCURACY_R", 512);
  const std::vector<int> levels{1, 2, 4, 8, 16, 32};
  {
    hf::test::TempDir dir("report_seq");
    const Measured m = measure(generate(dir, 4, tex, verts, 0.15f, 3), 2, R, levels);
    print("generated sequence (4 frames, seed 3), frame 2", m);
    CHECK(m.rows[3].rms_holes <= 1.0);
  }
  {
    hf::test::TempDir dir("report_static");
    const Measured m = measure(generate(dir, 1, tex, verts, 0.0f, 3), 0, R, levels);
    print("static LeePerrySmith head, noise-free", m);
    CHECK(m.rows[4].p95 <= 0.6);
  }
  {
    hf::test::TempDir dir("report_static_noisy");
    const Measured m = measure(generate(dir, 1, tex, verts, 0.15f, 3), 0, R, levels);
    print("static LeePerrySmith head, 0.15 mm noise", m);
    CHECK(m.rows[4].rms_measured <= 1.3 * m.scan_rms);
  }
}
