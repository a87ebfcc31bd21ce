// The main menu bar: File (open the demo, export, quit) and View (the
// original scan beside the model, the camera).
#include <imgui.h>

#include "app/gui/panels.h"

namespace hf::gui {

void panel_menu(Session& app) {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("Open the demo", nullptr, false, !app.job)) app.open({});
    if (ImGui::MenuItem("Export...", nullptr, false, app.loaded.has_value()))
      app.exporting.dialog = true;
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    if (ImGui::MenuItem("Original scan beside the model", nullptr, &app.scan.on,
                        app.loaded.has_value()))
      app.frame_camera();
    if (ImGui::MenuItem("Frame the face", "double click", false, app.renderer != nullptr))
      app.frame_camera();
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
}

}  // namespace hf::gui
