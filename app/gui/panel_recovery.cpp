// "Recover unsaved edits?": the modal over a session that did not end
// cleanly (the state and the files: app/session/recovery.cpp).
#include <imgui.h>

#include <algorithm>

#include "app/gui/panels.h"

namespace hf::gui {

void panel_recovery(Session& app) {
  if (!app.recovery.offered) return;
  if (!ImGui::IsPopupOpen("Recover unsaved edits?")) ImGui::OpenPopup("Recover unsaved edits?");
  const ImVec2 d = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(d.x * 0.5f, d.y * 0.4f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(std::min(560.0f, d.x - 40), 0), ImGuiCond_Always);
  if (ImGui::BeginPopupModal("Recover unsaved edits?", nullptr, ImGuiWindowFlags_NoResize)) {
    ImGui::TextWrapped(
        "The last session with this model did not end cleanly. Its autosave holds: %s.",
        app.recovery.what.c_str());
    ImGui::Separator();
    if (ImGui::Button("Recover", ImVec2(120, 0))) {
      app.apply_recovery();
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Discard", ImVec2(120, 0))) {
      app.discard_recovery();
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
}

}  // namespace hf::gui
