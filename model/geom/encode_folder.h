#pragma once
// A whole scan folder encoded into an encoded folder (geom_io.h): the coarse
// topology on the landmarks' mean shape (restricted to the scanned region of
// frame 0), then every frame, one in memory at a time: its coarse 3D mesh,
// shape-free texture, height image and missing-mask. `heightface-cli encode`.
// Regenerating a frame's mesh from that folder: `regenerate_encoded`.
#include <filesystem>
#include <string>
#include <vector>

#include "model/core/progress.h"
#include "model/geom/coarse.h"
#include "model/geom/encode.h"
#include "model/scan/scan_folder.h"

namespace hf::geom {

struct FolderEncodeOptions {
  // image_size is R; an empty coverage is filled with scan_coverage of frame 0.
  TopologyOptions topology;
  // Its mask is set from the folder's mask.png (carry_mask) when there is one.
  EncodeOptions encode;
  // Also write frame_XXXX_coarse.obj (the coarse 3D mesh, UVs into the
  // shape-free texture) beside the frame's json.
  bool write_coarse_obj = true;
};

struct FolderEncodeSummary {
  int frames = 0, landmarks = 0, triangles = 0, image_size = 0;
  long long missing_texels = 0;  // over all frames, inside the face
  int landmarks_in_holes = 0;    // lifts with status InHole, over all frames
  double seconds = 0.0;
};

// `samples` frame indices spread evenly over n frames, the first and the
// last among them (just 0 when samples or n is 1).
std::vector<int> spread_frames(int n, int samples);

// flip_to_surface (coarse.h) on the face of the spread_frames of the folder:
// px holds each frame's coarse vertex pixels (#V x 2), lifted onto that
// frame's scan; with `valid` (per frame, as encode_folder takes it) lost
// landmarks are completed first (complete_landmarks). The build and
// `encode` both flip this way. Returns the number of flips.
inline constexpr int kSurfaceFlipSamples = 12;
int flip_to_folder(CoarseTopology& topology, const ScanFolder& folder,
                   const std::vector<MatX2f>& px, const std::vector<ValidMask>& valid = {},
                   int samples = kSurfaceFlipSamples);

// Encodes every frame of `folder` into `out_dir` (created if needed).
//   px     one #L x 2 array of landmark pixels per frame (the folder's frames
//          in order; texture pixels, top-left origin)
//   valid  per frame #L tracked flags (empty vector or empty masks: all valid)
//   names  #L landmark names written to encoding.json (may be empty)
// Writes topology.json, encoding.json (scan folder, frame numbers, the height
// PNG's scale and offset, landmark names), mask.png when the folder has one,
// and per frame (named by the scan's frame number, frame_XXXX as in the scan
// folder) the files listed in geom_io.h plus frame_XXXX_coarse.obj. Progress
// stages "topology", "encoding". The folder must be cylindrical (convert an
// atlas or camera folder with ingest::convert_to_cylindrical first). Throws
// hf::Error naming the folder and frame (sizes that do not match, a frame
// without texture, a non-cylindrical folder) or hf::Cancelled.
FolderEncodeSummary encode_folder(const ScanFolder& folder, const std::vector<MatX2f>& px,
                                  const std::vector<ValidMask>& valid,
                                  const std::vector<std::string>& names,
                                  const std::filesystem::path& out_dir,
                                  const FolderEncodeOptions& options = {},
                                  const Progress& progress = no_progress());

// The frame numbers an encoded folder holds (from encoding.json). Throws
// hf::Error when `enc_dir` is not an encoded folder.
std::vector<int> encoded_frame_numbers(const std::filesystem::path& enc_dir);

// The regenerated mesh of encoded frame `frame` (its scan frame number) at
// level `level` (1..64): regenerate_mesh of its coarse 3D mesh and height
// image, in the scan's own coordinates (mm), UVs (OBJ convention) into
// frame_XXXX_texture.png. Throws hf::Error naming the missing frame or file.
Mesh regenerate_encoded(const std::filesystem::path& enc_dir, int frame, int level);

// A float as the double its shortest decimal form reads as (0.001f -> 0.001),
// for JSON that states the height PNG's scale and offset legibly.
double short_decimal(float value);

// "frame_XXXX" for a frame number.
std::string encoded_frame_stem(int frame);

}  // namespace hf::geom
