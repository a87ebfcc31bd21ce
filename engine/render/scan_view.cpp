#include "engine/render/scan_view.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/gl/context.h"
#include "model/core/error.h"

namespace hf::engine {

namespace {

Texture make_texture(const cv::Mat& t) {
  if (t.empty() || t.type() != CV_8UC3) throw Error("scan view: the texture must be CV_8UC3 BGR");
  const int levels =
      1 + static_cast<int>(std::floor(std::log2(static_cast<double>(std::max(t.cols, t.rows)))));
  Texture tex = Texture::make_2d(t.cols, t.rows, GL_RGB8, levels);
  tex.upload(t);
  tex.generate_mipmaps();
  tex.set_filter(GL_LINEAR_MIPMAP_LINEAR, GL_LINEAR);
  return tex;
}

}  // namespace

ScanView::ScanView(const ScanMeshData& d)
    : texture_(make_texture(d.texture)),
      prog_(Program::from_files({"scan.vert.glsl", "scan.frag.glsl"})) {
  const size_t n = d.positions.size();
  if (n % 3 != 0 || d.normals.size() != n || d.uv.size() != n)
    throw Error("scan view: positions, normals and uv must have 3 corners per triangle, got " +
                std::to_string(n) + ", " + std::to_string(d.normals.size()) + ", " +
                std::to_string(d.uv.size()));
  triangles_ = static_cast<int>(n / 3);
  std::vector<float> v(n * 8);
  for (size_t i = 0; i < n; ++i) {
    const glm::vec3 p = d.positions[i], q = d.normals[i];
    const glm::vec2 t = d.uv[i];
    std::copy_n(&p.x, 3, &v[8 * i]);
    std::copy_n(&q.x, 3, &v[8 * i + 3]);
    std::copy_n(&t.x, 2, &v[8 * i + 6]);
  }
  vb_.allocate(GL_ARRAY_BUFFER, v.size() * sizeof(float), v.data());
  vao_.attribute(0, vb_, 3, 8 * sizeof(float), 0);
  vao_.attribute(1, vb_, 3, 8 * sizeof(float), 3 * sizeof(float));
  vao_.attribute(2, vb_, 2, 8 * sizeof(float), 6 * sizeof(float));
  glBindVertexArray(0);
  check_gl("ScanView upload");
}

void ScanView::draw(const glm::mat4& view_proj, const glm::mat4& model, const glm::mat4& view,
                    const DrawOptions& o) {
  if (triangles_ == 0) return;
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  prog_.use();
  texture_.bind(0);
  prog_.set("u_texture", 0);
  prog_.set("u_mvp", view_proj * model);
  prog_.set("u_model", model);
  prog_.set("u_view", view);
  prog_.set("u_textured", o.shading == Shading::Textured ? 1 : 0);
  prog_.set("u_lighting", o.lighting ? 1 : 0);
  prog_.set("u_light_vs", glm::normalize(o.light_dir));
  vao_.bind();
  glDrawArrays(GL_TRIANGLES, 0, 3 * triangles_);
  glBindVertexArray(0);
}

}  // namespace hf::engine
