// Errors are shown in a modal; the app keeps working.
#include <imgui.h>

#include "app/gui/panels.h"

namespace hf::gui {

void panel_errors(Session& app) {
  if (app.errors.empty()) return;
  if (!ImGui::IsPopupOpen("Heightface")) ImGui::OpenPopup("Heightface");
  const ImVec2 d = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(d.x * 0.5f, d.y * 0.4f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(std::min(560.0f, d.x - 40), 0), ImGuiCond_Always);
  if (ImGui::BeginPopupModal("Heightface", nullptr, ImGuiWindowFlags_NoResize)) {
    ImGui::TextWrapped("%s", app.errors.front().c_str());
    ImGui::Separator();
    if (ImGui::Button("OK", ImVec2(120, 0))) {
      app.errors.erase(app.errors.begin());
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
}

}  // namespace hf::gui
