#include "model/gltf/face_export.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "model/core/bilinear.h"
#include "model/core/error.h"
#include "model/geom/coarse.h"
#include "model/geom/lod.h"
#include "model/gltf/gltf_io.h"
#include "model/pca/masked_fill.h"

namespace hf::gltf {
namespace {

int mode_count(const pca::AppearanceModel& m, int modes) {
  const int K = m.num_modes();
  return modes < 0 ? K : std::min(modes, K);
}

float sd(const pca::AppearanceModel& m, int k) {
  return static_cast<float>(std::sqrt(std::max(m.eigenvalues[k], 0.0)));
}

// Texels with no value: neither modelled nor substituted (pca::MaskedFill:
// the inner mouth and the eyes, as the app draws them), or not covered by any
// coarse triangle.
cv::Mat unknown_texels(const pca::AppearanceModel& m, const pca::MaskedFill& fill) {
  const int R = m.image_size();
  cv::Mat unknown(R, R, CV_8UC1, cv::Scalar(255));
  for (int t : m.texels) unknown.data[t] = 0;
  for (int t : fill.texels) unknown.data[t] = 0;
  const geom::TexelMap tm = geom::build_texel_map(m.topology);
  for (int y = 0; y < R; ++y)
    for (int x = 0; x < R; ++x)
      if (tm.triangle.at<int>(y, x) < 0) unknown.at<uint8_t>(y, x) = 255;
  return unknown;
}

// Fills the unknown texels of a CV_32FC(n) image by pull-push (Gortler et
// al. 1996): known values are averaged down a pyramid, then every level fills
// its unknown part from the smoothly upsampled coarser one. The result is
// linear in the image's values (the weights depend only on the mask), so
// filling the mean and each mode separately equals filling their sum.
cv::Mat fill_unknown(const cv::Mat& img, const cv::Mat& unknown) {
  if (cv::countNonZero(unknown) == 0) return img;
  cv::Mat w;
  cv::compare(unknown, 0, w, cv::CMP_EQ);
  w.convertTo(w, CV_32F, 1.0 / 255.0);
  std::vector<cv::Mat> V{cv::Mat()}, W{w};
  std::vector<cv::Mat> wc(img.channels(), w);
  cv::Mat wn;
  cv::merge(wc, wn);
  V[0] = img.mul(wn);
  while (V.back().cols > 1 || V.back().rows > 1) {
    const cv::Size s((V.back().cols + 1) / 2, (V.back().rows + 1) / 2);
    cv::Mat v, ww;
    cv::resize(V.back(), v, s, 0, 0, cv::INTER_AREA);
    cv::resize(W.back(), ww, s, 0, 0, cv::INTER_AREA);
    V.push_back(v);
    W.push_back(ww);
  }
  // Coarsest level: the mean of the known values.
  auto normalise = [&](const cv::Mat& v, const cv::Mat& ww) {
    cv::Mat out = v.clone();
    const int n = v.channels();
    for (int y = 0; y < v.rows; ++y)
      for (int x = 0; x < v.cols; ++x) {
        const float a = ww.at<float>(y, x);
        for (int c = 0; c < n; ++c)
          out.ptr<float>(y)[x * n + c] = a > 0 ? v.ptr<float>(y)[x * n + c] / a : 0.0f;
      }
    return out;
  };
  cv::Mat C = normalise(V.back(), W.back());
  for (int l = static_cast<int>(V.size()) - 2; l >= 0; --l) {
    cv::Mat up;
    cv::resize(C, up, V[l].size(), 0, 0, cv::INTER_LINEAR);
    // Premultiplied at this level: value = V/W where enough is known, blended
    // toward the coarser estimate where little is (W is the known fraction).
    const cv::Mat known = normalise(V[l], W[l]);
    C = up.clone();
    const int n = C.channels();
    for (int y = 0; y < C.rows; ++y)
      for (int x = 0; x < C.cols; ++x) {
        const float a = std::min(1.0f, W[l].at<float>(y, x));
        for (int c = 0; c < n; ++c) {
          float& o = C.ptr<float>(y)[x * n + c];
          o = a * known.ptr<float>(y)[x * n + c] + (1 - a) * o;
        }
      }
  }
  return C;
}

// Bilinear sample of a CV_32FC(n) image at uv in [0, 1] (x / R, y / R).
template <int N>
Eigen::Matrix<float, N, 1> sample(const cv::Mat& img, float u, float v) {
  using Vec = Eigen::Matrix<float, N, 1>;
  const BilinearTaps t =
      bilinear_taps(u * img.cols - 0.5f, v * img.rows - 0.5f, img.cols, img.rows);
  auto at = [&](int x, int y) { return Vec(Eigen::Map<const Vec>(img.ptr<float>(y) + x * N)); };
  return t.blend<Vec>(at(t.x0, t.y0), at(t.x1, t.y0), at(t.x0, t.y1), at(t.x1, t.y1));
}

float srgb_to_linear(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

MatX3f shape_at(const pca::AppearanceModel& m, const Eigen::VectorXf& b) {
  MatX3f s = m.mean_shape;
  const int K = static_cast<int>(b.size());
  if (K == 0) return s;
  const Eigen::VectorXf d = m.shape_modes.leftCols(K) * b;
  for (int l = 0; l < s.rows(); ++l) s.row(l) += d.segment<3>(3 * l).transpose();
  return s;
}

struct NodeHeights {
  geom::VecXf mean;
  std::vector<geom::VecXf> modes;
};

NodeHeights node_heights(const geom::LodGrid& grid, const FilledImages& img, int K) {
  NodeHeights h;
  h.mean = geom::node_heights(grid, img.mean_height);
  for (int k = 0; k < K; ++k) h.modes.push_back(geom::node_heights(grid, img.height_modes[k]));
  return h;
}

MatX3f regenerate(const pca::AppearanceModel& m, const geom::LodGrid& grid, const NodeHeights& h,
                  const Eigen::VectorXf& b) {
  geom::VecXf heights = h.mean;
  for (int k = 0; k < b.size(); ++k) heights += b[k] * h.modes[k];
  return geom::regenerate_mesh_from_nodes(grid, m.topology, shape_at(m, b), heights).V;
}

void check_model(const pca::AppearanceModel& m) {
  if (m.num_modes() == 0 || m.num_landmarks() == 0 || m.topology.num_triangles() == 0)
    throw Error(
        "glTF export: the model has no modes or no coarse mesh; build it with `heightface-cli "
        "build` first");
  if (m.shape_modes.rows() != 3 * m.num_landmarks() || m.height_modes.rows() != m.num_texels() ||
      m.texture_modes.rows() != 3 * m.num_texels())
    throw Error(
        "glTF export: the model's modes do not match its landmarks and texels; the model folder is "
        "damaged");
}

}  // namespace

ParamSequence training_sequence(const pca::AppearanceModel& m, int modes) {
  if (m.frames.empty())
    throw Error(
        "glTF export: the model keeps no training frames, so there is no performance to export; "
        "use --animation none or --animation FILE");
  const int K = mode_count(m, modes);
  std::vector<const pca::TrainingFrame*> f;
  for (const auto& fr : m.frames) f.push_back(&fr);
  std::stable_sort(f.begin(), f.end(), [](auto* a, auto* b) { return a->frame < b->frame; });
  ParamSequence s;
  s.params.resize(static_cast<Eigen::Index>(f.size()), K);
  int n = 0;
  for (const auto* fr : f) {
    const float t = static_cast<float>(fr->frame / m.fps);
    if (n > 0 && !(t > s.times.back())) continue;  // a repeated frame number
    s.times.push_back(t);
    for (int k = 0; k < K; ++k) s.params(n, k) = k < fr->params.size() ? fr->params[k] : 0.0f;
    s.poses.push_back(fr->pose);
    ++n;
  }
  s.params.conservativeResize(n, K);
  // The performance starts at t = 0 wherever the training started.
  const float t0 = s.times.front();
  for (float& t : s.times) t -= t0;
  return s;
}

ParamSequence track_sequence(const pca::AppearanceModel& m, const ParamTrack& track, int modes,
                             std::vector<std::string>* warnings) {
  const int K = mode_count(m, modes);
  const int N = track.num_frames(), P = static_cast<int>(track.params.cols());
  if (P > K && warnings)
    warnings->push_back("the parameter track has " + std::to_string(P) + " modes, the export " +
                        std::to_string(K) + ": modes " + std::to_string(K + 1) + ".." +
                        std::to_string(P) + " are dropped");
  ParamSequence s;
  s.times = track.times;
  s.params = Eigen::MatrixXf::Zero(N, K);
  for (int k = 0; k < std::min(P, K); ++k) {
    const float unit = track.units == ParamUnits::StdDev ? sd(m, k) : 1.0f;
    s.params.col(k) = track.params.col(k) * unit;
  }
  if (track.has_pose())
    for (int i = 0; i < N; ++i) {
      pca::Pose p;
      p.R = track.rotation[i].normalized().toRotationMatrix().cast<double>();
      if (track.translation.rows()) p.t = track.translation.row(i).transpose().cast<double>();
      if (!track.scale.empty()) p.scale = track.scale[i];
      s.poses.push_back(p);
    }
  return s;
}

FilledImages fill_model_images(const pca::AppearanceModel& m, int modes, bool textures) {
  check_model(m);
  const int K = mode_count(m, modes);
  // The masked texels as the app draws them (engine::face_data_from_model):
  // the harmonic fill of the mean and of each mode, then the substitute's
  // affine map (texture' = a texture + c, height' = height + offset; the
  // offset and c go to the mean, a scales the modes too).
  const pca::MaskedFill fill = (m.mask.empty() || cv::countNonZero(m.mask) == 0)
                                   ? pca::MaskedFill{}
                                   : pca::masked_fill_for(m);
  const int R = m.image_size();
  cv::Mat colour, offset;
  if (!fill.texels.empty()) pca::substitute_maps(fill, R, colour, offset);
  auto substitute = [&](cv::Mat& height, cv::Mat& texture, bool mean) {
    if (colour.empty()) return;
    for (int t : fill.texels) {
      const int y = t / R, x = t % R;
      const cv::Vec4f s = colour.at<cv::Vec4f>(y, x);
      if (!height.empty() && mean) height.at<float>(y, x) += offset.at<float>(y, x);
      if (!texture.empty()) {
        cv::Vec3f& c = texture.at<cv::Vec3f>(y, x);
        for (int ch = 0; ch < 3; ++ch) c[ch] = s[3] * c[ch] + (mean ? s[ch] : 0.0f);
      }
    }
  };
  const cv::Mat unknown = unknown_texels(m, fill);
  FilledImages out;
  {
    cv::Mat h = pca::mean_height_image(m), t = pca::mean_texture_image(m);
    if (!fill.texels.empty()) pca::apply_masked_fill(fill, 0, h, t);
    substitute(h, t, true);
    out.mean_texture = fill_unknown(t, unknown);
    out.mean_height = fill_unknown(h, unknown);
  }
  out.height_modes.resize(K);
  if (textures) out.texture_modes.resize(K);
  tbb::parallel_for(0, K, [&](int k) {
    cv::Mat h = pca::mode_height_image(m, k),
            t = textures ? pca::mode_texture_image(m, k) : cv::Mat();
    if (!fill.texels.empty()) pca::apply_masked_fill(fill, k + 1, h, t);
    substitute(h, t, false);
    out.height_modes[k] = fill_unknown(h, unknown);
    if (textures) out.texture_modes[k] = fill_unknown(t, unknown);
  });
  return out;
}

MatX3f regenerate_positions(const pca::AppearanceModel& m, const geom::LodGrid& grid,
                            const FilledImages& img, const Eigen::VectorXf& params) {
  return regenerate(m, grid, node_heights(grid, img, static_cast<int>(params.size())), params);
}

namespace {

using MatX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

// The design row of frame i: 1, b_ik / sd_k.
Eigen::RowVectorXd design_row(const Eigen::MatrixXf& params, int i, const Eigen::VectorXd& sdv) {
  const int K = static_cast<int>(sdv.size());
  Eigen::RowVectorXd a(K + 1);
  a[0] = 1.0;
  for (int k = 0; k < K; ++k) a[k + 1] = params(i, k) / sdv[k];
  return a;
}

// Least squares spreads the error over the frames; the export promises a
// maximum. The vertices whose worst frame is off by more than half of the
// worst of all (the 4096 worst at most) are refitted for their maximum:
// Lawson's iteratively reweighted least squares for the Chebyshev fit (each
// frame's weight times its residual's length, renormalised to sum N; the
// same ridge toward the central difference), 40 rounds, the round with the
// smallest maximum kept (the first round is the least-squares fit, so no
// vertex gets worse). The vertices are independent, so the result does not
// depend on the threads.
// S: rows M, sd_k D_k (as fit_to_frames solves them), refitted in place;
// f.modes still holds the central differences.
void refit_worst_vertices(const pca::AppearanceModel& m, const geom::LodGrid& grid,
                          const NodeHeights& h, const Eigen::MatrixXf& params,
                          const Eigen::VectorXd& sdv, double lambda, const LinearFace& f,
                          Eigen::MatrixXd& S) {
  const int K = static_cast<int>(sdv.size()), N = static_cast<int>(params.rows());
  const int V = static_cast<int>(f.mean.rows());
  Eigen::MatrixXd A(N, K + 1);
  for (int i = 0; i < N; ++i) A.row(i) = design_row(params, i, sdv);
  auto exact = [&](int i) {
    return regenerate(m, grid, h, params.row(i).transpose().head(K)).cast<double>().eval();
  };
  // Each vertex's worst frame under the least-squares fit (blocks of frames
  // in parallel; a maximum does not depend on the order).
  std::vector<double> worst(V, 0.0);
  const int block = 16;
  for (int i0 = 0; i0 < N; i0 += block) {
    const int n = std::min(block, N - i0);
    std::vector<Eigen::VectorXd> err(n);
    tbb::parallel_for(0, n, [&](int r) {
      const MatX3d x = exact(i0 + r);
      const Eigen::RowVectorXd lin = A.row(i0 + r) * S;
      err[r] = (x - Eigen::Map<const MatX3d>(lin.data(), V, 3)).rowwise().norm();
    });
    for (int r = 0; r < n; ++r)
      for (int v = 0; v < V; ++v) worst[v] = std::max(worst[v], err[r][v]);
  }
  const double cut = 0.5 * *std::max_element(worst.begin(), worst.end());
  std::vector<int> sel;
  for (int v = 0; v < V; ++v)
    if (worst[v] > cut && cut > 0) sel.push_back(v);
  if (sel.empty()) return;
  // The worst 4096 at most (an error spread evenly would otherwise refit
  // every vertex: 40 solves each); ties by index, deterministic.
  const size_t kMaxRefit = 4096;
  if (sel.size() > kMaxRefit) {
    std::stable_sort(sel.begin(), sel.end(), [&](int a, int b) { return worst[a] > worst[b]; });
    sel.resize(kMaxRefit);
    std::sort(sel.begin(), sel.end());
  }
  // Their positions in every frame.
  std::vector<Eigen::MatrixXd> Y(sel.size(), Eigen::MatrixXd(N, 3));
  tbb::parallel_for(0, N, [&](int i) {
    const MatX3d x = exact(i);
    for (size_t j = 0; j < sel.size(); ++j) Y[j].row(i) = x.row(sel[j]);
  });
  tbb::parallel_for(0, static_cast<int>(sel.size()), [&](int j) {
    const int v = sel[j];
    Eigen::MatrixXd prior = Eigen::MatrixXd::Zero(K + 1, 3);  // the ridge's pull
    for (int k = 0; k < K; ++k)
      prior.row(k + 1) = lambda * sdv[k] * f.modes[k].row(v).cast<double>();
    Eigen::VectorXd w = Eigen::VectorXd::Ones(N);
    Eigen::MatrixXd best = S.middleCols(3 * v, 3);
    double best_max = worst[v];
    for (int round = 0; round < 40; ++round) {
      Eigen::MatrixXd G = A.transpose() * w.asDiagonal() * A;
      G.diagonal().tail(K).array() += lambda;
      const Eigen::MatrixXd C = G.ldlt().solve(A.transpose() * w.asDiagonal() * Y[j] + prior);
      const Eigen::VectorXd r = (Y[j] - A * C).rowwise().norm();
      if (r.maxCoeff() < best_max) {
        best_max = r.maxCoeff();
        best = C;
      }
      w = w.cwiseProduct(r);
      const double sum = w.sum();
      if (!(sum > 0)) break;
      w *= N / sum;
    }
    S.middleCols(3 * v, 3) = best;
  });
}

// Replaces the central differences of `f` (mean and modes) by the least-squares
// fit to the exact regenerations at the rows of `params` (N x K, model units):
// min over M, D of sum_i |X(b_i) - M - sum_k b_ik D_k|^2
//   + lambda N sum_k sd_k^2 |D_k - D_k^cd|^2,
// the ridge (lambda = 1e-3, in units of one sd) pulling a mode the frames
// barely move toward its central difference. Normal equations in double,
// accumulated over blocks of frames in order (deterministic), solved once.
void fit_to_frames(const pca::AppearanceModel& m, const geom::LodGrid& grid, const NodeHeights& h,
                   const Eigen::MatrixXf& params, LinearFace& f) {
  const int K = f.num_modes(), N = static_cast<int>(params.rows());
  const Eigen::Index P = f.mean.rows() * 3;
  Eigen::VectorXd sdv(K);
  for (int k = 0; k < K; ++k) sdv[k] = sd(m, k) > 0 ? sd(m, k) : 1.0;
  // Columns: 1, b_k / sd_k (well scaled); rows of the solution: M, sd_k D_k.
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(K + 1, K + 1), RHS = Eigen::MatrixXd::Zero(K + 1, P);
  const int block = 16;
  for (int i0 = 0; i0 < N; i0 += block) {
    const int n = std::min(block, N - i0);
    Eigen::MatrixXd A(n, K + 1), X(n, P);
    tbb::parallel_for(0, n, [&](int r) {
      const MatX3f x = regenerate(m, grid, h, params.row(i0 + r).transpose().head(K));
      X.row(r) = Eigen::Map<const Eigen::RowVectorXf>(x.data(), P).cast<double>();
      A.row(r) = design_row(params, i0 + r, sdv);
    });
    G.noalias() += A.transpose() * A;
    RHS.noalias() += A.transpose() * X;
  }
  const double lambda = 1e-3 * N;
  for (int k = 0; k < K; ++k) {
    G(k + 1, k + 1) += lambda;
    RHS.row(k + 1) +=
        lambda * sdv[k] * Eigen::Map<const Eigen::RowVectorXf>(f.modes[k].data(), P).cast<double>();
  }
  Eigen::MatrixXd S = G.ldlt().solve(RHS);
  refit_worst_vertices(m, grid, h, params, sdv, lambda, f, S);
  Eigen::Map<Eigen::RowVectorXf>(f.mean.data(), P) = S.row(0).cast<float>();
  for (int k = 0; k < K; ++k)
    Eigen::Map<Eigen::RowVectorXf>(f.modes[k].data(), P) = (S.row(k + 1) / sdv[k]).cast<float>();
}

}  // namespace

LinearFace linearise(const pca::AppearanceModel& m, const geom::LodGrid& grid,
                     const FilledImages& img, const FaceExportOptions& o,
                     const Eigen::MatrixXf* cover, const Eigen::MatrixXf* fit) {
  const int K = static_cast<int>(img.height_modes.size());
  if (!(o.range_sd > 0)) throw Error("glTF export: the mode range must be positive (--range)");
  const NodeHeights h = node_heights(grid, img, K);
  LinearFace f;
  f.mean = regenerate(m, grid, h, Eigen::VectorXf::Zero(K));
  f.uvs = grid.uv;
  f.triangles = grid.faces;
  f.modes.resize(K);
  f.lower.resize(K);
  f.upper.resize(K);
  tbb::parallel_for(0, K, [&](int k) {
    float d = sd(m, k);
    if (!(d > 0)) d = 1.0f;
    Eigen::VectorXf b = Eigen::VectorXf::Zero(K);
    b[k] = d;
    const MatX3f plus = regenerate(m, grid, h, b);
    b[k] = -d;
    const MatX3f minus = regenerate(m, grid, h, b);
    f.modes[k] = (plus - minus) / (2 * d);
  });
  for (int k = 0; k < K; ++k) {
    f.names.push_back("mode_" + std::to_string(k + 1));
    const float d = sd(m, k) > 0 ? sd(m, k) : 1.0f;
    f.lower[k] = -o.range_sd * d;
    f.upper[k] = o.range_sd * d;
    if (cover && cover->rows() > 0 && k < cover->cols()) {
      f.lower[k] = std::min(f.lower[k], cover->col(k).minCoeff());
      f.upper[k] = std::max(f.upper[k], cover->col(k).maxCoeff());
    }
  }
  if (fit && fit->rows() > 0) fit_to_frames(m, grid, h, *fit, f);
  // glTF stores the texture once: the mean, 8-bit.
  img.mean_texture.convertTo(f.texture, CV_8UC3, 255.0);
  if (o.color_morphs) {
    const int V = static_cast<int>(f.mean.rows());
    f.mean_color = MatX3f::Ones(V, 3);
    f.color_modes.assign(K, MatX3f::Zero(V, 3));
    tbb::parallel_for(0, V, [&](int v) {
      const float u = grid.uv(v, 0), w = grid.uv(v, 1);
      const Eigen::Vector3f mean = sample<3>(img.mean_texture, u, w);  // BGR
      for (int k = 0; k < K; ++k) {
        const float d = sd(m, k) > 0 ? sd(m, k) : 1.0f;
        const Eigen::Vector3f t = sample<3>(img.texture_modes[k], u, w) * d;
        for (int c = 0; c < 3; ++c) {
          // COLOR_0 multiplies the texture in linear light: the relative
          // change of the linear colour per unit b_k (central difference).
          const float base = std::max(srgb_to_linear(mean[c]), 1e-3f);
          const float diff = srgb_to_linear(mean[c] + t[c]) - srgb_to_linear(mean[c] - t[c]);
          f.color_modes[k](v, 2 - c) = diff / (2 * d * base);  // BGR -> RGB
        }
      }
    });
  }
  return f;
}

LinearityReport linearisation_error(const pca::AppearanceModel& m, const geom::LodGrid& grid,
                                    const FilledImages& img, const LinearFace& face,
                                    const Eigen::MatrixXf& params) {
  LinearityReport r;
  const int K = face.num_modes();
  const NodeHeights h = node_heights(grid, img, K);
  double sum2 = 0;
  for (Eigen::Index i = 0; i < params.rows(); ++i) {
    const Eigen::VectorXf b = params.row(i).transpose().head(K);
    const MatX3f exact = regenerate(m, grid, h, b);
    const MatX3f lin = linear_positions(face, b);
    const Eigen::VectorXf d = (exact - lin).rowwise().norm();
    r.max_mm = std::max(r.max_mm, static_cast<double>(d.maxCoeff()));
    sum2 += d.squaredNorm();
    for (int k = 0; k < K; ++k)
      if (sd(m, k) > 0)
        r.max_params_sd = std::max(r.max_params_sd, std::abs(b[k] / sd(m, k)) * 1.0);
    ++r.samples;
  }
  if (r.samples) r.rms_mm = std::sqrt(sum2 / (static_cast<double>(r.samples) * face.mean.rows()));
  return r;
}

Animation to_animation(const LinearFace& face, WeightMapping mapping, const ParamSequence& s,
                       const std::string& name) {
  Animation a;
  a.name = name;
  a.times = s.times;
  const int N = static_cast<int>(s.times.size());
  const int T = mapping == WeightMapping::SplitSigned ? 2 * face.num_modes() : face.num_modes();
  a.weights.resize(N, T);
  for (int i = 0; i < N; ++i)
    a.weights.row(i) = to_weights(face, mapping, s.params.row(i).transpose()).transpose();
  if (!s.poses.empty()) {
    a.translation.resize(N, 3);
    bool scaled = false;
    for (int i = 0; i < N; ++i) {
      a.translation.row(i) = s.poses[i].t.transpose().cast<float>();
      a.rotation.emplace_back(Eigen::Quaterniond(s.poses[i].R).normalized().cast<float>());
      a.scale.push_back(static_cast<float>(s.poses[i].scale));
      scaled = scaled || std::abs(s.poses[i].scale - 1.0) > 1e-9;
    }
    if (!scaled) a.scale.clear();
  }
  return a;
}

FaceExport build_face_export(const pca::AppearanceModel& m, const FaceExportOptions& o,
                             const ParamTrack* track, const Progress& progress) {
  check_model(m);
  FaceExport out;
  const int K = mode_count(m, o.modes);
  if (K < 1) throw Error("glTF export: --modes must be at least 1");
  ParamSequence seq;
  const bool animated = o.animation != AnimationSource::None;
  if (o.animation == AnimationSource::Training) seq = training_sequence(m, K);
  if (o.animation == AnimationSource::Track) {
    if (!track) throw Error("glTF export: --animation FILE needs a parameter track");
    seq = track_sequence(m, *track, K, &out.warnings);
  }
  progress.step("filling masked texels", 0.0);
  const FilledImages img = fill_model_images(m, K, o.color_morphs);
  progress.step("linearising the modes", 0.3);
  const geom::LodGrid grid = geom::build_lod_grid(m.topology, o.lod);
  // The training performance the targets are fitted to (when asked and there
  // is one with more frames than modes).
  Eigen::MatrixXf training;
  if (o.fit_training && static_cast<int>(m.frames.size()) > K)
    training =
        o.animation == AnimationSource::Training ? seq.params : training_sequence(m, K).params;
  out.face = linearise(m, grid, img, o, animated && o.cover_animation ? &seq.params : nullptr,
                       training.rows() ? &training : nullptr);
  progress.step("morph targets", 0.6);
  out.asset.mesh = to_morph_mesh(out.face, o.mapping);
  if (animated) {
    out.asset.animations.push_back(to_animation(out.face, o.mapping, seq));
    progress.step("linearity check", 0.8);
    // Every frame of a fitted training performance (what the fit promises);
    // else at most 60 frames spread over the performance.
    const int N = static_cast<int>(seq.params.rows());
    const int step =
        training.rows() && o.animation == AnimationSource::Training ? 1 : std::max(1, N / 60);
    Eigen::MatrixXf sample((N + step - 1) / step, K);
    for (int i = 0, r = 0; i < N; i += step) sample.row(r++) = seq.params.row(i);
    out.linearity = linearisation_error(m, grid, img, out.face, sample);
  }
  for (auto& w : target_warnings(out.asset.mesh)) out.warnings.push_back(w);
  out.lod = o.lod;
  out.vertices = grid.num_points();
  out.triangles = grid.num_faces();
  out.modes = K;
  progress.step("morph targets", 1.0);
  return out;
}

}  // namespace hf::gltf
