// OBJ reader speed on a scan-sized frame: a 224 x 224 grid on a head-sized
// cylinder (50,176 vertices, 99,458 triangles, v/vt faces), written the way
// scanners write it (%.6f). Issue 2 asks for well under 100 ms per frame.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "model/core/atomic_file.h"
#include "model/scan/mesh_io.h"

namespace {

constexpr int kGrid = 224;

std::string make_obj() {
  std::string s;
  s.reserve(8 << 20);
  char line[128];
  s += "mtllib frame_0000.mtl\n";
  for (int r = 0; r < kGrid; ++r)
    for (int c = 0; c < kGrid; ++c) {
      double a = -1.4 + 2.8 * c / (kGrid - 1), y = -110.0 + 220.0 * r / (kGrid - 1);
      double rad = 85.0 + 3.0 * std::sin(0.37 * r) * std::cos(0.21 * c);
      std::snprintf(line, sizeof line, "v %.6f %.6f %.6f\n", rad * std::sin(a), y,
                    rad * std::cos(a));
      s += line;
    }
  for (int r = 0; r < kGrid; ++r)
    for (int c = 0; c < kGrid; ++c) {
      std::snprintf(line, sizeof line, "vt %.6f %.6f\n",
                    0.5 + (-1.4 + 2.8 * c / (kGrid - 1)) / 6.2832,
                    static_cast<double>(r) / (kGrid - 1));
      s += line;
    }
  for (int r = 0; r + 1 < kGrid; ++r)
    for (int c = 0; c + 1 < kGrid; ++c) {
      int a = r * kGrid + c + 1, b = a + 1, d = a + kGrid, e = d + 1;
      std::snprintf(line, sizeof line, "f %d/%d %d/%d %d/%d\nf %d/%d %d/%d %d/%d\n", a, a, b, b, e,
                    e, a, a, e, e, d, d);
      s += line;
    }
  return s;
}

const std::string& obj_text() {
  static const std::string text = make_obj();
  return text;
}

std::filesystem::path obj_file() {
  static const std::filesystem::path path = [] {
    auto p = std::filesystem::temp_directory_path() /
             ("heightface_bench_obj_" + std::to_string(::getpid()) + ".obj");
    hf::write_file_atomic(p, obj_text());
    return p;
  }();
  return path;
}

void BM_ParseObjFromMemory(benchmark::State& state) {
  const std::string& text = obj_text();
  for (auto _ : state) {
    hf::ObjResult r = hf::parse_obj(text, "bench.obj");
    benchmark::DoNotOptimize(r.mesh.F.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(text.size()));
  state.counters["vertices"] = kGrid * kGrid;
  state.counters["triangles"] = 2 * (kGrid - 1) * (kGrid - 1);
}
BENCHMARK(BM_ParseObjFromMemory)->Unit(benchmark::kMillisecond);

void BM_ReadObjFromDisk(benchmark::State& state) {
  const auto path = obj_file();
  for (auto _ : state) {
    hf::ObjResult r = hf::read_obj(path);
    benchmark::DoNotOptimize(r.mesh.F.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(obj_text().size()));
}
BENCHMARK(BM_ReadObjFromDisk)->Unit(benchmark::kMillisecond);

void BM_WriteObj(benchmark::State& state) {
  const hf::Mesh mesh = hf::parse_obj(obj_text(), "bench.obj").mesh;
  const auto path = std::filesystem::temp_directory_path() /
                    ("heightface_bench_write_" + std::to_string(::getpid()) + ".obj");
  for (auto _ : state) hf::write_obj(path, mesh);
  std::filesystem::remove(path);
}
BENCHMARK(BM_WriteObj)->Unit(benchmark::kMillisecond);

// The same mesh as binary PLY with per-face texcoords, for comparison.
void BM_ParsePlyBinaryFromMemory(benchmark::State& state) {
  const std::string bytes = hf::format_ply(hf::parse_obj(obj_text(), "bench.obj").mesh,
                                           hf::PlyFormat::BinaryLittleEndian);
  for (auto _ : state) {
    hf::Mesh m = hf::parse_ply(bytes, "bench.ply");
    benchmark::DoNotOptimize(m.F.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(bytes.size()));
}
BENCHMARK(BM_ParsePlyBinaryFromMemory)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::filesystem::remove(obj_file());
  return 0;
}
