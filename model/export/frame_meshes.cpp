#include "model/export/frame_meshes.h"

#include <cstdio>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/geom/lod.h"
#include "model/scan/mesh_io.h"

namespace hf::exports {

struct FrameMeshBuilder::Impl {
  const pca::AppearanceModel& model;
  FrameMeshOptions options;
  gltf::FilledImages img;
  geom::LodGrid grid;
  Mesh mesh;

  Impl(const pca::AppearanceModel& m, int K, const FrameMeshOptions& o)
      : model(m),
        options(o),
        img(gltf::fill_model_images(m, K, false)),
        grid(geom::build_lod_grid(m.topology, o.lod)) {
    mesh.UV.resize(grid.num_points(), 2);
    for (int p = 0; p < grid.num_points(); ++p)
      mesh.UV.row(p) << grid.uv(p, 0), 1.0f - grid.uv(p, 1);  // OBJ: v up
    mesh.F = grid.faces;
    mesh.FUV = grid.faces;
  }
};

FrameMeshBuilder::FrameMeshBuilder(const pca::AppearanceModel& model, int modes,
                                   const FrameMeshOptions& options)
    : impl_(std::make_unique<Impl>(model, modes, options)) {}
FrameMeshBuilder::~FrameMeshBuilder() = default;

const Mesh& FrameMeshBuilder::frame(const gltf::ParamSequence& seq, int i) {
  Impl& m = *impl_;
  const int N = static_cast<int>(seq.params.rows());
  m.mesh.V = gltf::regenerate_positions(m.model, m.grid, m.img, seq.params.row(i).transpose());
  if (m.options.posed && static_cast<int>(seq.poses.size()) == N)
    m.mesh.V = seq.poses[i].apply(m.mesh.V);
  return m.mesh;
}

const gltf::FilledImages& FrameMeshBuilder::images() const { return impl_->img; }
int FrameMeshBuilder::num_vertices() const { return impl_->grid.num_points(); }
int FrameMeshBuilder::num_faces() const { return impl_->grid.num_faces(); }

namespace {

// The files: the mean texture an OBJ names (written beside it), and each frame.
struct FrameMeshWriter {
  FrameMeshBuilder builder;
  std::string texture_name;

  FrameMeshWriter(const pca::AppearanceModel& model, int K, const FrameMeshOptions& o)
      : builder(model, K, o) {
    if (o.format == MeshFormat::Obj) texture_name = "texture.png";
  }

  void write_texture(const std::filesystem::path& dir, FrameMeshReport& r) const {
    if (texture_name.empty()) return;
    cv::Mat tex8;
    builder.images().mean_texture.convertTo(tex8, CV_8UC3, 255.0);
    write_image_atomic(dir / texture_name, tex8);
    r.files.push_back(dir / texture_name);
  }

  void write_frame(const gltf::ParamSequence& seq, int i, const std::filesystem::path& file,
                   const FrameMeshOptions& o, FrameMeshReport& r) {
    const Mesh& mesh = builder.frame(seq, i);
    if (o.format == MeshFormat::Obj)
      write_obj(file, mesh, texture_name);
    else
      write_ply_binary(file, mesh);
    r.files.push_back(file);
    ++r.frames;
  }
};

}  // namespace

std::filesystem::path frame_mesh_name(int frame, const FrameMeshOptions& o) {
  char stem[32];
  std::snprintf(stem, sizeof stem, "%04d", frame);
  return o.prefix + stem + (o.format == MeshFormat::Obj ? ".obj" : ".ply");
}

FrameMeshReport export_frame_meshes(const pca::AppearanceModel& model,
                                    const gltf::ParamSequence& seq,
                                    const std::filesystem::path& dir, const FrameMeshOptions& o,
                                    const Progress& progress) {
  const int N = static_cast<int>(seq.params.rows());
  if (N == 0) throw Error("mesh export: the sequence has no frames");
  FrameMeshWriter w(model, static_cast<int>(seq.params.cols()), o);
  FrameMeshReport r;
  r.vertices = w.builder.num_vertices();
  r.faces = w.builder.num_faces();
  w.write_texture(dir, r);
  for (int i = 0; i < N; ++i) {
    w.write_frame(seq, i, dir / frame_mesh_name(i, o), o, r);
    progress.step("writing meshes", static_cast<double>(i + 1) / N);
  }
  return r;
}

FrameMeshReport export_frame_mesh(const pca::AppearanceModel& model, const gltf::ParamSequence& seq,
                                  int frame, const std::filesystem::path& file,
                                  const FrameMeshOptions& o) {
  const int N = static_cast<int>(seq.params.rows());
  if (frame < 0 || frame >= N)
    throw Error("mesh export: no frame " + std::to_string(frame) + "; the sequence has frames 0.." +
                std::to_string(N - 1));
  FrameMeshWriter w(model, static_cast<int>(seq.params.cols()), o);
  FrameMeshReport r;
  r.vertices = w.builder.num_vertices();
  r.faces = w.builder.num_faces();
  w.write_texture(file.parent_path().empty() ? std::filesystem::path(".") : file.parent_path(), r);
  w.write_frame(seq, frame, file, o, r);
  return r;
}

}  // namespace hf::exports
