#include "engine/ingest/atlas_gl.h"

#include <cmath>
#include <string>
#include <vector>

#include "engine/gl/context.h"
#include "engine/gl/objects.h"
#include "engine/gl/shader.h"
#include "model/core/error.h"
#include "model/ingest/cylindrical.h"
#include "model/ingest/image_ops.h"

namespace hf::engine {

ingest::CylindricalFrame reproject_atlas_gpu(const Mesh& mesh, const cv::Mat& atlas_texture,
                                             const Cylinder& cylinder, cv::Size size,
                                             const ingest::AtlasOptions& options) {
  ingest::check_atlas_input(mesh, atlas_texture);
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (atlas_texture.cols > max_size || atlas_texture.rows > max_size || size.width > max_size ||
      size.height > max_size)
    throw Error("the atlas texture (" + std::to_string(atlas_texture.cols) + "x" +
                std::to_string(atlas_texture.rows) +
                ") or the cylindrical map is larger than this "
                "GPU's largest texture (" +
                std::to_string(max_size) + "); use the CPU path");

  ingest::CylindricalFrame out;
  out.mesh = ingest::with_cylindrical_uv(mesh, cylinder);
  const Mesh& cyl = out.mesh;
  const int W = size.width, H = size.height;

  // Unindexed corners: cylindrical pixel (2), atlas uv (2), radius (1).
  std::vector<float> verts;
  verts.reserve(static_cast<size_t>(mesh.num_faces()) * 3 * 5);
  float max_radius = 1.f;
  auto corner = [&](int f, int k, float dx) {
    const Eigen::Vector2f px = uv_to_pixel(cyl.UV.row(cyl.FUV(f, k)).transpose(), W, H);
    const Eigen::Vector3f p = mesh.V.row(mesh.F(f, k)).transpose();
    const float r = std::hypot(p.x() - cylinder.cx, p.z() - cylinder.cz);
    max_radius = std::max(max_radius, r);
    const Eigen::Vector2f a = mesh.UV.row(mesh.FUV(f, k)).transpose();
    verts.insert(verts.end(), {px.x() + dx, px.y(), a.x(), a.y(), r});
  };
  for (int f = 0; f < mesh.num_faces(); ++f) {
    bool past_seam = false;
    for (int k = 0; k < 3; ++k) {
      corner(f, k, 0.f);
      past_seam |= cyl.UV(cyl.FUV(f, k), 0) > 1.f;
    }
    if (past_seam)
      for (int k = 0; k < 3; ++k) corner(f, k, -static_cast<float>(W));
  }
  max_radius *= 1.01f;

  Texture atlas = Texture::make_2d(atlas_texture.cols, atlas_texture.rows, GL_RGBA8);
  atlas.upload(atlas_texture);
  atlas.set_filter(GL_LINEAR, GL_LINEAR);
  atlas.set_wrap(GL_CLAMP_TO_EDGE);
  Texture target = Texture::make_2d(W, H, GL_RGBA8);
  Renderbuffer depth(W, H, GL_DEPTH_COMPONENT32F);
  Framebuffer fb;
  fb.attach_color(0, target);
  fb.attach_depth(depth);
  fb.check_complete();

  Buffer vb;
  vb.allocate(GL_ARRAY_BUFFER, verts.size() * sizeof(float), verts.data());
  VertexArray vao;
  const size_t stride = 5 * sizeof(float);
  vao.attribute(0, vb, 2, stride, 0);
  vao.attribute(1, vb, 2, stride, 2 * sizeof(float));
  vao.attribute(2, vb, 1, stride, 4 * sizeof(float));

  Program prog = Program::from_files({"ingest_atlas.vert.glsl", "ingest_atlas.frag.glsl"});
  fb.bind();
  glViewport(0, 0, W, H);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glClearColor(0, 0, 0, 0);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  prog.use();
  prog.set("u_size", glm::vec2(static_cast<float>(W), static_cast<float>(H)));
  prog.set("u_max_radius", max_radius);
  prog.set("u_atlas", 0);
  atlas.bind(0);
  vao.bind();
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(verts.size() / 5));
  check_gl("atlas reprojection draw");
  const cv::Mat rgba = read_pixels(fb.id(), 0, 0, 0, W, H, CV_8UC4);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDisable(GL_DEPTH_TEST);

  std::vector<cv::Mat> ch;
  cv::split(rgba, ch);
  cv::merge(std::vector<cv::Mat>{ch[0], ch[1], ch[2]}, out.texture);
  out.covered = ch[3] > 127;
  if (options.fill == ingest::HoleFill::PushPull) ingest::fill_push_pull(out.texture, out.covered);
  return out;
}

}  // namespace hf::engine
