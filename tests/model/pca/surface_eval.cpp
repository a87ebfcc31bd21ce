#include "model/pca/surface_eval.h"

#include <catch2/catch.hpp>
#include <limits>
#include <random>

#include "model/geom/height.h"
#include "model/geom/lod.h"
#include "model/pca/build.h"
#include "model/pca/oracle.h"
#include "model/pca/synthesis.h"
#include "model/scan/mesh_io.h"
#include "tests/model/pca/fixtures.h"

using namespace hf;
using namespace hf::pca;
namespace fs = std::filesystem;

TEST_CASE("surface distance: point to a plane and to a sphere, unbounded", "[pca][surface]") {
  // The closest-point query surface_errors uses (geom::ScanRayCaster, no radius).
  constexpr float inf = std::numeric_limits<float>::infinity();
  // A 20 x 20 mm plane at z = 0 split into triangles.
  Mesh plane;
  const int n = 11;
  plane.V.resize(n * n, 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) plane.V.row(y * n + x) << 2.f * x, 2.f * y, 0.f;
  plane.F.resize(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      int a = y * n + x;
      plane.F.row(f++) << a, a + 1, a + n;
      plane.F.row(f++) << a + 1, a + n + 1, a + n;
    }
  const geom::ScanRayCaster sd(plane);
  CHECK(sd.distance({5.3f, 7.1f, 1.5f}, inf) == Approx(1.5f).margin(1e-5));
  CHECK(sd.distance({5.3f, 7.1f, -0.25f}, inf) == Approx(0.25f).margin(1e-5));
  // Beyond the edge: distance to the border line.
  CHECK(sd.distance({23.f, 10.f, 4.f}, inf) == Approx(5.f).margin(1e-4));
  // Far away, outside the grid.
  CHECK(sd.distance({10.f, 10.f, 100.f}, inf) == Approx(100.f).margin(1e-3));

  // Icosphere-like: a UV sphere of radius 10; a point at radius 13 is ~3 away.
  Mesh s;
  const int la = 30, lo = 60;
  for (int i = 0; i <= la; ++i)
    for (int j = 0; j < lo; ++j) {
      double th = M_PI * i / la, ph = 2 * M_PI * j / lo;
      s.V.conservativeResize(s.V.rows() + 1, 3);
      s.V.row(s.V.rows() - 1) << 10 * std::sin(th) * std::cos(ph), 10 * std::sin(th) * std::sin(ph),
          10 * std::cos(th);
    }
  for (int i = 0; i < la; ++i)
    for (int j = 0; j < lo; ++j) {
      int a = i * lo + j, b = i * lo + (j + 1) % lo, c = (i + 1) * lo + j,
          d = (i + 1) * lo + (j + 1) % lo;
      s.F.conservativeResize(s.F.rows() + 2, 3);
      s.F.row(s.F.rows() - 2) << a, b, c;
      s.F.row(s.F.rows() - 1) << b, d, c;
    }
  const geom::ScanRayCaster ss(s);
  std::mt19937 rng(2);
  std::normal_distribution<float> g;
  for (int t = 0; t < 20; ++t) {
    Eigen::Vector3f dir(g(rng), g(rng), g(rng));
    dir.normalize();
    // The tessellation is inside the sphere by at most ~0.06 mm here.
    CHECK(ss.distance(13.f * dir, inf) == Approx(3.f).margin(0.08));
    CHECK(ss.distance(9.f * dir, inf) == Approx(1.f).margin(0.08));
  }
}

TEST_CASE("surface error: a full-rank model regenerates its training surfaces", "[pca][surface]") {
  test::SetOptions so;
  so.frames = 8;
  so.size = 32;
  so.noise = 0.02;
  test::SyntheticSet s = test::make_set(so);
  BuildOptions o;
  o.variance_fraction = 1.0;
  AppearanceModel m = build_model(s.topology, s.mask, s.frames, o);
  // "Clean" surfaces: each frame's own encoded geometry regenerated at the
  // same level (masked texels read as 0, as the model synthesises them).
  fs::path dir = fs::path(HEIGHTFACE_TEST_TMP) / "surface_eval" / "ground_truth";
  fs::remove_all(dir.parent_path());
  geom::LodGrid grid = geom::build_lod_grid(s.topology, 4);
  for (int j = 0; j < so.frames; ++j) {
    cv::Mat h = s.frames[j].height.clone();
    h.setTo(0, s.mask);
    Mesh clean = geom::regenerate_mesh(grid, s.topology, s.frames[j].shape3d, h);
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04d_clean.obj", j);
    write_obj(dir / name, clean);
  }
  std::vector<fs::path> files = clean_surface_files(dir.parent_path());
  REQUIRE(files.size() == 8);
  CHECK(files[3].filename() == "frame_0003_clean.obj");
  SurfaceEvalOptions eo;
  eo.lod_level = 4;
  eo.modes = {0, 2, so.frames - 1};
  std::vector<SurfaceError> e = surface_errors(m, files, eo);
  REQUIRE(e.size() == 3);
  CHECK(e[2].rms_mm < 2e-3);
  CHECK(e[0].rms_mm > 0.1);
  CHECK(e[1].rms_mm < e[0].rms_mm);
  CHECK(e[2].points > 0);
  CHECK(e[2].max_mm < 0.01);

  // One clean surface moved 2 mm: its frame holds the largest error, at one
  // of its regenerated vertices.
  {
    Mesh moved = read_obj(files[5]).mesh;
    moved.V.col(2).array() += 2.0f;
    write_obj(files[5], moved);
  }
  eo.modes = {so.frames - 1};
  e = surface_errors(m, files, eo);
  REQUIRE(e.size() == 1);
  CHECK(e[0].worst_frame == m.frames[5].frame);
  CHECK(e[0].max_mm > 0.5);
  CHECK(e[0].max_mm < 2.01);
  const Synthesis syn = synthesize(m, m.frames[5].params, &m.frames[5].pose);
  const Mesh regen = geom::regenerate_mesh(grid, m.topology, syn.shape3d, syn.height);
  float nearest = std::numeric_limits<float>::infinity();
  for (int v = 0; v < regen.num_vertices(); ++v)
    nearest = std::min(nearest, (regen.V.row(v).transpose() - e[0].worst_at).norm());
  CHECK(nearest < 1e-4f);
}

TEST_CASE("oracle: PCA of true points reconstructs a rank-2 motion exactly with 2 modes",
          "[pca][oracle]") {
  // 30 points of an isotropic cloud moved by two symmetric strains (which
  // Procrustes leaves alone, see fixtures.h) plus a rigid pose per frame.
  std::mt19937 rng(9);
  std::normal_distribution<float> g;
  const int P = 30, N = 15;
  Eigen::MatrixX3d b(P, 3);
  for (int i = 0; i < P; ++i) b.row(i) << g(rng), g(rng), g(rng);
  b.rowwise() -= b.colwise().mean();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(b.transpose() * b);
  b = b * es.operatorInverseSqrt() * 30.0;
  Eigen::Matrix3d S1, S2;
  S1 << 0, 0, 0.02, 0, 0, 0, 0.02, 0, 0;
  S2 << 0.01, 0.005, 0, 0.005, -0.01, 0, 0, 0, 0;
  MatX3f base = b.cast<float>(), d1 = (b * S1).cast<float>(), d2 = (b * S2).cast<float>();
  GroundTruthPoints gt;
  for (int f = 0; f < N; ++f) {
    MatX3f x = base + g(rng) * d1 + g(rng) * d2;
    Pose p;
    p.R = test::random_rotation(rng, 0.3);
    p.t = {g(rng), g(rng), g(rng)};
    x = p.apply(x);
    std::vector<std::optional<Eigen::Vector3f>> row;
    for (int i = 0; i < P; ++i) row.emplace_back(x.row(i).transpose());
    row.emplace_back(std::nullopt);  // a point hidden in every frame is skipped
    gt.xyz.push_back(row);
  }
  std::vector<OracleError> e = oracle_point_errors(gt, {0, 1, 2, 5});
  REQUIRE(e.size() == 4);
  CHECK(e[0].rms_mm > 0.1);
  CHECK(e[1].rms_mm < e[0].rms_mm);
  // Rigid alignment takes the pose out, so two modes explain everything.
  CHECK(e[2].rms_mm < 1e-3 * e[0].rms_mm);
  CHECK(e[3].rms_mm <= e[2].rms_mm);
}
