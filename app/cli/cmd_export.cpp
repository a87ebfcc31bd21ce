// heightface-cli export: the model as animated glTF (or per-frame meshes), or
// the tracked landmarks as .pts / JSON.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/cli/cli.h"
#include "model/core/error.h"
#include "model/export/landmarks_export.h"
#include "model/export/model_export.h"
#include "model/pca/model_io.h"
#include "model/track/tracks.h"

namespace hf::cli {
namespace {

const char* kHelp =
    "usage: heightface-cli export MODEL_DIR -o face.glb [--lod L] [--modes K]\n"
    "                             [--animation training|none|FILE] [--split-signed]\n"
    "                             [--color-morphs] [--quantize] [--compress] [--range SD]\n"
    "                             [--central-differences]\n"
    "       heightface-cli export MODEL_DIR -o DIR --meshes obj|ply [--lod L] [--modes K]\n"
    "                             [--animation training|FILE] [--model-space]\n"
    "       heightface-cli export --tracks TRACKS.json -o DIR [--format pts|json|both]\n"
    "                             [--include-rejected]\n\n"
    "Writes what the user takes away from Heightface.\n\n"
    "glTF (-o NAME.glb, or NAME.gltf with NAME.bin and NAME_basecolor.png beside it):\n"
    "the face regenerated at LOD L as the base mesh, one morph target per mode\n"
    "(POSITION and NORMAL deltas, named mode_1.. in mesh.extras.targetNames), the\n"
    "mean texture as the base colour, and the performance as animation (morph weights\n"
    "at the sequence's fps, the head pose as translation and rotation). Weights stay\n"
    "in [0, 1], which Blender and Godot require: the base is the face with every mode\n"
    "at its lower limit and each target spans the mode's range. Positions are mm in\n"
    "the buffers; the root node scales the scene to glTF's metres.\n\n"
    "  -o FILE|DIR        output (.glb, .gltf, or a folder with --meshes / --tracks)\n"
    "  --lod L            subdivisions per coarse edge, 1..64 (default 8)\n"
    "  --modes K          export the first K modes (default: all)\n"
    "  --animation A      training (default): the training performance; none; or\n"
    "                     FILE: a keyframe file (heightface-keys, docs/animation.md),\n"
    "                     sampled at its fps (duration x fps + 1 frames; curves on\n"
    "                     local controls are added through the model's controls), or\n"
    "                     a parameter track (heightface-params, docs/export.md)\n"
    "  --range SD         each target spans +-SD standard deviations, widened to the\n"
    "                     animation's parameters (default 3)\n"
    "  --split-signed     two targets per mode (+ and -) on the mean face instead\n"
    "  --color-morphs     COLOR_0 deltas from the texture modes (per vertex)\n"
    "  --central-differences  targets as each mode's secant over +-1 sd at the mean\n"
    "                     face, instead of the default: base and targets fitted by\n"
    "                     least squares to the exactly regenerated training frames\n"
    "  --quantize         KHR_mesh_quantization: 16-bit positions, 8-bit normals\n"
    "  --compress         EXT_meshopt_compression of the buffers (three.js, Babylon.js\n"
    "                     and gltfpack read it; Khronos' validator does not know it)\n"
    "  --meshes obj|ply   one exactly regenerated mesh per animation frame into DIR\n"
    "                     (a keyframe file: duration x fps + 1 meshes)\n"
    "  --model-space      with --meshes: leave out the head pose\n"
    "  --tracks FILE      write the tracked landmarks of FILE per frame into DIR\n"
    "  --format F         with --tracks: pts, json or both (default both)\n"
    "  --include-rejected with --tracks: also the tracks the tracker rejected\n";

int run_landmarks(const Args& a, const Globals& g) {
  if (!a.positional().empty()) throw UsageError("export --tracks takes no MODEL_DIR");
  const std::string out = a.get_or("-o", "");
  if (out.empty()) throw UsageError("export --tracks needs -o DIR");
  exports::LandmarkExportOptions o;
  const std::string fmt = a.get_or("--format", "both");
  if (fmt == "pts")
    o.format = exports::LandmarkFormat::Pts;
  else if (fmt == "json")
    o.format = exports::LandmarkFormat::Json;
  else if (fmt != "both")
    throw UsageError("--format must be pts, json or both");
  o.include_rejected = a.has("--include-rejected");
  const track::Tracks tracks = track::read_tracks(*a.get("--tracks"));
  const auto r = exports::export_landmarks(tracks, out, o, make_progress(g));
  finish_progress(g);
  if (g.json)
    print_json(nlohmann::json({{"out", out},
                               {"frames", r.frames},
                               {"landmarks", r.landmarks},
                               {"files", r.files.size()}})
                   .dump(2));
  else if (!g.quiet)
    std::printf("wrote %d landmarks x %d frames (%zu files) to %s\n", r.landmarks, r.frames,
                r.files.size(), out.c_str());
  return kOk;
}

int run(const std::vector<std::string>& argv, const Globals& g) {
  Args a(argv,
         {"-o", "--lod", "--modes", "--animation", "--range", "--meshes", "--tracks", "--format"},
         {"--split-signed", "--central-differences", "--color-morphs", "--quantize", "--compress",
          "--model-space", "--include-rejected"});
  if (a.has("--tracks")) return run_landmarks(a, g);
  if (a.positional().size() > 1) throw UsageError("export takes one MODEL_DIR");
  const std::string model_dir = a.positional_at(0, "MODEL_DIR");
  const std::string out = a.get_or("-o", "");
  if (out.empty())
    throw UsageError("export needs -o OUTPUT (.glb, .gltf, or a folder with --meshes)");

  exports::ModelExportOptions o;
  o.out = out;
  o.face.lod = a.get_int("--lod", o.face.lod);
  if (o.face.lod < 1 || o.face.lod > 64) throw UsageError("--lod must be between 1 and 64");
  o.face.modes = a.get_int("--modes", -1);
  if (a.has("--modes") && o.face.modes < 1) throw UsageError("--modes must be at least 1");
  o.face.range_sd = static_cast<float>(a.get_double("--range", o.face.range_sd));
  if (!(o.face.range_sd > 0)) throw UsageError("--range must be positive");
  if (a.has("--split-signed")) o.face.mapping = gltf::WeightMapping::SplitSigned;
  o.face.color_morphs = a.has("--color-morphs");
  o.face.fit_training = !a.has("--central-differences");
  const std::string anim = a.get_or("--animation", "training");
  if (anim == "none") {
    o.animation = exports::AnimationChoice::None;
  } else if (anim == "training") {
    o.animation = exports::AnimationChoice::Training;
  } else {
    o.animation = exports::AnimationChoice::File;
    o.animation_file = anim;
  }
  if (a.has("--quantize")) o.encoding = gltf::Encoding::Quantized;
  if (a.has("--compress")) o.compression = gltf::Compression::Meshopt;
  if (a.has("--meshes")) {
    const std::string f = *a.get("--meshes");
    if (f == "ply")
      o.mesh_format = exports::MeshFormat::Ply;
    else if (f != "obj")
      throw UsageError("--meshes must be obj or ply");
    if (o.animation == exports::AnimationChoice::None)
      throw UsageError("--meshes needs an animation: training or FILE");
    o.kind = exports::ExportKind::Meshes;
    o.posed = !a.has("--model-space");
  }
  try {
    exports::check_export_options(o);
  } catch (const Error& e) {
    throw UsageError(e.what());
  }

  const pca::AppearanceModel model = pca::load_model(model_dir);
  const exports::ModelExportReport r = exports::export_model(model, o, make_progress(g));
  finish_progress(g);
  for (const auto& msg : r.warnings) std::fprintf(stderr, "warning: %s\n", msg.c_str());
  if (g.json)
    print_json(r.json.dump(2));
  else if (!g.quiet)
    std::printf("%s\n", r.summary.c_str());
  return kOk;
}

const Command kCommand{"export", "write the model as animated glTF, meshes or landmark files",
                       kHelp, &run, 50};

}  // namespace
}  // namespace hf::cli
