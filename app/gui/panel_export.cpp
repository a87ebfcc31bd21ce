// Export from the app (issue 6 item 9, issue 7 item 1): the File menu's
// dialog with heightface-cli export's options, run by the same
// exports::export_model on a worker thread with progress and cancel; errors
// in the error modal.
#include <imgui.h>

#include <cstring>
#include <filesystem>

#include "app/gui/layout.h"
#include "app/gui/panels.h"
#include "model/anim/keys.h"

namespace hf::gui {

void panel_export(Session& app) {
  if (app.exporting.dialog) {
    ImGui::OpenPopup("Export");
    app.exporting.dialog = false;
  }
  const ImVec2 d = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(d.x * 0.5f, d.y * 0.45f), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(std::min(520.0f, d.x - 40), 0), ImGuiCond_Appearing);
  if (!ImGui::BeginPopupModal("Export", nullptr, ImGuiWindowFlags_NoResize)) return;
  exports::ModelExportOptions& s = app.exporting.settings;
  const bool running = app.exporting.job != nullptr;
  ImGui::BeginDisabled(running);
  int kind = static_cast<int>(s.kind);
  ImGui::RadioButton("glTF", &kind, 0);
  ImGui::SameLine();
  ImGui::RadioButton("a mesh per frame", &kind, 1);
  s.kind = static_cast<exports::ExportKind>(kind);
  static char path[1024] = "";
  if (path[0] == 0) std::snprintf(path, sizeof path, "%s", s.out.string().c_str());
  ImGui::SetNextItemWidth(-90);
  if (ImGui::InputText(s.kind == exports::ExportKind::Gltf ? "file" : "folder", path, sizeof path))
    s.out = path;
  if (s.kind == exports::ExportKind::Gltf) {
    ImGui::TextDisabled(".glb: one file; .gltf: with .bin and _basecolor.png beside it");
  } else {
    int format = static_cast<int>(s.mesh_format);
    ImGui::RadioButton("OBJ", &format, 0);
    ImGui::SameLine();
    ImGui::RadioButton("PLY", &format, 1);
    s.mesh_format = static_cast<exports::MeshFormat>(format);
    ImGui::SameLine();
    ImGui::Checkbox("with the head pose", &s.posed);
  }
  ImGui::SetNextItemWidth(-90);
  ImGui::SliderInt("LOD", &s.face.lod, 1, 64);
  const int k = app.num_modes();
  int modes = s.face.modes < 0 ? 0 : s.face.modes;
  ImGui::SetNextItemWidth(-90);
  ImGui::SliderInt("modes", &modes, 0, k, modes == 0 ? "all" : "%d");
  s.face.modes = modes == 0 ? -1 : modes;
  int anim = static_cast<int>(s.animation);
  ImGui::TextUnformatted("animation:");
  ImGui::SameLine();
  ImGui::RadioButton("none", &anim, 0);
  ImGui::SameLine();
  ImGui::RadioButton("training", &anim, 1);
  ImGui::SameLine();
  ImGui::RadioButton("file", &anim, 2);
  ImGui::SameLine();
  ImGui::RadioButton("timeline", &anim, 3);
  s.animation = static_cast<exports::AnimationChoice>(anim);
  if (s.animation == exports::AnimationChoice::File) {
    static char file[1024] = "";
    ImGui::SetNextItemWidth(-90);
    if (ImGui::InputTextWithHint("track", "keys or parameter track .json", file, sizeof file))
      s.animation_file = file;
  }
  if (s.kind == exports::ExportKind::Gltf) {
    ImGui::SetNextItemWidth(-90);
    ImGui::SliderFloat("range", &s.face.range_sd, 0.5f, 5.0f, "+-%.1f sd");
    bool split = s.face.mapping == gltf::WeightMapping::SplitSigned;
    ImGui::Checkbox("split signed (+ and - target per mode)", &split);
    s.face.mapping = split ? gltf::WeightMapping::SplitSigned : gltf::WeightMapping::ShiftToLower;
    ImGui::Checkbox("colour morphs (COLOR_0 deltas)", &s.face.color_morphs);
    bool quantize = s.encoding == gltf::Encoding::Quantized;
    ImGui::Checkbox("quantize (KHR_mesh_quantization)", &quantize);
    s.encoding = quantize ? gltf::Encoding::Quantized : gltf::Encoding::Float;
    bool compress = s.compression == gltf::Compression::Meshopt;
    ImGui::Checkbox("compress (EXT_meshopt_compression)", &compress);
    s.compression = compress ? gltf::Compression::Meshopt : gltf::Compression::None;
  }
  ImGui::EndDisabled();
  ImGui::Separator();
  if (running) {
    job_progress(*app.exporting.job);
  } else {
    if (!app.exporting.status.empty()) ImGui::TextWrapped("%s", app.exporting.status.c_str());
    if (ImGui::Button("Export", ImVec2(120, 0))) app.start_export(s);
    ImGui::SameLine();
    if (ImGui::Button("Close", ImVec2(120, 0))) ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

}  // namespace hf::gui
