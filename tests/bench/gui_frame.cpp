// The GUI's figures (issue 6, Done when), on this machine's GL (llvmpipe):
//   - the frame time with ~100k triangles and 20 modes (median; the issue
//     asks <= 33 ms): the face alone into a 1280x720 target, by shading, and
//     the whole app frame (panels, ImGui, the face) from the GUI binary;
//   - the latency from a slider move to the changed frame, in frames and ms
//     (the parameters are set, the frame drawn, its pixels compared with
//     the previous frame's);
//   - the time from start to the first frame on the cached demo (the GUI
//     binary, headless, on ~/.cache/heightface/demo or $HEIGHTFACE_DEMO_DIR).
#include <benchmark/benchmark.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "../engine/test_face.h"
#include "engine/gl/context.h"
#include "engine/render/allocator.h"
#include "engine/render/face_renderer.h"
#include "engine/render/offscreen.h"
#include "model/core/atomic_file.h"

using namespace hf;
namespace fs = std::filesystem;

namespace {

engine::HeadlessContext& gl() {
  static engine::HeadlessContext ctx;
  return ctx;
}

struct Scene {
  engine::FaceData data = test::make_test_face(512, 12, 20, 3);
  engine::FaceRenderer renderer{data};
  engine::OffscreenTarget target{1280, 720, 0};
  glm::mat4 view = glm::lookAt(glm::vec3(0, 0, 250), glm::vec3(0, 0, 40), glm::vec3(0, 1, 0));
  glm::mat4 proj = glm::perspective(glm::radians(30.0f), 1280.0f / 720.0f, 10.0f, 2000.0f);
  engine::DrawOptions draw;
  Scene() { renderer.set_grid(test::make_test_grid(data, 20)); }  // 242 x 400 = 96.8k triangles
  void frame() {
    renderer.update();
    glBindFramebuffer(GL_FRAMEBUFFER, target.draw_framebuffer());
    glViewport(0, 0, 1280, 720);
    glClearColor(0.1f, 0.1f, 0.1f, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    renderer.draw(proj * view, glm::mat4(1.0f), view, draw);
    glFinish();
  }
};

Scene& scene() {
  gl();
  static Scene s;
  return s;
}

void BM_Face_100k_20modes(benchmark::State& st) {
  Scene& s = scene();
  s.draw = {};
  s.draw.shading = static_cast<engine::Shading>(st.range(0));
  s.draw.lighting = st.range(1) != 0;
  s.frame();
  for (auto _ : st) s.frame();
  st.counters["triangles"] = s.renderer.num_grid_triangles();
  st.counters["modes"] = s.renderer.num_modes();
  st.SetLabel(std::string(st.range(0) == 0 ? "textured" : st.range(0) == 1 ? "clay" : "height") +
              (st.range(1) ? ", lit" : ", unlit"));
}
BENCHMARK(BM_Face_100k_20modes)
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({0, 0})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

void BM_ClearOnly_1280x720(benchmark::State& st) {
  Scene& s = scene();
  for (auto _ : st) {
    glBindFramebuffer(GL_FRAMEBUFFER, s.target.draw_framebuffer());
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glFinish();
  }
}
BENCHMARK(BM_ClearOnly_1280x720)->Unit(benchmark::kMillisecond)->MinTime(0.5);

// A slider move: K floats uploaded, the synthesis and displacement passes
// re-run inside the same frame's update(), the frame drawn. Counts the frames
// until the target's pixels change (1: the frame of the move shows it).
void BM_SliderToChangedFrame(benchmark::State& st) {
  Scene& s = scene();
  s.draw = {};
  std::vector<float> p(20, 0.0f);
  s.frame();
  cv::Mat prev = s.target.read_rgba();
  double frames_sum = 0;
  int moves = 0, worst = 0;
  for (auto _ : st) {
    p[0] = (moves % 2) ? -2.0f : 2.0f;  // mode 1 swings between +-2 (test-face units)
    s.renderer.set_params(p);
    int frames = 0;
    cv::Mat now;
    do {
      s.frame();
      ++frames;
      st.PauseTiming();
      now = s.target.read_rgba();
      st.ResumeTiming();
    } while (cv::norm(now, prev, cv::NORM_INF) == 0 && frames < 10);
    prev = now;
    frames_sum += frames;
    worst = std::max(worst, frames);
    ++moves;
  }
  st.counters["frames_to_change_mean"] = frames_sum / std::max(moves, 1);
  st.counters["frames_to_change_max"] = worst;
}
BENCHMARK(BM_SliderToChangedFrame)->Unit(benchmark::kMillisecond)->MinTime(1.0);

#ifdef HEIGHTFACE_GUI_PATH
fs::path demo_model() {
  if (const char* d = std::getenv("HEIGHTFACE_DEMO_DIR"); d && *d) return fs::path(d) / "model";
  const char* home = std::getenv("HOME");
  return fs::path(home ? home : ".") / ".cache" / "heightface" / "demo" / "model";
}

double median(std::vector<float> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The GUI binary, headless, on the cached demo: start to the first frame
// (process start to the face on screen, and the wall time of the process
// up to then), and the whole app frame at LOD 24 (~100k triangles).
void BM_App_Demo(benchmark::State& st) {
  const fs::path model = demo_model();
  if (!fs::exists(model / "model.json")) {
    st.SkipWithError(("no cached demo at " + model.string() + ": run app/demo.sh").c_str());
    return;
  }
  const fs::path stats = fs::temp_directory_path() / ("bench_gui_frame_" + std::to_string(::getpid()) + ".json");
  nlohmann::json j;
  double wall = 0;
  for (auto _ : st) {
    const std::string cmd = std::string(HEIGHTFACE_GUI_PATH) + " '" + model.string() +
                            "' --headless --lod 24 --msaa " + std::to_string(st.range(0)) +
                            " --frames 40 --stats '" + stats.string() + "' > /dev/null 2>&1";
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = std::system(cmd.c_str());
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (rc != 0) {
      st.SkipWithError("the GUI failed");
      return;
    }
    j = nlohmann::json::parse(read_file(stats));
  }
  fs::remove(stats);
  const auto loop = j["loop_ms"].get<std::vector<float>>();
  const auto view = j["frame_ms"].get<std::vector<float>>();
  // The first frames upload and compile; the median of the rest.
  const auto tail = [](const std::vector<float>& v) {
    return std::vector<float>(v.begin() + std::min<size_t>(5, v.size()), v.end());
  };
  st.counters["start_to_first_frame_s"] = j["first_frame_s"].get<double>();
  st.counters["load_s"] = j["load_s"].get<double>();
  st.counters["process_s"] = wall;
  st.counters["app_frame_ms_median"] = median(tail(loop));
  st.counters["view_ms_median"] = median(tail(view));
  st.counters["triangles"] = j["triangles"].get<double>();
  st.counters["modes"] = j["modes"].get<double>();
  st.SetLabel("msaa " + std::to_string(st.range(0)));
}
BENCHMARK(BM_App_Demo)->Arg(4)->Arg(0)->Iterations(1)->Unit(benchmark::kSecond);
#endif

}  // namespace

int main(int argc, char** argv) {
  // As the GUI does (engine/render/allocator.h); HEIGHTFACE_BENCH_NO_MALLOPT=1
  // measures without it.
  if (!std::getenv("HEIGHTFACE_BENCH_NO_MALLOPT")) hf::engine::keep_freed_memory_for_gl();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
