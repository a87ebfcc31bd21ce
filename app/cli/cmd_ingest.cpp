// heightface-cli ingest: an atlas or camera-rig scan folder to a cylindrical one.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/cli/cli.h"
#include "model/ingest/convert.h"

namespace hf::cli {
namespace {

const char* kHelp =
    "usage: heightface-cli ingest SCAN_DIR OUT_DIR [--texture-size PX] [--blend "
    "multiband|average|best]\n"
    "                                              [--no-balance]\n\n"
    "Converts a scan folder whose textures are a UV atlas (sequence.json\n"
    "\"texture_projection\": \"atlas\") or come from a calibrated camera rig (\"cameras\",\n"
    "with cameras.json and one image per camera and frame) into the cylindrical scan\n"
    "folder the rest of Heightface reads: each frame's mesh with cylindrical vt and its\n"
    "cylindrical texture, landmarks and mask carried over. Camera images are fused with\n"
    "depth-map visibility, angle/border/silhouette weights, per-camera colour balance and\n"
    "multi-band blending. See docs/scan-format-cameras.md.\n\n"
    "  --texture-size PX  width and height of the cylindrical textures (default: the\n"
    "                     atlas's size, or sequence.json \"texture_size\" for cameras)\n"
    "  --blend MODE       how camera images are combined (default multiband)\n"
    "  --no-balance       no colour balance between cameras\n";

int run(const std::vector<std::string>& argv, const Globals& g) {
  Args a(argv, {"--texture-size", "--blend"}, {"--no-balance"});
  if (a.positional().size() > 2) throw UsageError("ingest takes SCAN_DIR and OUT_DIR");
  const std::string in = a.positional_at(0, "SCAN_DIR");
  const std::string out = a.positional_at(1, "OUT_DIR");
  ingest::IngestOptions o;
  if (a.has("--texture-size")) {
    const int px = a.get_int("--texture-size", 0);
    if (px < 16 || px > 16384) throw UsageError("--texture-size must be between 16 and 16384");
    o.texture_size = cv::Size(px, px);
  }
  const std::string blend = a.get_or("--blend", "multiband");
  if (blend == "multiband")
    o.fusion.blend = ingest::Blend::MultiBand;
  else if (blend == "average")
    o.fusion.blend = ingest::Blend::WeightedAverage;
  else if (blend == "best")
    o.fusion.blend = ingest::Blend::BestCamera;
  else
    throw UsageError("--blend must be multiband, average or best");
  if (a.has("--no-balance")) o.fusion.balance = ingest::ColourBalance::None;

  const ingest::IngestSummary s = ingest::convert_to_cylindrical(in, out, o, make_progress(g));
  finish_progress(g);
  const char* from = s.from == TextureProjection::Atlas ? "atlas" : "cameras";
  if (g.json) {
    nlohmann::json j = {
        {"out_dir", out},           {"from", from},
        {"frames", s.frames},       {"texture_size", {s.texture_size.width, s.texture_size.height}},
        {"landmarks", s.landmarks}, {"mask", s.mask},
        {"seconds", s.seconds}};
    if (s.from == TextureProjection::Cameras) j["mean_seen"] = s.mean_seen;
    print_json(j.dump(2));
  } else if (!g.quiet) {
    std::printf("converted %d %s frames of %s to %dx%d cylindrical textures in %s (%.1f s)\n",
                s.frames, from, in.c_str(), s.texture_size.width, s.texture_size.height,
                out.c_str(), s.seconds);
  }
  return kOk;
}

const Command kCommand{"ingest", "convert an atlas or camera-rig scan folder to a cylindrical one",
                       kHelp, &run, 15};

}  // namespace
}  // namespace hf::cli
