#include "model/geom/warp.h"

#include <tbb/parallel_for.h>

#include <opencv2/imgproc.hpp>

#include "model/core/error.h"
#include "model/geom/coarse.h"

namespace hf::geom {

namespace {
constexpr float kOutside = -1e6f;

// Remap coordinates (OpenCV: pixel centres on integers) for every texel of a
// TexelMap over the triangles with corner positions `to`.
cv::Mat remap_coords(const TexelMap& map, const MatX3i& T, const MatX2f& to) {
  const int R = map.triangle.rows, C = map.triangle.cols;
  cv::Mat out(R, C, CV_32FC2);
  tbb::parallel_for(0, R, [&](int i) {
    const int* tri = map.triangle.ptr<int>(i);
    const cv::Vec3f* bar = map.barycentric.ptr<cv::Vec3f>(i);
    cv::Vec2f* o = out.ptr<cv::Vec2f>(i);
    for (int j = 0; j < C; ++j) {
      const int t = tri[j];
      if (t < 0) {
        o[j] = cv::Vec2f(kOutside, kOutside);
        continue;
      }
      float x = 0, y = 0;
      for (int k = 0; k < 3; ++k) {
        x += bar[j][k] * to(T(t, k), 0);
        y += bar[j][k] * to(T(t, k), 1);
      }
      o[j] = cv::Vec2f(x - 0.5f, y - 0.5f);
    }
  });
  return out;
}
}  // namespace

cv::Mat source_pixel_map(const TexelMap& texel_map, const CoarseTopology& topology,
                         const MatX2f& px) {
  if (px.rows() != topology.num_landmarks())
    throw Error("texture warp: " + std::to_string(px.rows()) +
                " landmark positions for a topology of " +
                std::to_string(topology.num_landmarks()) + ".");
  cv::Mat m = remap_coords(texel_map, topology.triangles, px);
  // Back to the pixel convention (centres at +0.5), outside kept as marker.
  for (int i = 0; i < m.rows; ++i) {
    cv::Vec2f* r = m.ptr<cv::Vec2f>(i);
    for (int j = 0; j < m.cols; ++j)
      if (r[j][0] != kOutside) r[j] += cv::Vec2f(0.5f, 0.5f);
  }
  return m;
}

cv::Mat warp_to_mean(const cv::Mat& texture, const TexelMap& texel_map,
                     const CoarseTopology& topology, const MatX2f& px) {
  if (texture.empty()) throw Error("texture warp: the frame has no texture.");
  if (px.rows() != topology.num_landmarks())
    throw Error("texture warp: " + std::to_string(px.rows()) +
                " landmark positions for a topology of " +
                std::to_string(topology.num_landmarks()) + ".");
  cv::Mat map = remap_coords(texel_map, topology.triangles, px);
  cv::Mat warped;
  cv::remap(texture, warped, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar::all(0));
  cv::Mat out;
  const double scale =
      texture.depth() == CV_8U ? 1.0 / 255.0 : (texture.depth() == CV_16U ? 1.0 / 65535.0 : 1.0);
  warped.convertTo(out, CV_MAKETYPE(CV_32F, texture.channels()), scale);
  return out;
}

cv::Mat warp_from_mean(const cv::Mat& mean_image, const CoarseTopology& topology, const MatX2f& px,
                       cv::Size out_size) {
  if (px.rows() != topology.num_landmarks())
    throw Error("inverse texture warp: " + std::to_string(px.rows()) +
                " landmark positions for a topology of " +
                std::to_string(topology.num_landmarks()) + ".");
  TexelMap frame_map = rasterise_triangles(topology.triangles, px, out_size.width, out_size.height);
  cv::Mat map = remap_coords(frame_map, topology.triangles, topology.mean_img);
  cv::Mat out;
  cv::remap(mean_image, out, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar::all(0));
  return out;
}

}  // namespace hf::geom
