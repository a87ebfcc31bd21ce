#include "model/pca/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace hf::pca {
namespace {

std::string fmt(double v, double step) {
  char buf[32];
  int decimals = step >= 1 ? 0 : std::min(6, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(v) < step * 1e-6 ? 0.0 : v);
  return buf;
}

void draw_panel(cv::Mat& img, const PlotPanel& p) {
  const int W = img.cols, H = img.rows;
  const int left = 80, right = 20, top = 40, bottom = 60;
  const cv::Rect area(left, top, W - left - right, H - top - bottom);
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar black(0, 0, 0), grid(225, 225, 225);

  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
  for (const auto& s : p.series)
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xlo = std::min(xlo, s.x[i]), xhi = std::max(xhi, s.x[i]);
      ylo = std::min(ylo, s.y[i]), yhi = std::max(yhi, s.y[i]);
    }
  if (!std::isfinite(xlo)) xlo = 0, xhi = 1, ylo = 0, yhi = 1;
  if (p.y_from_zero) ylo = std::min(0.0, ylo);
  if (xhi <= xlo) xhi = xlo + 1;
  if (yhi <= ylo) yhi = ylo + (ylo == 0 ? 1 : std::abs(ylo) * 0.1);
  std::vector<double> xt = nice_ticks(xlo, xhi), yt = nice_ticks(ylo, yhi);
  // Extend the y range to whole ticks so the curve sits inside the frame.
  double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  ylo = std::floor(ylo / ystep + 1e-9) * ystep;
  yhi = std::ceil(yhi / ystep - 1e-9) * ystep;
  yt = nice_ticks(ylo, yhi);
  double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1;
  auto X = [&](double x) { return area.x + (x - xlo) / (xhi - xlo) * area.width; };
  auto Y = [&](double y) { return area.y + area.height - (y - ylo) / (yhi - ylo) * area.height; };

  for (double t : yt) {
    int y = static_cast<int>(std::lround(Y(t)));
    cv::line(img, {area.x, y}, {area.x + area.width, y}, grid, 1);
    cv::line(img, {area.x - 5, y}, {area.x, y}, black, 1);
    std::string s = fmt(t, ystep);
    int base = 0;
    cv::Size ts = cv::getTextSize(s, font, 0.45, 1, &base);
    cv::putText(img, s, {area.x - 8 - ts.width, y + ts.height / 2}, font, 0.45, black, 1,
                cv::LINE_AA);
  }
  for (double t : xt) {
    int x = static_cast<int>(std::lround(X(t)));
    cv::line(img, {x, area.y}, {x, area.y + area.height}, grid, 1);
    cv::line(img, {x, area.y + area.height}, {x, area.y + area.height + 5}, black, 1);
    std::string s = fmt(t, xstep);
    int base = 0;
    cv::Size ts = cv::getTextSize(s, font, 0.45, 1, &base);
    cv::putText(img, s, {x - ts.width / 2, area.y + area.height + 8 + ts.height}, font, 0.45, black,
                1, cv::LINE_AA);
  }
  cv::rectangle(img, area, black, 1);

  for (const auto& s : p.series) {
    std::vector<cv::Point> pts;
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      pts.emplace_back(static_cast<int>(std::lround(X(s.x[i]))),
                       static_cast<int>(std::lround(Y(s.y[i]))));
    }
    if (pts.size() > 1) cv::polylines(img, pts, false, s.color, 2, cv::LINE_AA);
    for (const auto& q : pts) cv::circle(img, q, 3, s.color, cv::FILLED, cv::LINE_AA);
  }

  int base = 0;
  cv::Size ts = cv::getTextSize(p.title, font, 0.6, 1, &base);
  cv::putText(img, p.title, {(W - ts.width) / 2, 26}, font, 0.6, black, 1, cv::LINE_AA);
  ts = cv::getTextSize(p.xlabel, font, 0.5, 1, &base);
  cv::putText(img, p.xlabel, {area.x + (area.width - ts.width) / 2, H - 14}, font, 0.5, black, 1,
              cv::LINE_AA);
  // Vertical y label: draw on a strip, rotate.
  ts = cv::getTextSize(p.ylabel, font, 0.5, 1, &base);
  cv::Mat strip(ts.height + base + 6, std::max(1, ts.width + 6), CV_8UC3, cv::Scalar::all(255));
  cv::putText(strip, p.ylabel, {3, ts.height + 2}, font, 0.5, black, 1, cv::LINE_AA);
  cv::Mat rot;
  cv::rotate(strip, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
  int y0 = std::max(0, area.y + (area.height - rot.rows) / 2);
  if (rot.rows <= H - y0 && rot.cols < left) rot.copyTo(img(cv::Rect(4, y0, rot.cols, rot.rows)));

  // Legend, top right inside the frame.
  int ly = area.y + 18;
  for (const auto& s : p.series) {
    ts = cv::getTextSize(s.name, font, 0.45, 1, &base);
    int lx = area.x + area.width - ts.width - 40;
    cv::line(img, {lx, ly - 4}, {lx + 24, ly - 4}, s.color, 2, cv::LINE_AA);
    cv::putText(img, s.name, {lx + 30, ly}, font, 0.45, black, 1, cv::LINE_AA);
    ly += 20;
  }
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo)) return {lo};
  double raw = (hi - lo) / std::max(1, target);
  double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double f : {1.0, 2.0, 5.0, 10.0})
    if (f * mag >= raw) {
      step = f * mag;
      break;
    }
  std::vector<double> t;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step)
    t.push_back(v);
  return t;
}

cv::Mat draw_plot(const std::vector<PlotPanel>& panels, int panel_width, int height) {
  cv::Mat out(height, panel_width * std::max<int>(1, static_cast<int>(panels.size())), CV_8UC3,
              cv::Scalar::all(255));
  for (size_t i = 0; i < panels.size(); ++i) {
    cv::Mat roi = out(cv::Rect(static_cast<int>(i) * panel_width, 0, panel_width, height));
    draw_panel(roi, panels[i]);
  }
  return out;
}

}  // namespace hf::pca
