#include "model/pca/synthesis.h"

#include <string>

#include "model/core/error.h"

namespace hf::pca {
namespace {

int used_modes(const AppearanceModel& m, const Eigen::VectorXf& b) {
  if (b.size() > m.num_modes())
    throw Error("synthesis: " + std::to_string(b.size()) + " parameters given but the model has " +
                std::to_string(m.num_modes()) + " modes");
  return static_cast<int>(b.size());
}

}  // namespace

Eigen::VectorXf synthesize_shape(const AppearanceModel& m, const Eigen::VectorXf& b) {
  const int k = used_modes(m, b);
  Eigen::VectorXf s = Eigen::Map<const Eigen::VectorXf>(m.mean_shape.data(), 3 * m.num_landmarks());
  if (k) s += m.shape_modes.leftCols(k) * b;
  return s;
}
Eigen::VectorXf synthesize_height(const AppearanceModel& m, const Eigen::VectorXf& b) {
  const int k = used_modes(m, b);
  Eigen::VectorXf h = m.mean_height;
  if (k) h.noalias() += m.height_modes.leftCols(k) * b;
  return h;
}
Eigen::VectorXf synthesize_texture(const AppearanceModel& m, const Eigen::VectorXf& b) {
  const int k = used_modes(m, b);
  Eigen::VectorXf t = m.mean_texture;
  if (k) t.noalias() += m.texture_modes.leftCols(k) * b;
  return t;
}

Synthesis synthesize(const AppearanceModel& m, const Eigen::VectorXf& b, const Pose* pose) {
  Synthesis out;
  Eigen::VectorXf s = synthesize_shape(m, b);
  out.shape3d = Eigen::Map<const MatX3f>(s.data(), m.num_landmarks(), 3);
  if (pose) out.shape3d = pose->apply(out.shape3d);
  Eigen::VectorXf h = synthesize_height(m, b);
  Eigen::VectorXf t = synthesize_texture(m, b);
  out.height = texels_to_image(h.data(), 1, m.texels, m.image_size());
  out.texture = texels_to_image(t.data(), 3, m.texels, m.image_size());
  return out;
}

Projection project(const AppearanceModel& m, const geom::EncodedFrame& f, int modes) {
  const int R = m.image_size(), L = m.num_landmarks();
  const std::string who = "projection: encoded frame " + std::to_string(f.frame);
  if (f.shape3d.rows() != L)
    throw Error(who + " has " + std::to_string(f.shape3d.rows()) + " landmarks; the model has " +
                std::to_string(L));
  if (f.texture.type() != CV_32FC3 || f.texture.rows != R || f.texture.cols != R ||
      f.height.type() != CV_32FC1 || f.height.rows != R || f.height.cols != R)
    throw Error(who + ": its texture and height must be " + std::to_string(R) + " x " +
                std::to_string(R) + " CV_32FC3 and CV_32FC1, like the model's");
  const int K = modes < 0 ? m.num_modes() : std::min(modes, m.num_modes());
  Projection p;
  p.pose = umeyama(m.mean_shape, f.shape3d, m.scaling);
  MatX3f aligned = p.pose.remove(f.shape3d);
  const Eigen::Index M = m.num_texels();
  Eigen::VectorXd ds = Eigen::Map<const Eigen::VectorXf>(aligned.data(), 3 * L).cast<double>() -
                       Eigen::Map<const Eigen::VectorXf>(m.mean_shape.data(), 3 * L).cast<double>();
  Eigen::VectorXf hv(M), tv(3 * M);
  image_to_texels(f.height, 1, m.texels, hv.data());
  image_to_texels(f.texture, 3, m.texels, tv.data());
  Eigen::VectorXd dh = (hv - m.mean_height).cast<double>();
  Eigen::VectorXd dt = (tv - m.mean_texture).cast<double>();
  const BlockWeights& w = m.weights;
  const double ws = w.shape * w.shape, wh = w.height * w.height, wt = w.texture * w.texture;
  Eigen::VectorXd b = ws * (m.shape_modes.leftCols(K).cast<double>().transpose() * ds);
  // Mode columns are float; accumulate the long dot products in double.
  for (int k = 0; k < K; ++k) {
    b[k] += wh * m.height_modes.col(k).cast<double>().dot(dh) +
            wt * m.texture_modes.col(k).cast<double>().dot(dt);
  }
  p.params = b.cast<float>();
  // Residual: |W d|^2 - |b|^2 (orthonormal weighted modes).
  double total = ws * ds.squaredNorm() + wh * dh.squaredNorm() + wt * dt.squaredNorm();
  p.residual = std::max(0.0, total - b.squaredNorm());
  return p;
}

}  // namespace hf::pca
