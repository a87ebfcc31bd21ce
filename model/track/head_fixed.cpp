#include "model/track/head_fixed.h"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "model/core/error.h"
#include "model/ingest/cylindrical.h"

namespace hf::track {

namespace {

constexpr int kFillPx = 12;  // holes of frame 0's scan up to twice this wide are filled

bool valid(const cv::Vec3f& v) { return !std::isnan(v[0]); }

// Fills the texels of `s` that no surface covers (NaN) within `reach` px of
// covered ones, ring by ring, with the mean of their covered 8-neighbours: a
// hole of the scan (a drop-out, a nostril) then shows the texture where the
// surface around it would put it, instead of nothing.
void fill_holes(cv::Mat& s, int reach) {
  const int W = s.cols, H = s.rows;
  cv::Mat next;
  for (int pass = 0; pass < reach; ++pass) {
    s.copyTo(next);
    bool changed = false;
    for (int y = 0; y < H; ++y) {
      cv::Vec3f* o = next.ptr<cv::Vec3f>(y);
      for (int x = 0; x < W; ++x) {
        if (valid(s.at<cv::Vec3f>(y, x))) continue;
        cv::Vec3f sum(0, 0, 0);
        int n = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= W || yy >= H || (dx == 0 && dy == 0)) continue;
            const cv::Vec3f& v = s.at<cv::Vec3f>(yy, xx);
            if (!valid(v)) continue;
            sum += v;
            ++n;
          }
        if (n >= 2) {
          o[x] = sum / static_cast<float>(n);
          changed = true;
        }
      }
    }
    std::swap(s, next);
    if (!changed) break;
  }
}

}  // namespace

HeadFixedFrames::HeadFixedFrames(const cv::Mat& texture0, const Mesh& mesh0,
                                 const Cylinder& cylinder, int max_levels)
    : cylinder_(cylinder), seq_(max_levels) {
  const cv::Size size = texture0.size();
  const ingest::CylindricalRaster r = ingest::rasterise_cylindrical(mesh0, cylinder, size);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  surface_ = cv::Mat(size, CV_32FC3, cv::Scalar(nan, nan, nan));
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      if (r.face.at<int>(y, x) >= 0) {
        const Eigen::Vector3f p = ingest::surface_point(mesh0, r, x, y);
        surface_.at<cv::Vec3f>(y, x) = cv::Vec3f(p.x(), p.y(), p.z());
      }
  fill_holes(surface_, kFillPx);
  seq_.add_frame(texture0);
  poses_.emplace_back();
}

void HeadFixedFrames::add_frame(const cv::Mat& texture, const HeadPose& pose) {
  const int f = seq_.num_frames();
  const cv::Size size = seq_.size();
  if (texture.size() != size)
    throw Error("frame " + std::to_string(f) + " is " + std::to_string(texture.cols) + "x" +
                std::to_string(texture.rows) + " but frame 0 is " + std::to_string(size.width) +
                "x" + std::to_string(size.height) +
                "; all textures of a sequence must have the same size");
  // Head-fixed texel centre (x, y) shows frame 0's point S there, which sits
  // at pose^-1 S = R^T (S - t) in frame f; its pixel in frame f's texture
  // (texel centres at +0.5 in the cylinder's convention).
  const Eigen::Matrix3f Rt = pose.R.transpose();
  cv::Mat map(size, CV_32FC2, cv::Scalar(-1e4f, -1e4f));
  for (int y = 0; y < size.height; ++y) {
    const cv::Vec3f* s = surface_.ptr<cv::Vec3f>(y);
    cv::Vec2f* m = map.ptr<cv::Vec2f>(y);
    for (int x = 0; x < size.width; ++x) {
      if (!valid(s[x])) continue;
      const Eigen::Vector3f p = Rt * (Eigen::Vector3f(s[x][0], s[x][1], s[x][2]) - pose.t);
      const Eigen::Vector2f px = cylinder_.pixel(p, size.width, size.height);
      m[x] = cv::Vec2f(px.x() - 0.5f, px.y() - 0.5f);
    }
  }
  cv::Mat grey = to_grey_u8(texture), out;
  cv::remap(grey, out, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  seq_.add_frame(out);
  poses_.push_back(pose);
}

bool HeadFixedFrames::surface_at(const Eigen::Vector2f& q, Eigen::Vector3f* p) const {
  // Bilinear over the covered corners of the texel square around q.
  const int x0 = static_cast<int>(std::floor(q.x())), y0 = static_cast<int>(std::floor(q.y()));
  const float fx = q.x() - x0, fy = q.y() - y0;
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  float wsum = 0.0f;
  for (int dy = 0; dy <= 1; ++dy)
    for (int dx = 0; dx <= 1; ++dx) {
      const int x = x0 + dx, y = y0 + dy;
      if (x < 0 || y < 0 || x >= surface_.cols || y >= surface_.rows) continue;
      const cv::Vec3f& v = surface_.at<cv::Vec3f>(y, x);
      if (!valid(v)) continue;
      const float w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) + 1e-6f;
      sum += w * Eigen::Vector3f(v[0], v[1], v[2]);
      wsum += w;
    }
  if (!(wsum > 0)) return false;
  *p = sum / wsum;
  return true;
}

Eigen::Vector2f HeadFixedFrames::to_texture(int frame, const Eigen::Vector2f& q) const {
  if (frame <= 0) return q;
  Eigen::Vector3f s;
  if (!surface_at(q, &s)) return q;
  const HeadPose& pose = poses_.at(frame);
  const Eigen::Vector3f p = pose.R.transpose() * (s - pose.t);
  return cylinder_.pixel(p, seq_.size().width, seq_.size().height) - Eigen::Vector2f(0.5f, 0.5f);
}

Eigen::Matrix2f HeadFixedFrames::jacobian(int frame, const Eigen::Vector2f& q) const {
  Eigen::Matrix2f J;
  for (int c = 0; c < 2; ++c) {
    const Eigen::Vector2f e = Eigen::Vector2f::Unit(c) * 0.5f;
    J.col(c) = to_texture(frame, q + e) - to_texture(frame, q - e);
  }
  return J;
}

Eigen::Vector2f HeadFixedFrames::to_head_fixed(int frame, const Eigen::Vector2f& p) const {
  if (frame <= 0) return p;
  // Newton's method on to_texture, its Jacobian by central differences, each
  // step halved until it brings the residual down, from two starts: p
  // itself, and where the rigid motion alone puts p (the point of p's
  // cylinder ray at the radius frame 0's surface has there, moved by the
  // pose into frame 0: within a pixel where the face moved rigidly). The
  // nearer wins. The plain fixed-point iteration this replaces diverged where
  // the head pitched far (the map's Jacobian far from the identity at the
  // face's sides: 16-138 px off in frames 28-44 of a realistic sequence).
  auto newton = [&](Eigen::Vector2f q, float* residual) {
    Eigen::Vector2f d = p - to_texture(frame, q);
    for (int it = 0; it < 20 && d.norm() >= 0.01f; ++it) {
      const Eigen::Matrix2f J = jacobian(frame, q);
      Eigen::Vector2f step = d;  // the fixed-point step where J is singular
      if (std::abs(J.determinant()) > 1e-6f) step = J.inverse() * d;
      bool better = false;
      for (int halve = 0; halve < 8 && !better; ++halve, step *= 0.5f) {
        const Eigen::Vector2f d_next = p - to_texture(frame, q + step);
        if (d_next.norm() < d.norm()) q += step, d = d_next, better = true;
      }
      if (!better) break;
    }
    *residual = d.norm();
    return q;
  };
  float best_residual = 0.0f;
  Eigen::Vector2f best = newton(p, &best_residual);
  if (Eigen::Vector3f s; best_residual >= 0.01f && surface_at(p, &s)) {
    const HeadPose& pose = poses_.at(frame);
    const cv::Size size = seq_.size();
    const float radius = std::hypot(s.x() - cylinder_.cx, s.z() - cylinder_.cz);
    const Eigen::Vector3f on_ray =
        cylinder_.point(p + Eigen::Vector2f(0.5f, 0.5f), size.width, size.height, radius);
    float residual = 0.0f;
    const Eigen::Vector2f q =
        newton(cylinder_.pixel(pose.R * on_ray + pose.t, size.width, size.height) -
                   Eigen::Vector2f(0.5f, 0.5f),
               &residual);
    if (residual < best_residual) best = q, best_residual = residual;
  }
  // Where the map kinks (under the chin, at the scan's sides) Newton can
  // stall on the way: the nearest of a grid around the best start then.
  if (best_residual >= 0.05f) {
    constexpr int kReach = 24, kStep = 2;
    Eigen::Vector2f start = best;
    float nearest = best_residual;
    for (int dy = -kReach; dy <= kReach; dy += kStep)
      for (int dx = -kReach; dx <= kReach; dx += kStep) {
        const Eigen::Vector2f q =
            best + Eigen::Vector2f(static_cast<float>(dx), static_cast<float>(dy));
        const float r = (p - to_texture(frame, q)).norm();
        if (r < nearest) nearest = r, start = q;
      }
    float residual = 0.0f;
    const Eigen::Vector2f q = newton(start, &residual);
    if (residual < best_residual) best = q;
  }
  return best;
}

}  // namespace hf::track
