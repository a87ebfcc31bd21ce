#pragma once
// Where the panels sit on first use: a column on each side of the 3D view;
// and the one widget every background job shows (progress and cancel).
#include <imgui.h>

#include "app/gui/job.h"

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
