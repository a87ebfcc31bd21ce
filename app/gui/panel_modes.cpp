// Mode sliders: each parameter within +-3 standard deviations (typed values
// allowed with ctrl+click), reset, a random plausible sample; and the
// Controls tab: a slider per local control (ControlsState, app.h, says how
// they and the mode sliders move each other), with its key button.
#include <imgui.h>

#include <algorithm>

#include "app/gui/layout.h"
#include "app/gui/panels.h"

namespace hf::gui {

namespace {

void mode_sliders(Session& app) {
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
    const float before = v;
    if (ImGui::SliderFloat(label, &v, -3.0f, 3.0f, "%+.2f sd")) {
      p[k] = v * sd[k];
      changed = true;
      // While recording, a moved slider is taken from the user from now on
      // (its own part: the face less the controls' share).
      app.timeline.recorder.sample({anim::Target::Kind::Mode, k}, app.timeline.transport.time,
                                   app.own_modes_sd()[k] + (v - before));
    }
    ImGui::EndDisabled();
    ImGui::PopID();
  }
  ImGui::EndChild();
  if (changed) {
    app.frame = -1;
    app.playback.playing = false;
    app.set_params(p);
  }
}

void control_sliders(Session& app) {
  ControlsState& cs = app.controls;
  cs.wanted = true;
  const pca::LocalControls* lc = app.local_controls();
  if (!lc) {
    ImGui::TextDisabled("%s",
                        cs.status.empty() ? "waiting for the model's modes" : cs.status.c_str());
    return;
  }
  if (ImGui::Button("Zero")) app.set_controls(std::vector<float>(cs.values.size(), 0.0f));
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("every control to 0 (the face loses their share)");
  ImGui::SameLine();
  if (ImGui::Button("From the face")) app.controls_from_face();
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "the controls take the whole face (control = rotation^T x the mode sliders,\n"
        "the modes' own part 0): the face does not move");
  ImGui::SameLine();
  ImGui::TextDisabled("(?)");
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "%s\nthe face = the modes' own part + rotation x the controls:\n"
        "a control moves the mode sliders by its column of the rotation;\n"
        "a mode slider leaves the controls; a key holds each one's own part",
        cs.status.c_str());
  ImGui::BeginChild("controls");
  const anim::Animation& a = app.timeline.editor.animation();
  for (int i = 0; i < lc->num_controls(); ++i) {
    const pca::LocalControl& c = lc->controls[i];
    const anim::Target t{anim::Target::Kind::Control, i};
    ImGui::PushID(i);
    // The key button: a key at the playhead on this control (filled once it has a curve).
    if (ImGui::SmallButton(a.find(t) ? "k" : "+")) app.key_sliders(&t);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("key %s at the playhead (%.2f s)", c.name.c_str(),
                        app.timeline.transport.time);
    ImGui::SameLine();
    float v = cs.values[i];
    ImGui::SetNextItemWidth(-110);
    if (c.detail) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.6f, 0.6f, 0.6f, 1));
    if (ImGui::SliderFloat(c.name.c_str(), &v, -3.0f, 3.0f, "%+.2f sd")) {
      app.set_control(i, v);
      app.timeline.recorder.sample(t, app.timeline.transport.time, v);
    }
    if (c.detail) ImGui::PopStyleColor();
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "control %d: %.0f%% of its energy in its region, locality %.0f%%,\n"
          "%.1f%% of the displacement variance, %.2f mm RMS at 1 sd%s",
          i, 100 * c.region_share, 100 * c.locality, 100 * c.energy_share, c.rms_mm,
          c.detail ? "\n(detail: scanner noise and small corrections)" : "");
    ImGui::PopID();
  }
  ImGui::EndChild();
}

}  // namespace

void panel_modes(Session& app) {
  place(true, 0.2f, 0.62f);
  ImGui::Begin("Modes");
  if (!app.loaded) {
    ImGui::TextDisabled("no model");
    ImGui::End();
    return;
  }
  if (ImGui::BeginTabBar("##modes")) {
    if (ImGui::BeginTabItem("Modes")) {
      mode_sliders(app);
      ImGui::EndTabItem();
    }
    const ImGuiTabItemFlags select =
        std::exchange(app.controls.select_tab, false) ? ImGuiTabItemFlags_SetSelected : 0;
    if (ImGui::BeginTabItem("Controls", nullptr, select)) {
      control_sliders(app);
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }
  ImGui::End();
}

}  // namespace hf::gui
