#include "model/geom/mask.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "model/core/error.h"
#include "model/geom/height_process.h"
#include "model/geom/warp.h"

namespace hf::geom {

cv::Mat carry_mask(const cv::Mat& mask_frame0, const TexelMap& texel_map,
                   const CoarseTopology& topology, const MatX2f& px0) {
  if (mask_frame0.empty()) return {};
  cv::Mat m;
  if (mask_frame0.channels() == 3)
    cv::cvtColor(mask_frame0, m, cv::COLOR_BGR2GRAY);
  else
    m = mask_frame0;
  cv::Mat binary = m > 0;                                      // 255 / 0 whatever the depth
  cv::Mat f = warp_to_mean(binary, texel_map, topology, px0);  // [0, 1]
  cv::Mat out = (f >= 0.5f) & (texel_map.triangle >= 0);
  return out;
}

std::vector<MaskRegion> mask_regions(const cv::Mat& mask, const TexelMap& texel_map,
                                     int min_texels) {
  std::vector<MaskRegion> regions;
  if (mask.empty()) return regions;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask > 0, labels, stats, centroids, 8, CV_32S);
  for (int k = 1; k < n; ++k) {
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area < min_texels) continue;
    MaskRegion r;
    r.pixels = labels == k;
    r.centre = Eigen::Vector2f(static_cast<float>(centroids.at<double>(k, 0)) + 0.5f,
                               static_cast<float>(centroids.at<double>(k, 1)) + 0.5f);
    r.radius = std::sqrt(area / std::numbers::pi_v<float>);
    r.box = cv::Rect(stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                     stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT));
    r.kind = MaskRegionKind::Eye;
    regions.push_back(std::move(r));
  }
  if (regions.empty()) return regions;
  auto lowest = std::max_element(
      regions.begin(), regions.end(),
      [](const MaskRegion& a, const MaskRegion& b) { return a.centre.y() < b.centre.y(); });
  if (regions.size() >= 3) {
    lowest->kind = MaskRegionKind::Mouth;
  } else if (regions.size() == 2) {
    Eigen::Vector2f d = regions[1].centre - regions[0].centre;
    if (std::abs(d.y()) >= std::abs(d.x())) lowest->kind = MaskRegionKind::Mouth;
  } else {
    cv::Rect face = cv::boundingRect(texel_map.triangle >= 0);
    if (regions[0].centre.y() > face.y + 0.5f * face.height)
      regions[0].kind = MaskRegionKind::Mouth;
  }
  return regions;
}

namespace {

float smoothstep(float e0, float e1, float x) {
  float t = std::clamp((x - e0) / std::max(e1 - e0, 1e-6f), 0.f, 1.f);
  return t * t * (3 - 2 * t);
}

// The region's values replaced by the membrane over its border (the lids, the lips).
void fill_region(cv::Mat& image, const cv::Mat& region) {
  if (image.channels() == 1) {
    harmonic_fill(image, region);
    return;
  }
  std::vector<cv::Mat> ch;
  cv::split(image, ch);
  for (auto& c : ch) harmonic_fill(c, region);
  cv::merge(ch, image);
}

}  // namespace

void substitute_masked(cv::Mat& height, cv::Mat& texture, const std::vector<MaskRegion>& regions,
                       float mm_per_texel, const SubstituteOptions& o) {
  substitute_masked(height, texture, regions, Eigen::Vector2f(mm_per_texel, mm_per_texel), o);
}

void substitute_masked(cv::Mat& height, cv::Mat& texture, const std::vector<MaskRegion>& regions,
                       const Eigen::Vector2f& mm_xy, const SubstituteOptions& o) {
  if (!height.empty()) CV_Assert(height.type() == CV_32FC1);
  if (!texture.empty()) CV_Assert(texture.type() == CV_32FC3);
  for (const MaskRegion& r : regions) {
    // Distance (texels) from the region's border, inward.
    cv::Mat dist;
    cv::Mat padded;
    cv::copyMakeBorder(r.pixels, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::distanceTransform(padded, dist, cv::DIST_L2, 3);
    dist = dist(cv::Rect(1, 1, r.pixels.cols, r.pixels.rows)).clone();
    if (!height.empty()) fill_region(height, r.pixels);
    if (!texture.empty()) fill_region(texture, r.pixels);
    // Equivalent radius in mm (area scales by sx * sy).
    const float r0_mm = r.radius * std::sqrt(mm_xy.x() * mm_xy.y());
    const float Rb = std::max(o.eyeball_radius_mm, r0_mm * 1.01f);
    const float cap0 = std::sqrt(Rb * Rb - r0_mm * r0_mm);
    // Ramps from the border, in mm (texels to mm by the mean scale), no
    // steeper than max_slope: smoothstep's steepest slope is 1.5 / width.
    const float mm = std::sqrt(mm_xy.x() * mm_xy.y());
    const float slope = std::max(o.max_slope, 1e-3f);
    const float mouth_ramp_mm = std::max(o.mouth_ramp_px * mm, 1.5f * o.mouth_depth_mm / slope);
    const float eye_ramp_mm = 1.5f * (Rb - cap0) / slope;
    for (int y = r.box.y; y < r.box.y + r.box.height; ++y)
      for (int x = r.box.x; x < r.box.x + r.box.width; ++x) {
        if (!r.pixels.at<uint8_t>(y, x)) continue;
        const float d = dist.at<float>(y, x);
        if (r.kind == MaskRegionKind::Mouth) {
          const float s = smoothstep(0.f, o.mouth_ramp_px, d);
          if (!height.empty())
            height.at<float>(y, x) -= o.mouth_depth_mm * smoothstep(0.f, mouth_ramp_mm, d * mm);
          if (!texture.empty()) {
            cv::Vec3f& t = texture.at<cv::Vec3f>(y, x);
            t = (1 - s) * t * 0.5f + s * o.mouth_colour;
          }
        } else {
          const Eigen::Vector2f off =
              (Eigen::Vector2f(x + 0.5f, y + 0.5f) - r.centre).cwiseProduct(mm_xy);
          const float rr_mm = off.norm();
          const float r_mm = std::min(rr_mm, Rb);
          if (!height.empty())
            height.at<float>(y, x) += std::max(0.f, std::sqrt(Rb * Rb - r_mm * r_mm) - cap0) *
                                      smoothstep(0.f, eye_ramp_mm, d * mm);
          if (!texture.empty()) {
            const float rn = rr_mm / std::max(r0_mm, 1e-3f);  // 0 at the centre, ~1 at the lids
            const float aa = 1.f / std::max(r.radius, 1.f);   // about one texel of antialiasing
            const float in_iris = 1 - smoothstep(o.iris_fraction - aa, o.iris_fraction + aa, rn);
            const float in_pupil = 1 - smoothstep(o.pupil_fraction - aa, o.pupil_fraction + aa, rn);
            cv::Vec3f c = o.sclera_colour * (1 - in_iris) + o.iris_colour * (in_iris - in_pupil) +
                          o.pupil_colour * in_pupil;
            const float shade = 0.55f + 0.45f * smoothstep(0.f, o.lid_shadow_px, d);
            texture.at<cv::Vec3f>(y, x) = c * shade;
          }
        }
      }
  }
}

cv::Mat background_texels(const cv::Mat& texture) {
  cv::Mat tex;
  if (texture.channels() == 1)
    cv::cvtColor(texture, tex, cv::COLOR_GRAY2BGR);
  else if (texture.channels() == 4)
    cv::cvtColor(texture, tex, cv::COLOR_BGRA2BGR);
  else
    tex = texture;
  CV_Assert(tex.type() == CV_8UC3);
  // The background colour: the median of the border pixels (generators and
  // scanners fill texels no surface projects to with one flat colour, black
  // or near black). When the border is not mostly that one colour, the
  // texture has no background and all of it is face.
  std::vector<cv::Vec3b> border;
  for (int x = 0; x < tex.cols; ++x)
    border.push_back(tex.at<cv::Vec3b>(0, x)), border.push_back(tex.at<cv::Vec3b>(tex.rows - 1, x));
  for (int y = 0; y < tex.rows; ++y)
    border.push_back(tex.at<cv::Vec3b>(y, 0)), border.push_back(tex.at<cv::Vec3b>(y, tex.cols - 1));
  cv::Vec3b bg;
  for (int c = 0; c < 3; ++c) {
    std::vector<uchar> v;
    for (const auto& p : border) v.push_back(p[c]);
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    bg[c] = v[v.size() / 2];
  }
  auto is_bg = [&](const cv::Vec3b& p) {
    return std::abs(p[0] - bg[0]) <= 2 && std::abs(p[1] - bg[1]) <= 2 &&
           std::abs(p[2] - bg[2]) <= 2;
  };
  size_t on_bg = std::count_if(border.begin(), border.end(), is_bg);
  if (on_bg * 2 < border.size()) return cv::Mat();
  cv::Mat m(tex.size(), CV_8UC1);
  for (int y = 0; y < tex.rows; ++y)
    for (int x = 0; x < tex.cols; ++x) m.at<uchar>(y, x) = is_bg(tex.at<cv::Vec3b>(y, x)) ? 255 : 0;
  return m;
}

cv::Mat face_region(const cv::Mat& texture) {
  cv::Mat m = background_texels(texture);
  if (m.empty()) return cv::Mat(texture.size(), CV_8UC1, cv::Scalar(255));
  m = ~m;
  auto k = [](int r) {
    return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
  };
  cv::morphologyEx(m, m, cv::MORPH_CLOSE, k(2));
  cv::morphologyEx(m, m, cv::MORPH_OPEN, k(2));
  return m;
}

}  // namespace hf::geom
