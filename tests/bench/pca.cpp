// Benchmark of the appearance model's PCA build (issue 5): N synthetic
// encoded frames of R x R texels x (3 texture + 1 height) floats, streamed
// into the builder one at a time (as the pipeline does), then alignment, the
// N x N Gram matrices, the eigen-decomposition and the modes; and the
// evaluation from the Gram matrices. Reports wall time and the process's peak
// resident memory.
//   bench_pca                                  60 x 512^2 and 300 x 512^2
//   bench_pca --benchmark_filter=1024          300 x 1024^2 (the large case)
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <random>

#include "model/pca/build.h"
#include "model/pca/evaluate.h"

using namespace hf;
using namespace hf::pca;

namespace {

double peak_rss_mib() {
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss / 1024.0;
}

// A face-like frame: mean + 12 smooth modes with decaying variance + noise.
geom::EncodedFrame make_frame(int j, int R, int L, std::mt19937& rng) {
  std::normal_distribution<float> g(0.f, 1.f);
  float c[12];
  for (int k = 0; k < 12; ++k) c[k] = g(rng) / (1.f + k);
  geom::EncodedFrame f;
  f.frame = j;
  f.shape3d.resize(L, 3);
  for (int i = 0; i < L; ++i)
    for (int d = 0; d < 3; ++d)
      f.shape3d(i, d) = 40.f * std::sin(1.7f * i + d) + 0.5f * c[(i + d) % 12];
  f.height.create(R, R, CV_32FC1);
  f.texture.create(R, R, CV_32FC3);
  std::uniform_real_distribution<float> u(-0.01f, 0.01f);
  for (int y = 0; y < R; ++y) {
    float* h = f.height.ptr<float>(y);
    float* t = f.texture.ptr<float>(y);
    float fy = static_cast<float>(y) / R;
    for (int x = 0; x < R; ++x) {
      float fx = static_cast<float>(x) / R;
      float s = 0.f;
      for (int k = 0; k < 4; ++k) s += c[k] * std::sin((k + 1) * 3.1f * fx + k * fy * 2.3f);
      h[x] = 2.f * s + u(rng);
      for (int ch = 0; ch < 3; ++ch)
        t[3 * x + ch] = 0.5f + 0.05f * s * (ch + 1) + c[4 + ch] * 0.02f * fy + u(rng);
    }
  }
  return f;
}

void BM_build(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0)), R = static_cast<int>(state.range(1)), L = 80;
  geom::CoarseTopology topo;
  topo.image_size = R;
  topo.mean_px.setZero(L, 2);
  topo.mean_img.setZero(L, 2);
  // A face-shaped mask: an ellipse covering about 70 % of the image.
  cv::Mat mask(R, R, CV_8UC1, cv::Scalar(255));
  for (int y = 0; y < R; ++y)
    for (int x = 0; x < R; ++x) {
      double dx = (x + 0.5 - R / 2.0) / (0.47 * R), dy = (y + 0.5 - R / 2.0) / (0.5 * R);
      if (dx * dx + dy * dy < 1.0) mask.at<uchar>(y, x) = 0;
    }
  BuildOptions o;
  o.variance_fraction = 0.98;
  Evaluation ev;
  AppearanceModel m;
  double build_s = 0, eval_s = 0;
  for (auto _ : state) {
    std::mt19937 rng(42);
    auto t0 = std::chrono::steady_clock::now();
    ModelBuilder b(topo, mask, o, N);
    for (int j = 0; j < N; ++j) b.add(make_frame(j, R, L, rng));
    auto t1 = std::chrono::steady_clock::now();
    m = b.build();
    auto t2 = std::chrono::steady_clock::now();
    EvalOptions eo;
    eo.max_modes = 20;
    ev = evaluate(m, eo);
    auto t3 = std::chrono::steady_clock::now();
    state.counters["stream_s"] = std::chrono::duration<double>(t1 - t0).count();
    build_s = std::chrono::duration<double>(t2 - t1).count();
    eval_s = std::chrono::duration<double>(t3 - t2).count();
  }
  state.counters["pca_s"] = build_s;
  state.counters["eval_s"] = eval_s;
  state.counters["modes"] = m.num_modes();
  state.counters["texels"] = m.num_texels();
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}

}  // namespace

BENCHMARK(BM_build)
    ->Args({60, 512})
    ->Args({300, 512})
    ->Args({300, 1024})
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);
BENCHMARK_MAIN();
