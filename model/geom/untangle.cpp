#include "model/geom/untangle.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "model/geom/surface.h"

namespace hf::geom {

int relax_folds(cv::Mat& height, const CoarseTopology& topology, const TexelMap& texel_map,
                const MatX3f& shape3d, const UntangleOptions& options) {
  CV_Assert(height.type() == CV_32FC1 && height.size() == texel_map.triangle.size());
  if (options.rounds <= 0) return 0;
  const int R = texel_map.triangle.rows, C = texel_map.triangle.cols;
  const cv::Mat& tri = texel_map.triangle;
  // Base point and ray direction of every texel inside the face.
  const CoarseSurface s = make_coarse_surface(topology, shape3d);
  cv::Mat B(R, C, CV_32FC3, cv::Scalar::all(0)), N(R, C, CV_32FC3, cv::Scalar::all(0));
  tbb::parallel_for(0, R, [&](int i) {
    for (int j = 0; j < C; ++j) {
      const int t = tri.at<int>(i, j);
      if (t < 0) continue;
      const cv::Vec3f b = texel_map.barycentric.at<cv::Vec3f>(i, j);
      Eigen::Vector3f base, n;
      base_and_normal(s, t, {b[0], b[1], b[2]}, base, n);
      B.at<cv::Vec3f>(i, j) = {base.x(), base.y(), base.z()};
      N.at<cv::Vec3f>(i, j) = {n.x(), n.y(), n.z()};
    }
  });
  auto inside = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < R && j < C && tri.at<int>(i, j) >= 0;
  };
  auto point = [&](int i, int j) {
    const cv::Vec3f b = B.at<cv::Vec3f>(i, j), n = N.at<cv::Vec3f>(i, j);
    const double h = height.at<float>(i, j);
    return Eigen::Vector3d(b[0] + h * n[0], b[1] + h * n[1], b[2] + h * n[2]);
  };
  const double cos_max =
      std::cos(static_cast<double>(options.max_bend_deg) * 3.14159265358979323846 / 180.0);
  // The finest sampling step at which the surface folds around texel (i, j),
  // 0 where it folds at none.
  auto fold_step = [&](int i, int j) {
    const Eigen::Vector3d p = point(i, j);
    for (int step : {1, 2, 4, 8}) {
      // The fan of four triangles to the east, south, west and north
      // neighbours at the step; consecutive ones share an edge.
      const int di[4] = {0, step, 0, -step}, dj[4] = {step, 0, -step, 0};
      Eigen::Vector3d q[4], n[4];
      for (int k = 0; k < 4; ++k) q[k].setZero(), n[k].setZero();
      bool ok[4], has[4];
      for (int k = 0; k < 4; ++k) {
        ok[k] = inside(i + di[k], j + dj[k]);
        if (ok[k]) q[k] = point(i + di[k], j + dj[k]) - p;
      }
      for (int k = 0; k < 4; ++k) {
        has[k] = ok[k] && ok[(k + 1) % 4];
        if (!has[k]) continue;
        n[k] = q[k].cross(q[(k + 1) % 4]);
        const double len = n[k].norm();
        has[k] = len > 0;  // a degenerate triangle bends nowhere
        if (has[k]) n[k] /= len;
      }
      for (int k = 0; k < 4; ++k) {
        const int m = (k + 1) % 4;
        if (has[k] && has[m] && n[k].dot(n[m]) < cos_max) return step;
      }
    }
    return 0;
  };
  // Texels to check: all in the first round, then only those near a texel
  // that changed (the widest fan reaches 8 texels).
  cv::Mat active = (tri >= 0);
  const cv::Mat outside = (tri < 0);
  cv::Mat folded(R, C, CV_8UC1);  // the step each texel is averaged at, 0: not folded
  const cv::Mat reach = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * 8 + 1, 2 * 8 + 1));
  int updates = 0;
  for (int round = 0; round < options.rounds; ++round) {
    folded.setTo(0);
    tbb::parallel_for(0, R, [&](int i) {
      for (int j = 0; j < C; ++j)
        if (active.at<uint8_t>(i, j) && inside(i, j))
          folded.at<uint8_t>(i, j) =
              static_cast<uint8_t>(std::min(fold_step(i, j), options.max_average_step));
    });
    const int count = cv::countNonZero(folded);
    if (count == 0) break;
    // The texels just outside the face next to a folded one move with it
    // (step 1): the bilinear samples at the face's border read them.
    const cv::Mat any = folded > 0;
    cv::Mat update;
    cv::dilate(any, update, cv::Mat());
    update &= outside;
    update /= 255;
    cv::max(update, folded, update);
    cv::Mat next = height.clone();
    tbb::parallel_for(0, R, [&](int i) {
      for (int j = 0; j < C; ++j) {
        const int st = update.at<uint8_t>(i, j);
        if (st == 0) continue;
        double sum = 0;
        int n = 0;
        // The cross of arms st texels long: the four neighbours at every
        // distance up to st (those at st alone would leave the odd and even
        // texels apart, a zigzag of their own).
        for (int d = 1; d <= st; ++d) {
          const int di[4] = {0, d, 0, -d}, dj[4] = {d, 0, -d, 0};
          for (int k = 0; k < 4; ++k) {
            const int y = i + di[k], x = j + dj[k];
            if (y >= 0 && x >= 0 && y < R && x < C) {
              sum += height.at<float>(y, x);
              ++n;
            }
          }
        }
        if (n > 0) next.at<float>(i, j) = static_cast<float>(sum / n);
      }
    });
    height = next;
    updates += count;
    cv::dilate(any, active, reach);
  }
  return updates;
}

}  // namespace hf::geom
