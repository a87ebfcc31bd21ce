// heightface-cli encode: a scan folder to an encoded folder (issue 4): the
// coarse topology, then per frame the coarse 3D mesh, the shape-free texture,
// the height image and its missing-mask.
#include <unistd.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/cli/cli.h"
#include "model/core/error.h"
#include "model/geom/encode_folder.h"
#include "model/geom/geom_io.h"
#include "model/ingest/convert.h"
#include "model/scan/scan_folder.h"
#include "model/track/kept.h"
#include "model/track/scan_input.h"
#include "model/track/tracks.h"

namespace hf::cli {
namespace {

// An atlas or camera-rig folder converted to a cylindrical one
// (ingest::convert_to_cylindrical) in a temporary folder, removed at the end.
class Converted {
 public:
  Converted(const std::filesystem::path& scan_dir, const Progress& progress) {
    tmp_ = std::filesystem::temp_directory_path() /
           ("heightface-encode-" + std::to_string(::getpid()));
    std::filesystem::remove_all(tmp_);
    ingest::convert_to_cylindrical(scan_dir, tmp_, {}, progress);
  }
  ~Converted() {
    std::error_code ec;
    std::filesystem::remove_all(tmp_, ec);
  }
  Converted(const Converted&) = delete;
  Converted& operator=(const Converted&) = delete;
  const std::filesystem::path& dir() const { return tmp_; }

 private:
  std::filesystem::path tmp_;
};

const char* kHelp =
    "usage: heightface-cli encode SCAN_DIR [--tracks F] [--resolution R] -o ENC_DIR\n\n"
    "Encodes every frame of a scan folder in the mean-shape image space (paper\n"
    "section 3): tracks the landmarks on the textures (or loads --tracks),\n"
    "triangulates the coarse mesh on their mean shape (limited to frame 0's scanned\n"
    "region), then writes per frame, named like the scan's frame_XXXX:\n"
    "  frame_XXXX.json         the coarse landmarks in 3D (mm, the scan's coordinates),\n"
    "                          their pixels and how each was lifted\n"
    "  frame_XXXX_coarse.obj   the coarse 3D mesh (UVs into the texture below)\n"
    "  frame_XXXX_texture.png  the shape-free texture, R x R, 8-bit\n"
    "  frame_XXXX_height.png   the height image, 16-bit: h_mm = -32.768 + 0.001 * value\n"
    "                          (signed elevation along the coarse normal, outward +)\n"
    "  frame_XXXX_missing.png  255 where the scan had no surface (inpainted)\n"
    "and once topology.json, encoding.json (frames, the height scale and offset,\n"
    "landmark names) and mask.png (the scan's mask.png carried to the mean shape).\n"
    "An atlas or camera-rig folder is converted to cylindrical textures first (as\n"
    "`heightface-cli ingest` does), in a temporary folder.\n"
    "Regenerate a frame's mesh with `heightface-cli regen`.\n\n"
    "  -o ENC_DIR        output folder (required)\n"
    "  --tracks F        use these landmark tracks instead of tracking\n"
    "  --resolution R    mean-shape image size, texels (default 512)\n";

int run(const std::vector<std::string>& argv, const Globals& g) {
  Args a(argv, {"-o", "--tracks", "--resolution"}, {});
  if (a.positional().size() > 1) throw UsageError("encode takes one SCAN_DIR");
  const std::filesystem::path scan_dir = a.positional_at(0, "SCAN_DIR");
  if (!a.has("-o")) throw UsageError("encode needs -o ENC_DIR");
  const std::filesystem::path out = *a.get("-o");
  geom::FolderEncodeOptions o;
  o.topology.image_size = a.get_int("--resolution", o.topology.image_size);
  if (o.topology.image_size < 32 || o.topology.image_size > 8192)
    throw UsageError("--resolution must be between 32 and 8192");

  const Progress progress = make_progress(g);
  std::optional<Converted> converted;
  if (ScanFolder(scan_dir).info().projection != TextureProjection::Cylindrical)
    converted.emplace(scan_dir, progress.sub(0.0, 0.1));  // atlas / cameras: to cylindrical first
  ScanFolder folder(converted ? converted->dir() : scan_dir);
  const int N = folder.num_frames();
  const cv::Size tex = folder.texture_size();
  track::Tracks tracks;
  if (auto tf = a.get("--tracks")) {
    tracks = track::read_tracks(*tf);
  } else {
    track::ScanTrackingInput in = track::read_for_tracking(folder, 5, progress.sub(0.0, 0.1));
    tracks = track::track_sequence(in.sequence, in.input, {}, progress.sub(0.1, 0.4)).tracks;
  }
  const track::KeptLandmarks kept = track::kept_landmarks(
      tracks, N, tex.width, tex.height, a.get_or("--tracks", scan_dir.string()), scan_dir.string());
  const std::vector<MatX2f>& px = kept.px;
  const std::vector<std::string>& names = kept.names;

  const bool tracked = !a.has("--tracks");
  const geom::FolderEncodeSummary s = geom::encode_folder(
      folder, px, {}, names, out, o, tracked ? progress.sub(0.4, 1.0) : progress);
  finish_progress(g);
  if (g.json) {
    nlohmann::json j = {{"enc_dir", out.string()},
                        {"frames", s.frames},
                        {"landmarks", s.landmarks},
                        {"triangles", s.triangles},
                        {"image_size", s.image_size},
                        {"missing_texels", s.missing_texels},
                        {"landmarks_in_holes", s.landmarks_in_holes},
                        {"height_scale_mm", geom::short_decimal(geom::kHeightScaleMm)},
                        {"height_offset_mm", geom::short_decimal(geom::kHeightOffsetMm)},
                        {"converted", converted.has_value()},
                        {"seconds", s.seconds}};
    print_json(j.dump(2));
  } else if (!g.quiet) {
    std::printf(
        "wrote %s: %d frames, %d landmarks, %d coarse triangles, %d x %d images in %.1f s\n",
        out.string().c_str(), s.frames, s.landmarks, s.triangles, s.image_size, s.image_size,
        s.seconds);
  }
  return kOk;
}

const Command kCommand{"encode",
                       "encode a scan folder: coarse meshes, shape-free textures, height images",
                       kHelp, &run, 25};

}  // namespace
}  // namespace hf::cli
