// heightface: the GUI. Shaped like Dear ImGui's example_glfw_opengl3 main:
// set up, loop (poll, new frame, panels, render, swap), clean up. With
// --headless the same loop renders into an offscreen target on a surfaceless
// EGL context (no X server) and ImGui gets its display size from us.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <thread>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <opencv2/imgproc.hpp>

#include "app/gui/allocator.h"
#include "app/gui/layout.h"
#include "app/gui/panels.h"
#include "engine/gl/context.h"
#include "engine/gl/objects.h"
#include "engine/render/offscreen.h"
#include "model/core/atomic_file.h"
#include "model/core/error.h"

namespace {

const char* kUsage =
    "usage: heightface [SCAN_DIR | MODEL_DIR] [--screenshot FILE.png] [--frames N]\n"
    "                  [--mode I=V]... [--control I=V]... [--lod L] [--auto-lod]\n"
    "                  [--frame F] [--size WxH] [--split] [--headless] [--msaa S]\n"
    "                  [--view ITEMS] [--export OUT [--export-options OPTS]]\n"
    "                  [--keys KEYS.json [--time T] [--play]]\n"
    "       test and benchmark hooks: [--stats FILE.json]\n"
    "                  [--drag-landmark NAME:FRAME:X,Y]... [--recover yes|no|ask]\n"
    "                  [--autosave] [--sweep-mode I] [--orbit]\n\n"
    "With no folder, opens the built-in demo (generated and built once, then\n"
    "loaded from ~/.cache/heightface/demo). A SCAN_DIR is built into\n"
    "SCAN_DIR/.heightface/model (once) and opened; a MODEL_DIR is opened.\n\n"
    "  --screenshot FILE  render, save the window to FILE once the model is shown\n"
    "                     and N more frames have passed, then exit\n"
    "  --frames N         frames before the screenshot (default 30; alias --after-frames)\n"
    "  --mode I=V         set mode I (0-based) to V standard deviations\n"
    "  --control I=V      set local control I (0-based, as heightface-cli controls\n"
    "                     lists them) to V sd once they are computed, as its slider\n"
    "                     in the Modes window's Controls tab does\n"
    "  --keys FILE        open the keyframe file FILE (heightface-keys,\n"
    "                     docs/animation.md) in the timeline\n"
    "  --time T           show the keys' animation at T seconds\n"
    "  --play             play the keys' animation (looping) once the model is shown\n"
    "  --lod L            subdivisions per coarse edge, 1..64 (default 16)\n"
    "  --auto-lod         choose the LOD from the face's size on screen\n"
    "  --frame F          show training frame F\n"
    "  --size WxH         window size (default 1280x720)\n"
    "  --split            show the original scan frame beside the model\n"
    "  --view ITEMS       set up the views once the model is shown, comma-separated:\n"
    "                     shading=textured|clay|height|normals, light=off,\n"
    "                     wireframe, coarse, image=texture|height|mask,\n"
    "                     landmarks (open the landmark editor), coverage (and\n"
    "                     show its bare areas), timeline (open the timeline),\n"
    "                     controls (the Controls tab), mask-disc=X:Y:R\n"
    "                     (paint the mask editor and preview the substitutes),\n"
    "                     panels=off (the 3D view alone, over the whole window)\n"
    "  --headless         no window: render on a surfaceless EGL context (needs\n"
    "                     --screenshot or --stats; exits after N frames)\n"
    "  --msaa S           multisample S samples a pixel (default auto: 4 on a GPU,\n"
    "                     0 on a software rasteriser such as llvmpipe)\n"
    "  --export OUT       once the model is shown, export it as the File > Export\n"
    "                     dialog and heightface-cli export do (.glb or .gltf; a\n"
    "                     folder with meshes=obj|ply), in the background\n"
    "  --export-options OPTS  the dialog's settings, comma-separated: lod=L,\n"
    "                     modes=K, range=SD, animation=training|none|authored|FILE\n"
    "                     (authored: the timeline's animation), meshes=obj|ply,\n"
    "                     model-space, split-signed, color-morphs,\n"
    "                     central-differences, quantize, compress\n"
    "\nTest and benchmark hooks (what the UI tests and benchmarks drive):\n"
    "  --stats FILE       write what was shown as JSON on exit (triangles, LOD,\n"
    "                     parameters, frame times, start to first frame)\n"
    "  --drag-landmark NAME:FRAME:X,Y\n"
    "                     once the model is shown, drag landmark NAME on FRAME to\n"
    "                     texture pixel (X, Y) in the landmark editor (autosaved)\n"
    "  --recover yes|no   answer \"Recover unsaved edits?\" (the autosave of a\n"
    "                     session that did not end cleanly) without asking; ask:\n"
    "                     ask even in a batch run (which otherwise leaves it)\n"
    "  --autosave         autosave the session in batch runs too (windowed runs\n"
    "                     always do, to MODEL_DIR.recovery.json)\n"
    "  --sweep-mode I     once the model is shown, move mode I every frame as a\n"
    "                     slider drag does (-2..+2 sd, 0.1 sd a frame): benchmarks\n"
    "  --orbit            once the model is shown, turn the camera every frame\n";

// Whether the current context renders in software (Mesa's llvmpipe,
// softpipe, swrast), where multisampling costs more than it gives: at ~100k
// triangles 4x MSAA more than doubled the frame (bench_gui_frame).
bool software_renderer() {
  const std::string r = hf::engine::current_context_info().renderer;
  for (const char* s : {"llvmpipe", "softpipe", "swrast", "Software"})
    if (r.find(s) != std::string::npos) return true;
  return false;
}

// Seconds since this process started (exec; a re-exec keeps the process),
// from /proc/self/stat's start time (clock ticks since boot); 0 if unknown.
double process_age_s() {
  std::FILE* f = std::fopen("/proc/self/stat", "r");
  if (!f) return 0.0;
  char buf[1024];
  const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  buf[n] = 0;
  const char* p = std::strrchr(buf, ')');  // the command name may hold spaces
  if (!p) return 0.0;
  unsigned long long start = 0;
  // Fields 3.. after the name; the start time is field 22.
  if (std::sscanf(
          p + 2, "%*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %*u %*u %*d %*d %*d %*d %*d %*d %llu",
          &start) != 1)
    return 0.0;
  timespec now{};
  clock_gettime(CLOCK_BOOTTIME, &now);
  const double age =
      now.tv_sec + now.tv_nsec * 1e-9 - static_cast<double>(start) / sysconf(_SC_CLK_TCK);
  return age > 0 ? age : 0.0;
}

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

int main(int argc, char** argv) {
  // --- set up
  hf::gui::reexec_with_huge_pages(argv);  // llvmpipe's texture storage (allocator.h)
  hf::gui::keep_freed_memory_for_gl();    // llvmpipe's per-frame page faults (allocator.h)
  // The GL context is declared before the Session, so the Session (and every GL
  // object it holds: the renderer, the scan view, the view cache's target, the
  // textures) is destroyed first, while its context is still current.
  std::unique_ptr<hf::engine::Window> window;
  std::unique_ptr<hf::engine::HeadlessContext> context;
  std::unique_ptr<hf::engine::OffscreenTarget> target;
  hf::gui::Session app;
  app.timing.process_age_s = process_age_s();
  try {
    hf::gui::CommandLine cl = hf::gui::parse_options(argc, argv);
    if (cl.help) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    app.options = std::move(cl.options);
    app.hooks = std::move(cl.hooks);
  } catch (const hf::Error& e) {
    std::fprintf(stderr, "heightface: %s\n\n%s", e.what(), kUsage);
    return 2;
  }
  const bool headless = app.options.headless;
  const bool batch = app.options.batch();
  try {
    if (headless) {
      context = std::make_unique<hf::engine::HeadlessContext>();
      if (app.options.msaa < 0) app.options.msaa = software_renderer() ? 0 : 4;
      target = std::make_unique<hf::engine::OffscreenTarget>(app.options.width, app.options.height,
                                                             app.options.msaa);
      app.target_framebuffer = target->draw_framebuffer();
    } else {
      hf::engine::Window::Options wo;
      wo.width = app.options.width;
      wo.height = app.options.height;
      wo.vsync = !batch;
      wo.samples = app.options.msaa < 0 ? 4 : app.options.msaa;
      window = std::make_unique<hf::engine::Window>(wo);
      if (app.options.msaa < 0 && software_renderer()) {
        // Again without multisampling, the second window opened before the
        // first closes: GLFW stays initialised (terminated and initialised
        // again, its X11 display failed to open now and then under load).
        wo.samples = 0;
        auto again = std::make_unique<hf::engine::Window>(wo);
        window = std::move(again);
        window->make_current();
      }
      if (app.options.msaa < 0) app.options.msaa = wo.samples;
    }
  } catch (const hf::Error& e) {
    std::fprintf(stderr, "heightface: %s\n", e.what());
    return 1;
  }
  app.timing.mark("GL context");
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = batch ? nullptr : "imgui.ini";
  ImGui::StyleColorsDark();
  ImGui::GetStyle().WindowRounding = 4.0f;
  if (window) ImGui_ImplGlfw_InitForOpenGL(window->handle(), true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  app.lod = app.options.lod;
  app.auto_lod = app.options.auto_lod;
  app.timing.mark("ImGui");
  app.open(app.options.input);

  // --- loop
  int frames_with_model = 0;
  auto last = std::chrono::steady_clock::now();
  int w = app.options.width, h = app.options.height;
  while (!window || !window->should_close()) {
    const auto frame_start = std::chrono::steady_clock::now();
    if (window) glfwPollEvents();
    const double dt = std::chrono::duration<double>(frame_start - last).count();
    last = frame_start;
    app.tick(dt);
    hf::gui::run_script(app);

    if (window) window->framebuffer_size(w, h);
    ImGui_ImplOpenGL3_NewFrame();
    if (window) {
      ImGui_ImplGlfw_NewFrame();
    } else {
      io.DisplaySize = ImVec2(static_cast<float>(w), static_cast<float>(h));
      io.DisplayFramebufferScale = ImVec2(1.0f, 1.0f);
      io.DeltaTime = dt > 0 ? static_cast<float>(dt) : 1.0f / 60.0f;
    }
    ImGui::NewFrame();
    const bool panels = app.options.view.panels;
    if (panels) {
      hf::gui::panel_menu(app);
      hf::gui::panel_model(app);
      hf::gui::panel_modes(app);
      hf::gui::panel_playback(app);
      hf::gui::panel_timeline(app);
      hf::gui::panel_display(app);
      hf::gui::panel_images(app);
      hf::gui::panel_plots(app);
      hf::gui::panel_landmarks(app);
      hf::gui::panel_recovery(app);
      hf::gui::panel_export(app);
      hf::gui::panel_errors(app);
      hf::gui::viewport_overlay(app);
    }
    hf::gui::viewport_input(app);
    ImGui::Render();

    hf::gui::layout_viewport(app, w, h, panels);
    hf::gui::viewport_draw(app, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, app.target_framebuffer);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (headless || (app.renderer && !app.hooks.stats.empty())) {
      // llvmpipe renders on submission: the whole frame's time. (A headless
      // run has no swap to wait for the frame: without this its frames queue.)
      glFinish();
      if (app.renderer && !app.settling())
        app.timing.loop_ms.push_back(static_cast<float>(ms_since(frame_start)));
    }

    if (app.renderer && !app.settling()) ++frames_with_model;
    const bool failed = !app.renderer && !app.job && !app.errors.empty();
    if (batch && (frames_with_model >= app.options.frames || failed)) {
      if (!app.options.screenshot.empty()) {
        try {
          cv::Mat rgba;
          if (target) {
            rgba = target->read_rgba();
          } else {
            rgba = hf::engine::read_pixels(0, 0, 0, 0, w, h, CV_8UC4);
            cv::flip(rgba, rgba, 0);  // GL row 0 is the bottom
          }
          cv::Mat bgr;
          cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
          hf::write_image_atomic(app.options.screenshot, bgr);
          std::printf("saved %s (%dx%d)\n", app.options.screenshot.c_str(), w, h);
        } catch (const hf::Error& e) {
          std::fprintf(stderr, "heightface: %s\n", e.what());
        }
      }
      break;
    }
    if (window) window->swap_buffers();
    // While a model builds or loads in the background, the window needs no
    // more than 30 frames a second: the rest of the CPU goes to the job.
    if (app.job) {
      const double rest_ms = 1000.0 / 30.0 - ms_since(frame_start);
      if (rest_ms > 0)
        std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(rest_ms));
    }
  }

  // --- clean up
  app.clean_exit();
  if (!app.hooks.stats.empty()) {
    try {
      hf::gui::write_stats(app, app.hooks.stats, w, h);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "heightface: %s\n", e.what());
    }
  }
  const int status = app.errors.empty() ? 0 : 1;
  for (const auto& e : app.errors) std::fprintf(stderr, "heightface: %s\n", e.c_str());
  app.job.reset();
  app.renderer.reset();
  app.image_view.reset();
  app.landmarks.texture.reset();
  app.landmarks.coverage_texture.reset();
  ImGui_ImplOpenGL3_Shutdown();
  if (window) ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  target.reset();
  return batch ? status : 0;
}
