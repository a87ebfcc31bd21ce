// heightface-cli regen: one frame's mesh at a level of detail, from an
// encoded folder (issue 4) or from a model folder (what export --meshes writes).
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/cli/cli.h"
#include "model/export/frame_meshes.h"
#include "model/geom/encode_folder.h"
#include "model/pca/model_io.h"
#include "model/pipeline/project_paths.h"
#include "model/scan/mesh_io.h"

namespace hf::cli {
namespace {

const char* kHelp =
    "usage: heightface-cli regen ENC_DIR --frame F [--lod L] -o mesh.obj|mesh.ply\n"
    "       heightface-cli regen MODEL_DIR --frame F [--modes K] [--lod L] [--model-space]\n"
    "                            -o mesh.obj|mesh.ply\n\n"
    "Regenerates frame F of an encoded folder (`heightface-cli encode`) at level of\n"
    "detail L: every coarse triangle subdivided into L^2 triangles, each node moved\n"
    "from the coarse mesh along its interpolated normal by the height image. The\n"
    "mesh is watertight across coarse edges and lies in the scan's own coordinates\n"
    "(mm), so it can be compared with the scan frame directly; its UVs map the\n"
    "frame's shape-free texture (an .obj gets an .mtl naming it).\n\n"
    "From a model folder, writes training frame F synthesised from its first K\n"
    "parameters (default all) and posed, exactly the mesh `heightface-cli export\n"
    "MODEL_DIR --meshes obj|ply` writes as frame_000F (the same bytes under the same\n"
    "name; an .obj gets texture.png, the filled mean texture, beside it).\n\n"
    "  --frame F      ENC_DIR: the scan's frame number (frame_XXXX); MODEL_DIR: the\n"
    "                 training frame, 0-based (required)\n"
    "  --lod L        subdivisions per coarse edge, 1..64 (default 16 for ENC_DIR,\n"
    "                 8 for MODEL_DIR, as export)\n"
    "  --modes K      MODEL_DIR: synthesise from the first K modes (default all)\n"
    "  --model-space  MODEL_DIR: leave out the frame's head pose\n"
    "  -o FILE        output mesh, .obj or .ply (required)\n";

int run_model(const Args& a, const Globals& g, const std::filesystem::path& model_dir, int frame,
              const std::filesystem::path& out) {
  exports::FrameMeshOptions mo;
  mo.format = out.extension() == ".ply" ? exports::MeshFormat::Ply : exports::MeshFormat::Obj;
  mo.lod = a.get_int("--lod", mo.lod);
  mo.modes = a.get_int("--modes", -1);
  if (a.has("--modes") && mo.modes < 1) throw UsageError("--modes must be at least 1");
  mo.posed = !a.has("--model-space");
  if (mo.lod < 1 || mo.lod > 64) throw UsageError("--lod must be between 1 and 64");
  const Progress progress = make_progress(g);
  progress.step("regenerating", 0.0);
  const pca::AppearanceModel model = pca::load_model(model_dir);
  if (frame >= model.num_frames())
    throw UsageError("--frame must be below " + std::to_string(model.num_frames()) +
                     ", the model's number of training frames");
  const auto r =
      exports::export_frame_mesh(model, gltf::training_sequence(model, mo.modes), frame, out, mo);
  progress.step("writing", 1.0);
  finish_progress(g);
  if (g.json) {
    print_json(nlohmann::json({{"mesh", out.string()},
                               {"frame", frame},
                               {"lod", mo.lod},
                               {"vertices", r.vertices},
                               {"triangles", r.faces}})
                   .dump(2));
  } else if (!g.quiet) {
    std::printf("wrote %s: training frame %d at LOD %d, %d vertices, %d triangles\n",
                out.string().c_str(), frame, mo.lod, r.vertices, r.faces);
  }
  return kOk;
}

int run(const std::vector<std::string>& argv, const Globals& g) {
  Args a(argv, {"-o", "--frame", "--lod", "--modes"}, {"--model-space"});
  if (a.positional().size() > 1) throw UsageError("regen takes one ENC_DIR or MODEL_DIR");
  const std::filesystem::path enc = a.positional_at(0, "ENC_DIR or MODEL_DIR");
  if (!a.has("--frame")) throw UsageError("regen needs --frame F");
  if (!a.has("-o")) throw UsageError("regen needs -o mesh.obj");
  const int frame = a.get_int("--frame", 0);
  if (frame < 0) throw UsageError("--frame must not be negative");
  const std::filesystem::path out = *a.get("-o");
  const std::string ext = out.extension().string();
  if (ext != ".obj" && ext != ".ply") throw UsageError("-o must name an .obj or .ply file");
  if (pipeline::is_model_dir(enc)) return run_model(a, g, enc, frame, out);
  if (a.has("--modes") || a.has("--model-space"))
    throw UsageError("--modes and --model-space need a MODEL_DIR; " + enc.string() +
                     " is no model folder");
  const int lod = a.get_int("--lod", 16);
  if (lod < 1 || lod > 64) throw UsageError("--lod must be between 1 and 64");

  const Progress progress = make_progress(g);
  progress.step("regenerating", 0.0);
  const Mesh mesh = geom::regenerate_encoded(enc, frame, lod);
  progress.step("writing", 0.5);
  if (ext == ".obj") {
    // The .mtl beside the .obj names the shape-free texture relative to it.
    const std::filesystem::path texture = enc / (geom::encoded_frame_stem(frame) + "_texture.png");
    std::filesystem::path dir =
        out.parent_path().empty() ? std::filesystem::path(".") : out.parent_path();
    std::filesystem::create_directories(dir);
    const std::string rel = std::filesystem::relative(texture, dir).generic_string();
    write_obj(out, mesh, rel.empty() ? texture.generic_string() : rel);
  } else {
    if (!out.parent_path().empty()) std::filesystem::create_directories(out.parent_path());
    write_ply(out, mesh, PlyFormat::BinaryLittleEndian);
  }
  progress.step("writing", 1.0);
  finish_progress(g);
  if (g.json) {
    nlohmann::json j = {{"mesh", out.string()},
                        {"frame", frame},
                        {"lod", lod},
                        {"vertices", mesh.num_vertices()},
                        {"triangles", mesh.num_faces()}};
    print_json(j.dump(2));
  } else if (!g.quiet) {
    std::printf("wrote %s: frame %d at LOD %d, %d vertices, %d triangles\n", out.string().c_str(),
                frame, lod, mesh.num_vertices(), mesh.num_faces());
  }
  return kOk;
}

const Command kCommand{"regen",
                       "regenerate one frame's mesh (encoded folder or model) at a level of detail",
                       kHelp, &run, 26};

}  // namespace
}  // namespace hf::cli
