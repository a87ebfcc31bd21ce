#include "model/track/coverage.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "model/core/error.h"

namespace hf::track {

cv::Mat patch_region(const cv::Mat& face, const cv::Mat& mask, int margin) {
  CV_Assert(face.type() == CV_8UC1);
  cv::Mat region = face.clone();
  cv::rectangle(region, cv::Rect(0, 0, region.cols, region.rows), cv::Scalar(0), 1);
  cv::erode(region, region,
            cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * margin + 1, 2 * margin + 1)));
  if (!mask.empty()) {
    CV_Assert(mask.size() == face.size() && mask.type() == CV_8UC1);
    cv::Mat m;
    cv::dilate(mask, m, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(9, 9)));
    region.setTo(0, m);
  }
  return region;
}

int patch_margin(const TrackerParams& params) { return params.template_size / 2 + 2; }

float coverage_reach(float coverage_px, int width) {
  return coverage_px * static_cast<float>(width) / 512.0f;
}

CoverageMap coverage_map(const Tracks& tracks, int frame, const cv::Mat& region, float reach) {
  if (frame < 0 || frame >= tracks.num_frames)
    throw Error("coverage: no frame " + std::to_string(frame) + " in the tracks (" +
                std::to_string(tracks.num_frames) + " frames)");
  const cv::Size size(tracks.image_width, tracks.image_height);
  CV_Assert(region.size() == size && region.type() == CV_8UC1);
  // Distance to the nearest kept landmark that is sure in this frame, and to
  // the nearest kept one at all.
  cv::Mat sure(size, CV_8UC1, cv::Scalar(255)), any(size, CV_8UC1, cv::Scalar(255));
  for (const Track& t : tracks.tracks) {
    if (t.status != TrackStatus::Kept || frame >= static_cast<int>(t.px.size())) continue;
    const cv::Point p(cvRound(t.px[frame].x()), cvRound(t.px[frame].y()));
    if (p.x < 0 || p.y < 0 || p.x >= size.width || p.y >= size.height) continue;
    any.at<uchar>(p) = 0;
    if (!std::binary_search(t.weak_frames.begin(), t.weak_frames.end(), frame))
      sure.at<uchar>(p) = 0;
  }
  cv::Mat d_sure, d_any;
  cv::distanceTransform(sure, d_sure, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::distanceTransform(any, d_any, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  CoverageMap m;
  m.reach = reach;
  m.cover = cv::Mat(size, CV_8UC1, cv::Scalar(static_cast<int>(Cover::Outside)));
  long inside = 0, bare = 0, weak = 0;
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      if (!region.at<uchar>(y, x)) continue;
      ++inside;
      const float ds = d_sure.at<float>(y, x), da = d_any.at<float>(y, x);
      m.farthest_px = std::max(m.farthest_px, ds);
      Cover c = Cover::Covered;
      if (ds > reach) c = da <= reach ? Cover::WeakOnly : Cover::Bare;
      bare += c == Cover::Bare;
      weak += c == Cover::WeakOnly;
      m.cover.at<uchar>(y, x) = static_cast<uchar>(c);
    }
  if (inside) {
    m.bare_share = static_cast<double>(bare) / inside;
    m.weak_share = static_cast<double>(weak) / inside;
  }
  return m;
}

}  // namespace hf::track
