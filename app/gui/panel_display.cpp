// Level of detail and display: the LOD slider (1..64) or automatic LOD,
// shading, lighting, wireframe and coarse-mesh overlays, frame time.
#include <imgui.h>

#include <algorithm>

#include "app/gui/layout.h"
#include "app/gui/panels.h"

namespace hf::gui {

void panel_display(Session& app) {
  place(true, 0.78f, 1.0f);
  ImGui::Begin("Display");
  ImGui::SetNextItemWidth(-90);
  if (ImGui::SliderInt("LOD", &app.lod, 1, 64)) app.auto_lod = false;
  ImGui::SameLine();
  ImGui::Checkbox("auto", &app.auto_lod);
  if (app.renderer) {
    app.apply_lod();
    ImGui::Text("%d triangles (L = %d)", app.renderer->num_grid_triangles(),
                app.renderer->grid_level());
  }
  const char* shadings[] = {"Textured", "Clay", "Height", "Normals"};
  int s = static_cast<int>(app.draw.shading);
  ImGui::SetNextItemWidth(120);
  if (ImGui::Combo("##shading", &s, shadings, 4))
    app.draw.shading = static_cast<engine::Shading>(s);
  ImGui::SameLine();
  ImGui::Checkbox("Light", &app.draw.lighting);
  ImGui::Checkbox("Wireframe", &app.draw.wireframe);
  ImGui::SameLine();
  ImGui::Checkbox("Coarse mesh", &app.draw.coarse_overlay);
  if (!app.timing.frame_ms.empty()) {
    std::vector<float> sorted = app.timing.frame_ms;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    ImGui::Text("frame %.1f ms (median of %zu)", sorted[sorted.size() / 2], sorted.size());
  }
  ImGui::End();
}

}  // namespace hf::gui
