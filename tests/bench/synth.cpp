// Timing of the synthetic 4D scanner at its real size: 60 frames of 512^2
// textures and ~20k-vertex scans, written with ground truth into a temporary
// folder (files, fsyncs and all). Run: build/tests/bench_synth
// The budget: at most 30 s on the 2-core development machine.
#include "model/synth/synth.h"

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace {

void BM_Synth60Frames512(benchmark::State& state) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("heightface_bench_synth_" + std::to_string(::getpid()));
  hf::synth::Options o;
  o.frames = 60;
  o.texture_size = 512;
  o.vertices = 20000;
  int vertices = 0;
  for (auto _ : state) {
    fs::remove_all(dir);
    hf::synth::Summary s = hf::synth::generate(dir, o);
    vertices = s.max_vertices;
  }
  fs::remove_all(dir);
  state.counters["frames"] = o.frames;
  state.counters["max_vertices"] = vertices;
}
BENCHMARK(BM_Synth60Frames512)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

void BM_Synth1Frame512(benchmark::State& state) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("heightface_bench_synth1_" + std::to_string(::getpid()));
  hf::synth::Options o;
  o.frames = 1;
  for (auto _ : state) {
    fs::remove_all(dir);
    hf::synth::generate(dir, o);
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_Synth1Frame512)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
