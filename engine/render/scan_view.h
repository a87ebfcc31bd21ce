#pragma once
// The original scan frame beside the model (issue 6 item 2): a frame's raw
// mesh (its own topology, holes and noise) textured with its own texture,
// drawn with the same camera as the face.
#include <glm/glm.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/gl/objects.h"
#include "engine/gl/shader.h"
#include "engine/render/face_renderer.h"

namespace hf::engine {

// A scan frame in engine terms, unindexed: corner c of triangle t at 3t + c.
//   positions  3T frame coordinates, mm
//   normals    3T area-weighted vertex normals (unit)
//   uv         3T texture coordinates, v down like image rows (OBJ's v flipped)
//   texture    the frame's texture, CV_8UC3 BGR
struct ScanMeshData {
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::vec2> uv;
  cv::Mat texture;
  int num_triangles() const { return static_cast<int>(positions.size() / 3); }
};

class ScanView {
 public:
  // Uploads the mesh and its texture (mipmapped). Needs a current GL 3.3
  // context; throws hf::Error for inconsistent sizes or an empty texture.
  explicit ScanView(const ScanMeshData& data);
  int num_triangles() const { return triangles_; }
  // Draws into the bound framebuffer (depth test on): `model` maps frame
  // coordinates to the world the face is drawn in. Shading::Textured uses the
  // texture, every other shading the clay colour.
  void draw(const glm::mat4& view_proj, const glm::mat4& model, const glm::mat4& view,
            const DrawOptions& options);

 private:
  int triangles_ = 0;
  Buffer vb_;
  VertexArray vao_;
  Texture texture_;
  Program prog_;
};

}  // namespace hf::engine
