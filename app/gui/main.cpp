// heightface: the GUI. Shaped like Dear ImGui's example_glfw_opengl3 main:
// set up, loop (poll, new frame, panels, render, swap), clean up.
#include <chrono>
#include <cstdio>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <opencv2/imgproc.hpp>

#include "app/gui/app.h"
#include "engine/gl/context.h"
#include "engine/gl/objects.h"
#include "model/core/atomic_file.h"
#include "model/core/error.h"

namespace {

const char* kUsage =
    "usage: heightface [SCAN_DIR | MODEL_DIR] [--screenshot FILE.png] [--frames N]\n"
    "                  [--mode I=V]... [--lod L] [--auto-lod] [--frame F] [--size WxH]\n\n"
    "With no folder, opens the built-in demo (generated and built once, then\n"
    "loaded from ~/.cache/heightface/demo). A SCAN_DIR is built into\n"
    "SCAN_DIR/.heightface/model (once) and opened; a MODEL_DIR is opened.\n\n"
    "  --screenshot FILE  render, save the window to FILE once the model is shown\n"
    "                     and N more frames have passed, then exit\n"
    "  --frames N         frames before the screenshot (default 30; alias --after-frames)\n"
    "  --mode I=V         set mode I (0-based) to V standard deviations\n"
    "  --lod L            subdivisions per coarse edge, 1..64 (default 16)\n"
    "  --auto-lod         choose the LOD from the face's size on screen\n"
    "  --frame F          show training frame F\n"
    "  --size WxH         window size (default 1280x720)\n";

void save_screenshot(const std::filesystem::path& path, int w, int h) {
  cv::Mat rgba = hf::engine::read_pixels(0, 0, 0, 0, w, h, CV_8UC4);
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  cv::flip(bgr, bgr, 0);  // GL row 0 is the bottom
  hf::write_image_atomic(path, bgr);
}

}  // namespace

int main(int argc, char** argv) {
  // --- set up
  hf::gui::App app;
  try {
    app.options = hf::gui::parse_options(argc, argv);
  } catch (const hf::Error& e) {
    std::fprintf(stderr, "heightface: %s\n\n%s", e.what(), kUsage);
    return 2;
  }
  if (app.options.input == "--help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  std::unique_ptr<hf::engine::Window> window;
  try {
    hf::engine::Window::Options wo;
    wo.width = app.options.width;
    wo.height = app.options.height;
    wo.vsync = app.options.screenshot.empty();
    window = std::make_unique<hf::engine::Window>(wo);
  } catch (const hf::Error& e) {
    std::fprintf(stderr, "heightface: %s\n", e.what());
    return 1;
  }
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = app.options.screenshot.empty() ? "imgui.ini" : nullptr;
  ImGui::StyleColorsDark();
  ImGui::GetStyle().WindowRounding = 4.0f;
  ImGui_ImplGlfw_InitForOpenGL(window->handle(), true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  app.lod = app.options.lod;
  app.auto_lod = app.options.auto_lod;
  app.open(app.options.input);

  // --- loop
  int frames_with_model = 0;
  auto last = std::chrono::steady_clock::now();
  while (!window->should_close()) {
    glfwPollEvents();
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    app.tick(dt);

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    hf::gui::panel_model(app);
    hf::gui::panel_modes(app);
    hf::gui::panel_playback(app);
    hf::gui::panel_display(app);
    hf::gui::panel_images(app);
    hf::gui::panel_plots(app);
    hf::gui::panel_landmarks(app);
    hf::gui::panel_errors(app);
    hf::gui::viewport_input(app);
    ImGui::Render();

    int w = 0, h = 0;
    window->framebuffer_size(w, h);
    hf::gui::viewport_draw(app, w, h);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());

    if (app.renderer) ++frames_with_model;
    const bool failed = !app.renderer && !app.job && !app.errors.empty();
    if (!app.options.screenshot.empty() && (frames_with_model >= app.options.frames || failed)) {
      try {
        save_screenshot(app.options.screenshot, w, h);
        std::printf("saved %s (%dx%d)\n", app.options.screenshot.c_str(), w, h);
      } catch (const hf::Error& e) {
        std::fprintf(stderr, "heightface: %s\n", e.what());
      }
      break;
    }
    window->swap_buffers();
  }

  // --- clean up
  const int status = app.errors.empty() ? 0 : 1;
  for (const auto& e : app.errors) std::fprintf(stderr, "heightface: %s\n", e.c_str());
  app.job.reset();
  app.renderer.reset();
  app.image_view.reset();
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  return app.options.screenshot.empty() ? 0 : status;
}
