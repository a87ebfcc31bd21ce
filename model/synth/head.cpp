// Loading and preparing the LeePerrySmith head (see head.h).
#include "model/synth/head.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "model/core/error.h"
#include "model/gltf/gltf_io.h"

namespace hf::synth {
namespace fs = std::filesystem;
namespace {

// The asset is in arbitrary units with y up and the face toward +z; 50 mm per
// unit gives a head 155 mm wide at the temples and eyes 91 mm apart at the
// outer corners (adult male means: about 150 and 90 mm).
constexpr float kMmPerUnit = 50.f;
// Asset coordinates of the new origin: the face's midline (x), the nose base
// (y) and the middle of the skull's depth at ear level (z).
const Eigen::Vector3f kOriginUnits(-0.09f, 0.9f, 0.3f);

// What a frontal three-camera rig sees.
constexpr float kCropYLo = -100.f, kCropYHi = 95.f;  // mm: from the neck to above the brows
constexpr float kCropMaxAngleDeg = 100.f;            // around the axis, from straight ahead
constexpr float kCropMaxFacingDeg = 100.f;           // normal from +z

Eigen::Vector2f units_to_mm(float x, float y) {
  return {(x - kOriginUnits.x()) * kMmPerUnit, (y - kOriginUnits.y()) * kMmPerUnit};
}

// The quadratic through three points (x distinct), sampled at 9 points from
// the first to the last: a smooth curve instead of a kinked polyline.
Polyline2 quadratic_through(Eigen::Vector2f a, Eigen::Vector2f b, Eigen::Vector2f c) {
  Polyline2 out;
  for (int i = 0; i <= 8; ++i) {
    float x = a.x() + (c.x() - a.x()) * i / 8.f;
    float la = (x - b.x()) * (x - c.x()) / ((a.x() - b.x()) * (a.x() - c.x()));
    float lb = (x - a.x()) * (x - c.x()) / ((b.x() - a.x()) * (b.x() - c.x()));
    float lc = (x - a.x()) * (x - b.x()) / ((c.x() - a.x()) * (c.x() - b.x()));
    out.emplace_back(x, la * a.y() + lb * b.y() + lc * c.y());
  }
  return out;
}

Anatomy make_anatomy() {
  // Read off the asset (frontal renders with a 0.05-unit grid), in asset units.
  Anatomy a;
  const float lip[][2] = {{-0.47f, 0.392f}, {-0.38f, 0.415f}, {-0.305f, 0.433f},
                          {-0.23f, 0.445f}, {-0.08f, 0.449f}, {0.07f, 0.448f},
                          {0.16f, 0.442f},  {0.25f, 0.43f},   {0.34f, 0.415f}};
  for (auto& q : lip) a.lip_line.push_back(units_to_mm(q[0], q[1]));
  a.eye_slit[0] = quadratic_through(units_to_mm(-0.42f, 1.705f), units_to_mm(-0.62f, 1.64f),
                                    units_to_mm(-0.99f, 1.625f));
  a.eye_slit[1] = quadratic_through(units_to_mm(0.22f, 1.695f), units_to_mm(0.42f, 1.635f),
                                    units_to_mm(0.79f, 1.62f));
  a.brow[0] = quadratic_through(units_to_mm(-0.31f, 1.95f), units_to_mm(-0.6f, 2.03f),
                                units_to_mm(-0.92f, 1.98f));
  a.brow[1] = quadratic_through(units_to_mm(0.11f, 1.95f), units_to_mm(0.42f, 2.03f),
                                units_to_mm(0.73f, 1.98f));
  a.mouth_center = 0.5f * (a.lip_line.front() + a.lip_line.back());
  a.mouth_center.y() = polyline_y_at(a.lip_line, a.mouth_center.x());
  a.mouth_half_width = 0.5f * (a.lip_line.back().x() - a.lip_line.front().x());
  a.chin_y = units_to_mm(0.f, -0.2f).y();
  // The temporomandibular joint, just in front of the ear canal.
  a.jaw_axis_yz = {5.f, -5.f};
  return a;
}

// One step of Loop subdivision (Loop 1987; Warren's weights), with the
// boundary rules of Hoppe et al. 1994 so the crop's rim and the holes keep
// their place; vertices on non-manifold edges stay fixed. Children inherit
// their parent's kind.
void loop_subdivide(MatX3f& V, MatX3i& F, std::vector<TriangleKind>& kind) {
  const int nv = static_cast<int>(V.rows()), nf = static_cast<int>(F.rows());
  struct EdgeInfo {
    int id = -1;
    int opp[2] = {-1, -1};
    int count = 0;
  };
  std::unordered_map<std::uint64_t, EdgeInfo> edges;
  edges.reserve(nf * 2);
  auto key = [](int a, int b) {
    if (a > b) std::swap(a, b);
    return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
  };
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      EdgeInfo& e = edges[key(F(f, k), F(f, (k + 1) % 3))];
      if (e.count < 2) e.opp[e.count] = F(f, (k + 2) % 3);
      ++e.count;
    }
  // Neighbours and boundary neighbours of each vertex.
  std::vector<std::vector<int>> nbr(nv), bnbr(nv);
  std::vector<bool> fixed(nv, false);
  for (auto& [k, e] : edges) {
    int a = static_cast<int>(k >> 32), b = static_cast<int>(k & 0xffffffffu);
    nbr[a].push_back(b);
    nbr[b].push_back(a);
    if (e.count == 1) {
      bnbr[a].push_back(b);
      bnbr[b].push_back(a);
    } else if (e.count > 2) {
      fixed[a] = fixed[b] = true;
    }
  }
  int next = nv;
  for (auto& [k, e] : edges) e.id = next++;
  MatX3f out(next, 3);
  for (int i = 0; i < nv; ++i) {
    Eigen::RowVector3f v = V.row(i);
    if (fixed[i] || (!bnbr[i].empty() && bnbr[i].size() != 2)) {
      out.row(i) = v;
    } else if (bnbr[i].size() == 2) {
      out.row(i) = 0.75f * v + 0.125f * (V.row(bnbr[i][0]) + V.row(bnbr[i][1]));
    } else {
      const int n = static_cast<int>(nbr[i].size());
      const float beta = n > 3 ? 3.f / (8.f * n) : 3.f / 16.f;
      Eigen::RowVector3f sum = Eigen::RowVector3f::Zero();
      for (int j : nbr[i]) sum += V.row(j);
      out.row(i) = (1.f - n * beta) * v + beta * sum;
    }
  }
  for (auto& [k, e] : edges) {
    int a = static_cast<int>(k >> 32), b = static_cast<int>(k & 0xffffffffu);
    if (e.count == 2)
      out.row(e.id) = 0.375f * (V.row(a) + V.row(b)) + 0.125f * (V.row(e.opp[0]) + V.row(e.opp[1]));
    else
      out.row(e.id) = 0.5f * (V.row(a) + V.row(b));
  }
  MatX3i G(nf * 4, 3);
  std::vector<TriangleKind> gk(nf * 4);
  for (int f = 0; f < nf; ++f) {
    int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    int ab = edges[key(a, b)].id, bc = edges[key(b, c)].id, ca = edges[key(c, a)].id;
    G.row(4 * f + 0) = Eigen::RowVector3i(a, ab, ca);
    G.row(4 * f + 1) = Eigen::RowVector3i(ab, b, bc);
    G.row(4 * f + 2) = Eigen::RowVector3i(ca, bc, c);
    G.row(4 * f + 3) = Eigen::RowVector3i(ab, bc, ca);
    for (int k = 0; k < 4; ++k) gk[4 * f + k] = kind[f];
  }
  V = std::move(out);
  F = std::move(G);
  kind = std::move(gk);
}

// The asset's mouth cavity is shallow and open at the back: an opened jaw
// would show through to nothing. A curved backdrop behind the lips (hidden at
// rest) split at the lip line gives the opened mouth its dark inside.
void add_mouth_backdrop(Head& head) {
  const Anatomy& an = head.anatomy;
  const int nx = 24;
  const float ys[] = {-18.f, -12.f, -7.f, -3.f, -0.5f, 0.5f, 3.f, 6.f, 9.f};
  const int ny = static_cast<int>(std::size(ys));
  const float x0 = an.mouth_center.x() - an.mouth_half_width - 3.f;
  const float x1 = an.mouth_center.x() + an.mouth_half_width + 3.f;
  const float rb = 84.f;
  const int base = static_cast<int>(head.V.rows());
  head.V.conservativeResize(base + nx * ny, 3);
  head.N.conservativeResize(base + nx * ny, 3);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      float x = x0 + (x1 - x0) * i / (nx - 1);
      float y = polyline_y_at(an.lip_line, x) + ys[j];
      float z = std::sqrt(rb * rb - x * x);
      int v = base + j * nx + i;
      head.V.row(v) = Eigen::RowVector3f(x, y, z);
      head.N.row(v) = Eigen::RowVector3f(x / rb, 0.f, z / rb);
      head.jaw_side.push_back(ys[j] < 0.f ? 1.f : 0.f);
    }
  const int nf = static_cast<int>(head.F.rows());
  head.F.conservativeResize(nf + 2 * (nx - 1) * (ny - 1), 3);
  int f = nf;
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      int a = base + j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      // Counter-clockwise seen from the front (x right, y up).
      head.F.row(f++) = Eigen::RowVector3i(a, b, d);
      head.F.row(f++) = Eigen::RowVector3i(a, d, c);
      head.kind.push_back(TriangleKind::InnerMouth);
      head.kind.push_back(TriangleKind::InnerMouth);
    }
}

}  // namespace

float polyline_y_at(const Polyline2& line, float x) {
  if (x <= line.front().x()) return line.front().y();
  if (x >= line.back().x()) return line.back().y();
  for (size_t i = 1; i < line.size(); ++i) {
    if (x <= line[i].x()) {
      float t = (x - line[i - 1].x()) / (line[i].x() - line[i - 1].x());
      return line[i - 1].y() + t * (line[i].y() - line[i - 1].y());
    }
  }
  return line.back().y();
}

float polyline_distance(const Polyline2& line, const Eigen::Vector2f& p) {
  float best = std::numeric_limits<float>::max();
  for (size_t i = 1; i < line.size(); ++i) {
    Eigen::Vector2f a = line[i - 1], d = line[i] - a;
    float t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.f, 1.f);
    best = std::min(best, (a + t * d - p).norm());
  }
  return best;
}

namespace {

SurfacePoint snap_frontal_where(const Head& head, float x, float y, float side) {
  SurfacePoint best;
  float best_z = -std::numeric_limits<float>::max();
  for (int f = 0; f < head.F.rows(); ++f) {
    if (head.kind[f] != TriangleKind::Skin) continue;
    if (side >= 0.f) {  // the triangle's vertices mostly on that side
      float m = 0.f;
      for (int k = 0; k < 3; ++k) m += head.jaw_side.at(head.F(f, k)) / 3.f;
      if (std::abs(m - side) > 0.5f) continue;
    }
    Eigen::Vector3f a = head.V.row(head.F(f, 0)), b = head.V.row(head.F(f, 1)),
                    c = head.V.row(head.F(f, 2));
    float den = (b.y() - c.y()) * (a.x() - c.x()) + (c.x() - b.x()) * (a.y() - c.y());
    if (std::abs(den) < 1e-12f) continue;
    float l0 = ((b.y() - c.y()) * (x - c.x()) + (c.x() - b.x()) * (y - c.y())) / den;
    float l1 = ((c.y() - a.y()) * (x - c.x()) + (a.x() - c.x()) * (y - c.y())) / den;
    float l2 = 1.f - l0 - l1;
    if (l0 < 0 || l1 < 0 || l2 < 0) continue;
    float z = l0 * a.z() + l1 * b.z() + l2 * c.z();
    if (z > best_z) {
      best_z = z;
      best.tri = f;
      best.bary = {l0, l1, l2};
    }
  }
  if (best.tri < 0 && side < 0.f)
    throw Error("synthetic head: no skin at (" + std::to_string(x) + ", " + std::to_string(y) +
                ") mm; the head asset is not the expected LeePerrySmith scan");
  return best;
}

}  // namespace

SurfacePoint snap_frontal(const Head& head, float x, float y) {
  return snap_frontal_where(head, x, y, -1.f);
}

SurfacePoint snap_frontal_on_side(const Head& head, float x, float y, float side) {
  return snap_frontal_where(head, x, y, side);
}

Head load_head(const fs::path& glb_in) {
  fs::path glb = glb_in.empty() ? fs::path(HEIGHTFACE_ASSETS_DIR) / "LeePerrySmith.glb" : glb_in;
  if (!fs::exists(glb))
    throw Error(glb.string() + ": the head model is missing; restore assets/LeePerrySmith.glb");
  // The fuzzed reader (model/gltf): the first mesh's first triangle
  // primitive, in the mesh node's parent frame.
  const gltf::MorphMesh source = gltf::read_gltf(glb).mesh;
  const MatX3f& pos = source.positions;
  const MatX3i& idx = source.triangles;
  const int nv_raw = static_cast<int>(pos.rows());

  // Weld the copies a UV atlas makes at its seams: the surface is one sheet.
  std::vector<int> weld(nv_raw);
  std::vector<Eigen::Vector3f> welded;
  {
    struct Key {
      std::uint32_t a, b, c;
      bool operator==(const Key& o) const { return a == o.a && b == o.b && c == o.c; }
    };
    struct KeyHash {
      size_t operator()(const Key& k) const {
        return (static_cast<size_t>(k.a) * 73856093u) ^ (static_cast<size_t>(k.b) * 19349663u) ^
               (static_cast<size_t>(k.c) * 83492791u);
      }
    };
    std::unordered_map<Key, int, KeyHash> seen;
    for (int i = 0; i < nv_raw; ++i) {
      Key k;
      std::memcpy(&k.a, &pos(i, 0), 4);
      std::memcpy(&k.b, &pos(i, 1), 4);
      std::memcpy(&k.c, &pos(i, 2), 4);
      auto [it, inserted] = seen.emplace(k, static_cast<int>(welded.size()));
      if (inserted) {
        const Eigen::Vector3f p = pos.row(i).transpose();
        welded.push_back((p - kOriginUnits) * kMmPerUnit);
      }
      weld[i] = it->second;
    }
  }
  const int nv = static_cast<int>(welded.size());
  MatX3f V(nv, 3);
  for (int i = 0; i < nv; ++i) V.row(i) = welded[i].transpose();
  std::vector<Eigen::Vector3i> tris;
  for (Eigen::Index t = 0; t < idx.rows(); ++t) {  // indices are in range: the reader checks
    const Eigen::Vector3i f(weld[idx(t, 0)], weld[idx(t, 1)], weld[idx(t, 2)]);
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;
    tris.push_back(f);
  }
  MatX3i F(static_cast<int>(tris.size()), 3);
  for (size_t t = 0; t < tris.size(); ++t) F.row(t) = tris[t].transpose();
  MatX3f N = vertex_normals(V, F);

  // Orientation check: the nose tip (front-most point) must sit high on the
  // midline, in front of the axis.
  int tip = 0;
  for (int i = 1; i < nv; ++i)
    if (V(i, 2) > V(tip, 2)) tip = i;
  if (std::abs(V(tip, 0)) > 15.f || V(tip, 1) < -10.f || V(tip, 1) > 40.f || V(tip, 2) < 80.f)
    throw Error(glb.string() +
                ": the front-most point is not where the nose of the LeePerrySmith "
                "scan should be; the head model is not the expected asset");

  Head head;
  head.anatomy = make_anatomy();
  const Anatomy& an = head.anatomy;

  // Classify vertices: inner mouth (the cavity behind the lips, kept for the
  // texture only), visible skin, or cropped.
  enum : std::uint8_t { kDrop, kSkin, kBag };
  std::vector<std::uint8_t> cls(nv, kDrop);
  const float cos_face = std::cos(kCropMaxFacingDeg * std::numbers::pi_v<float> / 180.f);
  for (int i = 0; i < nv; ++i) {
    Eigen::Vector3f p = V.row(i), n = N.row(i);
    if (p.y() < kCropYLo || p.y() > kCropYHi) continue;
    float ang = std::atan2(p.x(), p.z()) * 180.f / std::numbers::pi_v<float>;
    if (std::abs(ang) > kCropMaxAngleDeg) continue;
    float yl = polyline_y_at(an.lip_line, p.x());
    bool in_mouth_box = std::abs(p.x() - an.mouth_center.x()) < an.mouth_half_width + 4.f &&
                        p.y() > yl - 14.f && p.y() < yl + 10.f && p.z() > 60.f;
    if (in_mouth_box && n.z() < -0.3f) {
      cls[i] = kBag;
      continue;
    }
    if (n.z() < cos_face) continue;
    cls[i] = kSkin;
  }
  std::vector<int> remap(nv, -1);
  int kept = 0;
  std::vector<Eigen::Vector3i> out_tris;
  std::vector<TriangleKind> kinds;
  for (int f = 0; f < F.rows(); ++f) {
    std::uint8_t c0 = cls[F(f, 0)], c1 = cls[F(f, 1)], c2 = cls[F(f, 2)];
    if (c0 == kDrop || c1 == kDrop || c2 == kDrop) continue;
    bool bag = c0 == kBag || c1 == kBag || c2 == kBag;
    out_tris.push_back(F.row(f).transpose());
    kinds.push_back(bag ? TriangleKind::InnerMouth : TriangleKind::Skin);
  }
  for (auto& t : out_tris)
    for (int k = 0; k < 3; ++k) {
      if (remap[t[k]] < 0) remap[t[k]] = kept++;
      t[k] = remap[t[k]];
    }
  head.V.resize(kept, 3);
  for (int i = 0; i < nv; ++i)
    if (remap[i] >= 0) head.V.row(remap[i]) = V.row(i);
  head.F.resize(static_cast<int>(out_tris.size()), 3);
  for (size_t t = 0; t < out_tris.size(); ++t) head.F.row(t) = out_tris[t].transpose();
  head.kind = std::move(kinds);
  // The asset's triangles are 2 to 8 mm on the face: one Loop step makes the
  // true surface smooth at the scanner's sampling scale (~1.5 mm).
  loop_subdivide(head.V, head.F, head.kind);
  head.N = vertex_normals(head.V, head.F);
  kept = static_cast<int>(head.V.rows());

  // Which side of the lip line each vertex is on. Upper and lower lip are
  // separate sheets meeting at the line (joined only through the mouth
  // cavity), so near the line the normal decides: the upper lip's underside
  // faces down, the lower lip's top faces up.
  head.jaw_side.assign(kept, 0.f);
  for (int i = 0; i < kept; ++i) {
    Eigen::Vector3f p = head.V.row(i), n = head.N.row(i);
    float yl = polyline_y_at(an.lip_line, p.x());
    bool lower;
    if (p.y() > yl + 1.5f)
      lower = false;
    else if (p.y() < yl - 1.5f)
      lower = true;
    else
      lower = n.y() >= 0.f;
    head.jaw_side[i] = lower ? 1.f : 0.f;
  }
  // Triangles joining the upper and the lower lip's side (inside the mouth,
  // behind the lips) tear open with the jaw: they are the mouth's inside.
  for (int f = 0; f < head.F.rows(); ++f) {
    float lo = 1.f, hi = 0.f;
    Eigen::Vector3f c(0, 0, 0);
    for (int k = 0; k < 3; ++k) {
      lo = std::min(lo, head.jaw_side[head.F(f, k)]);
      hi = std::max(hi, head.jaw_side[head.F(f, k)]);
      c += head.V.row(head.F(f, k)).transpose() / 3.f;
    }
    if (hi - lo > 0.5f && std::abs(c.x() - an.mouth_center.x()) < an.mouth_half_width + 1.f)
      head.kind[f] = TriangleKind::InnerMouth;
  }
  head.anatomy.nose_tip = V.row(tip).transpose();
  add_mouth_backdrop(head);

  // The cylinder: the axis through the skull, the y range the crop spans plus a margin.
  head.cylinder.cx = 0.f;
  head.cylinder.cz = 0.f;
  head.cylinder.y0 = kCropYLo - 10.f;
  head.cylinder.y1 = kCropYHi + 10.f;

  // Named features, snapped onto the skin along the frontal view.
  auto add = [&](const char* name, Eigen::Vector2f xy) {
    head.features.push_back({name, snap_frontal(head, xy.x(), xy.y()), std::nullopt});
  };
  add("brow_right_outer", an.brow[0].back());
  add("brow_right_inner", an.brow[0].front());
  add("brow_left_inner", an.brow[1].front());
  add("brow_left_outer", an.brow[1].back());
  add("eye_right_outer", an.eye_slit[0].back());
  add("eye_right_inner", an.eye_slit[0].front());
  add("eye_left_inner", an.eye_slit[1].front());
  add("eye_left_outer", an.eye_slit[1].back());
  add("nose_bridge", units_to_mm(-0.09f, 1.75f));
  add("nose_tip", {head.anatomy.nose_tip.x(), head.anatomy.nose_tip.y()});
  add("nose_right_ala", units_to_mm(-0.43f, 1.0f));
  add("nose_left_ala", units_to_mm(0.25f, 1.0f));
  // Mouth corners: the commissure, midway between the upper lip's and the
  // lower lip's corner points (0.8 mm in from the lip line's end, the skin
  // of each lip nearest the line straight above and below). At rest they
  // meet on the lip line; when the jaw opens the corner is the middle of the
  // opening's lateral end.
  auto add_corner = [&](const char* name, Eigen::Vector2f xy) {
    const float yl = polyline_y_at(an.lip_line, xy.x());
    const float z_front = head.point(snap_frontal(head, xy.x(), yl)).z();
    SurfacePoint lip[2];
    for (int side = 0; side < 2; ++side) {
      for (float d = 0.3f; d <= 3.f && lip[side].tri < 0; d += 0.1f) {
        lip[side] = snap_frontal_on_side(head, xy.x(), side == 0 ? yl + d : yl - d, float(side));
        // The lip's front, not a sheet of that side deep inside the mouth.
        if (lip[side].tri >= 0 && std::abs(head.point(lip[side]).z() - z_front) > 3.f)
          lip[side].tri = -1;
      }
      if (lip[side].tri < 0)
        throw Error("synthetic head: no " + std::string(side == 0 ? "upper" : "lower") +
                    " lip skin near the mouth corner; the head asset is not the expected "
                    "LeePerrySmith scan");
    }
    head.features.push_back({name, lip[0], lip[1]});
  };
  add_corner("mouth_right", an.lip_line.front() + Eigen::Vector2f(0.8f, 0.f));
  add_corner("mouth_left", an.lip_line.back() - Eigen::Vector2f(0.8f, 0.f));
  add("lip_upper", {an.mouth_center.x(), units_to_mm(0.f, 0.58f).y()});
  add("lip_lower", {an.mouth_center.x(), units_to_mm(0.f, 0.32f).y()});
  add("chin", {0.f, an.chin_y});
  return head;
}

}  // namespace hf::synth
