// Opening a model folder the way the app does (app/gui/session.cpp): read it
// (pca::load_model), convert it for the renderer (engine::face_data_from_model:
// with the prepared substitute data of the folder, or the CPU fills when the
// folder has none), and upload it (engine::FaceRenderer). The bound
// is 3 s from start to the first frame on the cached demo.
// BM_Prepare writes a copy of the folder with the prepared data (what
// `heightface-cli build` now writes) to $TMPDIR/heightface-bench-model; the
// "Prepared" cases open that copy, the others the folder as it is.
//   HEIGHTFACE_BENCH_MODEL=DIR bench_gl_model_load    (default: ~/.cache/heightface/demo/model)
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "engine/gl/context.h"
#include "engine/render/face_renderer.h"
#include "engine/render/model_interop.h"
#include "model/pca/masked_fill.h"
#include "model/pca/model_io.h"

using namespace hf;

namespace {

std::filesystem::path model_dir() {
  if (const char* d = std::getenv("HEIGHTFACE_BENCH_MODEL"); d && *d) return d;
  const char* home = std::getenv("HOME");
  return std::filesystem::path(home ? home : ".") / ".cache" / "heightface" / "demo" / "model";
}

std::filesystem::path prepared_dir() {
  return std::filesystem::temp_directory_path() / "heightface-bench-model";
}

void BM_Prepare(benchmark::State& st) {
  for (auto _ : st) {
    pca::AppearanceModel m = pca::load_model(model_dir());
    m.masked_fill = pca::prepare_masked_fill(m);
    pca::save_model(prepared_dir(), m);
  }
}

void BM_LoadModel(benchmark::State& st) {
  for (auto _ : st) benchmark::DoNotOptimize(pca::load_model(model_dir()));
}

void BM_LoadModel_Prepared(benchmark::State& st) {
  for (auto _ : st) benchmark::DoNotOptimize(pca::load_model(prepared_dir()));
}

void BM_FaceData(benchmark::State& st) {
  const pca::AppearanceModel m = pca::load_model(model_dir());
  st.counters["prepared"] = m.masked_fill.empty() ? 0 : 1;
  for (auto _ : st) benchmark::DoNotOptimize(engine::face_data_from_model(m));
}

void BM_FaceData_Prepared(benchmark::State& st) {
  const pca::AppearanceModel m = pca::load_model(prepared_dir());
  st.counters["prepared"] = m.masked_fill.empty() ? 0 : 1;
  for (auto _ : st) benchmark::DoNotOptimize(engine::face_data_from_model(m));
}

// The same without the folder's prepared data: what an old model folder costs.
void BM_FaceData_Unprepared(benchmark::State& st) {
  pca::AppearanceModel m = pca::load_model(model_dir());
  m.masked_fill = {};
  for (auto _ : st) benchmark::DoNotOptimize(engine::face_data_from_model(m));
}

void open_to_renderer(benchmark::State& st, const std::filesystem::path& dir) {
  static engine::HeadlessContext ctx;
  for (auto _ : st) {
    const pca::AppearanceModel m = pca::load_model(dir);
    const engine::FaceData d = engine::face_data_from_model(m);
    engine::FaceRenderer r(d);
    r.update();
    glFinish();
  }
}

void BM_OpenToRenderer(benchmark::State& st) { open_to_renderer(st, model_dir()); }
void BM_OpenToRenderer_Prepared(benchmark::State& st) { open_to_renderer(st, prepared_dir()); }

}  // namespace

BENCHMARK(BM_Prepare)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_LoadModel)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_LoadModel_Prepared)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_FaceData)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_FaceData_Unprepared)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_FaceData_Prepared)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_OpenToRenderer)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_OpenToRenderer_Prepared)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_MAIN();
