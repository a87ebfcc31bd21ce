// The simulated scanner (scanner.h).
#include "model/synth/scanner.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "model/synth/random.h"

namespace hf::synth {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// Smooth 2D value noise in [0, 1] on a lattice of `cell` pixels.
float value_noise2(std::uint64_t seed, float x, float y) {
  float fx = std::floor(x), fy = std::floor(y);
  int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  float u = x - fx, v = y - fy;
  u = u * u * (3 - 2 * u);
  v = v * v * (3 - 2 * v);
  float a = hash01(seed, ix, iy, 0), b = hash01(seed, ix + 1, iy, 0);
  float c = hash01(seed, ix, iy + 1, 0), d = hash01(seed, ix + 1, iy + 1, 0);
  return (a + u * (b - a)) + v * ((c + u * (d - c)) - (a + u * (b - a)));
}

// The three cameras of the rig: straight ahead and 45 degrees to each side,
// slightly below eye level looking up a little.
const Eigen::Vector3f kCameras[3] = {
    Eigen::Vector3f(0.f, 0.1f, 1.f).normalized(),
    Eigen::Vector3f(std::sin(kPi / 4), 0.1f, std::cos(kPi / 4)).normalized(),
    Eigen::Vector3f(-std::sin(kPi / 4), 0.1f, std::cos(kPi / 4)).normalized()};
constexpr float kMinCosView = 0.2f;  // a camera sees surface within ~78 degrees of its axis

struct Sample {
  int tri = -1;
  Eigen::Vector3f bary;
};

}  // namespace

bool is_eye_hole(const Anatomy& an, const Eigen::Vector3f& rest) {
  Eigen::Vector2f xy(rest.x(), rest.y());
  for (int k = 0; k < 2; ++k) {
    const Polyline2& s = an.eye_slit[k];
    float xmin = std::min(s.front().x(), s.back().x()) + 1.5f;
    float xmax = std::max(s.front().x(), s.back().x()) - 1.5f;
    if (rest.x() < xmin || rest.x() > xmax) continue;
    // Taller in the middle of the eye, closing at the corners.
    float t = (rest.x() - xmin) / (xmax - xmin);
    float half_height = 1.0f + 2.4f * std::sqrt(std::max(0.f, 1.f - (2 * t - 1) * (2 * t - 1)));
    if (polyline_distance(s, xy) < half_height) return true;
  }
  return false;
}

bool is_lip_band(const Anatomy& an, const Eigen::Vector3f& rest) {
  if (std::abs(rest.x() - an.mouth_center.x()) > an.mouth_half_width - 0.5f) return false;
  return std::abs(rest.y() - polyline_y_at(an.lip_line, rest.x())) < 1.2f;
}

Mesh scan_frame(const Head& head, const MatX3f& V, const MatX3f& N, const CylRaster& r,
                const ScanOptions& o, std::uint64_t frame_seed) {
  Rng rng(mix64(frame_seed, 0x7363616Eull));  // "scan"
  const Anatomy& an = head.anatomy;
  const int W = r.width, H = r.height;
  const float cyl_h = head.cylinder.y1 - head.cylinder.y0;
  // Isotropic (roughly mm) coordinates of the raster: u scaled at the face's radius.
  const float sx = 2.f * kPi * 100.f / W, sy = cyl_h / H;

  // Drop-out blobs, centred on surface pixels.
  struct {
    std::vector<Eigen::Vector3f> blobs;  // (col, row, radius in rows)
  } drops;
  if (o.random_holes) {
    int nblobs = 3 + rng.below(5);
    for (int tries = 0; tries < 200 && static_cast<int>(drops.blobs.size()) < nblobs; ++tries) {
      int col = rng.below(W), row = rng.below(H);
      if (r.at(col, row) < 0) continue;
      float radius_mm = static_cast<float>(rng.uniform(2.5, 7.5));
      drops.blobs.emplace_back(col + 0.5f, row + 0.5f, radius_mm / sy);
    }
  }
  // Blob radius is in row pixels; columns are scaled to match in mm.
  const float col_to_row = sx / sy;
  auto in_blob = [&](const Eigen::Vector2f& q) {
    for (const auto& b : drops.blobs) {
      Eigen::Vector2f d((q.x() - b.x()) * col_to_row, q.y() - b.y());
      if (d.squaredNorm() > b.z() * b.z()) continue;
      float a = std::atan2(d.y(), d.x());
      float rr = b.z() * (0.75f + 0.25f * std::sin(3.f * a + b.x()) * std::cos(2.f * a + b.y()));
      if (d.norm() < rr) return true;
    }
    return false;
  };

  // A surface sample at raster point q, or tri = -1 where the scanner has a hole.
  auto sample_at = [&](const Eigen::Vector2f& q) -> Sample {
    Sample s;
    int col = static_cast<int>(q.x()), row = static_cast<int>(q.y());
    if (col < 0 || row < 0 || col >= W || row >= H) return s;
    int f = r.at(col, row);
    if (f < 0 || head.kind[f] != TriangleKind::Skin) return s;
    Eigen::Vector3f b = raster_bary(r, head.F, f, q).cwiseMax(0.f);
    b /= b.sum();
    const int a0 = head.F(f, 0), a1 = head.F(f, 1), a2 = head.F(f, 2);
    Eigen::Vector3f rest = b[0] * head.V.row(a0) + b[1] * head.V.row(a1) + b[2] * head.V.row(a2);
    if (is_eye_hole(an, rest)) return s;
    Eigen::Vector3f n = (b[0] * N.row(a0) + b[1] * N.row(a1) + b[2] * N.row(a2)).normalized();
    float best = -1.f;
    for (const auto& c : kCameras) best = std::max(best, n.dot(c));
    if (best < kMinCosView) return s;
    if (in_blob(q)) return s;
    s.tri = f;
    s.bary = b;
    return s;
  };

  // Density: a smooth random field between 0.35 and 1 of the peak density.
  const std::uint64_t dseed = rng.below(1 << 30);
  const float dcell = 40.f / sy;  // ~40 mm features
  auto accept_p = [&](const Eigen::Vector2f& q) {
    float n = value_noise2(dseed, q.x() * col_to_row / dcell, q.y() / dcell);
    return 0.35f + 0.65f * n;
  };

  // Scannable area (in mm^2) and mean acceptance, estimated on a coarse grid.
  const int step = 4;
  double area = 0.0, acc = 0.0;
  for (int row = step / 2; row < H; row += step)
    for (int col = step / 2; col < W; col += step) {
      Eigen::Vector2f q(col + 0.5f, row + 0.5f);
      if (sample_at(q).tri < 0) continue;
      area += 1.0;
      acc += accept_p(q);
    }
  if (area <= 0) return Mesh{};
  const double mean_p = acc / area;
  area *= static_cast<double>(step * step) * sx * sy;
  // Grid spacing (mm) giving about o.vertices accepted samples.
  const double h_mm = std::sqrt(area * mean_p / std::max(1, o.vertices));
  const float hc = static_cast<float>(h_mm / sx), hr = static_cast<float>(h_mm / sy);

  std::vector<Sample> samples;
  std::vector<Eigen::Vector2f> where;
  samples.reserve(o.vertices * 5 / 4);
  for (float gy = 0.f; gy < H; gy += hr)
    for (float gx = 0.f; gx < W; gx += hc) {
      Eigen::Vector2f q(gx + hc * static_cast<float>(rng.uniform()),
                        gy + hr * static_cast<float>(rng.uniform()));
      float pr = static_cast<float>(rng.uniform());
      if (q.x() >= W || q.y() >= H) continue;
      if (pr > accept_p(q)) continue;
      Sample s = sample_at(q);
      if (s.tri < 0) continue;
      samples.push_back(s);
      where.push_back(q);
    }
  const int n = static_cast<int>(samples.size());
  if (n < 3) return Mesh{};

  // Delaunay triangulation in isotropic (u, v) coordinates.
  cv::Subdiv2D subdiv(cv::Rect(-2, -2, static_cast<int>(W * sx) + 4, static_cast<int>(H * sy) + 4));
  std::unordered_map<std::uint64_t, int> index;
  index.reserve(n * 2);
  auto key = [](const cv::Point2f& p) {
    std::uint32_t a, b;
    std::memcpy(&a, &p.x, 4);
    std::memcpy(&b, &p.y, 4);
    return (static_cast<std::uint64_t>(a) << 32) | b;
  };
  for (int i = 0; i < n; ++i) {
    cv::Point2f p(where[i].x() * sx, where[i].y() * sy);
    if (index.emplace(key(p), i).second) subdiv.insert(p);
  }
  std::vector<cv::Vec6f> tris;
  subdiv.getTriangleList(tris);

  MatX3f clean(n, 3), normal(n, 3);
  for (int i = 0; i < n; ++i) {
    const Sample& s = samples[i];
    const int a0 = head.F(s.tri, 0), a1 = head.F(s.tri, 1), a2 = head.F(s.tri, 2);
    clean.row(i) = s.bary[0] * V.row(a0) + s.bary[1] * V.row(a1) + s.bary[2] * V.row(a2);
    normal.row(i) =
        (s.bary[0] * N.row(a0) + s.bary[1] * N.row(a1) + s.bary[2] * N.row(a2)).normalized();
  }
  const float max_edge = static_cast<float>(5.5 * h_mm);
  std::vector<Eigen::Vector3i> faces;
  faces.reserve(tris.size());
  for (const auto& t : tris) {
    int id[3];
    bool ok = true;
    for (int k = 0; k < 3 && ok; ++k) {
      auto it = index.find(key(cv::Point2f(t[2 * k], t[2 * k + 1])));
      if (it == index.end())
        ok = false;  // a corner of the virtual outer triangle
      else
        id[k] = it->second;
    }
    if (!ok) continue;
    // Over a hole: the centroid or an edge midpoint lies where nothing is scanned.
    Eigen::Vector2f q0 = where[id[0]], q1 = where[id[1]], q2 = where[id[2]];
    float e01 = (clean.row(id[0]) - clean.row(id[1])).norm(),
          e12 = (clean.row(id[1]) - clean.row(id[2])).norm(),
          e20 = (clean.row(id[2]) - clean.row(id[0])).norm();
    if (std::max({e01, e12, e20}) > max_edge) continue;
    if (sample_at((q0 + q1 + q2) / 3.f).tri < 0) continue;
    // Long edges may run along a hole's rim: check their middles too.
    const float long_edge = static_cast<float>(2.0 * h_mm);
    if ((e01 > long_edge && sample_at(0.5f * (q0 + q1)).tri < 0) ||
        (e12 > long_edge && sample_at(0.5f * (q1 + q2)).tri < 0) ||
        (e20 > long_edge && sample_at(0.5f * (q2 + q0)).tri < 0))
      continue;
    // Counter-clockwise seen from outside: in (u, v-up), i.e. clockwise in (col, row).
    float cross = (q1.x() - q0.x()) * (q2.y() - q0.y()) - (q1.y() - q0.y()) * (q2.x() - q0.x());
    if (cross > 0) std::swap(id[1], id[2]);
    faces.emplace_back(id[0], id[1], id[2]);
  }

  // Keep referenced vertices, add noise along the normal, project the UVs.
  std::vector<int> remap(n, -1);
  int kept = 0;
  for (auto& f : faces)
    for (int k = 0; k < 3; ++k) {
      if (remap[f[k]] < 0) remap[f[k]] = kept++;
    }
  Mesh m;
  m.V.resize(kept, 3);
  m.UV.resize(kept, 2);
  std::vector<int> order(kept);
  for (int i = 0; i < n; ++i)
    if (remap[i] >= 0) order[remap[i]] = i;
  for (int j = 0; j < kept; ++j) {
    int i = order[j];
    Eigen::Vector3f p = clean.row(i).transpose() +
                        static_cast<float>(rng.normal(0.0, o.noise_mm)) * normal.row(i).transpose();
    m.V.row(j) = p.transpose();
    m.UV.row(j) = head.cylinder.uv(p).transpose();
  }
  m.F.resize(static_cast<int>(faces.size()), 3);
  for (size_t t = 0; t < faces.size(); ++t)
    m.F.row(t) = Eigen::RowVector3i(remap[faces[t][0]], remap[faces[t][1]], remap[faces[t][2]]);
  m.FUV = m.F;
  return m;
}

}  // namespace hf::synth
