#pragma once
// The live face on the GPU (Sidorov et al. 2007, section 5): the model's mean
// and modes are uploaded once as texture arrays; a parameter change uploads
// the non-zero parameters and their modes (a uniform buffer) and re-runs
// three small steps:
//   1. coarse shape: mean shape + sum_k b_k shape mode_k per landmark,
//   2. coarse normals: the ray directions (geom::ray_normals, the CPU
//      regeneration's own kernel), both on the CPU (~150 landmarks) and
//      uploaded as #L x 1 float textures,
//   3. synthesis: R x R RGBA32F, rgb = texture (BGR order, as the model),
//      a = height (mm), mean + sum_k b_k mode_k from one texture array
//      (over the modes with b_k != 0: the others add exactly 0),
//      masked texels substituted (FaceData::substitute). When one parameter
//      changes (a slider drag) the sum is written once without that mode,
//      and the next changes of it add b_k mode_k to that (two fetches).
// The LOD grid's vertices are then displaced in the vertex shader: base point
// and interpolated, normalised normal on the coarse mesh plus the bilinearly
// sampled height along it, the same formula as geom::regenerate_mesh.
#include <glm/glm.hpp>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/gl/objects.h"
#include "engine/gl/shader.h"
#include "engine/render/face_data.h"

namespace hf::engine {

enum class Shading {
  Textured,  // synthesized texture, lit
  Clay,      // uniform grey, lit: shows the geometry
  Height,    // height colour map, lit
  Normals,   // surface normal as colour
};

struct DrawOptions {
  Shading shading = Shading::Textured;
  bool lighting = true;
  bool wireframe = false;                 // LOD grid edges over the face
  bool coarse_overlay = false;            // coarse mesh edges and landmarks
  glm::vec3 light_dir{0.3f, 0.4f, 1.0f};  // towards the light, view space
  float height_range_mm = 3.0f;           // colour map range for Shading::Height
  bool operator==(const DrawOptions&) const = default;
};

class FaceRenderer {
 public:
  static constexpr int kMaxModes = 256;

  // Uploads the model (mean, modes, mask, topology). Needs a current GL 3.3
  // context; throws hf::Error for inconsistent data (sizes, counts, K > 256).
  // A FaceData without mode images (height_modes and texture_modes both
  // empty, K shape modes) starts with the mean alone: the mode images then
  // come one at a time through upload_mode (a model read in steps).
  explicit FaceRenderer(const FaceData& data);
  ~FaceRenderer();
  FaceRenderer(const FaceRenderer&) = delete;
  FaceRenderer& operator=(const FaceRenderer&) = delete;

  int num_modes() const { return modes_; }
  int image_size() const { return size_; }
  int num_landmarks() const { return landmarks_; }

  // Uploads mode k's images: `layer` R x R CV_32FC4 (b, g, r texture, height
  // mm), as engine::face_mode_layer makes them. Throws hf::Error for a wrong
  // k or size. Synthesis sums modes 0..modes_ready()-1, the uploaded prefix
  // (shape, height and texture alike): the parameters of modes not yet in
  // count once they are.
  void upload_mode(int k, const cv::Mat& layer);
  int modes_ready() const { return modes_ready_; }

  // Sets the K parameters (missing ones are 0, extra ones ignored): uploads
  // K floats and marks the synthesis dirty. No GL work if unchanged.
  void set_params(const std::vector<float>& params);
  const std::vector<float>& params() const { return params_; }

  // Uploads a LOD grid (vertex and index buffers).
  void set_grid(const GridData& grid);
  int grid_level() const { return grid_level_; }
  int num_grid_triangles() const { return grid_faces_; }

  // Runs the three synthesis passes if the parameters changed since the last
  // call. Leaves viewport and framebuffer changed: call before binding the
  // target of draw().
  void update();

  // Draws the face into the bound framebuffer (depth test on) with
  // `view_proj` * `model` (model: the rigid pose, model -> world).
  void draw(const glm::mat4& view_proj, const glm::mat4& model, const glm::mat4& view,
            const DrawOptions& options);

  // Results of the last update(), read back (slow: for tests and the CLI).
  cv::Mat read_height();                         // R x R CV_32FC1 mm
  cv::Mat read_texture();                        // R x R CV_32FC3 BGR
  std::vector<glm::vec3> read_coarse_shape();    // #L mm
  std::vector<glm::vec3> read_coarse_normals();  // #L unit
  // The displaced grid vertices of the current grid and parameters, captured
  // by transform feedback from the face vertex shader (model coordinates).
  std::vector<glm::vec3> capture_vertices();

  // Counts the synthesis passes run so far: views derived from synthesized()
  // redraw only when it changed.
  int synthesis_generation() const { return synth_generation_; }
  // Counts the synthesis and displacement passes: the face drawn with the
  // same options and matrices looks the same while this stays (view caches).
  int draw_generation() const { return draw_generation_; }
  // The synthesis target: rgb = texture (BGR), a = height mm. For views.
  const Texture& synthesized() const { return *synth_; }
  // The mask (R8, 255 = masked), null when the model has none.
  const Texture* mask_texture() const { return mask_.get(); }
  // Axis-aligned bounds of the mean shape (model coordinates), for cameras.
  glm::vec3 bounds_min() const { return bmin_; }
  glm::vec3 bounds_max() const { return bmax_; }

 private:
  void draw_grid(const Program& prog, const glm::mat4& mvp, const glm::mat4& model,
                 const glm::mat4& view, const DrawOptions& o, int mode);
  void bind_face_inputs(const Program& prog);
  void bind_substitute(const Program& prog);

  int size_ = 0, modes_ = 0, landmarks_ = 0, triangles_ = 0;
  bool pn_base_ = false;  // FaceData::pn_base
  std::vector<float> params_;
  bool dirty_ = true;
  int modes_ready_ = 0;        // modes 0..modes_ready_-1 are uploaded
  std::vector<char> mode_in_;  // per mode: uploaded
  // What the last synthesis summed (parameters, modes), and which mode
  // base_ leaves out (-1: none, the full sum).
  std::vector<float> synth_params_;
  int synth_ready_ = -1;
  int base_skip_ = -1;
  int synth_generation_ = 0, draw_generation_ = 0;
  glm::vec3 bmin_{0}, bmax_{0};

  std::unique_ptr<Texture> layers_;      // R x R x (K+1) RGBA32F: rgb texture, a height
  std::unique_ptr<Texture> sub_color_;   // R x R RGBA32F: (c.bgr, a)
  std::unique_ptr<Texture> sub_height_;  // R x R R32F: offset mm
  std::unique_ptr<Texture> mask_;        // R x R R8 (255 masked) or null
  std::unique_ptr<Texture> tris_;        // #T x 1 RGBA32I landmark indices
  struct CoarseCpu;
  std::unique_ptr<CoarseCpu> coarse_;    // shapes, triangles, ray stencil (the CPU sums)
  std::unique_ptr<Texture> img_;         // #L x 1 RG32F mean_img (texels)
  std::unique_ptr<Texture> coarse_pos_;  // #L x 1 RGBA32F, uploaded per synthesis
  std::unique_ptr<Texture> coarse_nrm_;  // #L x 1 RGBA32F unit ray directions, likewise
  std::unique_ptr<Texture> synth_;       // R x R RGBA32F
  std::unique_ptr<Texture> base_;  // R x R RGBA32F: the sum without mode base_skip_, unsubstituted
  std::unique_ptr<Renderbuffer> synth_depth_;  // R x R: 0 on the support, 1 elsewhere
  Framebuffer fb_pos_, fb_nrm_, fb_synth_, fb_synth_base_;
  // Uniform block Terms of synthesis.frag.glsl (std140: vec4 and ivec4 arrays).
  struct Terms {
    float weight[kMaxModes];
    int layer[kMaxModes];
  };
  Buffer terms_;
  Buffer coarse_index_;  // coarse triangles as lines source (element buffer)
  VertexArray empty_vao_, coarse_vao_;
  Program prog_synth_, prog_synth_one_, prog_synth_all_, prog_displace_, prog_face_, prog_coarse_;
  void displace();
  void synthesize();

  // CPU copies for set_grid: owner triangle per texel (FaceData::owner), landmarks' image
  // positions, triangles.
  cv::Mat owner_cpu_;
  std::vector<glm::vec2> img_cpu_;
  std::vector<glm::ivec3> tris_cpu_;
  Buffer grid_vb_, grid_ib_;
  VertexArray grid_vao_;
  // The displaced grid (9 floats a vertex: position, normal, uv, height),
  // written by transform feedback when the parameters or the grid change.
  Buffer displaced_;
  VertexArray displaced_vao_;
  bool displaced_dirty_ = true;
  int grid_level_ = 0, grid_faces_ = 0, grid_points_ = 0;
};

// The automatic level of detail: the subdivision L in 1..64 that makes a
// grid edge about `target_px` pixels on screen, given the mean coarse edge
// length in mm and the projected size of 1 mm at the face (pixels per mm).
int auto_lod(float mean_coarse_edge_mm, float pixels_per_mm, float target_px = 6.0f);

}  // namespace hf::engine
