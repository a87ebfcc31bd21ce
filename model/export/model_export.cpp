#include "model/export/model_export.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "model/anim/keys.h"
#include "model/core/error.h"

namespace hf::exports {
namespace {

std::string trim(std::string_view s) {
  const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string_view::npos ? std::string() : std::string(s.substr(a, b - a + 1));
}

int to_int(const std::string& v, const std::string& item) {
  char* end = nullptr;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end || x < -1000000 || x > 1000000)
    throw Error("export option " + item + ": '" + v + "' is not an integer");
  return static_cast<int>(x);
}

std::string format(const char* fmt, auto... args) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

gltf::AnimationSource source(AnimationChoice c) {
  switch (c) {
    case AnimationChoice::None:
      return gltf::AnimationSource::None;
    case AnimationChoice::Training:
      return gltf::AnimationSource::Training;
    case AnimationChoice::File:
    case AnimationChoice::Authored:
      break;
  }
  return gltf::AnimationSource::Track;
}

ModelExportReport export_meshes(const pca::AppearanceModel& model, const ModelExportOptions& o,
                                const gltf::ParamTrack& track, const Progress& progress) {
  FrameMeshOptions mo;
  mo.format = o.mesh_format;
  mo.lod = o.face.lod;
  mo.modes = o.face.modes;
  mo.posed = o.posed;
  ModelExportReport rep;
  const gltf::ParamSequence seq =
      o.animation == AnimationChoice::Training
          ? gltf::training_sequence(model, o.face.modes)
          : gltf::track_sequence(model, track, o.face.modes, &rep.warnings);
  const FrameMeshReport r = export_frame_meshes(model, seq, o.out, mo, progress);
  rep.summary = format("wrote %d meshes (%d vertices, %d triangles each) to %s", r.frames,
                       r.vertices, r.faces, o.out.string().c_str());
  rep.json = {{"out", o.out.string()},
              {"frames", r.frames},
              {"vertices", r.vertices},
              {"faces", r.faces},
              {"warnings", rep.warnings}};
  return rep;
}

ModelExportReport export_gltf(const pca::AppearanceModel& model, const ModelExportOptions& o,
                              const gltf::ParamTrack& track, const Progress& progress) {
  gltf::FaceExportOptions fo = o.face;
  fo.animation = source(o.animation);
  const gltf::FaceExport e = gltf::build_face_export(
      model, fo, fo.animation == gltf::AnimationSource::Track ? &track : nullptr,
      progress.sub(0.0, 0.85));
  progress.step("writing", 0.9);
  gltf::WriteOptions w;
  w.encoding = o.encoding;
  w.compression = o.compression;
  const gltf::WriteReport r = gltf::write_gltf(o.out, e.asset, w);
  progress.step("done", 1.0);
  ModelExportReport rep;
  rep.warnings = e.warnings;
  // The writer checks the targets again (for callers that write an asset of
  // their own): each warning once.
  for (const std::string& w : r.warnings)
    if (std::find(rep.warnings.begin(), rep.warnings.end(), w) == rep.warnings.end())
      rep.warnings.push_back(w);
  const double duration = e.asset.animations.empty() ? 0.0 : e.asset.animations[0].duration();
  rep.summary =
      format("wrote %s: %d vertices, %d triangles, %d morph targets, %.1f s of animation, %.2f MiB",
             o.out.string().c_str(), e.vertices, e.triangles, r.targets, duration,
             r.total_bytes / 1048576.0);
  if (e.linearity.samples)
    rep.summary +=
        format("\nmorph targets vs exact regeneration over %d frames: max %.4f mm, rms %.4f mm",
               e.linearity.samples, e.linearity.max_mm, e.linearity.rms_mm);
  nlohmann::json files = nlohmann::json::array();
  for (const auto& f : r.files) files.push_back({{"path", f.path.string()}, {"bytes", f.bytes}});
  rep.json = {
      {"out", o.out.string()},
      {"lod", e.lod},
      {"vertices", e.vertices},
      {"triangles", e.triangles},
      {"modes", e.modes},
      {"targets", r.targets},
      {"quantized", o.encoding == gltf::Encoding::Quantized},
      {"compressed", o.compression == gltf::Compression::Meshopt},
      {"bytes", r.total_bytes},
      {"files", files},
      {"animation_frames", e.asset.animations.empty() ? 0 : e.asset.animations[0].num_frames()},
      {"duration_s", duration},
      {"linear_vs_exact_max_mm", e.linearity.max_mm},
      {"linear_vs_exact_rms_mm", e.linearity.rms_mm},
      {"warnings", rep.warnings}};
  return rep;
}

}  // namespace

void check_export_options(const ModelExportOptions& o) {
  if (o.out.empty()) throw Error("export: choose an output (.glb, .gltf, or a folder for meshes)");
  if (o.face.lod < 1 || o.face.lod > 64)
    throw Error("export: the level of detail must be between 1 and 64 (it is " +
                std::to_string(o.face.lod) + ")");
  if (o.face.modes == 0 || o.face.modes < -1)
    throw Error("export: the number of modes must be at least 1 (or all)");
  if (!(o.face.range_sd > 0)) throw Error("export: the target range must be positive");
  if (o.kind == ExportKind::Gltf) {
    const std::string ext = o.out.extension().string();
    if (ext != ".glb" && ext != ".gltf")
      throw Error("export: " + o.out.string() +
                  " must end in .glb or .gltf (or export meshes into a folder)");
  } else if (o.animation == AnimationChoice::None) {
    throw Error("export: meshes need an animation (the training performance or a file)");
  }
  if (o.animation == AnimationChoice::File && o.animation_file.empty())
    throw Error("export: choose the animation file (a keyframe file or a parameter track)");
  if (o.animation == AnimationChoice::Authored && o.track.num_frames() == 0)
    throw Error("export: the timeline has no keys to export");
}

ModelExportReport export_model(const pca::AppearanceModel& model, const ModelExportOptions& o,
                               const Progress& progress) {
  check_export_options(o);
  const gltf::ParamTrack track =
      o.animation == AnimationChoice::File
          ? anim::read_track_or_keys(o.animation_file, model, o.controls.get())
          : o.track;
  return o.kind == ExportKind::Meshes ? export_meshes(model, o, track, progress)
                                      : export_gltf(model, o, track, progress);
}

ModelExportOptions parse_export_options(std::string_view text, ModelExportOptions s) {
  size_t at = 0;
  while (at <= text.size()) {
    const size_t comma = text.find(',', at);
    const std::string item = trim(
        text.substr(at, comma == std::string_view::npos ? std::string_view::npos : comma - at));
    at = comma == std::string_view::npos ? text.size() + 1 : comma + 1;
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const bool flag = eq == std::string::npos;
    const std::string key = item.substr(0, eq), value = flag ? "" : item.substr(eq + 1);
    if (key == "lod" && !flag) {
      s.face.lod = to_int(value, item);
      if (s.face.lod < 1 || s.face.lod > 64)
        throw Error("export option lod must be between 1 and 64");
    } else if (key == "modes" && !flag) {
      const int k = to_int(value, item);
      if (k < 0) throw Error("export option modes must be 0 (all) or more");
      s.face.modes = k == 0 ? -1 : k;
    } else if (key == "range" && !flag) {
      char* end = nullptr;
      s.face.range_sd = std::strtof(value.c_str(), &end);
      if (value.empty() || *end || !(s.face.range_sd > 0))
        throw Error("export option range must be a positive number");
    } else if (key == "animation" && !flag && !value.empty()) {
      if (value == "training") {
        s.animation = AnimationChoice::Training;
      } else if (value == "authored") {
        s.animation = AnimationChoice::Authored;
      } else if (value == "none") {
        s.animation = AnimationChoice::None;
      } else {
        s.animation = AnimationChoice::File;
        s.animation_file = value;
      }
    } else if (key == "meshes" && (value == "obj" || value == "ply")) {
      s.kind = ExportKind::Meshes;
      s.mesh_format = value == "ply" ? MeshFormat::Ply : MeshFormat::Obj;
    } else if (key == "model-space" && flag) {
      s.posed = false;
    } else if (key == "split-signed" && flag) {
      s.face.mapping = gltf::WeightMapping::SplitSigned;
    } else if (key == "color-morphs" && flag) {
      s.face.color_morphs = true;
    } else if (key == "central-differences" && flag) {
      s.face.fit_training = false;
    } else if (key == "quantize" && flag) {
      s.encoding = gltf::Encoding::Quantized;
    } else if (key == "compress" && flag) {
      s.compression = gltf::Compression::Meshopt;
    } else {
      throw Error("unknown export option '" + item +
                  "' (lod=L, modes=K, range=SD, animation=training|none|authored|FILE, "
                  "meshes=obj|ply, model-space, split-signed, color-morphs, central-differences, "
                  "quantize, compress)");
    }
  }
  return s;
}

}  // namespace hf::exports
