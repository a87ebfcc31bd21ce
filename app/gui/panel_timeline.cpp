// The timeline: the transport (play, loop, speed, record), a time ruler to
// scrub, one lane per mode, per local control curve (keyed from the Controls
// tab) and per head pose channel with its curve drawn
// against time and its keys (click selects, drag moves, double click keys
// the slider there), the selected key's edits, undo and redo (Ctrl+Z,
// Ctrl+Y), the keys file, the head pose sliders and the expression presets.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "app/gui/layout.h"
#include "app/gui/panels.h"

namespace hf::gui {

namespace {

using anim::Interpolation;
using anim::Target;

constexpr float kLabelWidth = 120.0f, kLaneHeight = 26.0f;

// A lane's value range: modes and controls +-3 sd, angles +-30 degrees, translations +-30 mm.
float lane_range(const Target& t) { return t.kind == Target::Kind::Pose ? 30.0f : 3.0f; }

// A target's name on its lane: a control by its name ("jaw") once the
// controls are in, the rest as target_name ("mode 1", "yaw").
std::string lane_name(const Session& app, const Target& t) {
  const pca::LocalControls* lc = app.local_controls();
  if (t.kind == Target::Kind::Control && lc && t.index < lc->num_controls())
    return lc->controls[t.index].name;
  return anim::target_name(t);
}

void transport_row(Session& app, Timeline& tl, double duration) {
  anim::Transport& tr = tl.transport;
  if (ImGui::Button(tr.playing ? "Pause##tl" : "Play##tl")) {
    tr.playing = !tr.playing;
    if (tr.playing && !tl.recorder.recording() && tr.time >= duration) tr.time = 0.0;
  }
  ImGui::SameLine();
  ImGui::Checkbox("Loop##tl", &tr.loop);
  ImGui::SameLine();
  float speed = static_cast<float>(tr.speed);
  ImGui::SetNextItemWidth(90);
  if (ImGui::SliderFloat("speed##tl", &speed, 0.1f, 4.0f, "%.2fx", ImGuiSliderFlags_Logarithmic))
    tr.speed = speed;
  ImGui::SameLine();
  const bool rec = tl.recorder.recording();
  ImGui::PushStyleColor(ImGuiCol_Button, rec ? ImVec4(0.75f, 0.1f, 0.1f, 1)
                                             : ImGui::GetStyle().Colors[ImGuiCol_Button]);
  if (ImGui::Button(rec ? "Stop rec" : "Record")) {
    if (rec) {
      tr.playing = false;  // tick_timeline ends the take
    } else {
      tl.recorder.start();
      tr.playing = true;
      tr.loop = false;
    }
  }
  ImGui::PopStyleColor();
  ImGui::SameLine();
  ImGui::Text("%.2f / %.2f s", tr.time, duration);
  ImGui::SameLine();
  ImGui::BeginDisabled(!tl.editor.can_undo());
  const bool typing = ImGui::GetIO().WantTextInput;
  const bool ctrl = ImGui::GetIO().KeyCtrl;
  if (ImGui::Button("Undo##tl") ||
      (!typing && ctrl && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Z), false) &&
       tl.editor.can_undo())) {
    tl.editor.undo();
    tl.apply = true;
  }
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!tl.editor.can_redo());
  if (ImGui::Button("Redo##tl") ||
      (!typing && ctrl && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Y), false) &&
       tl.editor.can_redo())) {
    tl.editor.redo();
    tl.apply = true;
  }
  ImGui::EndDisabled();
}

void key_row(Session& app, Timeline& tl) {
  if (ImGui::Button("Key sliders")) app.key_sliders();
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "a key at the playhead on every mode and control that is not 0 or has a curve,\n"
        "and the head pose (a mode keys its own part: the face less the controls' share)");
  ImGui::SameLine();
  const anim::Curve* c = tl.selected_t >= 0 ? tl.editor.animation().find(tl.selected) : nullptr;
  if (c && anim::key_at(*c, tl.selected_t) < 0) c = nullptr, tl.selected_t = -1;
  ImGui::BeginDisabled(!c);
  if (ImGui::Button("Delete key")) {
    tl.editor.delete_key(tl.selected, tl.selected_t);
    tl.selected_t = -1;
    tl.apply = true;
  }
  ImGui::SameLine();
  if (ImGui::Button("Copy keys here")) tl.editor.copy_keys(tl.selected_t, tl.transport.time);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("copy every curve's key at the selected key's time to the playhead");
  ImGui::SameLine();
  int interp = c ? static_cast<int>(c->interpolation) : 2;
  ImGui::SetNextItemWidth(80);
  if (ImGui::Combo("##interp", &interp, "step\0linear\0cubic\0") && c)
    tl.editor.set_interpolation(tl.selected, static_cast<Interpolation>(interp)), tl.apply = true;
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (c)
    ImGui::Text("%s: key at %.2f s = %+.2f", lane_name(app, tl.selected).c_str(), tl.selected_t,
                c->keys[anim::key_at(*c, tl.selected_t)].v);
  else
    ImGui::TextDisabled("no key selected");
}

// One lane: its label, curve, keys; returns true when the mouse used it.
void lane(Session& app, Timeline& tl, const Target& target, float x0, float width, double t_max) {
  const anim::Curve* c = tl.editor.animation().find(target);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p = ImGui::GetCursorScreenPos();
  const bool selected_lane = tl.selected == target && tl.selected_t >= 0;
  const std::string name = lane_name(app, target);
  ImGui::PushID(static_cast<int>(target.kind) * 100000 + target.index);
  if (ImGui::SmallButton("+")) app.key_sliders(&target);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("key %s at the playhead", name.c_str());
  ImGui::SameLine();
  // Control lanes in the controls' colour (the Controls tab's sliders).
  const ImVec4 colour = !c                                     ? ImVec4(0.55f, 0.55f, 0.55f, 1)
                        : target.kind == Target::Kind::Control ? ImVec4(1.0f, 0.75f, 0.4f, 1)
                                                               : ImVec4(1, 1, 1, 1);
  ImGui::TextColored(colour, "%s", name.c_str());
  const ImVec2 a(x0, p.y), b(x0 + width, p.y + kLaneHeight - 2);
  ImGui::SetCursorScreenPos(a);
  ImGui::InvisibleButton("lane", ImVec2(width, kLaneHeight - 2));
  const bool hovered = ImGui::IsItemHovered();
  dl->AddRectFilled(a, b, selected_lane ? IM_COL32(45, 50, 70, 255) : IM_COL32(32, 32, 36, 255));
  const float range = lane_range(target);
  auto tx = [&](double t) { return a.x + static_cast<float>(t / t_max) * width; };
  auto vy = [&](double v) {
    const float f = std::clamp(static_cast<float>(v) / range, -1.0f, 1.0f);
    return 0.5f * (a.y + b.y) - f * 0.5f * (b.y - a.y - 4);
  };
  dl->AddLine(ImVec2(a.x, vy(0)), ImVec2(b.x, vy(0)), IM_COL32(70, 70, 80, 255));
  if (c) {
    ImVec2 prev;
    for (int i = 0; i <= 160; ++i) {
      const double t = t_max * i / 160.0;
      const ImVec2 q(tx(t), vy(anim::evaluate(*c, t)));
      if (i)
        dl->AddLine(prev, q,
                    target.kind == Target::Kind::Control ? IM_COL32(255, 180, 90, 255)
                                                         : IM_COL32(110, 180, 255, 255),
                    1.5f);
      prev = q;
    }
    const ImVec2 mouse = ImGui::GetIO().MousePos;
    int hit = -1;
    for (int i = 0; i < static_cast<int>(c->keys.size()); ++i) {
      const ImVec2 q(tx(c->keys[i].t), vy(c->keys[i].v));
      const bool sel = selected_lane && std::abs(c->keys[i].t - tl.selected_t) < anim::kTimeEpsilon;
      const float r = sel ? 5.5f : 4.0f;
      dl->AddQuadFilled(ImVec2(q.x, q.y - r), ImVec2(q.x + r, q.y), ImVec2(q.x, q.y + r),
                        ImVec2(q.x - r, q.y),
                        sel ? IM_COL32(255, 210, 60, 255) : IM_COL32(230, 230, 230, 255));
      if (hovered && std::abs(mouse.x - q.x) < 6 && std::abs(mouse.y - q.y) < 8) hit = i;
    }
    if (hit >= 0 && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
      tl.selected = target;
      tl.selected_t = c->keys[hit].t;
      tl.dragging = true;
    }
  }
  if (hovered && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
    tl.transport.time = std::max(0.0, (ImGui::GetIO().MousePos.x - a.x) / width * t_max);
    app.key_sliders(&target);
  }
  // Dragging the selected key of this lane moves it in time (on release).
  if (tl.dragging && tl.selected == target) {
    const double t = std::clamp((ImGui::GetIO().MousePos.x - a.x) / width * t_max, 0.0, t_max);
    dl->AddLine(ImVec2(tx(t), a.y), ImVec2(tx(t), b.y), IM_COL32(255, 210, 60, 200), 1.0f);
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      tl.dragging = false;
      if (std::abs(t - tl.selected_t) > 1.0 / tl.editor.animation().fps * 0.5 &&
          tl.editor.move_key(target, tl.selected_t, t)) {
        tl.selected_t = t;
        tl.apply = true;
      }
    }
  }
  dl->AddLine(ImVec2(tx(tl.transport.time), a.y), ImVec2(tx(tl.transport.time), b.y),
              IM_COL32(255, 80, 80, 255));
  ImGui::PopID();
}

void ruler(Timeline& tl, float x0, float width, double t_max) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImGui::SetCursorScreenPos(ImVec2(x0, p.y));
  ImGui::InvisibleButton("ruler", ImVec2(width, 18));
  const ImVec2 a(x0, p.y), b(x0 + width, p.y + 18);
  dl->AddRectFilled(a, b, IM_COL32(50, 50, 56, 255));
  const double step = t_max <= 2 ? 0.25 : t_max <= 6 ? 0.5 : t_max <= 20 ? 1.0 : 5.0;
  for (double t = 0; t <= t_max + 1e-9; t += step) {
    const float x = a.x + static_cast<float>(t / t_max) * width;
    dl->AddLine(ImVec2(x, b.y - 6), ImVec2(x, b.y), IM_COL32(160, 160, 160, 255));
    char s[16];
    std::snprintf(s, sizeof s, "%g", t);
    dl->AddText(ImVec2(x + 2, a.y + 1), IM_COL32(170, 170, 170, 255), s);
  }
  if (ImGui::IsItemActive()) {  // scrub
    tl.transport.time = std::clamp((ImGui::GetIO().MousePos.x - a.x) / width * t_max, 0.0, t_max);
    tl.transport.playing = false;
    tl.apply = true;
  }
  const float x = a.x + static_cast<float>(tl.transport.time / t_max) * width;
  dl->AddTriangleFilled(ImVec2(x - 5, a.y), ImVec2(x + 5, a.y), ImVec2(x, a.y + 8),
                        IM_COL32(255, 80, 80, 255));
}

void pose_and_presets(Session& app, Timeline& tl) {
  if (ImGui::CollapsingHeader("Head pose")) {
    for (int c = 0; c < anim::kPoseChannels; ++c) {
      const Target t{Target::Kind::Pose, c};
      ImGui::SetNextItemWidth(200);
      if (ImGui::SliderFloat(anim::pose_channel_name(static_cast<anim::PoseChannel>(c)),
                             &tl.pose[c], -30.0f, 30.0f, c < 3 ? "%+.1f deg" : "%+.1f mm"))
        tl.recorder.sample(t, tl.transport.time, tl.pose[c]);
      if (c % 3 != 2) ImGui::SameLine();
    }
  }
  if (ImGui::CollapsingHeader("Presets", ImGuiTreeNodeFlags_DefaultOpen)) {
    anim::Animation a = tl.editor.animation();
    static char name[64] = "preset";
    ImGui::SetNextItemWidth(120);
    ImGui::InputText("##name", name, sizeof name);
    ImGui::SameLine();
    auto add = [&](const std::vector<float>& v, const std::string& n) {
      a.presets.push_back({n.empty() ? "preset" : n, v});
      tl.editor.set_presets(a.presets);
      tl.preset = static_cast<int>(a.presets.size()) - 1;
    };
    if (ImGui::Button("From sliders")) add(app.params_sd(), name);
    static int training = 0;
    const int frames = static_cast<int>(app.loaded->model->frames.size());
    if (frames > 0) {
      ImGui::SameLine();
      if (ImGui::Button("From frame")) {
        const int f = std::clamp(training, 0, frames - 1);
        const Eigen::VectorXf& b = app.loaded->model->frames[f].params;
        std::vector<float> v(b.size());
        for (int k = 0; k < b.size(); ++k)
          v[k] = app.loaded->face.sd[k] > 0 ? b[k] / app.loaded->face.sd[k] : 0.0f;
        add(v, std::string(name) + " (frame " + std::to_string(f) + ")");
      }
      ImGui::SameLine();
      ImGui::SetNextItemWidth(90);
      ImGui::SliderInt("##frame", &training, 0, frames - 1, "frame %d");
    }
    for (int i = 0; i < static_cast<int>(a.presets.size()); ++i) {
      ImGui::PushID(i);
      if (ImGui::RadioButton(a.presets[i].name.c_str(), tl.preset == i)) {
        tl.preset = i;
        tl.blend = 0.0f;
      }
      ImGui::SameLine();
      if (ImGui::SmallButton("x")) {
        a.presets.erase(a.presets.begin() + i);
        tl.editor.set_presets(a.presets);
        tl.preset = -1;
        ImGui::PopID();
        break;
      }
      ImGui::PopID();
      if (i % 3 != 2 && i + 1 < static_cast<int>(a.presets.size())) ImGui::SameLine();
    }
    if (tl.preset >= 0 && tl.preset < static_cast<int>(a.presets.size())) {
      ImGui::SetNextItemWidth(240);
      if (ImGui::SliderFloat("blend toward it", &tl.blend, 0.0f, 1.0f, "%.2f")) {
        if (ImGui::IsItemActivated() || tl.blend_from.empty()) tl.blend_from = app.params_sd();
        app.frame = -1;
        app.set_params_sd(anim::blend_toward(tl.blend_from, a.presets[tl.preset], tl.blend));
      }
      if (ImGui::IsItemDeactivated()) tl.blend_from.clear();
    }
  }
}

}  // namespace

void panel_timeline(Session& app) {
  Timeline& tl = app.timeline;
  const ImVec2 d = ImGui::GetIO().DisplaySize;
  // Collapsed under the landmark editor's title bar until opened: the 3D view stays clear.
  ImGui::SetNextWindowPos(ImVec2(kLeftWidth + 10, menu_height() + 34), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(
      ImVec2(std::max(420.0f, d.x - kLeftWidth - kRightWidth - 20), d.y * 0.62f),
      ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowCollapsed(true, ImGuiCond_FirstUseEver);
  if (tl.expand) {
    ImGui::SetNextWindowCollapsed(false, ImGuiCond_Always);
    tl.expand = false;
  }
  if (!ImGui::Begin("Timeline") || !app.loaded) {
    ImGui::End();
    return;
  }
  const double duration = tl.editor.animation().duration();
  transport_row(app, tl, duration);
  key_row(app, tl);
  static char file[512] = "";
  if (file[0] == 0 && !tl.file.empty()) std::snprintf(file, sizeof file, "%s", tl.file.c_str());
  ImGui::SetNextItemWidth(-150);
  ImGui::InputTextWithHint("##file", "keys .json", file, sizeof file);
  ImGui::SameLine();
  if (ImGui::Button("Open")) try {
      app.load_keys(file);
    } catch (const std::exception& e) {
      app.report(e.what());
    }
  ImGui::SameLine();
  if (ImGui::Button("Save")) try {
      app.save_keys(file);
    } catch (const std::exception& e) {
      app.report(e.what());
    }
  if (!tl.status.empty()) ImGui::TextDisabled("%s", tl.status.c_str());

  // The lanes span the animation and a second beyond (room for new keys).
  const double t_max = std::max({1.0, duration + 1.0, tl.transport.time + 0.5});
  const float x0 = ImGui::GetCursorScreenPos().x + kLabelWidth;
  const float width = std::max(100.0f, ImGui::GetContentRegionAvail().x - kLabelWidth - 8);
  ruler(tl, x0, width, t_max);
  const float lanes_h = std::max(80.0f, ImGui::GetContentRegionAvail().y - 150);
  ImGui::BeginChild("lanes", ImVec2(0, lanes_h));
  // A lane per control curve first (the Controls tab's key buttons add
  // them; a lane's edits may change the curves, hence the copy).
  std::vector<Target> control_lanes;
  for (const anim::Curve& c : tl.editor.animation().curves)
    if (c.target.kind == Target::Kind::Control) control_lanes.push_back(c.target);
  for (const Target& t : control_lanes) lane(app, tl, t, x0, width, t_max);
  for (int k = 0; k < app.num_modes(); ++k)
    lane(app, tl, {Target::Kind::Mode, k}, x0, width, t_max);
  for (int c = 0; c < anim::kPoseChannels; ++c)
    lane(app, tl, {Target::Kind::Pose, c}, x0, width, t_max);
  ImGui::EndChild();
  pose_and_presets(app, tl);
  ImGui::End();
}

}  // namespace hf::gui
