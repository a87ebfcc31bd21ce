#include "model/ingest/rig_sim.h"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>

#include "model/core/error.h"
#include "model/ingest/cylindrical.h"
#include "model/ingest/image_ops.h"
#include "model/ingest/seam.h"

namespace hf::ingest {
namespace {

cv::Vec3b to8(const Eigen::Vector3f& c) {
  return {cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
          cv::saturate_cast<uchar>(c[2])};
}

struct Chart {
  int axis = 0;
  std::vector<int> faces;
  Eigen::Vector2f lo, hi;  // bounds of the projected corners, mm
  int x = 0, y = 0;        // top-left of its rectangle in the atlas, px (gutter included)
};

const std::array<Eigen::Vector3f, 6> kAxes = {Eigen::Vector3f(0, 0, 1),  Eigen::Vector3f(1, 0, 0),
                                              Eigen::Vector3f(-1, 0, 0), Eigen::Vector3f(0, 1, 0),
                                              Eigen::Vector3f(0, -1, 0), Eigen::Vector3f(0, 0, -1)};

// In-plane basis of an axis: e1 x e2 = axis, so front-facing triangles keep
// their orientation; e2 is "up" in the chart (v up, as OBJ).
std::pair<Eigen::Vector3f, Eigen::Vector3f> basis(int axis) {
  const Eigen::Vector3f a = kAxes[axis];
  const Eigen::Vector3f up =
      std::abs(a.y()) > 0.5f ? Eigen::Vector3f(0, 0, -a.y()) : Eigen::Vector3f(0, 1, 0);
  const Eigen::Vector3f e1 = up.cross(a).normalized();
  return {e1, a.cross(e1)};
}

// Shelf packing of rectangles (w, h) into a size x size square; false when
// they do not fit. Fills (x, y) of each.
bool shelf_pack(const std::vector<cv::Size>& rects, int size, std::vector<cv::Point>& pos) {
  std::vector<int> order(rects.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return rects[a].height > rects[b].height; });
  pos.assign(rects.size(), {0, 0});
  int x = 0, y = 0, shelf = 0;
  for (int i : order) {
    const cv::Size r = rects[i];
    if (r.width > size) return false;
    if (x + r.width > size) {
      y += shelf;
      x = 0;
      shelf = 0;
    }
    if (y + r.height > size) return false;
    pos[i] = {x, y};
    x += r.width;
    shelf = std::max(shelf, r.height);
  }
  return true;
}

}  // namespace

AtlasFrame make_atlas(const Mesh& mesh_in, const cv::Mat& cylindrical_texture,
                      const Cylinder& cylinder, const AtlasLayoutOptions& opt) {
  if (cylindrical_texture.empty() || cylindrical_texture.type() != CV_8UC3)
    throw Error("make_atlas: the cylindrical texture must be an 8-bit colour image");
  const Mesh mesh = mesh_in.has_uv() ? mesh_in : with_cylindrical_uv(mesh_in, cylinder);
  const int nf = mesh.num_faces(), nv = mesh.num_vertices();
  const int S = opt.size, g = opt.gutter_px;

  // Face normals (true) and smoothed normals (mean of corner vertex normals).
  std::vector<Eigen::Vector3f> fn(nf);
  const MatX3f vn = vertex_normals(mesh);
  std::vector<float> farea(nf);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3f a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                          c = mesh.V.row(mesh.F(f, 2));
    const Eigen::Vector3f n = (b - a).cross(c - a);
    farea[f] = 0.5f * n.norm();
    fn[f] = n.normalized();
  }
  std::vector<int> label(nf);
  auto best_axis = [&](const Eigen::Vector3f& n) {
    int best = 0;
    for (int a = 1; a < 6; ++a)
      if (n.dot(kAxes[a]) > n.dot(kAxes[best])) best = a;
    return best;
  };
  for (int f = 0; f < nf; ++f) {
    Eigen::Vector3f s = Eigen::Vector3f::Zero();
    for (int k = 0; k < 3; ++k) s += vn.row(mesh.F(f, k)).transpose();
    int l = best_axis(s);
    if (fn[f].dot(kAxes[l]) <= opt.min_axis_dot) l = best_axis(fn[f]);
    label[f] = l;
  }

  // Edge adjacency.
  std::vector<std::array<int, 3>> edges;  // (min v, max v, face)
  edges.reserve(static_cast<size_t>(nf) * 3);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      edges.push_back({std::min(a, b), std::max(a, b), f});
    }
  std::sort(edges.begin(), edges.end());
  std::vector<std::vector<int>> adj(nf);
  for (size_t i = 0; i + 1 < edges.size(); ++i)
    for (size_t j = i + 1;
         j < edges.size() && edges[j][0] == edges[i][0] && edges[j][1] == edges[i][1]; ++j) {
      adj[edges[i][2]].push_back(edges[j][2]);
      adj[edges[j][2]].push_back(edges[i][2]);
    }
  // Majority smoothing of the labels keeps charts from fraying where the
  // normal sits between two axes.
  for (int it = 0; it < 4; ++it) {
    std::vector<int> next = label;
    for (int f = 0; f < nf; ++f) {
      std::array<int, 6> count{};
      for (int o : adj[f]) ++count[label[o]];
      const int maj =
          static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
      if (maj != label[f] && count[maj] >= 2 && fn[f].dot(kAxes[maj]) > opt.min_axis_dot)
        next[f] = maj;
    }
    label = next;
  }

  // Charts: connected components of equal label, among the faces in `pool`.
  std::vector<int> chart_of(nf, -1);
  auto components = [&](const std::vector<int>& pool, std::vector<Chart>& out) {
    std::vector<char> in(nf, 0);
    for (int f : pool) in[f] = 1;
    for (int seed : pool) {
      if (!in[seed]) continue;
      Chart c;
      c.axis = label[seed];
      std::vector<int> stack{seed};
      in[seed] = 0;
      while (!stack.empty()) {
        const int f = stack.back();
        stack.pop_back();
        c.faces.push_back(f);
        for (int o : adj[f])
          if (in[o] && label[o] == c.axis) {
            in[o] = 0;
            stack.push_back(o);
          }
      }
      out.push_back(std::move(c));
    }
  };
  std::vector<int> all(nf);
  std::iota(all.begin(), all.end(), 0);
  std::vector<Chart> charts;
  components(all, charts);

  auto project = [&](int axis, int v) {
    const auto [e1, e2] = basis(axis);
    const Eigen::Vector3f p = mesh.V.row(v);
    return Eigen::Vector2f(p.dot(e1), p.dot(e2));
  };
  auto bounds = [&](Chart& c) {
    c.lo = Eigen::Vector2f::Constant(1e30f);
    c.hi = Eigen::Vector2f::Constant(-1e30f);
    for (int f : c.faces)
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector2f p = project(c.axis, mesh.F(f, k));
        c.lo = c.lo.cwiseMin(p);
        c.hi = c.hi.cwiseMax(p);
      }
  };
  // The largest scale (px per mm) at which the charts fit.
  std::vector<cv::Point> pos;
  auto rects_at = [&](double s) {
    std::vector<cv::Size> r;
    for (const Chart& c : charts)
      r.emplace_back(static_cast<int>(std::ceil((c.hi.x() - c.lo.x()) * s)) + 1 + 2 * g,
                     static_cast<int>(std::ceil((c.hi.y() - c.lo.y()) * s)) + 1 + 2 * g);
    return r;
  };
  auto fit_scale = [&]() {
    double area = 0;
    for (auto& c : charts) {
      bounds(c);
      area += static_cast<double>(c.hi.x() - c.lo.x()) * (c.hi.y() - c.lo.y());
    }
    double lo = 0, hi = S / std::sqrt(std::max(area, 1e-6));
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (shelf_pack(rects_at(mid), S, pos))
        lo = mid;
      else
        hi = mid;
    }
    if (!shelf_pack(rects_at(lo), S, pos))
      throw Error("make_atlas: " + std::to_string(charts.size()) + " charts do not fit a " +
                  std::to_string(S) + " px atlas; use a larger atlas or a smaller gutter");
    return lo;
  };

  // Split charts that fold over themselves in projection: a triangle that
  // covers a texel already owned by a triangle it shares no vertex with moves
  // to a new chart.
  double scale = fit_scale();
  for (int round = 0; round < 6; ++round) {
    std::vector<int> overflow;
    for (Chart& c : charts) {
      const int w = static_cast<int>(std::ceil((c.hi.x() - c.lo.x()) * scale)) + 2;
      const int h = static_cast<int>(std::ceil((c.hi.y() - c.lo.y()) * scale)) + 2;
      cv::Mat owner(h, w, CV_32SC1, cv::Scalar(-1));
      std::vector<int> keep;
      for (int f : c.faces) {
        Eigen::Vector2f p[3];
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector2f q = project(c.axis, mesh.F(f, k));
          p[k] =
              Eigen::Vector2f((q.x() - c.lo.x()) * scale + 0.5f, (c.hi.y() - q.y()) * scale + 0.5f);
        }
        bool clash = false;
        rasterise_triangle(p[0], p[1], p[2], w, h, [&](int x, int y, float, float, float) {
          const int o = owner.at<int>(y, x);
          if (o < 0 || clash) return;
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
              if (mesh.F(o, i) == mesh.F(f, j)) return;
          clash = true;
        });
        if (clash) {
          overflow.push_back(f);
          continue;
        }
        keep.push_back(f);
        rasterise_triangle(p[0], p[1], p[2], w, h,
                           [&](int x, int y, float, float, float) { owner.at<int>(y, x) = f; });
      }
      c.faces = std::move(keep);
    }
    std::erase_if(charts, [](const Chart& c) { return c.faces.empty(); });
    if (overflow.empty()) break;
    components(overflow, charts);
    scale = fit_scale();
  }
  scale = fit_scale();
  for (size_t i = 0; i < charts.size(); ++i) {
    charts[i].x = pos[i].x;
    charts[i].y = pos[i].y;
  }

  // Per-corner atlas UVs.
  AtlasFrame out;
  out.charts = static_cast<int>(charts.size());
  out.mesh.V = mesh.V;
  out.mesh.F = mesh.F;
  out.mesh.FUV.resize(nf, 3);
  std::vector<Eigen::Vector2f> uv;
  std::vector<int> slot(nv, -1);
  std::vector<std::array<Eigen::Vector2f, 3>> atlas_px(nf);
  for (const Chart& c : charts) {
    std::vector<int> used;
    for (int f : c.faces)
      for (int k = 0; k < 3; ++k) {
        const int v = mesh.F(f, k);
        if (slot[v] < 0) {
          const Eigen::Vector2f q = project(c.axis, v);
          const Eigen::Vector2f px(c.x + g + 0.5f + (q.x() - c.lo.x()) * static_cast<float>(scale),
                                   c.y + g + 0.5f + (c.hi.y() - q.y()) * static_cast<float>(scale));
          slot[v] = static_cast<int>(uv.size());
          uv.push_back(pixel_to_uv(px, S, S));
          used.push_back(v);
        }
        out.mesh.FUV(f, k) = slot[v];
        atlas_px[f][k] = uv_to_pixel(uv[slot[v]], S, S);
      }
    for (int v : used) slot[v] = -1;
  }
  out.mesh.UV.resize(static_cast<Eigen::Index>(uv.size()), 2);
  for (size_t i = 0; i < uv.size(); ++i)
    out.mesh.UV.row(static_cast<Eigen::Index>(i)) = uv[i].transpose();

  // Re-render the texture into the atlas.
  out.texture = cv::Mat(S, S, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat known(S, S, CV_8UC1, cv::Scalar(0));
  const int Wc = cylindrical_texture.cols, Hc = cylindrical_texture.rows;
  for (int f = 0; f < nf; ++f) {
    const auto t = unwrapped_corner_uv(mesh, f);
    rasterise_triangle(atlas_px[f][0], atlas_px[f][1], atlas_px[f][2], S, S,
                       [&](int x, int y, float b0, float b1, float b2) {
                         const Eigen::Vector2f u = b0 * t[0] + b1 * t[1] + b2 * t[2];
                         const Eigen::Vector2f p = uv_to_pixel(u, Wc, Hc);
                         out.texture.at<cv::Vec3b>(y, x) =
                             to8(sample_bilinear(cylindrical_texture, p.x(), p.y(), Wrap::RepeatX));
                         known.at<uchar>(y, x) = 255;
                       });
  }
  // Gutters: grow each chart's border colours outward a few texels (so
  // bilinear lookups at chart edges stay on the chart's colours), then fill
  // the rest smoothly.
  for (int it = 0; it < g; ++it) {
    cv::Mat next = known.clone();
    for (int y = 0; y < S; ++y)
      for (int x = 0; x < S; ++x) {
        if (known.at<uchar>(y, x)) continue;
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        int n = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= S || yy >= S || !known.at<uchar>(yy, xx)) continue;
            const cv::Vec3b c = out.texture.at<cv::Vec3b>(yy, xx);
            sum += Eigen::Vector3f(c[0], c[1], c[2]);
            ++n;
          }
        if (n == 0) continue;
        out.texture.at<cv::Vec3b>(y, x) =
            to8(sum / static_cast<float>(n) + Eigen::Vector3f::Constant(0.5f));
        next.at<uchar>(y, x) = 255;
      }
    known = next;
  }
  fill_push_pull(out.texture, known);
  return out;
}

std::vector<SimCamera> frontal_rig(const Eigen::Vector3f& centre, const RigOptions& opt) {
  if (opt.cameras < 1) throw Error("frontal_rig: the rig needs at least one camera");
  std::vector<SimCamera> rig;
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  const int K = opt.cameras;
  const int reference = K / 2;
  const float deg = std::numbers::pi_v<float> / 180.f;
  for (int i = 0; i < K; ++i) {
    const float yaw =
        K == 1 ? 0.f : (-0.5f * opt.yaw_span_deg + opt.yaw_span_deg * i / (K - 1)) * deg;
    const float pitch = (i % 2 ? 6.f : -4.f) * deg;
    const Eigen::Vector3f C =
        centre + opt.distance_mm * Eigen::Vector3f(std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                                                   std::cos(yaw) * std::cos(pitch));
    const Eigen::Vector3d z = (centre - C).normalized().cast<double>();
    const Eigen::Vector3d down(0, -1, 0);
    const Eigen::Vector3d y = (down - down.dot(z) * z).normalized();
    const Eigen::Vector3d x = y.cross(z);
    SimCamera s;
    Camera& c = s.camera;
    c.name = "cam" + std::to_string(i);
    c.image_size = opt.image_size;
    c.R.row(0) = x.transpose();
    c.R.row(1) = y.transpose();
    c.R.row(2) = z.transpose();
    c.t = -c.R * C.cast<double>();
    const double f = opt.image_size.height * opt.distance_mm / opt.field_mm * (1 + 0.02 * U(rng));
    c.K << f, 0, (opt.image_size.width - 1) / 2.0 + 4 * U(rng), 0, f * (1 + 0.002 * U(rng)),
        (opt.image_size.height - 1) / 2.0 + 4 * U(rng), 0, 0, 1;
    const double d = opt.distortion;
    c.distortion << d * (-0.08 + 0.02 * U(rng)), d * (0.03 + 0.01 * U(rng)), d * 0.0008 * U(rng),
        d * 0.0008 * U(rng), d * 0.005 * U(rng);
    c.colour_reference = i == reference;
    if (i != reference)
      for (int ch = 0; ch < 3; ++ch)
        s.gain[ch] =
            1.f + opt.exposure_spread * (0.06f * U(rng) + (i < reference ? 0.08f : -0.08f));
    rig.push_back(s);
  }
  return rig;
}

cv::Mat render_camera(const Mesh& mesh_in, const cv::Mat& cylindrical_texture, const SimCamera& sim,
                      const cv::Scalar& background) {
  if (cylindrical_texture.empty() || cylindrical_texture.type() != CV_8UC3)
    throw Error("render_camera: the cylindrical texture must be an 8-bit colour image");
  if (!mesh_in.has_uv())
    throw Error("render_camera: the mesh needs cylindrical texture coordinates");
  const Mesh& mesh = mesh_in;
  const CameraRaster r = rasterise_camera(mesh, sim.camera);
  cv::Mat img(sim.camera.image_size, CV_8UC3, background);
  const int Wc = cylindrical_texture.cols, Hc = cylindrical_texture.rows;
  tbb::parallel_for(0, img.rows, [&](int y) {
    for (int x = 0; x < img.cols; ++x) {
      const int f = r.face.at<int>(y, x);
      if (f < 0) continue;
      const cv::Vec3f b = r.bary.at<cv::Vec3f>(y, x);
      const auto t = unwrapped_corner_uv(mesh, f);
      const Eigen::Vector2f u = b[0] * t[0] + b[1] * t[1] + b[2] * t[2];
      const Eigen::Vector2f p = uv_to_pixel(u, Wc, Hc);
      const Eigen::Vector3f c = sample_bilinear(cylindrical_texture, p.x(), p.y(), Wrap::RepeatX);
      img.at<cv::Vec3b>(y, x) = to8(c.cwiseProduct(sim.gain) + Eigen::Vector3f::Constant(0.0f));
    }
  });
  return img;
}

}  // namespace hf::ingest
