// The GUI's figures (issue 6, Done when), on this machine's GL (llvmpipe):
//   - the frame time with ~100k triangles and 20 modes (median; the issue
//     asks <= 33 ms): the face alone into a 1280x720 target, by shading,
//     still and while a slider drags one mode (and in playback, where every
//     mode changes each frame); and the whole app frame (panels, ImGui, the
//     face) from the GUI binary on the demo: still, --sweep-mode 0 (a slider
//     drag, 0.1 sd a frame) and --orbit (the camera turning);
//   - the latency from a slider move to the changed frame, in frames and ms
//     (the parameters are set, the frame drawn, its pixels compared with
//     the previous frame's);
//   - the time from start (exec) to the first frame on the cached demo (the
//     GUI binary, headless, on ~/.cache/heightface/demo or
//     $HEIGHTFACE_DEMO_DIR), and to every mode in: warm (Mesa's shader cache
//     and the model's files in the page cache, after a first run), with a
//     cold shader cache (an empty MESA_SHADER_CACHE_DIR), and cold (that, and
//     the model folder and binary evicted from the page cache with
//     posix_fadvise DONTNEED). Take them at low load: they are wall times.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "../engine/test_face.h"
#include "app/gui/allocator.h"
#include "engine/gl/context.h"
#include "engine/render/face_renderer.h"
#include "engine/render/offscreen.h"
#include "model/anim/keys.h"
#include "model/core/atomic_file.h"

using namespace hf;
namespace fs = std::filesystem;

namespace {

// CPU seconds of the whole process, every thread (llvmpipe rasterises on its
// own threads): a frame's cost that, unlike its wall time, does not double
// when the shared machine's other work takes a core.
double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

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
  const double cpu0 = process_cpu_s();
  for (auto _ : st) s.frame();
  st.counters["cpu_ms_all_threads"] =
      1e3 * (process_cpu_s() - cpu0) / std::max<int64_t>(st.iterations(), 1);
  st.counters["triangles"] = s.renderer.num_grid_triangles();
  st.counters["modes"] = s.renderer.num_modes();
  st.SetLabel(std::string(st.range(0) == 0   ? "textured"
                          : st.range(0) == 1 ? "clay"
                                             : "height") +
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

// Frames while a slider drags mode `range(0)` (0.1 a frame over -2..+2, as
// --sweep-mode does), or, with range(0) = -1, while every mode changes each
// frame (playback of the training trajectory): synthesis, displacement and
// the draw every frame.
void BM_Face_Moving_100k_20modes(benchmark::State& st) {
  Scene& s = scene();
  s.draw = {};
  std::vector<float> p(20, 0.0f);
  int step = 0;
  auto next = [&] {
    const int phase = (step++ + 20) % 80;
    const float v = (phase < 40 ? phase - 20 : 60 - phase) * 0.1f;
    if (st.range(0) >= 0) {
      p[st.range(0)] = v;
    } else {
      for (int k = 0; k < 20; ++k) p[k] = v * std::cos(0.7f * k + 0.05f * step) / (1 + k % 4);
    }
    s.renderer.set_params(p);
  };
  const int before = s.renderer.synthesis_generation();
  const double cpu0 = process_cpu_s();
  for (auto _ : st) {
    next();
    s.frame();
  }
  st.counters["cpu_ms_all_threads"] =
      1e3 * (process_cpu_s() - cpu0) / std::max<int64_t>(st.iterations(), 1);
  st.counters["syntheses_per_frame"] =
      double(s.renderer.synthesis_generation() - before) / std::max<int64_t>(st.iterations(), 1);
  st.counters["triangles"] = s.renderer.num_grid_triangles();
  st.SetLabel(st.range(0) >= 0 ? "slider drag (one mode), textured, lit"
                               : "playback (every mode), textured, lit");
}
BENCHMARK(BM_Face_Moving_100k_20modes)
    ->Arg(0)
    ->Arg(-1)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

// Playback's frame in parts (every mode changing each frame, as
// BM_Face_Moving_100k_20modes/-1): range(0) = 0, the synthesis alone (a
// renderer with no grid: coarse shape, ray normals, texture and height);
// 1, that and the displacement (update(), no draw). The draw alone, of a
// still face, is BM_Face_100k_20modes/0/1.
void BM_Face_Playback_Parts(benchmark::State& st) {
  Scene& s = scene();
  static engine::FaceRenderer no_grid{s.data};
  engine::FaceRenderer& r = st.range(0) == 0 ? no_grid : s.renderer;
  std::vector<float> p(20, 0.0f);
  int step = 0;
  const double cpu0 = process_cpu_s();
  for (auto _ : st) {
    ++step;
    for (int k = 0; k < 20; ++k) p[k] = std::sin(0.05f * step + 0.7f * k) / (1 + k % 4);
    r.set_params(p);
    r.update();
    glFinish();
  }
  st.counters["cpu_ms_all_threads"] =
      1e3 * (process_cpu_s() - cpu0) / std::max<int64_t>(st.iterations(), 1);
  st.SetLabel(st.range(0) == 0 ? "synthesis" : "synthesis + displacement");
}
BENCHMARK(BM_Face_Playback_Parts)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

// An authored animation (issue 15 item 6): 20 cubic curves, every mode
// moving, keys every 0.4 s over 4 s, played at 30 frames a second.
anim::Animation authored_20_modes() {
  anim::Animation a;
  for (int k = 0; k < 20; ++k) {
    anim::Curve c;
    c.target = {anim::Target::Kind::Mode, k};
    for (int i = 0; i <= 10; ++i)
      c.keys.push_back({0.4 * i, 2.0 * std::sin(0.9 * i + 0.7 * k) / (1 + k % 4)});
    a.curves.push_back(c);
  }
  return a;
}

// The authored animation's frames: the curves evaluated, the parameters set,
// the frame drawn (the face alone; BM_App_Frame "authored" is the whole app).
void BM_Face_Authored_100k_20modes(benchmark::State& st) {
  Scene& s = scene();
  s.draw = {};
  const anim::Animation a = authored_20_modes();
  double t = 0.0;
  const double cpu0 = process_cpu_s();
  for (auto _ : st) {
    const anim::Sample smp = anim::evaluate(a, t, 20);
    s.renderer.set_params(std::vector<float>(smp.modes.data(), smp.modes.data() + 20));
    s.frame();
    t = std::fmod(t + 1.0 / 30.0, a.duration());
  }
  st.counters["cpu_ms_all_threads"] =
      1e3 * (process_cpu_s() - cpu0) / std::max<int64_t>(st.iterations(), 1);
  st.counters["triangles"] = s.renderer.num_grid_triangles();
  st.SetLabel("authored animation (20 modes moving), textured, lit");
}
BENCHMARK(BM_Face_Authored_100k_20modes)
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
    // Mode 1 swings between +-2 (test-face units), away from where the last
    // run of this function (Google Benchmark calls it several times) left it.
    p[0] = s.renderer.params()[0] > 0.0f ? -2.0f : 2.0f;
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

// Runs the GUI binary headless on the cached demo with `args`; its --stats.
bool run_app(const fs::path& model, const std::string& env, const std::string& args,
             nlohmann::json& j, double& wall, std::string& error) {
  const fs::path stats =
      fs::temp_directory_path() / ("bench_gui_frame_" + std::to_string(::getpid()) + ".json");
  const std::string cmd = env + " " + std::string(HEIGHTFACE_GUI_PATH) + " '" + model.string() +
                          "' --headless " + args + " --stats '" + stats.string() +
                          "' > /dev/null 2>&1";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rc != 0) {
    error = "the GUI failed: " + cmd;
    return false;
  }
  j = nlohmann::json::parse(read_file(stats));
  fs::remove(stats);
  return true;
}

// Drops the files' pages from the page cache (clean pages only; no root needed).
void evict(const fs::path& p) {
  std::error_code ec;
  auto one = [](const fs::path& f) {
    const int fd = ::open(f.c_str(), O_RDONLY);
    if (fd < 0) return;
    ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
    ::close(fd);
  };
  if (fs::is_directory(p, ec)) {
    for (const auto& e : fs::recursive_directory_iterator(p, ec))
      if (e.is_regular_file(ec)) one(e.path());
  } else {
    one(p);
  }
}

// The GUI binary, headless, on the cached demo: start (exec) to the first
// frame (the mean face; the sliders start at 0) and to every mode uploaded.
// range(0): 0 warm, 1 cold shader cache, 2 cold (shader cache and page cache).
void BM_App_Start(benchmark::State& st) {
  const fs::path model = demo_model();
  if (!fs::exists(model / "model.json")) {
    st.SkipWithError(("no cached demo at " + model.string() + ": run app/demo.sh").c_str());
    return;
  }
  const int kind = static_cast<int>(st.range(0));
  const fs::path empty_cache =
      fs::temp_directory_path() / ("bench_gui_shader_cache_" + std::to_string(::getpid()));
  nlohmann::json j;
  double wall = 0, first = 0, all = 0, age = 0;
  std::string error;
  int n = 0;
  for (auto _ : st) {
    st.PauseTiming();
    std::string env;
    if (kind >= 1) {
      fs::remove_all(empty_cache);
      fs::create_directories(empty_cache);
      env = "MESA_SHADER_CACHE_DIR='" + empty_cache.string() + "'";
    }
    if (kind == 2) {
      evict(model);
      evict(HEIGHTFACE_GUI_PATH);
    }
    if (kind == 0 && n == 0 &&
        !run_app(model, env, "--frames 2", j, wall, error)) {  // warms the caches
      st.SkipWithError(error.c_str());
      return;
    }
    st.ResumeTiming();
    if (!run_app(model, env, "--frames 2", j, wall, error)) {
      st.SkipWithError(error.c_str());
      return;
    }
    age = j["process_age_s"].get<double>();
    first += age + j["first_frame_s"].get<double>();
    all += age + j["all_modes_s"].get<double>();
    ++n;
  }
  fs::remove_all(empty_cache);
  st.counters["start_to_first_frame_s"] = first / std::max(n, 1);
  st.counters["start_to_all_modes_s"] = all / std::max(n, 1);
  st.counters["exec_to_main_s"] = age;
  st.counters["process_s"] = wall;
  st.SetLabel(kind == 0   ? "warm"
              : kind == 1 ? "cold shader cache"
                          : "cold (shader and page cache)");
}
BENCHMARK(BM_App_Start)->Arg(0)->Arg(1)->Arg(2)->Iterations(3)->Unit(benchmark::kSecond);

// The whole app frame at LOD 24 (~100k triangles, the demo's 33 modes), once
// the model is in: still (range 0), a slider drag of mode 1 (--sweep-mode 0),
// the camera orbiting (--orbit), the authored animation of 20 moving modes
// played by the timeline (--keys --play, range 3); range(1): MSAA samples.
void BM_App_Frame(benchmark::State& st) {
  const fs::path model = demo_model();
  if (!fs::exists(model / "model.json")) {
    st.SkipWithError(("no cached demo at " + model.string() + ": run app/demo.sh").c_str());
    return;
  }
  const int kind = static_cast<int>(st.range(0));
  std::string motion = kind == 1 ? " --sweep-mode 0" : kind == 2 ? " --orbit" : "";
  const fs::path keys =
      fs::temp_directory_path() / ("bench_gui_keys_" + std::to_string(::getpid()) + ".json");
  if (kind == 3) {
    anim::write_keys(keys, authored_20_modes());
    motion = " --keys '" + keys.string() + "' --play";
  }
  nlohmann::json j;
  double wall = 0;
  std::string error;
  for (auto _ : st) {
    if (!run_app(model, "", "--lod 24 --frames 60 --msaa " + std::to_string(st.range(1)) + motion,
                 j, wall, error)) {
      st.SkipWithError(error.c_str());
      return;
    }
  }
  const auto loop = j["loop_ms"].get<std::vector<float>>();
  const auto view = j["frame_ms"].get<std::vector<float>>();
  // The first frames compile and fault in; the median of the rest.
  const auto tail = [](const std::vector<float>& v) {
    return std::vector<float>(v.begin() + std::min<size_t>(5, v.size()), v.end());
  };
  st.counters["app_frame_ms_median"] = median(tail(loop));
  st.counters["view_ms_median"] = median(tail(view));
  st.counters["triangles"] = j["triangles"].get<double>();
  st.counters["modes"] = j["modes"].get<double>();
  if (kind == 3) fs::remove(keys);
  st.SetLabel(std::string(kind == 0   ? "still"
                          : kind == 1 ? "slider drag"
                          : kind == 2 ? "orbit"
                                      : "authored animation, 20 modes moving") +
              ", msaa " + std::to_string(st.range(1)));
}
BENCHMARK(BM_App_Frame)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({3, 0})
    ->Args({0, 4})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
#endif

}  // namespace

int main(int argc, char** argv) {
  // As the GUI does (app/gui/allocator.h); HEIGHTFACE_BENCH_NO_MALLOPT=1
  // measures without either.
  if (!std::getenv("HEIGHTFACE_BENCH_NO_MALLOPT")) {
    hf::gui::reexec_with_huge_pages(argv);
    hf::gui::keep_freed_memory_for_gl();
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
