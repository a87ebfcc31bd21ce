// heightface-cli regen: one encoded frame's mesh at a level of detail (issue 4).
#include <cstdio>

#include <nlohmann/json.hpp>

#include "app/cli/cli.h"
#include "model/geom/encode_folder.h"
#include "model/scan/mesh_io.h"

namespace hf::cli {
namespace {

const char* kHelp =
    "usage: heightface-cli regen ENC_DIR --frame F [--lod L] -o mesh.obj|mesh.ply\n\n"
    "Regenerates frame F of an encoded folder (`heightface-cli encode`) at level of\n"
    "detail L: every coarse triangle subdivided into L^2 triangles, each node moved\n"
    "from the coarse mesh along its interpolated normal by the height image. The\n"
    "mesh is watertight across coarse edges and lies in the scan's own coordinates\n"
    "(mm), so it can be compared with the scan frame directly; its UVs map the\n"
    "frame's shape-free texture (an .obj gets an .mtl naming it).\n\n"
    "  --frame F   the scan's frame number (frame_XXXX), required\n"
    "  --lod L     subdivisions per coarse edge, 1..64 (default 16)\n"
    "  -o FILE     output mesh, .obj or .ply (required)\n";

int run(const std::vector<std::string>& argv, const Globals& g) {
  Args a(argv, {"-o", "--frame", "--lod"}, {});
  if (a.positional().size() > 1) throw UsageError("regen takes one ENC_DIR");
  const std::filesystem::path enc = a.positional_at(0, "ENC_DIR");
  if (!a.has("--frame")) throw UsageError("regen needs --frame F");
  if (!a.has("-o")) throw UsageError("regen needs -o mesh.obj");
  const int frame = a.get_int("--frame", 0);
  const int lod = a.get_int("--lod", 16);
  if (frame < 0) throw UsageError("--frame must not be negative");
  if (lod < 1 || lod > 64) throw UsageError("--lod must be between 1 and 64");
  const std::filesystem::path out = *a.get("-o");
  const std::string ext = out.extension().string();
  if (ext != ".obj" && ext != ".ply") throw UsageError("-o must name an .obj or .ply file");

  const Progress progress = make_progress(g);
  progress.step("regenerating", 0.0);
  const Mesh mesh = geom::regenerate_encoded(enc, frame, lod);
  progress.step("writing", 0.5);
  if (ext == ".obj") {
    // The .mtl beside the .obj names the shape-free texture relative to it.
    const std::filesystem::path texture = enc / (geom::encoded_frame_stem(frame) + "_texture.png");
    std::filesystem::path dir = out.parent_path().empty() ? std::filesystem::path(".") : out.parent_path();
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
    nlohmann::json j = {{"mesh", out.string()},      {"frame", frame},
                        {"lod", lod},                {"vertices", mesh.num_vertices()},
                        {"triangles", mesh.num_faces()}};
    print_json(j.dump(2));
  } else if (!g.quiet) {
    std::printf("wrote %s: frame %d at LOD %d, %d vertices, %d triangles\n", out.string().c_str(), frame, lod,
                mesh.num_vertices(), mesh.num_faces());
  }
  return kOk;
}

const Command kCommand{"regen", "regenerate an encoded frame's mesh at a level of detail", kHelp, &run, 26};

}  // namespace
}  // namespace hf::cli
