#pragma once
// Where a frame's landmarks leave the face bare (issue 14 item 3), for the
// landmark editor's overlay and the tracker's own coverage rule.
//
// The face region is where a landmark's patch can lie: texels with surface
// (face_region of the texture), away from its edge by the largest
// half-template, outside mask.png (dilated by 4 px). A texel of the region is
// covered when a landmark kept in this frame, not weak, lies within `reach`
// pixels; covered only by a weak one (a frame filled from the neighbours'
// motion) when the nearest such landmark is weak; bare otherwise. The reach
// is TrackOptions::coverage_px (24 px of a 512 px texture) scaled with the
// texture.
#include <opencv2/core.hpp>

#include "model/track/tracks.h"

namespace hf::track {

// The face region from a texture's covered texels (face_region's CV_8UC1
// 255 = face), eroded by `margin` px and without the dilated `mask` (may be
// empty). CV_8UC1 255 = region.
cv::Mat patch_region(const cv::Mat& region, const cv::Mat& mask, int margin);

// The largest half-template of the tracker's parameters plus 2 px: what
// patch_region erodes by.
int patch_margin(const TrackerParams& params);

// coverage_px (given at 512 px) at a texture `width` pixels wide.
float coverage_reach(float coverage_px, int width);

enum class Cover : unsigned char { Outside = 0, Covered = 1, WeakOnly = 2, Bare = 3 };

struct CoverageMap {
  cv::Mat cover;             // CV_8UC1 of Cover values, the tracks' image size
  double bare_share = 0.0;   // fraction of the region that is bare
  double weak_share = 0.0;   // fraction covered only by weak landmarks
  float reach = 0.0f;        // px
  float farthest_px = 0.0f;  // the region's largest distance to a kept, not weak, landmark
};

// The map of `frame` for `region` (patch_region of that frame; CV_8UC1 of the
// tracks' image size). Throws hf::Error for a frame outside the tracks.
CoverageMap coverage_map(const Tracks& tracks, int frame, const cv::Mat& region, float reach);

}  // namespace hf::track
