#include "engine/render/face_renderer.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "engine/gl/context.h"
#include "model/core/error.h"
#include "model/geom/surface.h"

namespace hf::engine {

namespace {

constexpr GLuint kTermsBinding = 0;

std::unique_ptr<Texture> make_target(int w, int h, GLenum format, Framebuffer& fb) {
  auto t = std::make_unique<Texture>(Texture::make_2d(w, h, format));
  t->set_filter(GL_NEAREST, GL_NEAREST);
  fb.attach_color(0, *t);
  fb.check_complete();
  return t;
}

void check_image(const cv::Mat& m, int size, int type, const std::string& what) {
  if (m.rows != size || m.cols != size || m.type() != type)
    throw Error("face renderer: " + what + " must be " + std::to_string(size) + "x" +
                std::to_string(size) + " of type " + std::to_string(type) + ", got " +
                std::to_string(m.cols) + "x" + std::to_string(m.rows) + " type " +
                std::to_string(m.type()));
}

}  // namespace

// The coarse mesh's CPU side: mean and mode shapes (#L x 3 mm), the
// triangles and the ray directions' stencil (geom::ray_normal_stencil).
struct FaceRenderer::CoarseCpu {
  MatX3f mean;
  std::vector<MatX3f> modes;
  MatX3i triangles;
  geom::NormalStencil stencil;
};

int auto_lod(float mean_coarse_edge_mm, float pixels_per_mm, float target_px) {
  const float edge_px = mean_coarse_edge_mm * pixels_per_mm;
  const int l = static_cast<int>(std::lround(edge_px / std::max(target_px, 0.5f)));
  return std::clamp(l, 1, 64);
}

FaceRenderer::FaceRenderer(const FaceData& d) {
  size_ = d.image_size;
  pn_base_ = d.pn_base;
  modes_ = d.num_modes();
  landmarks_ = d.num_landmarks();
  triangles_ = static_cast<int>(d.triangles.size());
  if (size_ < 1) throw Error("face renderer: image_size must be positive");
  if (landmarks_ < 3 || triangles_ < 1) throw Error("face renderer: the model has no coarse mesh");
  if (modes_ > kMaxModes)
    throw Error("face renderer: " + std::to_string(modes_) + " modes, at most " +
                std::to_string(kMaxModes) + " are supported");
  if (static_cast<int>(d.mean_img.size()) != landmarks_)
    throw Error("face renderer: mean_img and mean_shape differ in landmark count");
  const bool streamed = d.height_modes.empty() && d.texture_modes.empty();
  if (!streamed && (static_cast<int>(d.height_modes.size()) != modes_ ||
                    static_cast<int>(d.texture_modes.size()) != modes_))
    throw Error("face renderer: shape, height and texture mode counts differ");
  for (const auto& t : d.triangles)
    for (int c = 0; c < 3; ++c)
      if (t[c] < 0 || t[c] >= landmarks_)
        throw Error("face renderer: a coarse triangle indexes landmark " + std::to_string(t[c]) +
                    " of " + std::to_string(landmarks_));
  check_image(d.owner, size_, CV_32SC1, "owner");
  check_image(d.mean_height, size_, CV_32FC1, "mean_height");
  check_image(d.mean_texture, size_, CV_32FC3, "mean_texture");
  for (int k = 0; k < modes_; ++k) {
    if (static_cast<int>(d.shape_modes[k].size()) != landmarks_)
      throw Error("face renderer: shape mode " + std::to_string(k) + " has the wrong size");
    if (streamed) continue;
    check_image(d.height_modes[k], size_, CV_32FC1, "height mode " + std::to_string(k));
    check_image(d.texture_modes[k], size_, CV_32FC3, "texture mode " + std::to_string(k));
  }
  const bool has_mask = !d.mask.empty();
  if (has_mask) check_image(d.mask, size_, CV_8UC1, "mask");

  cv::Mat sub_color(size_, size_, CV_32FC4, cv::Scalar(0, 0, 0, 1)),
      sub_height(size_, size_, CV_32FC1, cv::Scalar(0));
  if (!d.substitute.empty()) {
    check_image(d.substitute, size_, CV_32FC4, "substitute");
    check_image(d.substitute_height, size_, CV_32FC1, "substitute_height");
    sub_color = d.substitute;
    sub_height = d.substitute_height;
  }
  sub_color_ = std::make_unique<Texture>(Texture::make_2d(size_, size_, GL_RGBA32F));
  sub_color_->set_filter(GL_NEAREST, GL_NEAREST);
  sub_color_->upload(sub_color);
  sub_height_ = std::make_unique<Texture>(Texture::make_2d(size_, size_, GL_R32F));
  sub_height_->set_filter(GL_NEAREST, GL_NEAREST);
  sub_height_->upload(sub_height);
  if (has_mask) {
    mask_ = std::make_unique<Texture>(Texture::make_2d(size_, size_, GL_R8));
    mask_->set_filter(GL_NEAREST, GL_NEAREST);
    mask_->upload(d.mask);
  }

  // Layers: rgb texture (BGR, as given), a height; one staging image for all.
  layers_ = std::make_unique<Texture>(Texture::make_array(size_, size_, modes_ + 1, GL_RGBA32F));
  layers_->set_filter(GL_NEAREST, GL_NEAREST);
  mode_in_.assign(static_cast<size_t>(modes_), 0);
  cv::Mat rgba(size_, size_, CV_32FC4);
  auto upload_layer = [&](const cv::Mat& tex, const cv::Mat& h, int layer) {
    const cv::Mat src[] = {tex, h};
    const int from_to[] = {0, 0, 1, 1, 2, 2, 3, 3};
    cv::mixChannels(src, 2, &rgba, 1, from_to, 4);
    layers_->upload(rgba, layer);
  };
  upload_layer(d.mean_texture, d.mean_height, 0);
  if (!streamed) {
    for (int k = 0; k < modes_; ++k) upload_layer(d.texture_modes[k], d.height_modes[k], k + 1);
    mode_in_.assign(static_cast<size_t>(modes_), 1);
    modes_ready_ = modes_;
  }

  // Coarse shape and ray directions: summed on the CPU (synthesize()).
  {
    coarse_ = std::make_unique<CoarseCpu>();
    CoarseCpu& c = *coarse_;
    c.mean.resize(landmarks_, 3);
    c.modes.assign(static_cast<size_t>(modes_), MatX3f(landmarks_, 3));
    for (int i = 0; i < landmarks_; ++i) {
      const glm::vec3 p = d.mean_shape[i];
      c.mean.row(i) << p.x, p.y, p.z;
      bmin_ = i ? glm::min(bmin_, p) : p;
      bmax_ = i ? glm::max(bmax_, p) : p;
      for (int k = 0; k < modes_; ++k) {
        const glm::vec3 m = d.shape_modes[k][i];
        c.modes[k].row(i) << m.x, m.y, m.z;
      }
    }
    cv::Mat img(1, landmarks_, CV_32FC2);
    for (int i = 0; i < landmarks_; ++i)
      img.at<cv::Vec2f>(0, i) = {d.mean_img[i].x, d.mean_img[i].y};
    img_ = std::make_unique<Texture>(Texture::make_2d(landmarks_, 1, GL_RG32F));
    img_->set_filter(GL_NEAREST, GL_NEAREST);
    img_->upload(img);
    cv::Mat tri(1, triangles_, CV_32SC4);
    std::vector<GLuint> idx;
    for (int t = 0; t < triangles_; ++t) {
      const glm::ivec3 v = d.triangles[t];
      tri.at<cv::Vec4i>(0, t) = {v.x, v.y, v.z, 0};
      // Each edge once per triangle, as lines (shared edges drawn twice: harmless).
      const GLuint a = v.x, b = v.y, c = v.z;
      idx.insert(idx.end(), {a, b, b, c, c, a});
    }
    tris_ = std::make_unique<Texture>(Texture::make_2d(triangles_, 1, GL_RGBA32I));
    tris_->set_filter(GL_NEAREST, GL_NEAREST);
    tris_->upload(tri);
    c.triangles.resize(triangles_, 3);
    for (int t = 0; t < triangles_; ++t)
      c.triangles.row(t) << d.triangles[t].x, d.triangles[t].y, d.triangles[t].z;
    c.stencil = geom::ray_normal_stencil(c.triangles, landmarks_, d.ray_smoothing);
    coarse_index_.allocate(GL_ELEMENT_ARRAY_BUFFER, idx.size() * sizeof(GLuint), idx.data());
    coarse_vao_.elements(coarse_index_);
    glBindVertexArray(0);
  }

  coarse_pos_ = make_target(landmarks_, 1, GL_RGBA32F, fb_pos_);
  coarse_nrm_ = make_target(landmarks_, 1, GL_RGBA32F, fb_nrm_);
  synth_ = make_target(size_, size_, GL_RGBA32F, fb_synth_);
  // The full pass also writes the sum without one mode (base_) for the
  // one-mode passes of a slider drag: a second framebuffer with both.
  base_ = std::make_unique<Texture>(Texture::make_2d(size_, size_, GL_RGBA32F));
  base_->set_filter(GL_NEAREST, GL_NEAREST);
  fb_synth_base_.attach_color(0, *synth_);
  fb_synth_base_.attach_color(1, *base_);
  fb_synth_base_.check_complete(2);
  // Texels outside the support are 0 in every image: cleared once, never
  // synthesized (the depth test keeps the passes to the support).
  synth_depth_ = std::make_unique<Renderbuffer>(size_, size_, GL_DEPTH_COMPONENT24);
  fb_synth_.attach_depth(*synth_depth_);
  fb_synth_.check_complete();
  fb_synth_base_.attach_depth(*synth_depth_);
  fb_synth_base_.check_complete(2);
  glViewport(0, 0, size_, size_);
  glClearColor(0, 0, 0, 0);
  glClearDepth(1.0);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  if (!d.support.empty()) {
    check_image(d.support, size_, CV_8UC1, "support");
    Texture support = Texture::make_2d(size_, size_, GL_R8);
    support.set_filter(GL_NEAREST, GL_NEAREST);
    support.upload(d.support);
    Program p = Program::from_files({"fullscreen.vert.glsl", "support.frag.glsl"});
    p.use();
    support.bind(0);
    p.set("u_support", 0);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_ALWAYS);
    empty_vao_.bind();
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    glDepthFunc(GL_LESS);
    glDisable(GL_DEPTH_TEST);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  } else {
    glClearDepth(0.0);
    glClear(GL_DEPTH_BUFFER_BIT);
    glClearDepth(1.0);
  }
  synth_->set_filter(GL_LINEAR, GL_LINEAR);  // the face samples height bilinearly
  glBindFramebuffer(GL_FRAMEBUFFER, 0);

  params_.assign(static_cast<size_t>(modes_), 0.0f);
  terms_.allocate(GL_UNIFORM_BUFFER, sizeof(Terms), nullptr, GL_DYNAMIC_DRAW);

  prog_synth_ = Program::from_files({"fullscreen.vert.glsl", "synthesis.frag.glsl"});
  prog_synth_one_ =
      Program::from_files({"fullscreen.vert.glsl", "synthesis.frag.glsl"}, {"ONE_MODE 1"});
  prog_synth_all_ =
      Program::from_files({"fullscreen.vert.glsl", "synthesis.frag.glsl"}, {"NO_BASE 1"});
  prog_displace_ = Program::from_files({"face_displace.vert.glsl"}, {},
                                       {"v_model", "v_normal", "v_uv", "v_height"});
  prog_face_ = Program::from_files({"face.vert.glsl", "face.frag.glsl"});
  prog_coarse_ = Program::from_files({"coarse_overlay.vert.glsl", "flat_color.frag.glsl"});
  // For set_grid (the shading normal's sample points).
  owner_cpu_ = d.owner;
  img_cpu_ = d.mean_img;
  tris_cpu_ = d.triangles;
  prog_synth_.bind_block("Terms", kTermsBinding);
  prog_synth_one_.bind_block("Terms", kTermsBinding);
  prog_synth_all_.bind_block("Terms", kTermsBinding);
  check_gl("FaceRenderer upload");
}

FaceRenderer::~FaceRenderer() = default;

void FaceRenderer::set_params(const std::vector<float>& params) {
  std::vector<float> p(static_cast<size_t>(modes_), 0.0f);
  std::copy_n(params.begin(), std::min(params.size(), p.size()), p.begin());
  if (p == params_ && !dirty_) return;
  params_ = std::move(p);
  dirty_ = true;
}

void FaceRenderer::upload_mode(int k, const cv::Mat& layer) {
  if (k < 0 || k >= modes_) throw Error("face renderer: no mode " + std::to_string(k));
  check_image(layer, size_, CV_32FC4, "mode layer " + std::to_string(k));
  layers_->upload(layer, k + 1);
  mode_in_[k] = 1;
  const int before = modes_ready_;
  while (modes_ready_ < modes_ && mode_in_[modes_ready_]) ++modes_ready_;
  // The face changes only where the newly summed modes have weight.
  for (int i = before; i < modes_ready_; ++i)
    if (params_[i] != 0.0f) dirty_ = true;
  check_gl("FaceRenderer::upload_mode");
}

// The shading normal's central differences sample the displaced surface at
// q +- (d, 0) and q +- (0, d) in the mean-shape image, each in the coarse
// triangle that owns it (the vertex's own outside the face). Which triangle
// and where in it does not depend on the parameters: found once per grid.
// d = 1.5 texels, as face_displace.vert.glsl's comment says.
void FaceRenderer::set_grid(const GridData& g) {
  const size_t n = g.triangle.size();
  if (g.bary.size() != n || g.uv.size() != n) throw Error("face renderer: inconsistent LOD grid");
  struct Vertex {
    int triangle;
    float bary[3];
    float uv[2];
    int neighbour_triangle[4];  // +x, -x, +y, -y
    float neighbour_l[8];       // (l1, l2) in each: barycentrics (1 - l1 - l2, l1, l2)
  };
  constexpr float kStep = 1.5f;
  const glm::vec2 offsets[4] = {{kStep, 0}, {-kStep, 0}, {0, kStep}, {0, -kStep}};
  std::vector<Vertex> v(n);
  for (size_t i = 0; i < n; ++i) {
    if (g.triangle[i] < 0 || g.triangle[i] >= triangles_)
      throw Error("face renderer: LOD grid sample on coarse triangle " +
                  std::to_string(g.triangle[i]));
    Vertex& o = v[i];
    o = {g.triangle[i], {g.bary[i].x, g.bary[i].y, g.bary[i].z}, {g.uv[i].x, g.uv[i].y}, {}, {}};
    const glm::vec2 q = g.uv[i] * static_cast<float>(size_);
    for (int j = 0; j < 4; ++j) {
      const glm::vec2 p = q + offsets[j];
      const int x = std::clamp(static_cast<int>(std::floor(p.x)), 0, size_ - 1),
                y = std::clamp(static_cast<int>(std::floor(p.y)), 0, size_ - 1);
      const int owner = owner_cpu_.at<int>(y, x);
      const int t = owner >= 0 && owner < triangles_ ? owner : g.triangle[i];
      const glm::ivec3 tri = tris_cpu_[t];
      const glm::vec2 q0 = img_cpu_[tri.x], q1 = img_cpu_[tri.y], q2 = img_cpu_[tri.z];
      const glm::vec2 l = glm::inverse(glm::mat2(q1 - q0, q2 - q0)) * (p - q0);
      o.neighbour_triangle[j] = t;
      o.neighbour_l[2 * j] = l.x;
      o.neighbour_l[2 * j + 1] = l.y;
    }
  }
  grid_vb_.allocate(GL_ARRAY_BUFFER, v.size() * sizeof(Vertex), v.data());
  grid_ib_.allocate(GL_ELEMENT_ARRAY_BUFFER, g.faces.size() * sizeof(glm::ivec3), g.faces.data());
  grid_vao_.attribute_int(0, grid_vb_, 1, sizeof(Vertex), offsetof(Vertex, triangle));
  grid_vao_.attribute(1, grid_vb_, 3, sizeof(Vertex), offsetof(Vertex, bary));
  grid_vao_.attribute(2, grid_vb_, 2, sizeof(Vertex), offsetof(Vertex, uv));
  grid_vao_.attribute_int(3, grid_vb_, 4, sizeof(Vertex), offsetof(Vertex, neighbour_triangle));
  grid_vao_.attribute(4, grid_vb_, 4, sizeof(Vertex), offsetof(Vertex, neighbour_l));
  grid_vao_.attribute(5, grid_vb_, 4, sizeof(Vertex),
                      offsetof(Vertex, neighbour_l) + 4 * sizeof(float));
  grid_vao_.elements(grid_ib_);
  displaced_.allocate(GL_ARRAY_BUFFER, n * 9 * sizeof(float), nullptr, GL_DYNAMIC_COPY);
  displaced_vao_.attribute(0, displaced_, 3, 9 * sizeof(float), 0);
  displaced_vao_.attribute(1, displaced_, 3, 9 * sizeof(float), 3 * sizeof(float));
  displaced_vao_.attribute(2, displaced_, 2, 9 * sizeof(float), 6 * sizeof(float));
  displaced_vao_.attribute(3, displaced_, 1, 9 * sizeof(float), 8 * sizeof(float));
  displaced_vao_.elements(grid_ib_);
  glBindVertexArray(0);
  displaced_dirty_ = true;
  grid_level_ = g.level;
  grid_faces_ = static_cast<int>(g.faces.size());
  grid_points_ = static_cast<int>(n);
  check_gl("FaceRenderer::set_grid");
}

void FaceRenderer::update() {
  if (dirty_) {
    dirty_ = false;
    displaced_dirty_ = true;
    synthesize();
  }
  if (displaced_dirty_ && grid_points_ > 0) {
    displaced_dirty_ = false;
    displace();
  }
}

void FaceRenderer::synthesize() {
  ++synth_generation_;
  ++draw_generation_;
  GLint prev_fb = 0, vp[4];
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &prev_fb);
  glGetIntegerv(GL_VIEWPORT, vp);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_SCISSOR_TEST);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  empty_vao_.bind();

  // 1, 2. Coarse shape and ray directions on the CPU (geom::ray_normals, the
  // CPU regeneration's kernel), uploaded as #L texels each: ~150 landmarks
  // are microseconds here. The GPU's former pass 2 drew one point per
  // stencil entry (20.1k at ray smoothing 8 on the benchmark's 144-landmark
  // face) through llvmpipe's single-threaded vertex stage: ~1 ms a frame.
  {
    const CoarseCpu& c = *coarse_;
    MatX3f V = c.mean;
    for (int k = 0; k < modes_ready_; ++k)
      if (params_[k] != 0.0f) V += params_[k] * c.modes[k];
    const MatX3f N = geom::ray_normals(c.stencil, c.triangles, V);
    cv::Mat pos(1, landmarks_, CV_32FC4), nrm(1, landmarks_, CV_32FC4);
    for (int i = 0; i < landmarks_; ++i) {
      pos.at<cv::Vec4f>(0, i) = {V(i, 0), V(i, 1), V(i, 2), 1.0f};
      nrm.at<cv::Vec4f>(0, i) = {N(i, 0), N(i, 1), N(i, 2), 0.0f};
    }
    coarse_pos_->upload(pos);
    coarse_nrm_->upload(nrm);
  }

  // 3. texture + height synthesis. A slider drag changes one mode a frame:
  // the full sum is then written once with that mode left out (base_), and
  // the next frames add just that mode to it (4 fetches a texel, not K + 3).
  int changed = -1, n_changed = 0;
  if (synth_ready_ == modes_ready_) {
    for (int k = 0; k < modes_ready_; ++k)
      if (params_[k] != synth_params_[k]) {
        changed = k;
        ++n_changed;
      }
  } else {
    n_changed = -1;  // other modes summed now: all of it again
  }
  // The terms of the sum: the modes in with a non-zero parameter, but the
  // one a drag's base leaves out. An authored animation moves some of the
  // modes (the demo's: 20 of 52), so playback sums those alone.
  const bool one = n_changed == 1 && changed >= 0 && base_skip_ == changed;
  const bool first_of_drag = n_changed == 1 && changed >= 0 && !one;
  const int skip = one || first_of_drag ? changed : -1;
  Terms terms{};
  int n_terms = 0;
  for (int k = 0; k < modes_ready_; ++k)
    if (k != skip && params_[k] != 0.0f) {
      terms.weight[n_terms] = params_[k];
      terms.layer[n_terms] = k + 1;
      ++n_terms;
    }
  const Program& prog = one ? prog_synth_one_ : first_of_drag ? prog_synth_ : prog_synth_all_;
  glViewport(0, 0, size_, size_);
  prog.use();
  if (one) {
    fb_synth_.bind();
    base_->bind(0);
    prog.set("u_base", 0);
  } else {
    // The first frame of a drag writes the sum and the base without that
    // mode; several modes changed (playback): the sum alone, no base to keep.
    base_skip_ = skip;
    (first_of_drag ? fb_synth_base_ : fb_synth_).bind();
    terms_.update(GL_UNIFORM_BUFFER, 0, sizeof(Terms), &terms);
    glBindBufferBase(GL_UNIFORM_BUFFER, kTermsBinding, terms_.id());
    prog.set("u_terms", n_terms);
  }
  if (skip >= 0) {
    prog.set("u_mode", skip);
    prog.set("u_weight", params_[skip]);
  }
  layers_->bind(3);
  prog.set("u_layers", 3);
  bind_substitute(prog);
  glEnable(GL_DEPTH_TEST);  // the support only (depth 0 there, 1 elsewhere)
  glDepthFunc(GL_GREATER);
  glDepthMask(GL_FALSE);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  glDisable(GL_DEPTH_TEST);
  synth_params_ = params_;
  synth_ready_ = modes_ready_;

  glBindVertexArray(0);
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(prev_fb));
  glViewport(vp[0], vp[1], vp[2], vp[3]);
}

void FaceRenderer::bind_substitute(const Program& p) {
  sub_color_->bind(1);
  sub_height_->bind(2);
  p.set("u_sub_color", 1);
  p.set("u_sub_height", 2);
}

void FaceRenderer::bind_face_inputs(const Program& p) {
  coarse_pos_->bind(0);
  coarse_nrm_->bind(1);
  tris_->bind(3);
  synth_->bind(4);
  p.set("u_pos", 0);
  p.set("u_nrm", 1);
  p.set("u_tris", 3);
  p.set("u_synth", 4);
  p.set("u_size", static_cast<float>(size_));
  p.set("u_pn_base", pn_base_ ? 1 : 0);
}

void FaceRenderer::draw(const glm::mat4& view_proj, const glm::mat4& model, const glm::mat4& view,
                        const DrawOptions& o) {
  update();
  if (grid_faces_ == 0) return;
  const glm::mat4 mvp = view_proj * model;
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  prog_face_.use();
  synth_->bind(4);
  prog_face_.set("u_synth", 4);
  prog_face_.set("u_mvp", mvp);
  prog_face_.set("u_model", model);
  prog_face_.set("u_view", view);
  prog_face_.set("u_lighting", o.lighting ? 1 : 0);
  prog_face_.set("u_light_vs", glm::normalize(o.light_dir));
  prog_face_.set("u_height_range", std::max(o.height_range_mm, 1e-3f));
  prog_face_.set("u_shading", static_cast<int>(o.shading));
  displaced_vao_.bind();
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0f, 1.0f);
  glDrawElements(GL_TRIANGLES, 3 * grid_faces_, GL_UNSIGNED_INT, nullptr);
  glDisable(GL_POLYGON_OFFSET_FILL);
  if (o.wireframe) {
    glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
    prog_face_.set("u_shading", 4);
    prog_face_.set("u_color", glm::vec4(0.05f, 0.05f, 0.05f, 1.0f));
    glDrawElements(GL_TRIANGLES, 3 * grid_faces_, GL_UNSIGNED_INT, nullptr);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  }
  if (o.coarse_overlay) {
    // Drawn over the surface (the coarse mesh lies partly below it).
    glDisable(GL_DEPTH_TEST);
    prog_coarse_.use();
    coarse_pos_->bind(0);
    prog_coarse_.set("u_pos", 0);
    prog_coarse_.set("u_mvp", mvp);
    coarse_vao_.bind();
    prog_coarse_.set("u_color", glm::vec4(1.0f, 0.85f, 0.1f, 1.0f));
    glDrawElements(GL_LINES, 6 * triangles_, GL_UNSIGNED_INT, nullptr);
    glEnable(GL_PROGRAM_POINT_SIZE);
    prog_coarse_.set("u_color", glm::vec4(0.1f, 1.0f, 0.3f, 1.0f));
    glDrawArrays(GL_POINTS, 0, landmarks_);
    glDisable(GL_PROGRAM_POINT_SIZE);
    glEnable(GL_DEPTH_TEST);
  }
  glBindVertexArray(0);
}

cv::Mat FaceRenderer::read_height() {
  update();
  cv::Mat rgba = read_pixels(fb_synth_.id(), 0, 0, 0, size_, size_, CV_32FC4);
  cv::Mat h;
  cv::extractChannel(rgba, h, 3);
  return h;
}

cv::Mat FaceRenderer::read_texture() {
  update();
  cv::Mat rgba = read_pixels(fb_synth_.id(), 0, 0, 0, size_, size_, CV_32FC4);
  cv::Mat t;
  cv::cvtColor(rgba, t, cv::COLOR_BGRA2BGR);  // drops alpha, keeps channel order
  return t;
}

std::vector<glm::vec3> FaceRenderer::read_coarse_shape() {
  update();
  cv::Mat m = read_pixels(fb_pos_.id(), 0, 0, 0, landmarks_, 1, CV_32FC4);
  std::vector<glm::vec3> out(static_cast<size_t>(landmarks_));
  for (int i = 0; i < landmarks_; ++i) {
    const cv::Vec4f v = m.at<cv::Vec4f>(0, i);
    out[i] = {v[0], v[1], v[2]};
  }
  return out;
}

std::vector<glm::vec3> FaceRenderer::read_coarse_normals() {
  update();
  cv::Mat m = read_pixels(fb_nrm_.id(), 0, 0, 0, landmarks_, 1, CV_32FC4);
  std::vector<glm::vec3> out(static_cast<size_t>(landmarks_));
  for (int i = 0; i < landmarks_; ++i) {
    const cv::Vec4f v = m.at<cv::Vec4f>(0, i);
    const glm::vec3 n{v[0], v[1], v[2]};
    const float len = glm::length(n);
    out[i] = len > 0 ? n / len : glm::vec3(0.0f);
  }
  return out;
}

void FaceRenderer::displace() {
  ++draw_generation_;
  prog_displace_.use();
  bind_face_inputs(prog_displace_);
  grid_vao_.bind();
  // A draw needs a complete framebuffer even with rasterisation discarded
  // (a headless context has no default one): any of ours will do.
  GLint prev_fb = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &prev_fb);
  fb_pos_.bind();
  glEnable(GL_RASTERIZER_DISCARD);
  glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, displaced_.id());
  glBeginTransformFeedback(GL_POINTS);
  glDrawArrays(GL_POINTS, 0, grid_points_);
  glEndTransformFeedback();
  glDisable(GL_RASTERIZER_DISCARD);
  glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(prev_fb));
  glBindVertexArray(0);
}

std::vector<glm::vec3> FaceRenderer::capture_vertices() {
  update();
  std::vector<glm::vec3> out(static_cast<size_t>(grid_points_));
  if (grid_points_ == 0) return out;
  std::vector<float> raw(static_cast<size_t>(grid_points_) * 9);
  glBindBuffer(GL_ARRAY_BUFFER, displaced_.id());
  glGetBufferSubData(GL_ARRAY_BUFFER, 0, raw.size() * sizeof(float), raw.data());
  for (size_t i = 0; i < out.size(); ++i) out[i] = {raw[9 * i], raw[9 * i + 1], raw[9 * i + 2]};
  check_gl("FaceRenderer::capture_vertices");
  return out;
}

}  // namespace hf::engine
