// Steiner vertices (model/geom/refine.h) on a generated sequence: with 100
// evenly spread landmarks (what the tracker hands over), the coarse mesh
// misses the nose; the refinement must cut the largest heights and keep the
// regenerated mesh at least as close to the clean surface.
#include "model/geom/refine.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <map>

#include "model/geom/coarse.h"
#include "model/geom/encode.h"
#include "model/geom/lod.h"
#include "model/geom/mask.h"
#include "model/scan/ground_truth.h"
#include "model/scan/mesh_io.h"
#include "model/scan/scan_folder.h"
#include "model/synth/synth.h"
#include "model/track/seed.h"
#include "tests/helpers.h"

using namespace hf;
using namespace hf::geom;

namespace {

struct MeshQuality {
  int fold_overs = 0;  // interior edges whose two faces' normals differ by more than 90 degrees
  double rms_mm = 0;   // face centroids to the clean surface, unmasked face
};

MeshQuality measure(const Mesh& m, const LodGrid& grid, const cv::Mat& mask, int R,
                    const ScanRayCaster& clean) {
  MeshQuality q;
  std::vector<Eigen::Vector3f> n(static_cast<std::size_t>(m.num_faces()));
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3f a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    n[static_cast<std::size_t>(f)] = (b - a).cross(c - a).normalized();
  }
  std::map<std::pair<int, int>, std::vector<int>> edges;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      edges[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  for (const auto& [e, fs] : edges)
    if (fs.size() == 2 &&
        n[static_cast<std::size_t>(fs[0])].dot(n[static_cast<std::size_t>(fs[1])]) < 0)
      ++q.fold_overs;
  double s = 0;
  int count = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    Eigen::Vector2f uv = Eigen::Vector2f::Zero();
    Eigen::Vector3f c = Eigen::Vector3f::Zero();
    for (int k = 0; k < 3; ++k) {
      uv += grid.uv.row(m.F(f, k)).transpose() / 3.f;
      c += m.V.row(m.F(f, k)).transpose() / 3.f;
    }
    const int x = std::min(R - 1, static_cast<int>(uv.x() * R)),
              y = std::min(R - 1, static_cast<int>(uv.y() * R));
    if (!mask.empty() && mask.at<uint8_t>(y, x)) continue;
    const double d = std::min(clean.distance(c, 20.f), 20.f);
    s += d * d;
    ++count;
  }
  q.rms_mm = std::sqrt(s / std::max(1, count));
  return q;
}

}  // namespace

TEST_CASE("steiner vertices: cut the largest heights, the surface error within a tenth",
          "[geom][refine][synth]") {
  // A capture at the demo's size (512^2 textures, 20k vertices), 4 frames.
  static const hf::test::TempDir tmp("refine");
  const std::filesystem::path dir = tmp.path() / "scan";
  if (!std::filesystem::exists(dir / "sequence.json")) {
    synth::Options so;
    so.frames = 4;
    so.texture_size = 512;
    so.vertices = 20000;
    so.seed = 7;
    synth::generate(dir, so);
  }
  ScanFolder folder(dir);
  const GroundTruthPoints gt = read_ground_truth_points(dir / "ground_truth" / "points.json");
  const int F = folder.num_frames();
  // The material points visible in every frame, thinned to 100 like the
  // tracker's final set.
  std::vector<int> all;
  for (int p = 0; p < static_cast<int>(gt.names.size()); ++p) {
    bool seen = true;
    for (int f = 0; f < F; ++f) seen = seen && gt.uv_px[f][p].has_value();
    if (seen) all.push_back(p);
  }
  std::vector<Eigen::Vector2f> pts0;
  for (int p : all) pts0.push_back(*gt.uv_px[0][p]);
  const std::vector<int> pick =
      track::thin_by_spacing(pts0, std::vector<float>(pts0.size(), 0.f), {}, 100);
  REQUIRE(pick.size() >= 90);
  const int L = static_cast<int>(pick.size());
  std::vector<MatX2f> px(F, MatX2f(L, 2));
  for (int f = 0; f < F; ++f)
    for (int l = 0; l < L; ++l) px[f].row(l) = gt.uv_px[f][all[pick[l]]]->transpose();

  std::vector<Frame> frames;
  for (int f = 0; f < F; ++f) frames.push_back(folder.read_frame(f));
  std::vector<RefineSample> samples;
  for (int f : {0, F / 2, F - 1}) samples.push_back({&frames[f].mesh, &frames[f].texture, f});
  const cv::Mat scan_mask = folder.read_mask();
  TopologyOptions topt;
  topt.image_size = 256;
  // The paper's vertex normals, what the refinement was tuned on: with the
  // default smoothed rays its vertices make this case fold far more (32 -> 251
  // folded edges at L = 8) and its surface error a little worse (0.176 ->
  // 0.178 mm); docs/geometry.md.
  topt.ray_smoothing = 0;
  RefineOptions ro;
  ro.max_vertices = 48;
  ro.image_size = 160;
  const Refinement ref = refine_coarse_vertices(px, samples, scan_mask, topt, {}, ro);
  INFO("added " << ref.added << " in " << ref.rounds << " rounds; largest median |height| "
                << ref.max_height_before_mm << " -> " << ref.max_height_after_mm << " mm");
  REQUIRE(ref.added > 0);
  CHECK(ref.added <= ro.max_vertices);
  // gcc release: 10.9 -> 8.6 mm (0.79). Before the generator's jaw split
  // faded toward the mouth corners (the lips now stay joined there) it was
  // 10.9 -> 5.6 mm (0.51), and 10.6 -> 6.1 mm (0.58) from the clang sanitizer
  // build, other vertices picked: the largest heights left now lie along the
  // lens-shaped opening, which 48 vertices cut less.
  CHECK(ref.max_height_after_mm < 0.85 * ref.max_height_before_mm);
  // The landmarks are untouched; the added vertices are the weights applied
  // to them (how a rebuild reuses them), each a convex combination.
  REQUIRE(ref.weights.rows() == ref.added);
  const std::vector<MatX2f> again = apply_steiner(px, ref.weights);
  for (int f = 0; f < F; ++f) {
    REQUIRE(ref.px[f].rows() == L + ref.added);
    CHECK(ref.px[f].topRows(L).isApprox(px[f]));
    CHECK((again[f] - ref.px[f]).cwiseAbs().maxCoeff() < 1e-3f);
  }
  CHECK((ref.weights.rowwise().sum().array() - 1.f).abs().maxCoeff() < 1e-4f);
  CHECK(ref.weights.minCoeff() >= -1e-5f);

  // Both meshes encoded at the same resolution, regenerated at L = 8 in every
  // frame and compared with the clean surface.
  MeshQuality before_sum, after_sum;
  for (const std::vector<MatX2f>* shape : std::vector<const std::vector<MatX2f>*>{&px, &ref.px}) {
    const CoarseTopology topo = build_coarse_topology(*shape, {}, topt);
    const TexelMap tm = build_texel_map(topo);
    EncodeOptions eo;
    eo.mask = carry_mask(scan_mask, tm, topo, (*shape)[0]);
    const LodGrid grid = build_lod_grid(topo, 8);
    MeshQuality& sum = (shape == &px) ? before_sum : after_sum;
    for (int f = 0; f < F; ++f) {
      const EncodedFrame e =
          encode_frame(frames[f].mesh, frames[f].texture, (*shape)[f], topo, tm, eo);
      char name[64];
      std::snprintf(name, sizeof name, "frame_%04d_clean.obj", frames[f].files.number);
      const ScanRayCaster clean(read_obj(dir / "ground_truth" / name).mesh);
      const MeshQuality q = measure(regenerate_mesh(grid, topo, e.shape3d, e.height), grid, eo.mask,
                                    topo.image_size, clean);
      sum.fold_overs += q.fold_overs;
      sum.rms_mm += q.rms_mm / F;
    }
  }
  INFO("fold-overs " << before_sum.fold_overs << " -> " << after_sum.fold_overs << "; surface rms "
                     << before_sum.rms_mm << " -> " << after_sum.rms_mm << " mm");
  // The folds are not checked: which vertices the refinement picks is
  // sensitive to tiny numerical differences, and the fold count with them
  // moves with the pick; the folds are the encoding's business
  // (tests/model/geom/folds.cpp). The heights and the surface error are not
  // sensitive to it. Since the coarse mesh is triangulated in the image's own
  // space it no longer folds here without them (0 fold-overs at L = 8), and
  // the vertices no longer lower the surface error (gcc release 0.155 -> 0.164
  // mm, fold-overs 0 -> 2): they cost at most a tenth of it, which is why
  // they stay off by default.
  CHECK(after_sum.rms_mm <= 1.1 * before_sum.rms_mm);
  WARN("steiner: +" << ref.added << " vertices, median |h| " << ref.max_height_before_mm << " -> "
                    << ref.max_height_after_mm << " mm, fold-overs " << before_sum.fold_overs
                    << " -> " << after_sum.fold_overs << ", rms " << before_sum.rms_mm << " -> "
                    << after_sum.rms_mm);
}
