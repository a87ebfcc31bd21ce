#include "model/geom/lift.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <unordered_map>

#include "model/core/cylinder.h"
#include "model/core/error.h"
#include "model/core/rigid.h"
#include "model/geom/coarse.h"
#include "model/geom/surface.h"

namespace hf::geom {

UvTriangleIndex::UvTriangleIndex(const Mesh& scan, int W, int H) : mesh_(&scan), width_(W) {
  if (!scan.has_uv())
    throw Error(
        "landmark lifting: the scan mesh has no texture coordinates; landmarks cannot be "
        "placed on it. Re-export the frame with UVs.");
  const int nf = scan.num_faces();
  corner_px_.resize(3 * static_cast<size_t>(nf));
  std::vector<char> keep(nf, 1);
  Eigen::Vector2f lo = Eigen::Vector2f::Constant(1e30f), hi = Eigen::Vector2f::Constant(-1e30f);
  double area = 0;
  int kept = 0;
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      int t = scan.FUV(f, k);
      if (t < 0 || t >= scan.UV.rows())
        throw Error("landmark lifting: face " + std::to_string(f) + " indexes texture coordinate " +
                    std::to_string(t) + " of " + std::to_string(scan.UV.rows()) +
                    "; the mesh is corrupt.");
      corner_px_[3 * f + k] = uv_to_pixel(scan.UV.row(t).transpose(), W, H);
    }
    const Eigen::Vector2f &a = corner_px_[3 * f], &b = corner_px_[3 * f + 1],
                          &c = corner_px_[3 * f + 2];
    Eigen::Vector2f flo = a.cwiseMin(b).cwiseMin(c), fhi = a.cwiseMax(b).cwiseMax(c);
    if (fhi.x() - flo.x() > 0.5f * W) {  // wraps around the cylindrical seam
      keep[f] = 0;
      continue;
    }
    lo = lo.cwiseMin(flo);
    hi = hi.cwiseMax(fhi);
    area += (fhi - flo).prod();
    ++kept;
  }
  if (kept == 0) {
    origin_ = Eigen::Vector2f::Zero();
    start_.assign(2, 0);
    return;
  }
  origin_ = lo;
  // About two triangles' boxes per cell.
  cell_ = std::max(0.25f, static_cast<float>(std::sqrt(2.0 * area / kept)));
  nx_ = std::clamp(static_cast<int>((hi.x() - lo.x()) / cell_) + 1, 1, 4096);
  ny_ = std::clamp(static_cast<int>((hi.y() - lo.y()) / cell_) + 1, 1, 4096);
  cell_ = std::max(cell_, std::max((hi.x() - lo.x()) / nx_, (hi.y() - lo.y()) / ny_) * 1.0001f);
  std::vector<int> count(static_cast<size_t>(nx_) * ny_ + 1, 0);
  auto cells_of = [&](int f, auto&& fn) {
    const Eigen::Vector2f &a = corner_px_[3 * f], &b = corner_px_[3 * f + 1],
                          &c = corner_px_[3 * f + 2];
    Eigen::Vector2f flo = (a.cwiseMin(b).cwiseMin(c) - origin_) / cell_;
    Eigen::Vector2f fhi = (a.cwiseMax(b).cwiseMax(c) - origin_) / cell_;
    int x0 = std::clamp(static_cast<int>(flo.x()), 0, nx_ - 1),
        x1 = std::clamp(static_cast<int>(fhi.x()), 0, nx_ - 1);
    int y0 = std::clamp(static_cast<int>(flo.y()), 0, ny_ - 1),
        y1 = std::clamp(static_cast<int>(fhi.y()), 0, ny_ - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) fn(y * nx_ + x);
  };
  for (int f = 0; f < nf; ++f)
    if (keep[f]) cells_of(f, [&](int c) { count[c + 1]++; });
  for (size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
  start_ = count;
  items_.resize(static_cast<size_t>(count.back()));
  std::vector<int> fill(count.begin(), count.end() - 1);
  for (int f = 0; f < nf; ++f)
    if (keep[f]) cells_of(f, [&](int c) { items_[fill[c]++] = f; });
}

UvTriangleIndex::Hit UvTriangleIndex::locate(const Eigen::Vector2f& px) const {
  Hit hit;
  if (items_.empty()) return hit;
  Eigen::Vector2f g = (px - origin_) / cell_;
  int x = static_cast<int>(std::floor(g.x())), y = static_cast<int>(std::floor(g.y()));
  if (x < 0 || y < 0 || x >= nx_ || y >= ny_) return hit;
  const int c = y * nx_ + x;
  float best = -1e-4f;
  for (int k = start_[c]; k < start_[c + 1]; ++k) {
    int f = items_[k];
    Eigen::Vector3f b;
    if (!barycentric_2d(px, corner_px_[3 * f], corner_px_[3 * f + 1], corner_px_[3 * f + 2], b))
      continue;
    if (b.minCoeff() >= best) {
      best = b.minCoeff();
      hit.face = f;
      hit.bary = b.cwiseMax(0.f) / b.cwiseMax(0.f).sum();
    }
  }
  return hit;
}

std::vector<std::pair<int, Eigen::Vector2f>> UvTriangleIndex::neighbours(
    const Eigen::Vector2f& px, int max_points, float max_radius_px) const {
  std::unordered_map<int, Eigen::Vector2f> found;  // vertex -> nearest corner position
  if (items_.empty()) return {};
  Eigen::Vector2f g = (px - origin_) / cell_;
  const int cx = static_cast<int>(std::floor(g.x())), cy = static_cast<int>(std::floor(g.y()));
  const int max_ring = static_cast<int>(std::ceil(max_radius_px / cell_)) + 1;
  auto visit_cell = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= nx_ || y >= ny_) return;
    const int c = y * nx_ + x;
    for (int k = start_[c]; k < start_[c + 1]; ++k) {
      int f = items_[k];
      for (int j = 0; j < 3; ++j) {
        int v = mesh_->F(f, j);
        const Eigen::Vector2f& p = corner_px_[3 * f + j];
        auto it = found.find(v);
        if (it == found.end())
          found.emplace(v, p);
        else if ((p - px).squaredNorm() < (it->second - px).squaredNorm())
          it->second = p;
      }
    }
  };
  for (int r = 0; r <= max_ring; ++r) {
    if (r == 0)
      visit_cell(cx, cy);
    else
      for (int d = -r; d <= r; ++d) {
        visit_cell(cx + d, cy - r);
        visit_cell(cx + d, cy + r);
        if (d != -r && d != r) visit_cell(cx - r, cy + d), visit_cell(cx + r, cy + d);
      }
    // Everything within r * cell of px has been seen: stop once enough lie there.
    const float sure = r * cell_;
    int within = 0;
    for (const auto& [v, p] : found) within += (p - px).norm() <= sure;
    if (within >= max_points) break;
  }
  std::vector<std::pair<int, Eigen::Vector2f>> out(found.begin(), found.end());
  std::sort(out.begin(), out.end(), [&](const auto& a, const auto& b) {
    return (a.second - px).squaredNorm() < (b.second - px).squaredNorm();
  });
  while (!out.empty() && (out.back().second - px).norm() > max_radius_px) out.pop_back();
  if (static_cast<int>(out.size()) > max_points) out.resize(static_cast<size_t>(max_points));
  return out;
}

namespace {

// Weighted least-squares fit of pixel -> 3D around px over the given vertices,
// evaluated at px.
Eigen::Vector3f fit_from_neighbours(const Mesh& scan,
                                    const std::vector<std::pair<int, Eigen::Vector2f>>& nb,
                                    const Eigen::Vector2f& px) {
  const int n = static_cast<int>(nb.size());
  float scale = 0;
  Eigen::Vector2f dir_sum = Eigen::Vector2f::Zero();
  for (const auto& [v, p] : nb) {
    scale = std::max(scale, (p - px).norm());
    if ((p - px).norm() > 0) dir_sum += (p - px).normalized();
  }
  scale = std::max(scale, 1e-3f);
  // One-sided neighbours (a landmark off the edge of the scan): a quadratic
  // would extrapolate wildly, an affine map is safer.
  const bool surrounded = dir_sum.norm() < 0.5f * n;
  const int terms = (surrounded && n >= 10) ? 6 : (n >= 3 ? 3 : 1);
  Eigen::MatrixXd A(n, terms);
  Eigen::MatrixXd B(n, 3);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector2d d = ((nb[i].second - px) / scale).cast<double>();
    double w = 1.0 / (d.squaredNorm() + 0.05);
    double sw = std::sqrt(w);
    double basis[6] = {1, d.x(), d.y(), d.x() * d.x(), d.x() * d.y(), d.y() * d.y()};
    for (int k = 0; k < terms; ++k) A(i, k) = sw * basis[k];
    B.row(i) = sw * scan.V.row(nb[i].first).cast<double>();
  }
  Eigen::MatrixXd X = A.colPivHouseholderQr().solve(B);
  return X.row(0).transpose().cast<float>();
}

// The connected piece of the scan each vertex belongs to (faces joining
// vertices; union-find, the smaller index as root, so the ids depend on the
// mesh alone), and each piece's size in vertices.
struct ScanPieces {
  std::vector<int> of;    // per vertex, its piece (the root's index)
  std::vector<int> size;  // per root, its piece's vertex count
};
ScanPieces scan_pieces(const Mesh& scan) {
  ScanPieces p;
  const std::size_t n = static_cast<std::size_t>(scan.V.rows());
  p.of.resize(n);
  for (std::size_t v = 0; v < n; ++v) p.of[v] = static_cast<int>(v);
  auto find = [&](int a) {
    while (p.of[static_cast<std::size_t>(a)] != a) {
      int& up = p.of[static_cast<std::size_t>(a)];
      up = p.of[static_cast<std::size_t>(up)];  // path halving
      a = up;
    }
    return a;
  };
  for (int f = 0; f < scan.num_faces(); ++f)
    for (int k = 1; k < 3; ++k) {
      const int a = find(scan.F(f, 0)), b = find(scan.F(f, k));
      if (a != b) p.of[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  p.size.assign(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    p.of[v] = find(p.of[v]);
    ++p.size[static_cast<std::size_t>(p.of[v])];
  }
  return p;
}

// A landmark in a hole is fitted from one piece of the scan: of the pieces
// among its neighbours, the largest (on a tie, the lower id); the nearest
// `keep` of its vertices. Through a hole in the skin a texture can also show
// what lies behind it, and a cylindrical one the inside of the mouth (teeth,
// tongue: pieces of their own) at every angle, since it lies near the axis.
// A fit across both put a coarse vertex beside the ear 20 mm inside the head
// in every other frame (realistic seed 202, frames 35-39: the mouth's inside
// 5-8 mm from the axis, the skin 38-60 mm), and its triangles folded. What
// is one piece with the skin (an eye's socket behind the lids) stays in:
// there a layer deeper than the skin around it can be the right one (an eye
// corner hidden behind the nose of a turned head, seed 701).
void keep_largest_piece(std::vector<std::pair<int, Eigen::Vector2f>>& nb, const ScanPieces& pieces,
                        int keep) {
  int best = -1;
  for (const auto& e : nb) {
    const int id = pieces.of[static_cast<std::size_t>(e.first)];
    const int n = pieces.size[static_cast<std::size_t>(id)];
    const int m = best < 0 ? -1 : pieces.size[static_cast<std::size_t>(best)];
    if (n > m || (n == m && id < best)) best = id;
  }
  std::erase_if(
      nb, [&](const auto& e) { return pieces.of[static_cast<std::size_t>(e.first)] != best; });
  if (static_cast<int>(nb.size()) > keep) nb.resize(static_cast<std::size_t>(keep));
}

// Whether px, farther than `out` from every scan vertex, is off the scan's
// edge rather than in a hole inside it: along at least 2 of 8 directions
// there is no scan within 6 times `out` (at most `limit`), where a hole
// inside the scan ends on every side.
bool off_the_edge(const UvTriangleIndex& index, const Eigen::Vector2f& px, float out, float limit) {
  int open = 0;
  for (int k = 0; k < 8; ++k) {
    const float a = static_cast<float>(k) * std::numbers::pi_v<float> / 4.0f;
    const Eigen::Vector2f d(std::cos(a), std::sin(a));
    bool hit = false;
    for (float s : {1.5f, 2.0f, 3.0f, 4.0f, 6.0f})
      if (index.locate(px + std::min(s * out, limit) * d).face >= 0) {
        hit = true;
        break;
      }
    open += hit ? 0 : 1;
  }
  return open >= 2;
}

}  // namespace

LiftResult lift_landmarks(const UvTriangleIndex& index, const Mesh& scan, const MatX2f& px,
                          const LiftOptions& options) {
  const int L = static_cast<int>(px.rows());
  LiftResult r;
  r.xyz.resize(L, 3);
  r.status.assign(L, LiftStatus::OnSurface);
  r.face = VecXi::Constant(L, -1);
  ScanPieces pieces;  // found at the first landmark in a hole
  for (int i = 0; i < L; ++i) {
    const Eigen::Vector2f p = px.row(i).transpose();
    UvTriangleIndex::Hit h = index.locate(p);
    if (h.face >= 0) {
      Eigen::Vector3f x = Eigen::Vector3f::Zero();
      for (int k = 0; k < 3; ++k) x += h.bary[k] * scan.V.row(scan.F(h.face, k)).transpose();
      r.xyz.row(i) = x.transpose();
      r.face(i) = h.face;
      continue;
    }
    // Twice as many as the fit takes: those on other pieces are dropped.
    auto nb = index.neighbours(p, 2 * options.fit_points, options.max_search_px);
    if (!nb.empty()) {
      if (pieces.of.empty()) pieces = scan_pieces(scan);
      keep_largest_piece(nb, pieces, options.fit_points);
    }
    if (nb.empty())
      throw Error("landmark " + std::to_string(i) + " at pixel (" + std::to_string(p.x()) + ", " +
                  std::to_string(p.y()) + ") has no scan surface within " +
                  std::to_string(static_cast<int>(options.max_search_px)) +
                  " px; check the tracking of this frame.");
    // Off the scan's edge: no farther out than max_outside_px.
    Eigen::Vector2f at = p;
    const float reach = options.max_outside_px * static_cast<float>(index.width()) / 512.0f;
    const float out = (nb.front().second - p).norm();
    if (out > reach && off_the_edge(index, p, out, options.max_search_px))
      at = nb.front().second + (p - nb.front().second) * (reach / out);
    r.xyz.row(i) = fit_from_neighbours(scan, nb, at).transpose();
    r.status[i] = LiftStatus::InHole;
  }
  return r;
}

LiftResult lift_landmarks(const Mesh& scan, int W, int H, const MatX2f& px,
                          const LiftOptions& options) {
  return lift_landmarks(UvTriangleIndex(scan, W, H), scan, px, options);
}

namespace {

// How far toward its ring's centre the third proposal moves a corner.
constexpr float kInward = 0.5f;

// ray_normals(topology, xyz) for many shapes of one topology: its stencil
// built once.
class RayDirections {
 public:
  explicit RayDirections(const CoarseTopology& topology) : topology_(topology) {
    if (topology.ray_smoothing > 0)
      stencil_ =
          ray_normal_stencil(topology.triangles, topology.num_landmarks(), topology.ray_smoothing);
  }
  MatX3f operator()(const MatX3f& xyz) const {
    return topology_.ray_smoothing == 0 ? ray_normals(topology_, xyz)
                                        : ray_normals(stencil_, topology_.triangles, xyz);
  }

 private:
  const CoarseTopology& topology_;
  NormalStencil stencil_;
};

int turned_on_face(const CoarseTopology& topology, const RayDirections& rays, const MatX3f& xyz,
                   float min_cos, std::vector<char>& out) {
  const MatX3i& T = topology.triangles;
  out.assign(static_cast<std::size_t>(T.rows()), 0);
  const MatX3f N = rays(xyz);
  int n = 0;
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    const Eigen::Vector3f a = xyz.row(T(t, 0)), b = xyz.row(T(t, 1)), c = xyz.row(T(t, 2));
    const Eigen::Vector3f face = (b - a).cross(c - a);
    const Eigen::Vector3f ray = (N.row(T(t, 0)) + N.row(T(t, 1)) + N.row(T(t, 2))).transpose();
    const float len = face.norm() * ray.norm();
    const bool bad = len > 0 && face.dot(ray) < min_cos * len;
    out[static_cast<std::size_t>(t)] = bad;
    n += bad;
  }
  return n;
}

}  // namespace

int turned_on_face(const CoarseTopology& topology, const MatX3f& xyz, float min_cos,
                   std::vector<char>& out) {
  return turned_on_face(topology, RayDirections(topology), xyz, min_cos, out);
}

int unfold_lifted_frame(const UvTriangleIndex& index, const Mesh& scan, MatX2f& px,
                        const CoarseTopology& topology, const std::vector<char>& movable,
                        float min_cos, int rounds) {
  const MatX3i& T = topology.triangles;
  const int L = static_cast<int>(topology.mean_px.rows());
  if (px.rows() != L || static_cast<int>(movable.size()) != L)
    throw Error("unfold lifted frame: " + std::to_string(px.rows()) + " positions and " +
                std::to_string(movable.size()) + " flags for " + std::to_string(L) + " landmarks");
  // The turned triangles of a configuration. One that puts a corner where no
  // scan is near (an affine prediction carried across the back of a turned
  // head, seed 7801 at 1024²: 200 px from any surface) counts as worse than
  // every other.
  const RayDirections rays(topology);
  auto turned = [&](const MatX2f& P, std::vector<char>& out) {
    MatX3f xyz;
    try {
      xyz = lift_landmarks(index, scan, P).xyz;
    } catch (const Error&) {
      std::fill(out.begin(), out.end(), 1);
      return std::pair<int, double>(static_cast<int>(T.rows()) + 1, 0.0);
    }
    return std::pair<int, double>(turned_on_face(topology, rays, xyz, min_cos, out), 0.0);
  };
  const std::vector<std::vector<int>> ring = vertex_rings(T, L);
  // Where the nearest matched landmarks put each filled one (a whole cluster
  // of fills, under the jaw, has no matched ring to follow).
  ValidMask matched(L);
  for (int i = 0; i < L; ++i) matched(i) = !movable[static_cast<std::size_t>(i)];
  const MatX2f from_matched = complete_landmarks(px, matched, topology.mean_px);
  // Three proposals for the movable corners of the turned triangles, in
  // order of preference: their ring's prediction, the nearest matched
  // landmarks', and halfway to their ring's centre (a border landmark lifted
  // onto another part of the body that the texture holds beside the face,
  // the neck below a dropped jaw: both predictions put it back where it is,
  // the coarse mesh must give way).
  auto by_ring = [&](const MatX2f& P, int i, Eigen::Vector2f& out) {
    if (!predict_from_ring(topology.mean_px, P, ring[static_cast<std::size_t>(i)], i, out))
      out = P.row(i).transpose();
    return true;
  };
  auto by_matched = [&](const MatX2f&, int i, Eigen::Vector2f& out) {
    out = from_matched.row(i).transpose();
    return true;
  };
  auto inward = [&](const MatX2f& P, int i, Eigen::Vector2f& out) {
    const std::vector<int>& r = ring[static_cast<std::size_t>(i)];
    out = P.row(i).transpose();
    if (r.empty()) return true;
    Eigen::RowVector2f c = Eigen::RowVector2f::Zero();
    for (int j : r) c += P.row(j);
    c /= static_cast<float>(r.size());
    out = (P.row(i) + kInward * (c - P.row(i))).transpose();
    return true;
  };
  std::vector<char> bad;
  return unfold_rounds(px, T, movable, turned, {by_ring, by_matched, inward}, rounds, bad);
}

int unturn_in_3d(MatX3f& xyz, const CoarseTopology& topology, const std::vector<char>& movable,
                 const MatX3f& reference, float min_cos, int rounds) {
  const MatX3i& T = topology.triangles;
  const int L = static_cast<int>(xyz.rows());
  if (static_cast<int>(movable.size()) != L || (reference.size() != 0 && reference.rows() != L))
    throw Error("unturn in 3d: " + std::to_string(L) + " positions, " +
                std::to_string(movable.size()) + " flags and " + std::to_string(reference.rows()) +
                " reference positions");
  const RayDirections rays(topology);
  std::vector<char> bad, trial;
  int turned = turned_on_face(topology, rays, xyz, min_cos, bad);
  if (turned == 0) return 0;
  const std::vector<std::vector<int>> ring = vertex_rings(T, L);
  // The fixed vertices within two rings of vertex i: the skin around it,
  // whose motion since the reference frame it follows.
  auto fixed_near = [&](int i) {
    std::vector<int> near;
    for (int j : ring[static_cast<std::size_t>(i)]) {
      near.push_back(j);
      for (int k : ring[static_cast<std::size_t>(j)]) near.push_back(k);
    }
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    std::erase_if(near, [&](int j) { return j == i || movable[static_cast<std::size_t>(j)]; });
    return near;
  };
  auto in_turned = [&](int i) {
    for (Eigen::Index t = 0; t < T.rows(); ++t)
      if (bad[static_cast<std::size_t>(t)] && (T(t, 0) == i || T(t, 1) == i || T(t, 2) == i))
        return true;
    return false;
  };
  for (int round = 0; round < rounds && turned > 0; ++round) {
    bool moved = false;
    // Gauss-Seidel in vertex order: deterministic.
    for (int i = 0; i < L && turned > 0; ++i) {
      if (!movable[static_cast<std::size_t>(i)] || !in_turned(i)) continue;
      const Eigen::Vector3f at = xyz.row(i).transpose();
      std::vector<Eigen::Vector3f> proposals;
      const std::vector<int> near = fixed_near(i);
      if (reference.size() != 0 && near.size() >= 3) {
        Eigen::MatrixX3d from(static_cast<Eigen::Index>(near.size()), 3), to(from.rows(), 3);
        for (std::size_t k = 0; k < near.size(); ++k) {
          from.row(static_cast<Eigen::Index>(k)) = reference.row(near[k]).cast<double>();
          to.row(static_cast<Eigen::Index>(k)) = xyz.row(near[k]).cast<double>();
        }
        const Pose motion = umeyama(from, to, Scaling::Rigid);
        const Eigen::Vector3f rigid =
            (motion.R * reference.row(i).transpose().cast<double>() + motion.t).cast<float>();
        proposals.push_back(rigid);
      }
      const std::vector<int>& r = ring[static_cast<std::size_t>(i)];
      if (!r.empty()) {
        Eigen::Vector3f c = Eigen::Vector3f::Zero();
        for (int j : r) c += xyz.row(j).transpose();
        c /= static_cast<float>(r.size());
        proposals.push_back(c);
      }
      // Each proposal, and a quarter and half of the way to it: the least
      // move that turns the most back keeps the vertex nearest the scan.
      int best = turned;
      Eigen::Vector3f best_at = at;
      float best_move = 0.f;
      for (const Eigen::Vector3f& p : proposals)
        for (const float part : {0.25f, 0.5f, 1.f}) {
          const Eigen::Vector3f q = at + part * (p - at);
          xyz.row(i) = q.transpose();
          const int n = turned_on_face(topology, rays, xyz, min_cos, trial);
          const float move = (q - at).norm();
          if (n < best || (n == best && best < turned && move < best_move))
            best = n, best_at = q, best_move = move;
        }
      xyz.row(i) = best_at.transpose();
      if (best < turned) {
        turned = turned_on_face(topology, rays, xyz, min_cos, bad);
        moved = true;
      }
    }
    if (!moved) break;
  }
  return turned;
}

MatX2f complete_landmarks(const MatX2f& px, const ValidMask& valid, const MatX2f& mean_px,
                          int neighbours) {
  MatX2f out = px;
  if (valid.size() == 0) return out;
  const int L = static_cast<int>(px.rows());
  std::vector<int> good;
  for (int i = 0; i < L; ++i)
    if (valid(i)) good.push_back(i);
  if (good.empty()) return out;
  for (int i = 0; i < L; ++i) {
    if (valid(i)) continue;
    std::vector<int> nb = good;
    std::sort(nb.begin(), nb.end(), [&](int a, int b) {
      return (mean_px.row(a) - mean_px.row(i)).squaredNorm() <
             (mean_px.row(b) - mean_px.row(i)).squaredNorm();
    });
    if (static_cast<int>(nb.size()) > std::max(3, neighbours))
      nb.resize(static_cast<size_t>(std::max(3, neighbours)));
    const int n = static_cast<int>(nb.size());
    Eigen::Vector2f offset = Eigen::Vector2f::Zero();
    for (int j : nb) offset += (px.row(j) - mean_px.row(j)).transpose() / static_cast<float>(n);
    Eigen::Vector2f guess = mean_px.row(i).transpose() + offset;
    if (n >= 3) {
      Eigen::MatrixXd A(n, 3), B(n, 2);
      for (int k = 0; k < n; ++k) {
        A.row(k) << mean_px(nb[k], 0) - mean_px(i, 0), mean_px(nb[k], 1) - mean_px(i, 1), 1.0;
        B.row(k) = px.row(nb[k]).cast<double>();
      }
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
      if (svd.singularValues()(2) > 1e-6 * svd.singularValues()(0))
        guess = svd.solve(B).row(2).transpose().cast<float>();
    }
    out.row(i) = guess.transpose();
  }
  return out;
}

}  // namespace hf::geom
