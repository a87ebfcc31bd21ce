#pragma once
// Where the panels sit on first use: a column on each side of the 3D view;
// and the one widget every background job shows (progress and cancel).
#include <imgui.h>

#include <algorithm>

#include "app/session/session.h"

namespace hf::gui {

inline constexpr float kLeftWidth = 360.0f;
inline constexpr float kRightWidth = 330.0f;

// Height of the main menu bar above the columns.
inline float menu_height() { return ImGui::GetFrameHeight(); }

// Places the next window in the left (or right) column, from y0 to y1 as
// fractions of the display height below the menu bar.
inline void place(bool left, float y0, float y1) {
  const ImVec2 d = ImGui::GetIO().DisplaySize;
  const float w = left ? kLeftWidth : kRightWidth;
  const float top = menu_height(), h = d.y - top;
  ImGui::SetNextWindowPos(ImVec2(left ? 0.0f : d.x - w, top + h * y0), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(w, h * (y1 - y0)), ImGuiCond_FirstUseEver);
}

// The 3D view between the columns (the whole window without panels), in
// framebuffer pixels (fb_width x fb_height; ImGui's display may be scaled),
// into app.viewport for the draw.
inline void layout_viewport(Session& app, int fb_width, int fb_height, bool panels = true) {
  const float sx = fb_width / std::max(ImGui::GetIO().DisplaySize.x, 1.0f);
  const int x0 = panels ? static_cast<int>(kLeftWidth * sx) : 0,
            x1 = fb_width - (panels ? static_cast<int>(kRightWidth * sx) : 0);
  app.viewport[0] = x0;
  app.viewport[1] = 0;
  app.viewport[2] = std::max(x1 - x0, 1);
  app.viewport[3] = std::max(fb_height, 1);
}

// A running job's stage and fraction as a progress bar, and its Cancel button.
template <class JobT>
void job_progress(JobT& job) {
  const JobStatus st = job.status();
  ImGui::ProgressBar(static_cast<float>(st.fraction), ImVec2(-1, 0), st.stage.c_str());
  if (job.cancelling())
    ImGui::TextDisabled("cancelling...");
  else if (ImGui::Button("Cancel", ImVec2(120, 0)))
    job.cancel();
}

}  // namespace hf::gui
