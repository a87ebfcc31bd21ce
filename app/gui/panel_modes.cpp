// Mode sliders: each parameter within +-3 standard deviations (typed values
// allowed with ctrl+click), reset, a random plausible sample.
#include <imgui.h>

#include "app/gui/app.h"
#include "app/gui/layout.h"

namespace hf::gui {

void panel_modes(App& app) {
  place(true, 0.2f, 0.62f);
  ImGui::Begin("Modes");
  if (!app.loaded) {
    ImGui::TextDisabled("no model");
    ImGui::End();
    return;
  }
  if (ImGui::Button("Reset")) app.reset_params();
  ImGui::SameLine();
  static unsigned seed = 1;
  if (ImGui::Button("Random face")) app.random_params(seed++);
  ImGui::SameLine();
  ImGui::TextDisabled("(sd units; ctrl+click to type)");
  const auto& sd = app.loaded->face.sd;
  std::vector<float> p = app.params;
  bool changed = false;
  const int ready = app.renderer ? app.renderer->modes_ready() : 0;
  if (ready < app.num_modes())
    ImGui::TextDisabled("loading the modes: %d of %d in", ready, app.num_modes());
  ImGui::BeginChild("sliders");
  for (int k = 0; k < app.num_modes(); ++k) {
    float v = sd[k] > 0 ? p[k] / sd[k] : 0.0f;
    ImGui::PushID(k);
    char label[32];
    std::snprintf(label, sizeof label, "mode %d", k + 1);
    ImGui::SetNextItemWidth(-80);
    ImGui::BeginDisabled(k >= ready);  // its images are not uploaded yet
    if (ImGui::SliderFloat(label, &v, -3.0f, 3.0f, "%+.2f sd")) {
      p[k] = v * sd[k];
      changed = true;
      // While recording, a moved slider is taken from the user from now on.
      app.timeline.recorder.sample({anim::Target::Kind::Mode, k}, app.timeline.transport.time, v);
    }
    ImGui::EndDisabled();
    ImGui::PopID();
  }
  ImGui::EndChild();
  if (changed) {
    app.frame = -1;
    app.playing = false;
    app.set_params(p);
  }
  ImGui::End();
}

}  // namespace hf::gui
