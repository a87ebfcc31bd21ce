#pragma once
// A scan folder (see README "Scan folder format"): one OBJ or PLY per frame
// plus its texture, sequence.json, landmarks.json, mask.png. Opening a folder
// reads only the small files and lists the frames; frames are then read one at
// a time (streamed), never all held in memory.
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/core/cylinder.h"
#include "model/core/mesh.h"
#include "model/scan/landmarks.h"

namespace hf {

// Cylindrical: vt are the cylindrical projection; Atlas: arbitrary UV atlas;
// Cameras: meshes without texture + camera images + cameras.json
// (docs/scan-format-cameras.md). The last two are converted by model/ingest.
enum class TextureProjection { Cylindrical, Atlas, Cameras };

struct SequenceInfo {
  double fps = 30.0;
  std::string units = "mm";
  TextureProjection projection = TextureProjection::Cylindrical;
  Cylinder cylinder;           // y range filled from frame 0 when the file omits it
  bool y_range_given = false;  // whether sequence.json gave cylinder.y_range
};

struct FrameFiles {
  int number = 0;                 // the number in the file name
  std::filesystem::path mesh;     // .obj or .ply
  std::filesystem::path texture;  // resolved through .mtl map_Kd, or same stem
};

// One frame as read from disk.
struct Frame {
  int index = 0;  // position in the sequence, 0-based
  FrameFiles files;
  Mesh mesh;
  cv::Mat texture;  // CV_8UC3, BGR, rows = height; empty for a Cameras folder
};

// "MESH (frame N): what": an error met while working on a frame, naming the
// frame's mesh file and its position in the sequence.
inline std::string in_frame(const Frame& frame, std::string_view what) {
  return frame.files.mesh.string() + " (frame " + std::to_string(frame.index) +
         "): " + std::string(what);
}

class ScanFolder {
 public:
  // Lists and validates the folder. Throws hf::Error when it is not a scan
  // folder (no frames), or sequence.json / landmarks.json are malformed.
  explicit ScanFolder(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  const SequenceInfo& info() const { return info_; }
  int num_frames() const { return static_cast<int>(frames_.size()); }
  const FrameFiles& frame_files(int i) const { return frames_.at(i); }

  // Reads frame i (mesh + texture). Throws hf::Error naming the file and the
  // frame when the mesh is malformed or empty (no faces), has a coordinate
  // more than 100 m from the origin (not millimetres), has no uv while the
  // projection is atlas, or the texture is missing or of another size than
  // frame 0's. A frame without uv under the cylindrical projection gets
  // per-vertex uv from info().cylinder (FUV = F).
  Frame read_frame(int i) const;
  // Reads only the texture of frame i (cheap path for 2D tracking).
  cv::Mat read_texture(int i) const;

  // landmarks.json (or landmarks.pts) if the folder has one.
  const std::optional<LandmarkSet>& landmarks() const { return landmarks_; }
  // mask.png as CV_8UC1 (255 = leave out of the model), empty when absent.
  cv::Mat read_mask() const;
  // Texture size of frame 0 (width, height).
  cv::Size texture_size() const { return texture_size_; }
  // Whether the folder has a mask.png (checked at open: readable, frame 0's size).
  bool has_mask() const { return has_mask_; }

 private:
  std::filesystem::path dir_;
  SequenceInfo info_;
  std::vector<FrameFiles> frames_;
  std::optional<LandmarkSet> landmarks_;
  cv::Size texture_size_;
  bool has_mask_ = false;
};

// Parses sequence.json text (all fields optional; see the scan folder format):
// fps > 0, units "mm", texture_projection "cylindrical" | "atlas",
// cylinder.center [cx, cz], cylinder.y_range [y0, y1] with y0 < y1. Unknown
// fields are ignored. Throws hf::Error naming `name` and the field.
SequenceInfo parse_sequence_json(std::string_view text, const std::filesystem::path& name);

// The size of the cylindrical texture a camera folder asks for (model/ingest
// fuses its camera images into it): sequence.json "texture_size": [w, h],
// default 1024 x 1024. Throws hf::Error when malformed.
cv::Size fused_texture_size(const std::filesystem::path& scan_dir);

// Reads an image file as CV_8UC3 BGR. Throws hf::Error naming the file.
cv::Mat read_texture_file(const std::filesystem::path& path);

}  // namespace hf
