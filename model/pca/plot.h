#pragma once
// Line plots drawn with OpenCV for the evaluation curves (heightface-cli eval):
// axes with "nice" ticks, tick labels, axis labels, a title and a legend.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace hf::pca {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;       // same length; non-finite points are skipped
  cv::Scalar color{200, 80, 30};  // BGR
};

struct PlotPanel {
  std::string title, xlabel, ylabel;
  std::vector<PlotSeries> series;
  bool y_from_zero = true;  // y axis starts at 0 (else at the data's minimum)
};

// Panels side by side, each panel_width x height pixels; CV_8UC3, white background.
cv::Mat draw_plot(const std::vector<PlotPanel>& panels, int panel_width = 640, int height = 480);

// Ticks for [lo, hi]: about `target` round values (1, 2 or 5 times a power of ten).
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

}  // namespace hf::pca
