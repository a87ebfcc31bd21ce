#pragma once
// A whole scan folder from an atlas or a camera rig (docs/scan-format-cameras.md)
// converted into the cylindrical scan folder the pipeline reads: the
// heightface-cli `ingest` command, and what the pipeline does first when it is
// given such a folder.
#include <filesystem>
#include <opencv2/core.hpp>

#include "model/core/progress.h"
#include "model/ingest/atlas.h"
#include "model/ingest/fusion.h"
#include "model/scan/scan_folder.h"

namespace hf::ingest {

struct IngestOptions {
  cv::Size texture_size;  // of the cylindrical textures; empty: the atlas's size, or
                          // sequence.json "texture_size" for cameras (default 1024 x 1024)
  AtlasOptions atlas;
  FusionOptions fusion;
};

struct IngestSummary {
  int frames = 0;
  TextureProjection from = TextureProjection::Cylindrical;
  cv::Size texture_size;
  int landmarks = 0;
  bool mask = false;
  double mean_seen = 0;  // cameras: mean fraction of the covered texels some camera sees
  double seconds = 0;
};

// Writes into `out_dir` (created; files written atomically) the cylindrical
// version of the atlas or camera folder `scan_dir`: frame_XXXX.obj with
// cylindrical vt + frame_XXXX.png, sequence.json ("cylindrical", with the
// cylinder that was used written out), landmarks.json carried from frame 0's
// atlas to its cylindrical texture through the surface point under each
// landmark (camera folders: copied, they are placed on the fused texture),
// mask.png reprojected likewise (and holes of the surface whose rim is
// largely masked, such as open eyes, masked whole), ground_truth/ copied. Throws hf::Error (a
// cylindrical folder, a landmark on no triangle, any reader error).
IngestSummary convert_to_cylindrical(const std::filesystem::path& scan_dir,
                                     const std::filesystem::path& out_dir,
                                     const IngestOptions& options = {},
                                     const Progress& progress = no_progress());

}  // namespace hf::ingest
