#include "model/pca/local_controls.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string_view>

#include "model/core/error.h"
#include "model/geom/coarse.h"
#include "model/geom/surface.h"

namespace hf::pca {
namespace {

// The face sampled for the rotation and the figures: texels of the mean-shape
// image on a grid, each with its coarse triangle, barycentrics, texel index
// into the model's texel vectors and the 3D area (mm^2) it stands for.
struct FaceSamples {
  geom::CoarseSurface surface;
  std::vector<int> tri, texel;  // texel: index into model.texels (0..M-1)
  std::vector<Eigen::Vector3f> bary;
  std::vector<Eigen::Vector2f> img;  // texel centre, mean-shape image
  Eigen::VectorXd area;              // mm^2 per sample
  double total_area = 0;
  int size() const { return static_cast<int>(tri.size()); }
};

// stride 0: chosen so that at most max_samples samples are taken.
FaceSamples sample_face(const AppearanceModel& m, int max_samples, int stride) {
  const int R = m.image_size(), L = m.num_landmarks();
  const geom::TexelMap map = geom::build_texel_map(m.topology);
  std::vector<int> index(static_cast<std::size_t>(R) * R, -1);
  for (int i = 0; i < m.num_texels(); ++i)
    index[static_cast<std::size_t>(m.texels[static_cast<std::size_t>(i)])] = i;
  int candidates = 0;
  for (int y = 0; y < R; ++y)
    for (int x = 0; x < R; ++x)
      if (map.triangle.at<int>(y, x) >= 0 && index[static_cast<std::size_t>(y) * R + x] >= 0)
        ++candidates;
  if (stride <= 0)
    stride = std::max(
        1, static_cast<int>(std::ceil(std::sqrt(double(candidates) / std::max(1, max_samples)))));

  // Per coarse triangle: 3D area (mean shape) over image area, mm^2 per texel.
  const MatX3i& T = m.topology.triangles;
  std::vector<double> mm2_per_texel(static_cast<std::size_t>(T.rows()), 0.0);
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    const Eigen::Vector3f a = m.mean_shape.row(T(t, 0)), b = m.mean_shape.row(T(t, 1)),
                          c = m.mean_shape.row(T(t, 2));
    const Eigen::Vector2f p = m.topology.mean_img.row(T(t, 0)),
                          q = m.topology.mean_img.row(T(t, 1)),
                          r = m.topology.mean_img.row(T(t, 2));
    const double a3 = 0.5 * (b - a).cross(c - a).norm();
    const double a2 = 0.5 * std::abs((q - p).x() * (r - p).y() - (q - p).y() * (r - p).x());
    if (a2 > 0) mm2_per_texel[static_cast<std::size_t>(t)] = a3 / a2;
  }

  FaceSamples s;
  s.surface = geom::make_coarse_surface(m.topology, m.mean_shape);
  std::vector<double> area;
  const int off = stride / 2;
  for (int y = off; y < R; y += stride)
    for (int x = off; x < R; x += stride) {
      const int t = map.triangle.at<int>(y, x), i = index[static_cast<std::size_t>(y) * R + x];
      if (t < 0 || i < 0) continue;
      const cv::Vec3f b = map.barycentric.at<cv::Vec3f>(y, x);
      s.tri.push_back(t);
      s.texel.push_back(i);
      s.bary.emplace_back(b[0], b[1], b[2]);
      s.img.emplace_back(x + 0.5f, y + 0.5f);
      area.push_back(double(stride) * stride * mm2_per_texel[static_cast<std::size_t>(t)]);
    }
  (void)L;
  s.area = Eigen::Map<const Eigen::VectorXd>(area.data(), static_cast<Eigen::Index>(area.size()));
  s.total_area = s.area.sum();
  return s;
}

// Surface displacement at triangle t, barycentrics b: the coarse shape's
// displacement `ds` (3L, [x0 y0 z0 ...]) interpolated, plus the height change
// `dh` along the mean coarse surface's normal there (mm).
Eigen::Vector3d displacement(const FaceSamples& s, const MatX3i& T, int t, const Eigen::Vector3f& b,
                             const float* ds, float dh) {
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  for (int c = 0; c < 3; ++c) {
    const float* v = ds + 3 * T(t, c);
    d += double(b[c]) * Eigen::Vector3d(v[0], v[1], v[2]);
  }
  Eigen::Vector3f base, normal;
  geom::base_and_normal(s.surface, t, b, base, normal);
  return d + double(dh) * normal.cast<double>();
}

// D: 3S x K, the surface displacement of every mode per standard deviation.
Eigen::MatrixXd mode_displacements(const AppearanceModel& m, const FaceSamples& s) {
  const int K = m.num_modes(), S = s.size();
  Eigen::MatrixXd D(3 * S, K);
  for (int k = 0; k < K; ++k) {
    const double sd = std::sqrt(std::max(0.0, m.eigenvalues[k]));
    const float* ds = m.shape_modes.col(k).data();
    for (int j = 0; j < S; ++j) {
      const auto sj = static_cast<std::size_t>(j);
      D.block<3, 1>(3 * j, k) = sd * displacement(s, m.topology.triangles, s.tri[sj], s.bary[sj],
                                                  ds, m.height_modes(s.texel[sj], k));
    }
  }
  return D;
}

// rho(j, k) = |d_jk|^2, the energy density of field k at sample j.
Eigen::MatrixXd densities(const Eigen::MatrixXd& B) {
  const Eigen::Index S = B.rows() / 3;
  Eigen::MatrixXd rho(S, B.cols());
  for (Eigen::Index j = 0; j < S; ++j) rho.row(j) = B.middleRows(3 * j, 3).colwise().squaredNorm();
  return rho;
}

// The fraction of sum_j area_j rho_j inside the `fraction` of the total area
// where rho is highest (the last sample counted in part).
double locality(const Eigen::VectorXd& rho, const Eigen::VectorXd& area, double fraction) {
  const double total = rho.dot(area);
  if (!(total > 0)) return 0.0;
  std::vector<int> order(static_cast<std::size_t>(rho.size()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return rho[a] > rho[b]; });
  const double budget = fraction * area.sum();
  double used = 0, inside = 0;
  for (int j : order) {
    const double take = std::min(area[j], budget - used);
    if (take <= 0) break;
    used += take;
    inside += take * rho[j];
  }
  return inside / total;
}

// Orthomax rotation of the grouped loadings D (3S x K, rows in triples, one
// triple per sample with weight area_j): maximises
//   sum_k [ sum_j area_j rho_jk^2 - gamma / A (sum_j area_j rho_jk)^2 ],  rho = densities(D Q),
// by the standard SVD iteration (Q <- U V^T of the criterion's gradient).
Eigen::MatrixXd orthomax(const Eigen::MatrixXd& D, const Eigen::VectorXd& area,
                         const LocalControlOptions& o, int& iterations, bool& converged) {
  const Eigen::Index K = D.cols(), S = area.size();
  const double A = area.sum();
  Eigen::MatrixXd WD = D;
  for (Eigen::Index j = 0; j < S; ++j) WD.middleRows(3 * j, 3) *= area[j];
  const Eigen::MatrixXd C = D.transpose() * WD;  // K x K
  Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(K, K);
  double last = 0;
  iterations = 0;
  converged = false;
  for (int it = 0; it < o.max_iterations; ++it) {
    const Eigen::MatrixXd B = D * Q;
    const Eigen::MatrixXd rho = densities(B);
    const Eigen::VectorXd t = rho.transpose() * area;  // K: each field's energy
    Eigen::MatrixXd PB = B;
    for (Eigen::Index j = 0; j < S; ++j)
      PB.middleRows(3 * j, 3).array().rowwise() *= (area[j] * rho.row(j)).array();
    const Eigen::MatrixXd G = D.transpose() * PB - (o.gamma / A) * C * Q * t.asDiagonal();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(G, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Q = svd.matrixU() * svd.matrixV().transpose();
    const double d = svd.singularValues().sum();
    iterations = it + 1;
    if (it > 0 && d < last * (1 + o.tolerance)) {
      converged = true;
      break;
    }
    last = d;
  }
  // A control's sign is a convention: its largest entry is made positive, so
  // raising a control raises the mode that dominates it.
  for (Eigen::Index i = 0; i < K; ++i) {
    Eigen::Index r = 0;
    Q.col(i).cwiseAbs().maxCoeff(&r);
    if (Q(r, i) < 0) Q.col(i) *= -1.0;
  }
  return Q;
}

// --- regions ---

struct Anchors {
  std::array<Eigen::Vector2f, kNumFaceRegions> at;
  bool from_names = false;
};

std::optional<Eigen::Vector2f> mean_of(const AppearanceModel& m,
                                       std::initializer_list<std::string_view> prefixes) {
  Eigen::Vector2f sum = Eigen::Vector2f::Zero();
  int n = 0;
  for (std::size_t l = 0;
       l < m.landmark_names.size() && l < static_cast<std::size_t>(m.num_landmarks()); ++l)
    for (std::string_view p : prefixes)
      if (std::string_view(m.landmark_names[l]).substr(0, p.size()) == p) {
        sum += m.topology.mean_img.row(static_cast<Eigen::Index>(l)).transpose();
        ++n;
        break;
      }
  if (n == 0) return std::nullopt;
  return sum / float(n);
}

Anchors face_anchors(const AppearanceModel& m) {
  Anchors a;
  auto set = [&](FaceRegion r, const Eigen::Vector2f& p) { a.at[static_cast<std::size_t>(r)] = p; };
  const auto brow_r = mean_of(m, {"brow_right"}), brow_l = mean_of(m, {"brow_left"});
  const auto eye_r = mean_of(m, {"eye_right"}), eye_l = mean_of(m, {"eye_left"});
  const auto eye_r_out = mean_of(m, {"eye_right_outer"}),
             eye_l_out = mean_of(m, {"eye_left_outer"});
  const auto lips = mean_of(m, {"mouth", "lip"}), chin = mean_of(m, {"chin"}),
             nose = mean_of(m, {"nose"});
  if (brow_r && brow_l && eye_r && eye_l && lips && chin) {
    a.from_names = true;
    const Eigen::Vector2f eyes = 0.5f * (*eye_r + *eye_l), brows = 0.5f * (*brow_r + *brow_l);
    set(FaceRegion::Jaw, *chin);
    set(FaceRegion::Lips, *lips);
    set(FaceRegion::Nose, nose ? *nose : 0.5f * (eyes + *lips));
    set(FaceRegion::RightEye, *eye_r);
    set(FaceRegion::LeftEye, *eye_l);
    set(FaceRegion::RightBrow, *brow_r);
    set(FaceRegion::LeftBrow, *brow_l);
    set(FaceRegion::Forehead, brows + 2.5f * (brows - eyes));
    // The cheeks: below the outer eye corners, halfway down to the mouth.
    const float y = 0.5f * (eyes.y() + lips->y());
    set(FaceRegion::RightCheek, {(eye_r_out ? *eye_r_out : *eye_r).x(), y});
    set(FaceRegion::LeftCheek, {(eye_l_out ? *eye_l_out : *eye_l).x(), y});
    return a;
  }
  // No names: fixed fractions of the face's bounding box in the image, a
  // frontal face with the subject's left on the image's right.
  Eigen::Vector2f lo = Eigen::Vector2f::Constant(1e30f), hi = Eigen::Vector2f::Constant(-1e30f);
  for (Eigen::Index t = 0; t < m.topology.triangles.rows(); ++t)
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector2f p = m.topology.mean_img.row(m.topology.triangles(t, c)).transpose();
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  auto at = [&](float u, float v) {
    return Eigen::Vector2f(lo.x() + u * (hi.x() - lo.x()), lo.y() + v * (hi.y() - lo.y()));
  };
  set(FaceRegion::Forehead, at(0.5f, 0.08f));
  set(FaceRegion::RightBrow, at(0.3f, 0.25f));
  set(FaceRegion::LeftBrow, at(0.7f, 0.25f));
  set(FaceRegion::RightEye, at(0.3f, 0.38f));
  set(FaceRegion::LeftEye, at(0.7f, 0.38f));
  set(FaceRegion::Nose, at(0.5f, 0.55f));
  set(FaceRegion::RightCheek, at(0.2f, 0.6f));
  set(FaceRegion::LeftCheek, at(0.8f, 0.6f));
  set(FaceRegion::Lips, at(0.5f, 0.78f));
  set(FaceRegion::Jaw, at(0.5f, 0.95f));
  return a;
}

int nearest_region(const Anchors& a, const Eigen::Vector2f& p) {
  int best = 0;
  float best_d = 1e30f;
  for (int r = 0; r < kNumFaceRegions; ++r) {
    const float d = (a.at[static_cast<std::size_t>(r)] - p).squaredNorm();
    if (d < best_d) best_d = d, best = r;
  }
  return best;
}

}  // namespace

const char* region_name(FaceRegion region) {
  switch (region) {
    case FaceRegion::Jaw:
      return "jaw";
    case FaceRegion::Lips:
      return "lips";
    case FaceRegion::RightCheek:
      return "right cheek";
    case FaceRegion::LeftCheek:
      return "left cheek";
    case FaceRegion::Nose:
      return "nose";
    case FaceRegion::RightEye:
      return "right eye";
    case FaceRegion::LeftEye:
      return "left eye";
    case FaceRegion::RightBrow:
      return "right brow";
    case FaceRegion::LeftBrow:
      return "left brow";
    case FaceRegion::Forehead:
      return "forehead";
  }
  return "?";
}

LocalControls compute_local_controls(const AppearanceModel& m, const LocalControlOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const int K = m.num_modes();
  if (K < 1) throw Error("local controls: the model has no modes");
  if (m.shape_modes.cols() != K || m.height_modes.cols() != K)
    throw Error("local controls: the model's shape and height modes are not loaded");
  const FaceSamples s = sample_face(m, o.max_samples, 0);
  if (s.size() < 3 || !(s.total_area > 0))
    throw Error("local controls: the model's face has no modelled texels");
  const int S = s.size();

  LocalControls out;
  out.samples = S;
  out.face_area_mm2 = s.total_area;
  const Eigen::MatrixXd D = mode_displacements(m, s);
  const Eigen::MatrixXd Q = orthomax(D, s.area, o, out.iterations, out.converged);

  const Eigen::MatrixXd rho_modes = densities(D), rho = densities(D * Q);
  const double total = (rho.transpose() * s.area).sum();
  out.mode_locality.resize(static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k) {
    out.mode_locality[static_cast<std::size_t>(k)] =
        locality(rho_modes.col(k), s.area, o.area_fraction);
    out.mean_locality_modes +=
        out.mode_locality[static_cast<std::size_t>(k)] * rho_modes.col(k).dot(s.area);
  }
  out.mean_locality_modes /= std::max(total, 1e-300);

  const Anchors anchors = face_anchors(m);
  out.named_from_landmarks = anchors.from_names;
  std::vector<int> region_of(static_cast<std::size_t>(S));
  for (int j = 0; j < S; ++j)
    region_of[static_cast<std::size_t>(j)] =
        nearest_region(anchors, s.img[static_cast<std::size_t>(j)]);

  std::vector<LocalControl> controls(static_cast<std::size_t>(K));
  for (int i = 0; i < K; ++i) {
    LocalControl& c = controls[static_cast<std::size_t>(i)];
    const Eigen::VectorXd e = rho.col(i).cwiseProduct(s.area);
    const double ei = e.sum();
    std::array<double, kNumFaceRegions> share{};
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (int j = 0; j < S; ++j) {
      share[static_cast<std::size_t>(region_of[static_cast<std::size_t>(j)])] += e[j];
      centre += e[j] * s.img[static_cast<std::size_t>(j)].cast<double>();
    }
    const auto best = std::max_element(share.begin(), share.end());
    c.region = static_cast<FaceRegion>(best - share.begin());
    c.region_share = ei > 0 ? *best / ei : 0.0;
    // Both cheeks, eyes or brows when each side holds a good part and the
    // two together more than any single region.
    for (FaceRegion r : {FaceRegion::RightCheek, FaceRegion::RightEye, FaceRegion::RightBrow}) {
      const double a = share[static_cast<std::size_t>(r)],
                   b = share[static_cast<std::size_t>(r) + 1];
      if (ei > 0 && a + b > *best && std::min(a, b) > 0.3 * (a + b)) {
        c.region = r;
        c.both_sides = true;
        c.region_share = (a + b) / ei;
      }
    }
    c.locality = locality(rho.col(i), s.area, o.area_fraction);
    c.energy_share = total > 0 ? ei / total : 0.0;
    c.rms_mm = std::sqrt(ei / s.total_area);
    if (ei > 0) c.centre_img = (centre / ei).cast<float>();
    out.mean_locality_controls += c.locality * ei;
  }
  out.mean_locality_controls /= std::max(total, 1e-300);

  // Order: by region (jaw first), then by energy, the detail controls last;
  // number repeated names.
  for (LocalControl& c : controls) c.detail = c.energy_share < o.detail_share;
  auto key = [](const LocalControl& c) {
    return c.detail ? 3 * kNumFaceRegions : 3 * int(c.region) + (c.both_sides ? 0 : 1);
  };
  std::vector<int> order(static_cast<std::size_t>(K));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const LocalControl &ca = controls[static_cast<std::size_t>(a)],
                       &cb = controls[static_cast<std::size_t>(b)];
    if (key(ca) != key(cb)) return key(ca) < key(cb);
    return ca.energy_share > cb.energy_share;
  });
  out.rotation.resize(K, K);
  std::map<std::string, int> seen;
  for (int i = 0; i < K; ++i) {
    const int from = order[static_cast<std::size_t>(i)];
    out.rotation.col(i) = Q.col(from);
    LocalControl c = controls[static_cast<std::size_t>(from)];
    std::string base = region_name(c.region);
    if (c.both_sides)
      base = c.region == FaceRegion::RightCheek ? "cheeks"
             : c.region == FaceRegion::RightEye ? "eyes"
                                                : "brows";
    if (c.detail) base = "detail";
    const int n = ++seen[base];
    c.name = n > 1 ? base + " " + std::to_string(n) : base;
    if (c.locality >= o.local_threshold) {
      ++out.num_local;
      out.energy_local += c.energy_share;
    }
    out.controls.push_back(std::move(c));
  }
  for (int k = 0; k < K; ++k)
    if (out.mode_locality[static_cast<std::size_t>(k)] >= o.local_threshold)
      out.energy_local_modes += rho_modes.col(k).dot(s.area) / std::max(total, 1e-300);

  // Reconstruction: the K modes' residual, and the residual after the
  // parameters went to controls and back (the weighted modes are orthonormal
  // and the residual is orthogonal to them, so the change adds |b' - b|^2).
  for (const TrainingFrame& f : m.frames) {
    if (f.params.size() != K) continue;
    const Eigen::VectorXf back =
        params_from_controls(m, out, controls_from_params(m, out, f.params));
    out.residual_modes += f.residual;
    out.residual_controls += f.residual + (back - f.params).cast<double>().squaredNorm();
  }
  if (m.num_frames() > 0) {
    out.residual_modes /= m.num_frames();
    out.residual_controls /= m.num_frames();
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

namespace {
void check_size(const LocalControls& c, Eigen::Index n, const char* what) {
  if (c.rotation.rows() != n || c.rotation.cols() != n)
    throw Error(std::string("local controls: ") + what + " has " + std::to_string(n) +
                " entries, the controls " + std::to_string(c.rotation.rows()));
}
}  // namespace

Eigen::VectorXf mode_sd_from_controls(const LocalControls& c, const Eigen::VectorXf& control_sd) {
  check_size(c, control_sd.size(), "the control vector");
  return (c.rotation * control_sd.cast<double>()).cast<float>();
}

Eigen::VectorXf controls_from_mode_sd(const LocalControls& c, const Eigen::VectorXf& mode_sd) {
  check_size(c, mode_sd.size(), "the mode vector");
  return (c.rotation.transpose() * mode_sd.cast<double>()).cast<float>();
}

Eigen::VectorXf params_from_controls(const AppearanceModel& m, const LocalControls& c,
                                     const Eigen::VectorXf& control_sd) {
  check_size(c, m.num_modes(), "the model");
  const Eigen::VectorXd sd = m.eigenvalues.cwiseMax(0.0).cwiseSqrt();
  return mode_sd_from_controls(c, control_sd).cast<double>().cwiseProduct(sd).cast<float>();
}

Eigen::VectorXf controls_from_params(const AppearanceModel& m, const LocalControls& c,
                                     const Eigen::VectorXf& params) {
  check_size(c, m.num_modes(), "the model");
  check_size(c, params.size(), "the parameter vector");
  Eigen::VectorXd z(params.size());
  for (Eigen::Index k = 0; k < params.size(); ++k)
    z[k] = m.eigenvalues[k] > 0 ? params[k] / std::sqrt(m.eigenvalues[k]) : 0.0;
  return (c.rotation.transpose() * z).cast<float>();
}

cv::Mat control_magnitude_image(const AppearanceModel& m, const LocalControls& c, int i) {
  if (i < 0 || i >= c.num_controls())
    throw Error("local controls: no control " + std::to_string(i));
  const FaceSamples s = sample_face(m, 0, 1);
  const Eigen::VectorXd w = c.rotation.col(i).cwiseProduct(m.eigenvalues.cwiseMax(0.0).cwiseSqrt());
  const Eigen::VectorXf ds = m.shape_modes * w.cast<float>();
  const int R = m.image_size();
  cv::Mat out(R, R, CV_32FC1, cv::Scalar(0));
  for (int j = 0; j < s.size(); ++j) {
    const auto sj = static_cast<std::size_t>(j);
    const float dh = m.height_modes.row(s.texel[sj]).dot(w.cast<float>());
    const Eigen::Vector3d d =
        displacement(s, m.topology.triangles, s.tri[sj], s.bary[sj], ds.data(), dh);
    out.at<float>(static_cast<int>(s.img[sj].y()), static_cast<int>(s.img[sj].x())) =
        static_cast<float>(d.norm());
  }
  return out;
}

cv::Mat local_controls_picture(const AppearanceModel& m, const LocalControls& c, int tile,
                               int columns, int count) {
  const int K = count < 0 ? c.num_controls() : std::min(count, c.num_controls());
  if (K < 1) throw Error("local controls: no control to draw");
  columns = std::max(1, std::min(columns, K));
  const int rows = (K + columns - 1) / columns, label = 36;
  cv::Mat out(rows * (tile + label), columns * tile, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat grey;
  cv::cvtColor(mean_texture_image(m), grey, cv::COLOR_BGR2GRAY);
  cv::resize(grey, grey, {tile, tile}, 0, 0, cv::INTER_AREA);
  for (int i = 0; i < K; ++i) {
    cv::Mat mag = control_magnitude_image(m, c, i);
    cv::resize(mag, mag, {tile, tile}, 0, 0, cv::INTER_AREA);
    double hi = 0;
    cv::minMaxLoc(mag, nullptr, &hi);
    cv::Mat level(tile, tile, CV_8UC1), heat;
    for (int y = 0; y < tile; ++y)
      for (int x = 0; x < tile; ++x)
        level.at<uchar>(y, x) =
            cv::saturate_cast<uchar>(hi > 0 ? 255.0 * mag.at<float>(y, x) / hi : 0.0);
    cv::applyColorMap(level, heat, cv::COLORMAP_JET);
    // The texture in grey where the control does not move the face, the
    // colour map blended in as the displacement grows.
    cv::Mat tile_img(tile, tile, CV_8UC3);
    for (int y = 0; y < tile; ++y)
      for (int x = 0; x < tile; ++x) {
        const float g = 255.f * (0.15f + 0.7f * std::clamp(grey.at<float>(y, x), 0.f, 1.f));
        const float a = std::min(1.f, 2.f * level.at<uchar>(y, x) / 255.f);
        const cv::Vec3b h = heat.at<cv::Vec3b>(y, x);
        for (int ch = 0; ch < 3; ++ch)
          tile_img.at<cv::Vec3b>(y, x)[ch] = cv::saturate_cast<uchar>((1.f - a) * g + a * h[ch]);
      }
    const int x0 = (i % columns) * tile, y0 = (i / columns) * (tile + label);
    tile_img.copyTo(out(cv::Rect(x0, y0 + label, tile, tile)));
    const LocalControl& lc = c.controls[static_cast<std::size_t>(i)];
    char text[96];
    std::snprintf(text, sizeof text, "%d %s", i, lc.name.c_str());
    cv::putText(out, text, {x0 + 4, y0 + 15}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1,
                cv::LINE_AA);
    std::snprintf(text, sizeof text, "loc %.0f%%  %.2f mm  max %.1f", 100 * lc.locality, lc.rms_mm,
                  hi);
    cv::putText(out, text, {x0 + 4, y0 + 31}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {60, 60, 60}, 1,
                cv::LINE_AA);
  }
  return out;
}

}  // namespace hf::pca
