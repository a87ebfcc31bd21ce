// Export of animated glTF from the app (issue 6 item 9, issue 7 item 1): the
// File menu's dialog with heightface-cli export's options, the export on a
// worker thread with progress and cancel, errors in the error modal.
#include <imgui.h>

#include <cstring>
#include <filesystem>

#include "app/gui/app.h"
#include "model/core/error.h"
#include "model/gltf/face_export.h"
#include "model/gltf/gltf_io.h"

namespace hf::gui {

namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

int to_int(const std::string& v, const std::string& item) {
  char* end = nullptr;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end) throw Error("export option " + item + ": '" + v + "' is not an integer");
  return static_cast<int>(x);
}

}  // namespace

ExportSettings parse_export_settings(const std::string& text, ExportSettings s) {
  size_t at = 0;
  while (at <= text.size()) {
    const size_t comma = text.find(',', at);
    const std::string item = trim(text.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
    at = comma == std::string::npos ? text.size() + 1 : comma + 1;
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq), value = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (key == "lod") {
      s.lod = to_int(value, item);
      if (s.lod < 1 || s.lod > 64) throw Error("export option lod must be between 1 and 64");
    } else if (key == "modes") {
      s.modes = to_int(value, item);
      if (s.modes < 0) throw Error("export option modes must be 0 (all) or more");
    } else if (key == "range") {
      char* end = nullptr;
      s.range_sd = std::strtof(value.c_str(), &end);
      if (value.empty() || *end || !(s.range_sd > 0)) throw Error("export option range must be a positive number");
    } else if (key == "animation") {
      if (value == "training") {
        s.animation = ExportSettings::Animation::Training;
      } else if (value == "authored") {
        s.animation = ExportSettings::Animation::Authored;
      } else if (value == "none") {
        s.animation = ExportSettings::Animation::None;
      } else if (!value.empty()) {
        s.animation = ExportSettings::Animation::File;
        s.animation_file = value;
      } else {
        throw Error("export option animation takes training, none, authored or a FILE");
      }
    } else if (key == "split-signed" && eq == std::string::npos) {
      s.split_signed = true;
    } else if (key == "color-morphs" && eq == std::string::npos) {
      s.color_morphs = true;
    } else if (key == "quantize" && eq == std::string::npos) {
      s.quantize = true;
    } else {
      throw Error("unknown export option '" + item +
                  "' (lod=L, modes=K, range=SD, animation=training|none|authored|FILE, split-signed, "
                  "color-morphs, quantize)");
    }
  }
  return s;
}

void App::start_export(const ExportSettings& settings) {
  ExportSettings s = settings;
  s.authored = timeline.editor.animation();
  if (!loaded) {
    report("export: no model is open");
    return;
  }
  if (!loaded->complete) {
    report("export: the model's modes are still loading; try again in a moment");
    return;
  }
  if (export_job) {
    report("export: an export is already running");
    return;
  }
  export_job = std::make_unique<ExportJob>();
  export_status = "exporting to " + s.path;
  ExportJob* j = export_job.get();
  std::shared_ptr<const pca::AppearanceModel> model = loaded->model;
  j->thread = std::thread([j, model, s] {
    const Progress progress(
        [j](std::string_view stage, double f) {
          std::lock_guard lock(j->mutex);
          j->stage = std::string(stage);
          j->fraction = f;
        },
        &j->cancel);
    try {
      if (s.path.empty()) throw Error("export: choose a file name (.glb or .gltf)");
      const std::filesystem::path out = s.path;
      const std::string ext = out.extension().string();
      if (ext != ".glb" && ext != ".gltf")
        throw Error("export: " + s.path + " must end in .glb or .gltf");
      gltf::FaceExportOptions o;
      o.lod = s.lod;
      o.modes = s.modes > 0 ? s.modes : -1;
      o.range_sd = s.range_sd;
      if (s.split_signed) o.mapping = gltf::WeightMapping::SplitSigned;
      o.color_morphs = s.color_morphs;
      gltf::ParamTrack track;
      switch (s.animation) {
        case ExportSettings::Animation::None:
          o.animation = gltf::AnimationSource::None;
          break;
        case ExportSettings::Animation::Training:
          o.animation = gltf::AnimationSource::Training;
          break;
        case ExportSettings::Animation::File:
          o.animation = gltf::AnimationSource::Track;
          track = anim::read_track_or_keys(s.animation_file);
          break;
        case ExportSettings::Animation::Authored:
          if (s.authored.curves.empty()) throw Error("export: the timeline has no keys to export");
          o.animation = gltf::AnimationSource::Track;
          track = anim::sample_track(s.authored, std::max(1, anim::modes_used(s.authored)));
          break;
      }
      const gltf::FaceExport e = gltf::build_face_export(
          *model, o, o.animation == gltf::AnimationSource::Track ? &track : nullptr,
          progress.sub(0.0, 0.85));
      progress.step("writing", 0.9);
      gltf::WriteOptions w;
      if (s.quantize) w.encoding = gltf::Encoding::Quantized;
      const gltf::WriteReport r = gltf::write_gltf(out, e.asset, w);
      progress.step("done", 1.0);
      const double duration = e.asset.animations.empty() ? 0.0 : e.asset.animations[0].duration();
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "wrote %s: %d vertices, %d triangles, %d morph targets, %.1f s of "
                    "animation, %.2f MiB",
                    s.path.c_str(), e.vertices, e.triangles, r.targets, duration,
                    r.total_bytes / 1048576.0);
      std::string summary = buf;
      std::vector<std::string> warnings = e.warnings;
      warnings.insert(warnings.end(), r.warnings.begin(), r.warnings.end());
      for (const auto& wmsg : warnings) summary += "\nwarning: " + wmsg;
      nlohmann::json rep = {{"path", s.path},         {"lod", e.lod},
                            {"vertices", e.vertices}, {"triangles", e.triangles},
                            {"modes", e.modes},       {"targets", r.targets},
                            {"bytes", r.total_bytes}, {"duration_s", duration},
                            {"quantized", s.quantize}, {"warnings", warnings}};
      std::lock_guard lock(j->mutex);
      j->summary = summary;
      j->report = std::move(rep);
    } catch (const Cancelled&) {
      std::lock_guard lock(j->mutex);
      j->error = "cancelled";
    } catch (const std::exception& ex) {
      std::lock_guard lock(j->mutex);
      j->error = ex.what();
    }
    j->done = true;
  });
}

void App::poll_export() {
  if (!export_job || !export_job->done) return;
  if (export_job->thread.joinable()) export_job->thread.join();
  std::string error, summary;
  nlohmann::json rep;
  {
    std::lock_guard lock(export_job->mutex);
    error = export_job->error;
    summary = export_job->summary;
    rep = export_job->report;
  }
  export_job.reset();
  if (error == "cancelled") {
    export_status = "export cancelled";
  } else if (!error.empty()) {
    export_status = "export failed";
    report("export failed: " + error);
  } else {
    export_status = summary;
    export_report = rep;
    std::printf("%s\n", summary.c_str());
  }
}

void panel_export(App& app) {
  if (app.export_dialog) {
    ImGui::OpenPopup("Export glTF");
    app.export_dialog = false;
  }
  const ImVec2 d = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(d.x * 0.5f, d.y * 0.45f), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(std::min(520.0f, d.x - 40), 0), ImGuiCond_Appearing);
  if (!ImGui::BeginPopupModal("Export glTF", nullptr, ImGuiWindowFlags_NoResize)) return;
  ExportSettings& s = app.export_settings;
  const bool running = app.export_job != nullptr;
  ImGui::BeginDisabled(running);
  static char path[1024] = "";
  if (path[0] == 0) std::snprintf(path, sizeof path, "%s", s.path.c_str());
  ImGui::SetNextItemWidth(-90);
  if (ImGui::InputText("file", path, sizeof path)) s.path = path;
  ImGui::TextDisabled(".glb: one file; .gltf: with .bin and _basecolor.png beside it");
  ImGui::SetNextItemWidth(-90);
  ImGui::SliderInt("LOD", &s.lod, 1, 64);
  const int k = app.num_modes();
  ImGui::SetNextItemWidth(-90);
  ImGui::SliderInt("modes", &s.modes, 0, k, s.modes == 0 ? "all" : "%d");
  ImGui::SetNextItemWidth(-90);
  ImGui::SliderFloat("range", &s.range_sd, 0.5f, 5.0f, "+-%.1f sd");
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
  s.animation = static_cast<ExportSettings::Animation>(anim);
  if (s.animation == ExportSettings::Animation::File) {
    static char file[1024] = "";
    ImGui::SetNextItemWidth(-90);
    if (ImGui::InputTextWithHint("track", "keys or parameter track .json", file, sizeof file))
      s.animation_file = file;
  }
  ImGui::Checkbox("split signed (+ and - target per mode)", &s.split_signed);
  ImGui::Checkbox("colour morphs (COLOR_0 deltas)", &s.color_morphs);
  ImGui::Checkbox("quantize (KHR_mesh_quantization)", &s.quantize);
  ImGui::EndDisabled();
  ImGui::Separator();
  if (running) {
    std::string stage;
    double f;
    {
      std::lock_guard lock(app.export_job->mutex);
      stage = app.export_job->stage;
      f = app.export_job->fraction;
    }
    ImGui::ProgressBar(static_cast<float>(f), ImVec2(-1, 0), stage.c_str());
    if (app.export_job->cancel)
      ImGui::TextDisabled("cancelling...");
    else if (ImGui::Button("Cancel", ImVec2(120, 0)))
      app.export_job->cancel = true;
  } else {
    if (!app.export_status.empty()) ImGui::TextWrapped("%s", app.export_status.c_str());
    if (ImGui::Button("Export", ImVec2(120, 0))) app.start_export(s);
    ImGui::SameLine();
    if (ImGui::Button("Close", ImVec2(120, 0))) ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

}  // namespace hf::gui
