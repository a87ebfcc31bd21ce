#pragma once
// One export of a model, the same for `heightface-cli export` and the app's
// File > Export: animated glTF (.glb, or .gltf with .bin and texture beside
// it), or one exactly regenerated mesh per animation frame into a folder.
// The options are parsed from the command line by the CLI and from the
// dialog (or --export-options) by the app; the work, its checks, its summary
// and its JSON report are here, once.
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "model/core/progress.h"
#include "model/export/frame_meshes.h"
#include "model/gltf/face_export.h"
#include "model/gltf/gltf_io.h"
#include "model/gltf/param_track.h"
#include "model/pca/appearance_model.h"
#include "model/pca/local_controls.h"

namespace hf::exports {

enum class ExportKind { Gltf, Meshes };

// Where the exported animation comes from.
enum class AnimationChoice {
  None,      // the face alone (glTF only)
  Training,  // the training performance, at the model's fps
  File,      // a keyframe file or a parameter track (animation_file)
  Authored,  // the caller's own track (`track`: the app's timeline, sampled)
};

struct ModelExportOptions {
  std::filesystem::path out = "face.glb";  // .glb or .gltf; a folder for Meshes
  ExportKind kind = ExportKind::Gltf;
  // Level of detail, modes, target range, weight mapping, colour morphs and
  // the least-squares fit. face.animation is derived from `animation`.
  gltf::FaceExportOptions face;
  AnimationChoice animation = AnimationChoice::Training;
  std::filesystem::path animation_file;  // File
  // File with curves on local controls: the model's controls when the caller
  // has them (the app); else they are computed from the model.
  std::shared_ptr<const pca::LocalControls> controls;
  gltf::ParamTrack track;  // Authored
  // glTF only.
  gltf::Encoding encoding = gltf::Encoding::Float;
  gltf::Compression compression = gltf::Compression::None;
  // Meshes only.
  MeshFormat mesh_format = MeshFormat::Obj;
  bool posed = true;  // apply each frame's head pose
};

// Throws hf::Error naming the option when `o` cannot be exported (a name
// that is not .glb/.gltf, meshes without an animation, an authored
// animation without keys, a level of detail outside 1..64). export_model
// calls it first; callers may call it earlier to refuse bad options at once.
void check_export_options(const ModelExportOptions& o);

struct ModelExportReport {
  std::string summary;  // what the CLI prints and the app shows (one or two lines)
  nlohmann::json json;  // what `heightface-cli --json export` prints
  std::vector<std::string> warnings;
};

// Runs the export. Throws hf::Error (or hf::Cancelled from `progress`).
ModelExportReport export_model(const pca::AppearanceModel& model, const ModelExportOptions& o,
                               const Progress& progress = no_progress());

// Parses comma-separated export options onto `base`: lod=L, modes=K (0: all),
// range=SD, animation=training|none|authored|FILE, meshes=obj|ply,
// model-space, split-signed, color-morphs, central-differences, quantize,
// compress. Throws hf::Error naming the bad item.
ModelExportOptions parse_export_options(std::string_view text, ModelExportOptions base = {});

}  // namespace hf::exports
