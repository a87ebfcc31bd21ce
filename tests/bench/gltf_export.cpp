// glTF export at the size issue 7 asks to report: a 20-mode face at about 50k
// vertices (a 224 x 224 grid: 50,176 vertices, 99,458 triangles), 512 x 512
// texture, a 10 s performance at 30 fps with head pose. Counters: the .glb's
// size in bytes (plain floats, KHR_mesh_quantization, EXT_meshopt_compression)
// and bytes per vertex.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "model/gltf/gltf_io.h"
#include "model/gltf/morph_mesh.h"
#include "tests/model/gltf/synthetic_face.h"

namespace {

constexpr int kGrid = 224, kModes = 20, kFrames = 300;

const hf::gltf::LinearFace& face() {
  static const hf::gltf::LinearFace f = [] {
    hf::gltf::LinearFace x = hf::test::synthetic_face(kGrid, kModes);
    cv::Mat tex(512, 512, CV_8UC3);
    cv::randu(tex, 60, 220);
    cv::GaussianBlur(tex, tex, cv::Size(0, 0), 3.0);
    x.texture = tex;
    return x;
  }();
  return f;
}

hf::gltf::Asset asset(hf::gltf::WeightMapping mapping) {
  const auto& f = face();
  hf::gltf::Asset a;
  a.mesh = hf::gltf::to_morph_mesh(f, mapping);
  hf::gltf::Animation an;
  const int T = a.mesh.num_targets();
  an.weights.resize(kFrames, T);
  an.translation.resize(kFrames, 3);
  for (int i = 0; i < kFrames; ++i) {
    an.times.push_back(i / 30.0f);
    Eigen::VectorXf p(kModes);
    for (int k = 0; k < kModes; ++k) p[k] = 0.5f * f.upper[k] * std::sin(0.05f * (k + 1) * i);
    an.weights.row(i) = hf::gltf::to_weights(f, mapping, p).transpose();
    an.translation.row(i) << std::sin(0.02f * i), 0.0f, 0.0f;
    an.rotation.push_back(Eigen::Quaternionf(
        Eigen::AngleAxisf(0.1f * std::sin(0.03f * i), Eigen::Vector3f::UnitY())));
  }
  a.animations.push_back(an);
  return a;
}

void BM_MorphMesh(benchmark::State& state) {
  for (auto _ : state) {
    auto m = hf::gltf::to_morph_mesh(face(), hf::gltf::WeightMapping::ShiftToLower);
    benchmark::DoNotOptimize(m.positions.data());
  }
  state.counters["vertices"] = static_cast<double>(face().mean.rows());
}
BENCHMARK(BM_MorphMesh)->Unit(benchmark::kMillisecond);

void BM_EncodeGlb(benchmark::State& state) {
  const auto enc = state.range(0) ? hf::gltf::Encoding::Quantized : hf::gltf::Encoding::Float;
  const auto mapping =
      state.range(1) ? hf::gltf::WeightMapping::SplitSigned : hf::gltf::WeightMapping::ShiftToLower;
  const hf::gltf::Asset a = asset(mapping);
  hf::gltf::WriteOptions o;
  o.encoding = enc;
  if (state.range(2)) {
    o.compression = hf::gltf::Compression::Meshopt;
  }
  size_t bytes = 0;
  for (auto _ : state) {
    const std::string glb = hf::gltf::encode_glb(a, o);
    bytes = glb.size();
    benchmark::DoNotOptimize(glb.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes);
  state.counters["MiB"] = bytes / 1048576.0;
  state.counters["targets"] = a.mesh.num_targets();
  state.counters["bytes_per_vertex"] = static_cast<double>(bytes) / a.mesh.num_vertices();
  state.SetLabel(std::string(state.range(0) ? "quantized" : "float") +
                 (state.range(1) ? ", split-signed" : "") + (state.range(2) ? ", meshopt" : ""));
}
// Args: quantized, split-signed, meshopt.
BENCHMARK(BM_EncodeGlb)
    ->Args({0, 0, 0})
    ->Args({1, 0, 0})
    ->Args({0, 0, 1})
    ->Args({1, 0, 1})
    ->Args({0, 1, 0})
    ->Args({1, 1, 0})
    ->Args({1, 1, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
