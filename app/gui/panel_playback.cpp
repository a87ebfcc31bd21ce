// Playback of the training trajectory: timeline scrubbing, play/pause, loop,
// speed, rigid head pose.
#include <imgui.h>

#include "app/gui/layout.h"
#include "app/gui/panels.h"

namespace hf::gui {

void panel_playback(Session& app) {
  place(true, 0.62f, 0.78f);
  ImGui::Begin("Playback");
  if (!app.loaded || app.loaded->model->frames.empty()) {
    ImGui::TextDisabled("no training frames");
    ImGui::End();
    return;
  }
  const int n = static_cast<int>(app.loaded->model->frames.size());
  const double fps = app.loaded->model->fps > 0 ? app.loaded->model->fps : 30.0;
  if (ImGui::Button(app.playback.playing ? "Pause" : "Play")) {
    app.playback.playing = !app.playback.playing;
    if (app.playback.playing && app.frame < 0) app.playback.time = 0.0;
  }
  ImGui::SameLine();
  ImGui::Checkbox("Loop", &app.playback.loop);
  ImGui::SameLine();
  ImGui::Checkbox("Head pose", &app.playback.rigid_pose);
  ImGui::SetNextItemWidth(-60);
  ImGui::SliderFloat("speed", &app.playback.speed, 0.1f, 4.0f, "%.2fx",
                     ImGuiSliderFlags_Logarithmic);
  int f = std::max(app.frame, 0);
  ImGui::SetNextItemWidth(-60);
  if (ImGui::SliderInt("frame", &f, 0, n - 1)) {
    app.playback.playing = false;
    app.playback.time = f / fps;
    app.show_frame(f);
  }
  if (app.frame < 0) ImGui::TextDisabled("free parameters (not a training frame)");
  ImGui::End();
}

}  // namespace hf::gui
