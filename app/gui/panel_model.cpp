// The model panel: what is open, the background job's progress and cancel.
#include <imgui.h>

#include <cstring>

#include "app/gui/layout.h"
#include "app/gui/panels.h"

namespace hf::gui {

void panel_model(Session& app) {
  place(true, 0.0f, 0.2f);
  ImGui::Begin("Model");
  if (app.job) {
    ImGui::TextWrapped("%s", app.job->title().c_str());
    job_progress(*app.job);
  } else if (app.loaded) {
    const auto& m = *app.loaded->model;
    ImGui::TextWrapped("%s", app.loaded->model_dir.string().c_str());
    ImGui::Text("%d frames, %d coarse vertices, %d triangles", m.num_frames(), m.num_landmarks(),
                static_cast<int>(m.topology.triangles.rows()));
    ImGui::Text("%d modes, %d x %d image, %d texels", m.num_modes(), m.image_size(), m.image_size(),
                m.num_texels());
  } else {
    ImGui::TextDisabled("no model open");
  }
  static char path[1024] = "";
  ImGui::SetNextItemWidth(-70);
  ImGui::InputTextWithHint("##open", "scan or model folder", path, sizeof path);
  ImGui::SameLine();
  if (ImGui::Button("Open") && std::strlen(path) > 0) app.open(path);
  if (ImGui::Button("Open the demo")) app.open({});
  ImGui::End();
}

}  // namespace hf::gui
