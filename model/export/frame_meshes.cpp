#include "model/export/frame_meshes.h"

#include <cstdio>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/geom/lod.h"
#include "model/scan/mesh_io.h"

namespace hf::exports {

FrameMeshReport export_frame_meshes(const pca::AppearanceModel& model,
                                    const gltf::ParamSequence& seq,
                                    const std::filesystem::path& dir, const FrameMeshOptions& o,
                                    const Progress& progress) {
  const int N = static_cast<int>(seq.params.rows());
  if (N == 0) throw Error("mesh export: the sequence has no frames");
  const int K = static_cast<int>(seq.params.cols());
  const gltf::FilledImages img = gltf::fill_model_images(model, K, false);
  const geom::LodGrid grid = geom::build_lod_grid(model.topology, o.lod);
  FrameMeshReport r;
  r.vertices = grid.num_points();
  r.faces = grid.num_faces();
  std::string texture_name;
  if (o.format == MeshFormat::Obj) {
    texture_name = "texture.png";
    cv::Mat tex8;
    img.mean_texture.convertTo(tex8, CV_8UC3, 255.0);
    write_image_atomic(dir / texture_name, tex8);
    r.files.push_back(dir / texture_name);
  }
  Mesh mesh;
  mesh.UV.resize(grid.num_points(), 2);
  for (int p = 0; p < grid.num_points(); ++p)
    mesh.UV.row(p) << grid.uv(p, 0), 1.0f - grid.uv(p, 1);  // OBJ: v up
  mesh.F = grid.faces;
  mesh.FUV = grid.faces;
  for (int i = 0; i < N; ++i) {
    mesh.V = gltf::regenerate_positions(model, grid, img, seq.params.row(i).transpose());
    if (o.posed && static_cast<int>(seq.poses.size()) == N) mesh.V = seq.poses[i].apply(mesh.V);
    char stem[32];
    std::snprintf(stem, sizeof stem, "%04d", i);
    const std::filesystem::path file =
        dir / (o.prefix + stem + (o.format == MeshFormat::Obj ? ".obj" : ".ply"));
    if (o.format == MeshFormat::Obj)
      write_obj(file, mesh, texture_name);
    else
      write_ply_binary(file, mesh);
    r.files.push_back(file);
    ++r.frames;
    progress.step("writing meshes", static_cast<double>(i + 1) / N);
  }
  return r;
}

}  // namespace hf::exports
