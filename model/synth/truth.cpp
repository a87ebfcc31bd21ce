// Ground-truth material points (truth.h).
#include "model/synth/truth.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "model/synth/random.h"
#include "model/synth/scanner.h"

namespace hf::synth {

Eigen::Vector3f surface_point(const MatX3i& F, const MatX3f& V, const SurfacePoint& s) {
  return s.bary[0] * V.row(F(s.tri, 0)).transpose() + s.bary[1] * V.row(F(s.tri, 1)).transpose() +
         s.bary[2] * V.row(F(s.tri, 2)).transpose();
}

std::vector<SurfacePoint> select_material_points(const Head& head, int count, std::uint64_t seed) {
  Rng rng(mix64(seed, 0x707473ull));  // "pts"
  const Anatomy& an = head.anatomy;
  // Candidates: area-weighted random points of the face's skin.
  std::vector<double> cum;
  std::vector<int> tris;
  double total = 0.0;
  for (int f = 0; f < head.F.rows(); ++f) {
    if (head.kind[f] != TriangleKind::Skin) continue;
    Eigen::Vector3f a = head.V.row(head.F(f, 0)), b = head.V.row(head.F(f, 1)),
                    c = head.V.row(head.F(f, 2));
    total += 0.5 * (b - a).cross(c - a).norm();
    cum.push_back(total);
    tris.push_back(f);
  }
  std::vector<SurfacePoint> cand;
  std::vector<Eigen::Vector3f> cpos;
  const int want = count * 25;
  for (int tries = 0; tries < want * 4 && static_cast<int>(cand.size()) < want; ++tries) {
    double t = rng.uniform() * total;
    int i = static_cast<int>(std::lower_bound(cum.begin(), cum.end(), t) - cum.begin());
    i = std::min(i, static_cast<int>(tris.size()) - 1);
    float r1 = static_cast<float>(rng.uniform()), r2 = static_cast<float>(rng.uniform());
    if (r1 + r2 > 1.f) {
      r1 = 1.f - r1;
      r2 = 1.f - r2;
    }
    SurfacePoint s{tris[i], Eigen::Vector3f(1.f - r1 - r2, r1, r2)};
    Eigen::Vector3f p = head.point(s);
    Eigen::Vector3f n =
        (s.bary[0] * head.N.row(head.F(s.tri, 0)) + s.bary[1] * head.N.row(head.F(s.tri, 1)) +
         s.bary[2] * head.N.row(head.F(s.tri, 2)))
            .normalized();
    float theta = std::abs(std::atan2(p.x(), p.z())) * 180.f / std::numbers::pi_v<float>;
    if (theta > 65.f || p.y() < an.chin_y - 12.f || p.y() > 80.f) continue;
    if (n.z() < 0.35f) continue;  // nostrils, under the nose and chin
    if (is_eye_hole(an, p)) continue;
    float yl = polyline_y_at(an.lip_line, p.x());
    if (std::abs(p.x() - an.mouth_center.x()) < an.mouth_half_width + 2.f &&
        std::abs(p.y() - yl) < 2.5f)
      continue;
    cand.push_back(s);
    cpos.push_back(p);
  }
  // Farthest-point sampling from the nose tip outward.
  std::vector<SurfacePoint> out;
  if (cand.empty()) return out;
  std::vector<float> d(cand.size(), std::numeric_limits<float>::max());
  int next = 0;
  for (size_t i = 0; i < cand.size(); ++i)
    if ((cpos[i] - an.nose_tip).squaredNorm() < (cpos[next] - an.nose_tip).squaredNorm())
      next = static_cast<int>(i);
  for (int k = 0; k < count && k < static_cast<int>(cand.size()); ++k) {
    out.push_back(cand[next]);
    int best = 0;
    for (size_t i = 0; i < cand.size(); ++i) {
      d[i] = std::min(d[i], (cpos[i] - cpos[next]).squaredNorm());
      if (d[i] > d[best]) best = static_cast<int>(i);
    }
    next = best;
  }
  return out;
}

bool point_facing(const Head& head, const MatX3f& V, const MatX3f& N, const CylRaster& r,
                  const SurfacePoint& s) {
  Eigen::Vector3f p = surface_point(head.F, V, s);
  Eigen::Vector2f q = head.cylinder.pixel(p, r.width, r.height);
  if (!(q.x() >= 0 && q.y() >= 0 && q.x() < r.width && q.y() < r.height)) return false;
  Eigen::Vector3f n = (s.bary[0] * N.row(head.F(s.tri, 0)) + s.bary[1] * N.row(head.F(s.tri, 1)) +
                       s.bary[2] * N.row(head.F(s.tri, 2)))
                          .normalized();
  Eigen::Vector2f radial(p.x() - head.cylinder.cx, p.z() - head.cylinder.cz);
  radial.normalize();
  return n.x() * radial.x() + n.z() * radial.y() >= 0.05f;
}

bool point_visible(const Head& head, const MatX3f& V, const MatX3f& N, const CylRaster& r,
                   const SurfacePoint& s) {
  Eigen::Vector3f p = surface_point(head.F, V, s);
  Eigen::Vector2f q = head.cylinder.pixel(p, r.width, r.height);
  int col = static_cast<int>(std::floor(q.x())), row = static_cast<int>(std::floor(q.y()));
  if (col < 0 || row < 0 || col >= r.width || row >= r.height) return false;
  Eigen::Vector3f n = (s.bary[0] * N.row(head.F(s.tri, 0)) + s.bary[1] * N.row(head.F(s.tri, 1)) +
                       s.bary[2] * N.row(head.F(s.tri, 2)))
                          .normalized();
  Eigen::Vector2f radial(p.x() - head.cylinder.cx, p.z() - head.cylinder.cz);
  radial.normalize();
  if (n.x() * radial.x() + n.z() * radial.y() < 0.05f) return false;  // seen edge-on or from behind
  int f = r.at(col, row);
  if (f < 0 || head.kind[f] != TriangleKind::Skin) return false;
  if (f == s.tri) return true;
  // Another triangle covers the pixel's centre: the same sheet of skin if its
  // plane passes through the point's radius (an occluder is millimetres out).
  Eigen::Vector3f b = raster_bary(r, head.F, f, q);
  float rad_there = 0.f;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3f v = V.row(head.F(f, k));
    rad_there += b[k] * std::hypot(v.x() - head.cylinder.cx, v.z() - head.cylinder.cz);
  }
  float rad = std::hypot(p.x() - head.cylinder.cx, p.z() - head.cylinder.cz);
  return rad_there - rad < 0.3f;
}

}  // namespace hf::synth
