// Timings of the geometry stage at real sizes: a face-like height-field scan
// of about 12k or 50k vertices, textures and mean-shape images of 512^2 and
// 1024^2, ~120 landmarks. Run: build/tests/bench_geom [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>

#include "model/geom/coarse.h"
#include "model/geom/encode.h"
#include "model/geom/height.h"
#include "model/geom/height_process.h"
#include "model/geom/lift.h"
#include "model/geom/lod.h"
#include "model/geom/warp.h"
#include "model/synth/synth.h"
#include "tests/model/geom/fixtures.h"
#include "tests/model/geom/fold_check.h"

using namespace hf;
using namespace hf::geom;

namespace {

float face_z(float x, float y) {
  // A head-sized ellipsoid front with a nose-like bump.
  const float e = 1.f - (x * x) / (85.f * 85.f) - (y * y) / (110.f * 110.f);
  return 95.f * std::sqrt(std::max(e, 0.f)) +
         18.f * std::exp(-(x * x + (y + 5) * (y + 5)) / (2 * 9.f * 9.f));
}

struct Setup {
  test::OrthoUV ortho;
  Mesh scan;
  cv::Mat texture;
  MatX2f px;
  CoarseTopology topo;
  TexelMap map;
  MatX3f shape3d;
};

// vertices: about 12000 or 50000; R: mean-shape image; tex: texture size.
const Setup& setup(int vertices, int R, int tex) {
  static std::map<std::tuple<int, int, int>, Setup> cache;
  auto key = std::make_tuple(vertices, R, tex);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Setup s;
  s.ortho.half = 80.f;
  s.ortho.size = tex;
  const float extent = 75.f;
  const float step = 2 * extent / (std::sqrt(static_cast<float>(vertices)) - 1);
  s.scan = test::height_field_mesh(face_z, extent, step, s.ortho);
  s.texture = cv::Mat(tex, tex, CV_8UC3);
  cv::randu(s.texture, cv::Scalar::all(0), cv::Scalar::all(255));
  MatX2f xy = test::jittered_disc(68, 11, 2.5f, 3);
  s.px = test::to_pixels(xy, s.ortho);
  TopologyOptions o;
  o.image_size = R;
  s.topo = triangulate_mean_shape(s.px, o);
  s.map = build_texel_map(s.topo);
  s.shape3d = lift_landmarks(s.scan, tex, tex, s.px).xyz;
  return cache.emplace(key, std::move(s)).first->second;
}

void BM_TexelMap(benchmark::State& st) {
  const Setup& s = setup(12000, static_cast<int>(st.range(0)), 512);
  for (auto _ : st) benchmark::DoNotOptimize(build_texel_map(s.topo));
  st.counters["triangles"] = s.topo.num_triangles();
}
BENCHMARK(BM_TexelMap)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);

void BM_LiftLandmarks(benchmark::State& st) {
  const Setup& s = setup(static_cast<int>(st.range(0)), 512, 1024);
  for (auto _ : st) benchmark::DoNotOptimize(lift_landmarks(s.scan, 1024, 1024, s.px));
  st.counters["vertices"] = s.scan.num_vertices();
  st.counters["landmarks"] = static_cast<double>(s.px.rows());
}
BENCHMARK(BM_LiftLandmarks)->Arg(12000)->Arg(50000)->Unit(benchmark::kMillisecond);

void BM_WarpTexture(benchmark::State& st) {
  const int R = static_cast<int>(st.range(0));
  const Setup& s = setup(12000, R, R);
  for (auto _ : st) benchmark::DoNotOptimize(warp_to_mean(s.texture, s.map, s.topo, s.px));
}
BENCHMARK(BM_WarpTexture)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);

void BM_BuildRayScene(benchmark::State& st) {
  const Setup& s = setup(static_cast<int>(st.range(0)), 512, 1024);
  for (auto _ : st) ScanRayCaster caster(s.scan);
  st.counters["vertices"] = s.scan.num_vertices();
}
BENCHMARK(BM_BuildRayScene)->Arg(12000)->Arg(50000)->Unit(benchmark::kMillisecond);

void BM_BakeHeights(benchmark::State& st) {
  const Setup& s = setup(static_cast<int>(st.range(0)), static_cast<int>(st.range(1)), 1024);
  ScanRayCaster caster(s.scan);
  for (auto _ : st) benchmark::DoNotOptimize(bake_heights(caster, s.topo, s.map, s.shape3d));
  st.counters["vertices"] = s.scan.num_vertices();
  st.counters["texels"] = cv::countNonZero(s.map.triangle >= 0);
}
BENCHMARK(BM_BakeHeights)
    ->Args({12000, 512})
    ->Args({50000, 512})
    ->Args({50000, 1024})
    ->Unit(benchmark::kMillisecond);

void BM_ProcessHeight(benchmark::State& st) {
  const int R = static_cast<int>(st.range(0));
  const Setup& s = setup(50000, R, 1024);
  HeightImage raw = bake_heights(s.scan, s.topo, s.map, s.shape3d);
  cv::Mat missing = raw.missing.clone();
  cv::circle(missing, {R / 2, R / 2}, R / 16, cv::Scalar(255), cv::FILLED);  // a hole to fill
  missing &= (s.map.triangle >= 0);
  for (auto _ : st) benchmark::DoNotOptimize(process_height(raw.height, missing, s.map));
}
BENCHMARK(BM_ProcessHeight)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);

void BM_EncodeFrame(benchmark::State& st) {
  const int R = static_cast<int>(st.range(1));
  const Setup& s = setup(static_cast<int>(st.range(0)), R, 1024);
  EncodeTimings t;
  for (auto _ : st)
    benchmark::DoNotOptimize(encode_frame(s.scan, s.texture, s.px, s.topo, s.map, {}, {}, &t));
  st.counters["lift_ms"] = t.lift_ms;
  st.counters["warp_ms"] = t.warp_ms;
  st.counters["scene_ms"] = t.scene_ms;
  st.counters["bake_ms"] = t.bake_ms;
  st.counters["process_ms"] = t.process_ms;
}
BENCHMARK(BM_EncodeFrame)
    ->Args({12000, 512})
    ->Args({50000, 512})
    ->Args({50000, 1024})
    ->Unit(benchmark::kMillisecond);

void BM_LodRegenerate(benchmark::State& st) {
  const Setup& s = setup(50000, 512, 1024);
  HeightImage raw = bake_heights(s.scan, s.topo, s.map, s.shape3d);
  cv::Mat h = process_height(raw.height, raw.missing, s.map);
  // The level giving about 100k triangles.
  const int L =
      std::max(1, static_cast<int>(std::round(std::sqrt(100000.0 / s.topo.num_triangles()))));
  LodGrid grid = build_lod_grid(s.topo, L);
  for (auto _ : st) benchmark::DoNotOptimize(regenerate_mesh(grid, s.topo, s.shape3d, h));
  st.counters["level"] = L;
  st.counters["triangles"] = grid.num_faces();
}
BENCHMARK(BM_LodRegenerate)->Unit(benchmark::kMillisecond);

// Folded edges of the exact regeneration against the true surface (issue 17),
// per frame of generated sequences at 512^2 and 20k vertices, R = 512, 100
// landmarks (the generator's material points thinned like the tracker's), at
// L = 8, 16, 32; with the paper's vertex normals (ray smoothing 0) and the
// default smoothing. Prints a table; counters: frames with more folds than
// the truth under the default. Environment: HEIGHTFACE_BENCH_FOLDS_SEEDS
// (default "5101 5102"), HEIGHTFACE_BENCH_FOLDS_FRAMES (default 12),
// HEIGHTFACE_BENCH_FOLDS_SMOOTHING (default "0 8"), HEIGHTFACE_BENCH_FOLDS_RELAX
// and HEIGHTFACE_BENCH_FOLDS_BEND (geom::UntangleOptions rounds, max_bend_deg),
// HEIGHTFACE_BENCH_FOLDS_BOUND (the bake's bound_mm; main before issue 17:
// SMOOTHING=2 BOUND=15 RELAX=0), HEIGHTFACE_BENCH_FOLDS_DEBUG
// (a folder: frame HEIGHTFACE_BENCH_FOLDS_DEBUG_FRAME's (default 0) folds drawn on its
// height image, red on grey, mask blue, texels with no hit green),
// HEIGHTFACE_BENCH_FOLDS_BASE (linear or pn, the topology's ray base; default linear),
// HEIGHTFACE_BENCH_FOLDS_LANDMARKS (the coarse landmarks, default 100),
// HEIGHTFACE_BENCH_FOLDS_DIR (an existing generated folder instead, with
// HEIGHTFACE_BENCH_FOLDS_STEP: every n-th frame of it).
// Seeds 1701 and 1702 belong to the fast test.
void BM_Folds(benchmark::State& st) {
  const synth::PerformanceKind kind =
      st.range(0) ? synth::PerformanceKind::Real : synth::PerformanceKind::Gentle;
  const char* kind_name = st.range(0) ? "real" : "gentle";
  auto env = [](const char* name, const char* fallback) {
    const char* v = std::getenv(name);
    return std::string(v && *v ? v : fallback);
  };
  std::vector<std::uint64_t> seeds;
  std::vector<int> smoothings;
  {
    std::istringstream in(env("HEIGHTFACE_BENCH_FOLDS_SEEDS", "5101 5102"));
    for (std::uint64_t v; in >> v;) seeds.push_back(v);
    std::istringstream sm(env("HEIGHTFACE_BENCH_FOLDS_SMOOTHING", "0 8"));
    for (int v; sm >> v;) smoothings.push_back(v);
  }
  const int frames = std::stoi(env("HEIGHTFACE_BENCH_FOLDS_FRAMES", "12"));
  int worse = 0;
  for (auto _ : st) {
    for (std::uint64_t seed : seeds) {
      std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                  ("hf_bench_folds_" + std::string(kind_name) + "_" +
                                   std::to_string(seed) + "_" + std::to_string(frames));
      if (const char* d = std::getenv("HEIGHTFACE_BENCH_FOLDS_DIR"); d && *d) dir = d;
      if (!std::filesystem::exists(dir / "sequence.json")) {
        synth::Options so;
        so.frames = frames;
        so.texture_size = 512;
        so.vertices = 20000;
        so.seed = seed;
        so.performance = kind;
        synth::generate(dir, so);
      }
      for (int smoothing : smoothings) {
        test::FoldSetup fs;
        fs.image_size = 512;
        fs.ray_smoothing = smoothing;
        fs.surface_error = true;
        // The encoding's fold relaxation and bake bound (defaults unless set).
        if (const char* v = std::getenv("HEIGHTFACE_BENCH_FOLDS_RELAX"); v && *v)
          fs.untangle.rounds = std::stoi(v);
        if (const char* v = std::getenv("HEIGHTFACE_BENCH_FOLDS_BEND"); v && *v)
          fs.untangle.max_bend_deg = std::stof(v);
        if (const char* v = std::getenv("HEIGHTFACE_BENCH_FOLDS_BOUND"); v && *v)
          fs.bound_mm = std::stof(v);
        if (const char* d = std::getenv("HEIGHTFACE_BENCH_FOLDS_DEBUG")) fs.debug_dir = d;
        fs.debug_frame = std::stoi(env("HEIGHTFACE_BENCH_FOLDS_DEBUG_FRAME", "0"));
        fs.landmarks = std::stoi(env("HEIGHTFACE_BENCH_FOLDS_LANDMARKS", "100"));
        if (const char* b = std::getenv("HEIGHTFACE_BENCH_FOLDS_BASE"); b && *b)
          if (!geom::ray_base_from_string(b, &fs.ray_base))
            throw std::runtime_error("HEIGHTFACE_BENCH_FOLDS_BASE must be pn or linear");
        fs.frame_step = std::stoi(env("HEIGHTFACE_BENCH_FOLDS_STEP", "1"));
        const auto counts = test::count_folds(dir, fs);
        std::printf(
            "folds %s seed %llu, ray smoothing %d, %d frames: truth mean %.1f max %d\n", kind_name,
            static_cast<unsigned long long>(seed), smoothing, frames,
            std::accumulate(counts.begin(), counts.end(), 0.0,
                            [](double a, const auto& c) { return a + c.truth; }) /
                counts.size(),
            std::max_element(counts.begin(), counts.end(), [](const auto& a, const auto& b) {
              return a.truth < b.truth;
            })->truth);
        for (size_t l = 0; l < fs.levels.size(); ++l) {
          double sum = 0, rms = 0;
          int mx = 0, over = 0;
          for (const auto& c : counts) {
            sum += c.regenerated[l];
            rms += c.rms_mm[l] / counts.size();
            mx = std::max(mx, c.regenerated[l]);
            over += c.regenerated[l] > c.truth;
          }
          if (smoothing == kDefaultRaySmoothing) worse += over;
          std::string above;
          for (const auto& c : counts)
            if (c.regenerated[l] > c.truth)
              above += ' ' + std::to_string(c.frame) + " (" + std::to_string(c.regenerated[l]) +
                       " > " + std::to_string(c.truth) + ')';
          std::printf(
              "  L = %2d: regenerated mean %.1f max %d, frames above the truth %d/%zu, surface rms "
              "%.4f mm%s%s\n",
              fs.levels[l], sum / counts.size(), mx, over, counts.size(), rms,
              above.empty() ? "" : "; above:", above.c_str());
        }
        std::fflush(stdout);
      }
    }
  }
  st.counters["frames_above_truth"] = worse;
}
BENCHMARK(BM_Folds)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kSecond);

void BM_LodGrid(benchmark::State& st) {
  const Setup& s = setup(12000, 512, 512);
  for (auto _ : st) benchmark::DoNotOptimize(build_lod_grid(s.topo, static_cast<int>(st.range(0))));
}
BENCHMARK(BM_LodGrid)->Arg(8)->Arg(32)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
