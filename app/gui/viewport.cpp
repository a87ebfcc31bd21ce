// The 3D view between the panels: orbit (left drag), pan (right or middle
// drag, or shift + left), zoom (wheel); the face drawn into the default
// framebuffer before ImGui draws over it.
#include <imgui.h>

#include <chrono>

#include "app/gui/layout.h"
#include "app/gui/panels.h"
#include "engine/gl/gl.h"

namespace hf::gui {

void viewport_input(Session& app) {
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
  if (ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left) && app.renderer) app.frame_camera();
}

void viewport_overlay(Session& app) {
  if (!app.renderer || !app.scan.on) return;
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const float sx = 1.0f / std::max(ImGui::GetIO().DisplayFramebufferScale.x, 1e-3f);
  const float x0 = app.viewport[0] * sx, w = app.viewport[2] * sx;
  const float y = menu_height() + 6.0f;
  const ImU32 text = IM_COL32(230, 230, 230, 255);
  char label[160];
  if (app.frame >= 0)
    std::snprintf(label, sizeof label, "model, frame %d", app.frame);
  else
    std::snprintf(label, sizeof label, "model (free parameters)");
  dl->AddText(ImVec2(x0 + 8, y + 24), text, label);
  const ScanSide& s = app.scan;
  if (!s.status.empty())
    std::snprintf(label, sizeof label, "scan: %s", s.status.c_str());
  else if (s.view && s.shown >= 0)
    std::snprintf(label, sizeof label, "scan frame %d (%d triangles)%s",
                  app.loaded->model->frames[s.shown].frame, s.view->num_triangles(),
                  s.pending.valid() ? ", reading..." : "");
  else
    std::snprintf(label, sizeof label, "scan: reading...");
  dl->AddText(ImVec2(x0 + w * 0.5f + 8, y + 24), text, label);
  dl->AddLine(ImVec2(x0 + w * 0.5f, menu_height()),
              ImVec2(x0 + w * 0.5f, ImGui::GetIO().DisplaySize.y), IM_COL32(90, 90, 90, 255));
}

}  // namespace hf::gui
