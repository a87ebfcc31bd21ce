#pragma once
// A parameter sequence as one mesh per frame (issue 7): the face exactly
// regenerated at a level of detail (no linearisation), as OBJ (with the mean
// texture, v/vt faces, an .mtl per frame) or binary PLY (per-face texcoords).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "model/core/mesh.h"
#include "model/core/progress.h"
#include "model/gltf/face_export.h"
#include "model/pca/appearance_model.h"

namespace hf::exports {

enum class MeshFormat { Obj, Ply };

struct FrameMeshOptions {
  MeshFormat format = MeshFormat::Obj;
  int lod = 8;
  int modes = -1;                 // the first K modes (-1: all)
  bool posed = true;              // apply each frame's pose (when the sequence has one)
  std::string prefix = "frame_";  // PREFIX0000.obj, ...
};

struct FrameMeshReport {
  int frames = 0, vertices = 0, faces = 0;
  std::vector<std::filesystem::path> files;
};

// The meshes export_frame_meshes writes, in memory: what every frame shares
// (the filled images, the LOD grid, UVs and faces) built once, then each
// frame's positions regenerated exactly on request.
class FrameMeshBuilder {
 public:
  FrameMeshBuilder(const pca::AppearanceModel& model, int modes, const FrameMeshOptions& options);
  ~FrameMeshBuilder();
  FrameMeshBuilder(const FrameMeshBuilder&) = delete;
  FrameMeshBuilder& operator=(const FrameMeshBuilder&) = delete;
  // Frame i of `seq` (posed when the options say so and `seq` has poses).
  // The reference stays valid until the next call.
  const Mesh& frame(const gltf::ParamSequence& seq, int i);
  const gltf::FilledImages& images() const;
  int num_vertices() const;
  int num_faces() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes every frame of `seq` into `dir` (created; files atomic), plus
// texture.png (the filled mean texture) for OBJ. Throws hf::Error.
FrameMeshReport export_frame_meshes(const pca::AppearanceModel& model,
                                    const gltf::ParamSequence& seq,
                                    const std::filesystem::path& dir,
                                    const FrameMeshOptions& options = {},
                                    const Progress& progress = no_progress());

// The name export_frame_meshes gives frame i: PREFIX0000.obj (or .ply).
std::filesystem::path frame_mesh_name(int frame, const FrameMeshOptions& options);

// Frame `frame` of `seq` alone, exactly as export_frame_meshes writes it (the
// same bytes for the same file name), to `file`, plus texture.png beside it
// for OBJ. Throws hf::Error (also for a frame outside the sequence).
FrameMeshReport export_frame_mesh(const pca::AppearanceModel& model, const gltf::ParamSequence& seq,
                                  int frame, const std::filesystem::path& file,
                                  const FrameMeshOptions& options = {});

}  // namespace hf::exports
