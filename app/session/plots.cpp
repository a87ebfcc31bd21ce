// What the plots show, computed without drawing (the Plots window: app/gui/panel_plots.cpp).
#include <algorithm>
#include <cmath>

#include "app/session/session.h"

namespace hf::gui {

float round_trip_range(const std::vector<float>& errors, float threshold) {
  float hi = 2.0f * std::max(threshold, 1e-3f);
  for (float e : errors) hi = std::max(hi, e);
  return std::min(hi, 4.0f * std::max(threshold, 1e-3f));  // far outliers share the last bin
}

std::vector<int> round_trip_histogram(const std::vector<float>& errors, float threshold, int bins) {
  std::vector<int> h(static_cast<size_t>(std::max(bins, 1)), 0);
  const float hi = round_trip_range(errors, threshold);
  for (float e : errors) {
    const int b =
        static_cast<int>(std::floor(std::max(e, 0.0f) / hi * static_cast<float>(h.size())));
    ++h[static_cast<size_t>(std::clamp(b, 0, static_cast<int>(h.size()) - 1))];
  }
  return h;
}

}  // namespace hf::gui
