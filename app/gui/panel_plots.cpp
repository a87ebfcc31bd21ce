// Plots with ImGui's own widgets: the eigenvalue spectrum (share of the
// variance per mode, and cumulative), the per-frame reconstruction error
// (the residual the kept modes leave), the histogram of the tracks'
// round-trip errors, and the frame time.
#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "app/gui/layout.h"
#include "app/gui/panels.h"

namespace hf::gui {

void panel_plots(Session& app) {
  place(false, 0.58f, 1.0f);
  ImGui::Begin("Plots");
  if (!app.loaded) {
    ImGui::TextDisabled("no model");
    ImGui::End();
    return;
  }
  const auto& m = *app.loaded->model;
  const Eigen::VectorXd& ev = m.all_eigenvalues.size() ? m.all_eigenvalues : m.eigenvalues;
  const double total = ev.sum();
  if (ev.size() > 0 && total > 0) {
    std::vector<float> share(static_cast<size_t>(ev.size())), cum(share.size());
    double acc = 0;
    for (Eigen::Index i = 0; i < ev.size(); ++i) {
      share[i] = static_cast<float>(100.0 * ev[i] / total);
      acc += ev[i];
      cum[i] = static_cast<float>(100.0 * acc / total);
    }
    const float w = ImGui::GetContentRegionAvail().x;
    char over[64];
    std::snprintf(over, sizeof over, "mode 1: %.1f%%", share[0]);
    ImGui::PlotHistogram("##spectrum", share.data(), static_cast<int>(share.size()), 0, over, 0.0f,
                         share[0] * 1.05f, ImVec2(w, 56));
    std::snprintf(over, sizeof over, "%d modes kept: %.1f%% of the variance", m.num_modes(),
                  m.num_modes() > 0 ? cum[std::min<size_t>(m.num_modes(), cum.size()) - 1] : 0.0f);
    ImGui::PlotLines("##cumulative", cum.data(), static_cast<int>(cum.size()), 0, over, 0.0f,
                     100.0f, ImVec2(w, 34));
    ImGui::TextDisabled("eigenvalue spectrum (%%), cumulative");
  }
  if (!m.frames.empty()) {
    std::vector<float> err;
    float hi = 0;
    for (const auto& f : m.frames) {
      err.push_back(static_cast<float>(f.residual));
      hi = std::max(hi, err.back());
    }
    char over[64];
    std::snprintf(over, sizeof over, "max %.3g", hi);
    ImGui::PlotLines("##residual", err.data(), static_cast<int>(err.size()), 0, over, 0.0f,
                     hi * 1.1f + 1e-9f, ImVec2(ImGui::GetContentRegionAvail().x, 44));
    ImGui::TextDisabled("per-frame reconstruction error (weighted residual)");
  }
  if (!app.round_trip.errors.empty()) {
    // Histogram of the round-trip tracking errors: 24 bins from 0 to twice
    // the rejection threshold (or the largest error); the last bin holds the
    // rest. The threshold is marked.
    const auto& rt = app.round_trip;
    const std::vector<int> bins = round_trip_histogram(rt.errors, rt.threshold, kRoundTripBins);
    const float hi_px = round_trip_range(rt.errors, rt.threshold);
    std::vector<float> counts(bins.begin(), bins.end());
    const float top = *std::max_element(counts.begin(), counts.end());
    char over[96];
    std::snprintf(over, sizeof over, "%zu %s, %d rejected (> %.2f px)", rt.errors.size(),
                  rt.all_candidates ? "candidates" : "tracks", rt.rejected, rt.threshold);
    const ImVec2 at = ImGui::GetCursorScreenPos();
    const float w = ImGui::GetContentRegionAvail().x;
    ImGui::PlotHistogram("##roundtrip", counts.data(), static_cast<int>(counts.size()), 0, over,
                         0.0f, top * 1.25f + 1e-6f, ImVec2(w, 60));
    const float x = at.x + w * std::min(rt.threshold / hi_px, 1.0f);
    ImGui::GetWindowDrawList()->AddLine(ImVec2(x, at.y), ImVec2(x, at.y + 60),
                                        IM_COL32(255, 80, 60, 255), 1.5f);
    ImGui::TextDisabled(
        "tracking error (forward-backward and warp checks), 0 .. %.2f px (red: threshold)", hi_px);
  }
  if (!app.timing.frame_ms.empty()) {
    ImGui::PlotLines("##frametime", app.timing.frame_ms.data(),
                     static_cast<int>(app.timing.frame_ms.size()),
                     static_cast<int>(app.timing.frame_ms_next), "frame time (ms)", 0.0f, 50.0f,
                     ImVec2(ImGui::GetContentRegionAvail().x, 30));
  }
  ImGui::End();
}

}  // namespace hf::gui
