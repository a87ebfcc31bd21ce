#include "model/ingest/layout.h"

#include <array>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "model/core/cylinder.h"
#include "model/ingest/image_ops.h"
#include "model/ingest/seam.h"

namespace hf::ingest {
namespace {

// Barycentric coordinates of p in triangle t (any winding); nullopt if degenerate.
std::optional<Eigen::Vector3f> bary(const std::array<Eigen::Vector2f, 3>& t,
                                    const Eigen::Vector2f& p) {
  const Eigen::Vector2f e1 = t[1] - t[0], e2 = t[2] - t[0], d = p - t[0];
  const float det = e1.x() * e2.y() - e2.x() * e1.y();
  if (std::abs(det) < 1e-14f) return std::nullopt;
  const float b1 = (d.x() * e2.y() - e2.x() * d.y()) / det;
  const float b2 = (e1.x() * d.y() - d.x() * e1.y()) / det;
  return Eigen::Vector3f(1 - b1 - b2, b1, b2);
}

}  // namespace

std::optional<SurfaceLocation> locate_uv(const Mesh& layout, const Eigen::Vector2f& uv,
                                         float tolerance) {
  std::optional<SurfaceLocation> best;
  float best_out = std::numeric_limits<float>::infinity();
  for (int f = 0; f < layout.num_faces(); ++f) {
    const auto t = unwrapped_corner_uv(layout, f);
    for (float shift : {0.f, 1.f}) {
      const Eigen::Vector2f p(uv.x() + shift, uv.y());
      const auto b = bary(t, p);
      if (!b) continue;
      // How far outside (in UV units, roughly): the most negative coordinate
      // scaled by the triangle's size.
      const float size = std::max((t[1] - t[0]).norm(), (t[2] - t[0]).norm());
      const float out = std::max(0.f, -b->minCoeff()) * size;
      if (out < best_out) {
        best_out = out;
        best = SurfaceLocation{f, *b};
      }
    }
    if (best_out == 0.f) break;
  }
  if (!best || best_out > tolerance) return std::nullopt;
  return best;
}

Eigen::Vector2f uv_at(const Mesh& layout, const SurfaceLocation& where) {
  const auto t = unwrapped_corner_uv(layout, where.face);
  return where.bary[0] * t[0] + where.bary[1] * t[1] + where.bary[2] * t[2];
}

cv::Mat transfer_image(const Mesh& from, const cv::Mat& image, bool from_wraps, const Mesh& to,
                       cv::Size to_size) {
  CV_Assert(image.type() == CV_8UC1 || image.type() == CV_8UC3);
  CV_Assert(from.F.rows() == to.F.rows());
  cv::Mat src;
  if (image.channels() == 1)
    cv::cvtColor(image, src, cv::COLOR_GRAY2BGR);
  else
    src = image;
  cv::Mat out(to_size, CV_8UC3, cv::Scalar(0, 0, 0));
  const int W = to_size.width, H = to_size.height;
  for (int f = 0; f < to.num_faces(); ++f) {
    const auto ts = unwrapped_corner_uv(to, f);
    const auto fs = unwrapped_corner_uv(from, f);
    Eigen::Vector2f p[3];
    bool past = false;
    for (int k = 0; k < 3; ++k) {
      p[k] = uv_to_pixel(ts[k], W, H);
      past |= ts[k].x() > 1.f;
    }
    for (float dx : {0.f, -static_cast<float>(W)}) {
      if (dx != 0.f && !past) break;
      const Eigen::Vector2f o(dx, 0.f);
      rasterise_triangle(
          p[0] + o, p[1] + o, p[2] + o, W, H, [&](int x, int y, float b0, float b1, float b2) {
            const Eigen::Vector2f u = b0 * fs[0] + b1 * fs[1] + b2 * fs[2];
            const Eigen::Vector2f q = uv_to_pixel(u, src.cols, src.rows);
            const Eigen::Vector3f c =
                sample_bilinear(src, q.x(), q.y(), from_wraps ? Wrap::RepeatX : Wrap::Clamp);
            out.at<cv::Vec3b>(y, x) =
                cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                          cv::saturate_cast<uchar>(c[2]));
          });
    }
  }
  if (image.channels() == 1) cv::cvtColor(out, out, cv::COLOR_BGR2GRAY);
  return out;
}

void mask_holes(cv::Mat& mask, const cv::Mat& covered) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(covered == 0, labels, stats, centroids, 8, CV_32S);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5});
  for (int l = 1; l < n; ++l) {
    const int x = stats.at<int>(l, cv::CC_STAT_LEFT), y = stats.at<int>(l, cv::CC_STAT_TOP);
    const int w = stats.at<int>(l, cv::CC_STAT_WIDTH), h = stats.at<int>(l, cv::CC_STAT_HEIGHT);
    if (x == 0 || y == 0 || x + w == mask.cols || y + h == mask.rows) continue;
    const cv::Rect box =
        cv::Rect(x - 3, y - 3, w + 6, h + 6) & cv::Rect(0, 0, mask.cols, mask.rows);
    const cv::Mat comp = labels(box) == l;
    cv::Mat rim;
    cv::dilate(comp, rim, kernel);
    rim &= covered(box);
    const int ring = cv::countNonZero(rim);
    if (ring > 0 && cv::countNonZero(rim & mask(box)) >= ring / 4) mask(box).setTo(255, comp);
  }
}

void mark_hole_rims(cv::Mat& mask, const cv::Mat& covered) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(covered == 0, labels, stats, centroids, 8, CV_32S);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::Mat out = mask.clone();
  for (int l = 1; l < n; ++l) {
    const int x = stats.at<int>(l, cv::CC_STAT_LEFT), y = stats.at<int>(l, cv::CC_STAT_TOP);
    const int w = stats.at<int>(l, cv::CC_STAT_WIDTH), h = stats.at<int>(l, cv::CC_STAT_HEIGHT);
    if (x == 0 || y == 0 || x + w == mask.cols || y + h == mask.rows) continue;
    const cv::Rect box =
        cv::Rect(x - 2, y - 2, w + 4, h + 4) & cv::Rect(0, 0, mask.cols, mask.rows);
    const cv::Mat comp = labels(box) == l;
    const int area = cv::countNonZero(comp);
    if (cv::countNonZero(comp & mask(box)) * 2 < area) continue;
    cv::Mat rim;
    cv::dilate(comp, rim, kernel);
    rim &= covered(box);
    out(box).setTo(255, rim);
  }
  mask = out;
}

}  // namespace hf::ingest
