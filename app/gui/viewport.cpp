// The 3D view between the panels: orbit (left drag), pan (right or middle
// drag, or shift + left), zoom (wheel); the face drawn into the default
// framebuffer before ImGui draws over it.
#include <imgui.h>

#include <chrono>

#include "app/gui/app.h"
#include "app/gui/layout.h"
#include "engine/gl/gl.h"

namespace hf::gui {

void viewport_input(App& app) {
  ImGuiIO& io = ImGui::GetIO();
  if (io.WantCaptureMouse) return;
  const ImVec2 d = io.MouseDelta;
  if (ImGui::IsMouseDragging(ImGuiMouseButton_Left) && !io.KeyShift)
    app.camera.orbit(d.x, d.y);
  else if (ImGui::IsMouseDragging(ImGuiMouseButton_Right) ||
           ImGui::IsMouseDragging(ImGuiMouseButton_Middle) ||
           (ImGui::IsMouseDragging(ImGuiMouseButton_Left) && io.KeyShift))
    app.camera.pan(d.x, d.y, static_cast<float>(app.viewport[3]));
  if (io.MouseWheel != 0.0f) app.camera.zoom(io.MouseWheel);
  if (ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left) && app.renderer)
    app.camera.frame(app.renderer->bounds_min(), app.renderer->bounds_max());
}

void viewport_draw(App& app, int fb_width, int fb_height) {
  const auto t0 = std::chrono::steady_clock::now();
  glBindFramebuffer(GL_FRAMEBUFFER, app.target_framebuffer);
  glViewport(0, 0, fb_width, fb_height);
  glClearColor(0.16f, 0.17f, 0.19f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  // The view sits between the columns (in framebuffer pixels).
  const float sx = fb_width / std::max(ImGui::GetIO().DisplaySize.x, 1.0f);
  const int x0 = static_cast<int>(kLeftWidth * sx),
            x1 = fb_width - static_cast<int>(kRightWidth * sx);
  app.viewport[0] = x0;
  app.viewport[1] = 0;
  app.viewport[2] = std::max(x1 - x0, 1);
  app.viewport[3] = std::max(fb_height, 1);
  if (!app.renderer) return;
  app.renderer->update();
  glBindFramebuffer(GL_FRAMEBUFFER, app.target_framebuffer);
  glViewport(app.viewport[0], app.viewport[1], app.viewport[2], app.viewport[3]);
  const float aspect = static_cast<float>(app.viewport[2]) / static_cast<float>(app.viewport[3]);
  const glm::mat4 view = app.camera.view();
  app.renderer->draw(app.camera.proj(aspect) * view, app.pose_matrix(), view, app.draw);
  glViewport(0, 0, fb_width, fb_height);
  glDisable(GL_DEPTH_TEST);
  // CPU-side time of the frame's GL calls (llvmpipe renders on submission).
  glFinish();
  const float ms =
      std::chrono::duration<float, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (app.frame_ms.size() < 120)
    app.frame_ms.push_back(ms);
  else
    app.frame_ms[app.frame_ms_next] = ms;
  app.frame_ms_next = (app.frame_ms_next + 1) % 120;
  if (app.first_frame_s < 0)
    app.first_frame_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - app.start_time).count();
}

}  // namespace hf::gui
