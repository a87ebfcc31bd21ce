// GPU timings on this machine's GL (llvmpipe without a GPU): the face
// renderer's frame at ~100k triangles and 20 modes into 1280x720, a slider
// move to the changed frame, the synthesis passes, the texture warp at 1024²
// and the height baking at 512² from 12k- and 50k-vertex scans.
#include <benchmark/benchmark.h>

#include <glm/gtc/matrix_transform.hpp>

#include "../engine/test_face.h"
#include "engine/gl/context.h"
#include "engine/gpu/bake.h"
#include "engine/gpu/warp.h"
#include "engine/render/face_renderer.h"

using namespace hf;

namespace {

engine::HeadlessContext& gl() {
  static engine::HeadlessContext ctx;
  return ctx;
}

struct Scene {
  engine::FaceData data = test::make_test_face(512, 12, 20, 3);
  engine::FaceRenderer renderer{data};
  engine::Texture color = engine::Texture::make_2d(1280, 720, GL_RGBA8);
  engine::Renderbuffer depth{1280, 720, GL_DEPTH_COMPONENT24};
  engine::Framebuffer fb;
  glm::mat4 view = glm::lookAt(glm::vec3(0, 0, 250), glm::vec3(0, 0, 40), glm::vec3(0, 1, 0));
  glm::mat4 proj = glm::perspective(glm::radians(30.0f), 1280.0f / 720.0f, 10.0f, 2000.0f);
  Scene() {
    renderer.set_grid(test::make_test_grid(data, 20));  // 242 coarse triangles x 400 = 96.8k
    fb.attach_color(0, color);
    fb.attach_depth(depth);
    fb.check_complete();
  }
  void frame() {
    renderer.update();
    fb.bind();
    glViewport(0, 0, 1280, 720);
    glClearColor(0.1f, 0.1f, 0.1f, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    renderer.draw(proj * view, glm::mat4(1.0f), view, engine::DrawOptions{});
    glFinish();
  }
};

Scene& scene() {
  gl();
  static Scene s;
  return s;
}

void BM_FaceFrame_100k_20modes(benchmark::State& st) {
  Scene& s = scene();
  s.frame();
  for (auto _ : st) s.frame();
  st.counters["triangles"] = s.renderer.num_grid_triangles();
}
BENCHMARK(BM_FaceFrame_100k_20modes)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_SliderMoveToFrame(benchmark::State& st) {
  Scene& s = scene();
  std::vector<float> p(20, 0.0f);
  int i = 0;
  for (auto _ : st) {
    p[i % 20] = 0.1f * static_cast<float>(i % 7);  // a new value every time: K floats uploaded
    ++i;
    s.renderer.set_params(p);
    s.frame();
  }
}
BENCHMARK(BM_SliderMoveToFrame)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_SynthesisPasses_512_20modes(benchmark::State& st) {
  Scene& s = scene();
  std::vector<float> p(20, 0.0f);
  int i = 0;
  for (auto _ : st) {
    p[0] = 0.01f * static_cast<float>(++i % 100);
    s.renderer.set_params(p);
    s.renderer.update();
    glFinish();
  }
}
BENCHMARK(BM_SynthesisPasses_512_20modes)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_GpuWarp_1024(benchmark::State& st) {
  gl();
  const engine::FaceData d = test::make_test_face(1024, 12, 0, 5);
  const geom::CoarseTopology topo = test::topology_of(d);
  cv::Mat tex(1024, 1024, CV_8UC3);
  cv::randu(tex, 0, 255);
  MatX2f px = topo.mean_img * 0.9f;
  px.array() += 40.0f;
  engine::TextureWarper w(1024);
  w.warp(tex, topo, px);
  for (auto _ : st) benchmark::DoNotOptimize(w.warp(tex, topo, px));
}
BENCHMARK(BM_GpuWarp_1024)->Unit(benchmark::kMillisecond)->MinTime(2.0);

Mesh sphere(int seg) {
  Mesh m;
  const int rings = seg / 2;
  m.V.resize((rings + 1) * seg, 3);
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i < seg; ++i) {
      const float th = float(M_PI) * j / rings, ph = 2 * float(M_PI) * i / seg;
      m.V.row(j * seg + i) = 60.0f * Eigen::Vector3f(std::sin(th) * std::cos(ph),
                                                     std::sin(th) * std::sin(ph), std::cos(th));
    }
  m.F.resize(2 * rings * seg, 3);
  int k = 0;
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < seg; ++i) {
      const int a = j * seg + i, b = j * seg + (i + 1) % seg;
      m.F.row(k++) << a, a + seg, b;
      m.F.row(k++) << b, a + seg, b + seg;
    }
  return m;
}

void BM_GpuBake_512(benchmark::State& st) {
  gl();
  const int seg = static_cast<int>(st.range(0));
  const engine::FaceData d = test::make_test_face(512, 12, 0, 5);
  const geom::CoarseTopology topo = test::topology_of(d);
  const geom::TexelMap tm = geom::build_texel_map(topo);
  MatX3f shape(d.num_landmarks(), 3);
  for (int i = 0; i < d.num_landmarks(); ++i) {
    const glm::vec3 p = glm::normalize(d.mean_shape[i]) * 58.0f;
    shape.row(i) << p.x, p.y, p.z;
  }
  const Mesh scan = sphere(seg);
  engine::HeightBaker baker(512);
  baker.set_scan(scan);
  baker.bake(topo, tm, shape);
  for (auto _ : st) benchmark::DoNotOptimize(baker.bake(topo, tm, shape));
  st.counters["scan_vertices"] = scan.num_vertices();
  st.counters["coarse_triangles"] = static_cast<double>(topo.triangles.rows());
}
BENCHMARK(BM_GpuBake_512)->Arg(156)->Arg(316)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
