#include "model/track/preview.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace hf::track {

cv::Scalar error_colour(float e, float t) {
  float x = t > 0 ? std::clamp(e / t, 0.0f, 1.0f) : 1.0f;
  // green (0,255,0) -> yellow (0,255,255) -> red (0,0,255), BGR
  if (x < 0.5f) return cv::Scalar(0, 255, 510 * x);
  return cv::Scalar(0, 255 * (1.0f - x) * 2.0f, 255);
}

cv::Mat draw_preview(const Tracks& t, const std::function<cv::Mat(int)>& texture,
                     const PreviewOptions& o) {
  std::vector<int> frames = o.frames;
  if (frames.empty()) {
    int n = t.num_frames;
    for (int k = 0; k < std::min(4, n); ++k)
      frames.push_back(n == 1 ? 0
                              : static_cast<int>(std::lround(k * (n - 1) /
                                                             std::max(1.0, std::min(4, n) - 1.0))));
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  }
  const int cols = std::max(1, std::min(o.columns, static_cast<int>(frames.size())));
  const int rows = (static_cast<int>(frames.size()) + cols - 1) / cols;
  const double scale =
      std::min(1.0, static_cast<double>(o.max_side) / std::max(t.image_width, t.image_height));
  // Small textures are drawn enlarged so markers stay legible.
  const double zoom =
      std::max(scale, std::min(4.0, 512.0 / std::max(t.image_width, t.image_height)));
  const int tw = static_cast<int>(std::lround(t.image_width * zoom));
  const int th = static_cast<int>(std::lround(t.image_height * zoom));
  cv::Mat sheet(rows * th, cols * tw, CV_8UC3, cv::Scalar(30, 30, 30));
  const float thr = t.max_round_trip_error;
  for (size_t k = 0; k < frames.size(); ++k) {
    const int f = std::clamp(frames[k], 0, t.num_frames - 1);
    cv::Mat tex = texture(f), tile;
    if (tex.channels() == 1) cv::cvtColor(tex, tex, cv::COLOR_GRAY2BGR);
    cv::resize(tex, tile, cv::Size(tw, th), 0, 0, zoom > 1 ? cv::INTER_NEAREST : cv::INTER_AREA);
    tile *= 0.8;  // dim a little so the markers stand out
    auto P = [&](const Eigen::Vector2f& p) {
      return cv::Point(static_cast<int>(std::lround(p.x() * zoom * 16)),
                       static_cast<int>(std::lround(p.y() * zoom * 16)));
    };
    const int shift = 4;  // sub-pixel drawing: coordinates in 1/16 px
    for (const Track& tr : t.tracks) {
      if (tr.kind == LandmarkKind::Hand) continue;
      if (tr.status == TrackStatus::Rejected) {
        cv::Point c = P(tr.px[f]);
        int d = 3 << shift;
        cv::line(tile, c - cv::Point(d, d), c + cv::Point(d, d), cv::Scalar(140, 140, 140), 1,
                 cv::LINE_AA, shift);
        cv::line(tile, c - cv::Point(d, -d), c + cv::Point(d, -d), cv::Scalar(140, 140, 140), 1,
                 cv::LINE_AA, shift);
        continue;
      }
      cv::Scalar col = error_colour(tr.error, thr);
      for (int g = std::max(1, f - o.trail + 1); g <= f; ++g)
        cv::line(tile, P(tr.px[g - 1]), P(tr.px[g]), col * 0.7, 1, cv::LINE_AA, shift);
      cv::circle(tile, P(tr.px[f]), 3 << shift, col, 1, cv::LINE_AA, shift);
    }
    for (const Track& tr : t.tracks) {
      if (tr.kind != LandmarkKind::Hand) continue;
      bool weak = std::binary_search(tr.weak_frames.begin(), tr.weak_frames.end(), f);
      cv::Scalar col = weak ? cv::Scalar(255, 0, 255) : cv::Scalar(255, 200, 0);
      for (int g = std::max(1, f - o.trail + 1); g <= f; ++g)
        cv::line(tile, P(tr.px[g - 1]), P(tr.px[g]), col * 0.7, 1, cv::LINE_AA, shift);
      cv::Point c = P(tr.px[f]);
      int d = 5 << shift;
      cv::rectangle(tile, c - cv::Point(d, d), c + cv::Point(d, d), col, tr.locked(f) ? 2 : 1,
                    cv::LINE_AA, shift);
      cv::putText(tile, tr.name, cv::Point(c.x >> shift, c.y >> shift) + cv::Point(7, -7),
                  cv::FONT_HERSHEY_PLAIN, 0.8, col, 1, cv::LINE_AA);
    }
    cv::putText(tile, "frame " + std::to_string(f), {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    tile.copyTo(
        sheet(cv::Rect(static_cast<int>(k % cols) * tw, static_cast<int>(k / cols) * th, tw, th)));
  }
  return sheet;
}

}  // namespace hf::track
