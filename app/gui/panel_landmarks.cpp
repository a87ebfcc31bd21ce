// The landmark editor (issue 6 item 6): the current frame's texture with its
// landmarks coloured by the tracker's confidence (locked ones ringed white,
// hand landmarks weak in the frame ringed orange, rejected ones grey); drag one to correct it
// (track::TrackEditor locks it and re-tracks the frames around), unlock to re-track, undo and redo.
// Every edit is saved at once, atomically, to the tracks file the next build reads.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "app/gui/layout.h"
#include "app/gui/panels.h"
#include "model/core/error.h"
#include "model/track/coverage.h"
#include "model/track/seed.h"
#include "model/track/track.h"

namespace hf::gui {

namespace {

ImU32 confidence_colour(float c) {
  const float t = std::clamp((c - 0.5f) / 0.5f, 0.0f, 1.0f);  // NCC 0.5 red .. 1 green
  return IM_COL32(static_cast<int>(255 * (1 - t)), static_cast<int>(220 * t + 35), 40, 255);
}

// Buttons to the previous and the next of the sorted `frames` from `frame`.
void step_buttons(const char* id, const std::vector<int>& frames, int& frame) {
  const auto next = std::upper_bound(frames.begin(), frames.end(), frame);
  const auto prev = std::lower_bound(frames.begin(), frames.end(), frame);
  ImGui::PushID(id);
  ImGui::BeginDisabled(prev == frames.begin());
  if (ImGui::ArrowButton("##prev", ImGuiDir_Left)) frame = *(prev - 1);
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(next == frames.end());
  if (ImGui::ArrowButton("##next", ImGuiDir_Right)) frame = *next;
  ImGui::EndDisabled();
  ImGui::PopID();
}

// Under the frame slider: a strip with a red tick at every frame where the
// build will leave coarse triangles turned over in the texture (click: go
// there), the previous and next such frame, and how many there are.
void fold_strip(Session& app, int num_frames) {
  LandmarkEditor& e = app.landmarks;
  update_texture_folds(app);
  if (!e.folds_note.empty()) {
    ImGui::TextDisabled("turned triangles not shown: %s", e.folds_note.c_str());
    return;
  }
  const std::vector<int>& frames = e.folds.frames;
  const float w = ImGui::GetContentRegionAvail().x - 120, h = 10;
  const ImVec2 a = ImGui::GetCursorScreenPos(), b(a.x + w, a.y + h);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(a, b, IM_COL32(40, 40, 44, 255));
  auto x_of = [&](int f) { return a.x + w * (f + 0.5f) / static_cast<float>(num_frames); };
  for (int f : frames)
    dl->AddRectFilled(ImVec2(x_of(f) - 1, a.y), ImVec2(x_of(f) + 1, b.y),
                      IM_COL32(255, 60, 60, 255));
  dl->AddRectFilled(ImVec2(x_of(e.frame) - 1, a.y - 2), ImVec2(x_of(e.frame) + 1, b.y + 2),
                    IM_COL32(230, 230, 230, 255));
  ImGui::InvisibleButton("##folds", ImVec2(w, h));
  if (ImGui::IsItemActive() && num_frames > 0)
    e.frame = std::clamp(static_cast<int>((ImGui::GetIO().MousePos.x - a.x) / w * num_frames), 0,
                         num_frames - 1);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("red: frames where the build will leave coarse triangles turned over");
  ImGui::SameLine();
  step_buttons("fold", frames, e.frame);
  if (frames.empty()) {
    ImGui::TextDisabled("no coarse triangle turns over in any frame");
  } else {
    const int here =
        e.frame < static_cast<int>(e.folds.triangles.size())
            ? static_cast<int>(e.folds.triangles[static_cast<std::size_t>(e.frame)].size())
            : 0;
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.45f, 1.0f));
    ImGui::TextWrapped(
        "%zu frame(s) with coarse triangles turned over (red) that the build cannot unfold; "
        "here %d: drag their landmarks until none is red",
        frames.size(), here);
    ImGui::PopStyleColor();
  }
}

bool weak_in(const track::Track& t, int frame) {
  return std::binary_search(t.weak_frames.begin(), t.weak_frames.end(), frame);
}

// The selected landmark's weak frames (where the tracker is unsure of it:
// it scores low or its passes part): how many, and buttons to the previous
// and next one.
void weak_frames_row(LandmarkEditor& e, const track::Track& t) {
  const std::vector<int>& w = t.weak_frames;
  step_buttons("weak", w, e.frame);
  ImGui::SameLine();
  ImGui::Text("weak (to check) in %zu of %zu frames%s", w.size(), t.px.size(),
              weak_in(t, e.frame) ? ", this one too" : "");
}

}  // namespace

void panel_landmarks(Session& app) {
  LandmarkEditor& e = app.landmarks;
  const ImVec2 d = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(370, menu_height() + 10), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(560, std::min(640.0f, d.y - 20)), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowCollapsed(true, ImGuiCond_FirstUseEver);
  if (e.expand) {
    ImGui::SetNextWindowCollapsed(false, ImGuiCond_Always);
    e.expand = false;
  }
  if (!ImGui::Begin("Landmark editor")) {
    ImGui::End();
    return;
  }
  if (!app.loaded) {
    ImGui::TextDisabled("no model");
    ImGui::End();
    return;
  }
  if (!e.editor) {
    ImGui::TextWrapped(
        "Corrects the tracked landmarks of %s by hand.",
        app.loaded->scan_dir.empty() ? "the scan" : app.loaded->scan_dir.string().c_str());
    if (ImGui::Button("Load the scan's textures and tracks")) {
      try {
        open_landmark_editor(app);
      } catch (const std::exception& ex) {
        app.report(ex.what());
      }
    }
    ImGui::End();
    return;
  }
  const track::Tracks& tracks = e.editor->tracks();
  ImGui::SetNextItemWidth(-120);
  ImGui::SliderInt("frame##lm", &e.frame, 0, tracks.num_frames - 1);
  ImGui::SameLine();
  ImGui::BeginDisabled(!e.editor->can_undo());
  if (ImGui::Button("Undo") && e.editor->undo()) save_landmarks(app);
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!e.editor->can_redo());
  if (ImGui::Button("Redo") && e.editor->redo()) save_landmarks(app);
  ImGui::EndDisabled();

  ImGui::SameLine();
  ImGui::Checkbox("bare areas", &e.show_coverage);
  fold_strip(app, tracks.num_frames);
  if (e.texture_frame != e.frame || (e.show_coverage && e.coverage_frame != e.frame) ||
      (e.show_coverage && e.coverage_edits != e.edits)) {
    cv::Mat bgr = e.folder->read_texture(e.frame), rgb;
    if (e.show_coverage) {
      try {
        update_coverage(e, bgr);
      } catch (const std::exception& ex) {
        e.show_coverage = false;
        app.report(ex.what());
      }
    }
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    if (!e.texture || e.texture->width() != rgb.cols || e.texture->height() != rgb.rows)
      e.texture =
          std::make_unique<engine::Texture>(engine::Texture::make_2d(rgb.cols, rgb.rows, GL_RGB8));
    e.texture->upload(rgb);
    e.texture_frame = e.frame;
  }
  // The texture as large as the window allows with the rows below it (the
  // selected landmark, its weak frames, the buttons) still in view.
  const float reserve = 4.5f * ImGui::GetFrameHeightWithSpacing();
  const float scale =
      std::max(0.1f, std::min(ImGui::GetContentRegionAvail().x / e.texture->width(),
                              (ImGui::GetContentRegionAvail().y - reserve) / e.texture->height()));
  const float avail = e.texture->width() * scale;
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(e.texture->id())),
               ImVec2(avail, e.texture->height() * scale));
  const bool hovered = ImGui::IsItemHovered();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  if (e.show_coverage && e.coverage_texture)
    dl->AddImage(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(e.coverage_texture->id())),
                 origin, ImVec2(origin.x + avail, origin.y + e.texture->height() * scale));
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  auto to_screen = [&](const Eigen::Vector2f& p) {
    return ImVec2(origin.x + p.x() * scale, origin.y + p.y() * scale);
  };
  // The coarse triangles the build will leave turned over here, red.
  if (e.frame < static_cast<int>(e.folds.triangles.size())) {
    const MatX3i& T = app.loaded->model->topology.triangles;
    for (int t : e.folds.triangles[static_cast<std::size_t>(e.frame)]) {
      ImVec2 c[3];
      for (int k = 0; k < 3; ++k) {
        const int i = e.folds.track_of_vertex[static_cast<std::size_t>(T(t, k))];
        c[k] = to_screen(i == e.dragging ? e.drag_pos : tracks.tracks[i].px[e.frame]);
      }
      dl->AddTriangleFilled(c[0], c[1], c[2], IM_COL32(255, 40, 40, 90));
      dl->AddTriangle(c[0], c[1], c[2], IM_COL32(255, 60, 60, 255), 1.5f);
      // Most are slivers, thin as a line: a ring says where.
      const ImVec2 m((c[0].x + c[1].x + c[2].x) / 3, (c[0].y + c[1].y + c[2].y) / 3);
      dl->AddCircle(m, 10.0f, IM_COL32(255, 60, 60, 220), 16, 1.5f);
    }
  }
  int nearest = -1;
  float best = 8.0f;  // screen pixels
  for (int i = 0; i < static_cast<int>(tracks.tracks.size()); ++i) {
    const track::Track& t = tracks.tracks[i];
    const Eigen::Vector2f p = (i == e.dragging) ? e.drag_pos : t.px[e.frame];
    const ImVec2 s = to_screen(p);
    const bool rejected = t.status == track::TrackStatus::Rejected;
    dl->AddCircleFilled(
        s, 3.5f,
        rejected ? IM_COL32(140, 140, 140, 200) : confidence_colour(t.confidence[e.frame]));
    if (t.locked(e.frame))
      dl->AddCircle(s, 6.0f, IM_COL32(255, 255, 255, 255), 12, 1.5f);
    else if (t.kind == track::LandmarkKind::Hand && weak_in(t, e.frame))
      dl->AddCircle(s, 6.0f, IM_COL32(255, 170, 0, 255), 12, 1.5f);  // to check here
    if (i == e.selected) dl->AddCircle(s, 8.0f, IM_COL32(80, 160, 255, 255), 12, 2.0f);
    const float dist = std::hypot(s.x - mouse.x, s.y - mouse.y);
    if (dist < best) {
      best = dist;
      nearest = i;
    }
  }
  if (hovered && nearest >= 0 && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    e.dragging = e.selected = nearest;
    e.drag_pos = tracks.tracks[nearest].px[e.frame];
  }
  if (e.dragging >= 0) {
    if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      e.drag_pos = Eigen::Vector2f((mouse.x - origin.x) / scale, (mouse.y - origin.y) / scale);
    } else {
      const int i = e.dragging;
      e.dragging = -1;
      try {
        landmark_drop(app, i, e.drag_pos);
      } catch (const std::exception& ex) {
        app.report(ex.what());
      }
    }
  }
  if (e.selected >= 0) {
    const track::Track& t = tracks.tracks[e.selected];
    ImGui::Text("%s (%s): confidence %.2f, tracking error %.2f px%s", t.name.c_str(),
                track::to_string(t.kind), t.confidence[e.frame],
                t.error > 0 ? t.error : t.round_trip_error,
                t.locked(e.frame) ? ", locked here" : "");
    weak_frames_row(e, t);
    ImGui::BeginDisabled(!t.locked(e.frame));
    if (ImGui::Button("Unlock and re-track")) {
      try {
        e.editor->unlock(e.selected, e.frame);
        save_landmarks(app);
      } catch (const std::exception& ex) {
        app.report(ex.what());
      }
    }
    ImGui::EndDisabled();
    ImGui::SameLine();
  }
  ImGui::BeginDisabled(e.edits == 0 || app.job != nullptr);
  if (ImGui::Button("Rebuild the model")) app.rebuild();
  ImGui::EndDisabled();
  if (e.show_coverage) ImGui::TextWrapped("%s", e.coverage_text.c_str());
  ImGui::TextDisabled("%s", e.status.c_str());
  ImGui::End();
}

}  // namespace hf::gui
