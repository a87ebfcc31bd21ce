// heightface-cli synth: the synthetic 4D scanner.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/cli/cli.h"
#include "model/ingest/rig_sim.h"
#include "model/synth/synth.h"

namespace hf::cli {
namespace {

const char* kHelp =
    "usage: heightface-cli synth OUT_DIR [--frames N] [--texture-size PX] [--seed S]\n"
    "                            [--performance gentle|real] [--vertices V] [--fps F]\n"
    "                            [--noise MM] [--no-holes]\n"
    "                            [--atlas [--atlas-size PX] | --cameras K]\n\n"
    "Writes a synthetic scan folder with ground truth (ground_truth/points.json and\n"
    "the clean surface of every frame) from the LeePerrySmith head scan animated by a\n"
    "performance: jaw opening, smile, frown, pucker, brow raise, blinks, and rigid\n"
    "head motion. Every frame is resampled and triangulated afresh, with holes and\n"
    "scanner noise. Deterministic for a seed. Prints the performance's statistics\n"
    "(lip gap, head pose ranges, skin motion per frame) for comparison with a real\n"
    "capture.\n\n"
    "  --performance P    gentle (default): a short, slow performance spread over the\n"
    "                     sequence (lips 12-32 mm apart, head within +-3 degrees);\n"
    "                     real: a real capture's motion in real time at --fps: speech,\n"
    "                     wide openings (lips 0-60 mm apart, teeth and tongue showing),\n"
    "                     lips pressed and rolled in, head turns beyond +-10 degrees and\n"
    "                     +-15 mm, fast moments; use hundreds of frames\n"
    "  --frames N         number of frames (default 60)\n"
    "  --texture-size PX  texture width and height (default 512)\n"
    "  --seed S           random seed (default 1)\n"
    "  --vertices V       approximate vertices per scan frame (default 20000)\n"
    "  --fps F            frames per second written to sequence.json (default 30)\n"
    "  --noise MM         scanner noise, standard deviation in mm (default 0.15)\n"
    "  --no-holes         no random drop-outs (eyes and inner mouth stay open)\n"
    "  --atlas            write each texture as a UV atlas (\"texture_projection\": \"atlas\"),\n"
    "                     as many scanners do; the true cylindrical textures go to\n"
    "                     ground_truth/frame_XXXX_cylindrical.png\n"
    "  --atlas-size PX    atlas width and height (default: --texture-size)\n"
    "  --cameras K        write no textures but K calibrated camera images per frame\n"
    "                     and cameras.json (\"texture_projection\": \"cameras\"); see\n"
    "                     docs/scan-format-cameras.md\n";

nlohmann::json stats_json(const synth::PerformanceStats& p) {
  auto range = [](float lo, float hi) { return nlohmann::json::array({lo, hi}); };
  return {{"duration_s", p.duration_s},
          {"lip_gap_mm", range(p.lip_gap_min_mm, p.lip_gap_max_mm)},
          {"yaw_deg", range(p.rot_min_deg[0], p.rot_max_deg[0])},
          {"pitch_deg", range(p.rot_min_deg[1], p.rot_max_deg[1])},
          {"roll_deg", range(p.rot_min_deg[2], p.rot_max_deg[2])},
          {"translation_x_mm", range(p.trans_min_mm[0], p.trans_max_mm[0])},
          {"translation_y_mm", range(p.trans_min_mm[1], p.trans_max_mm[1])},
          {"translation_z_mm", range(p.trans_min_mm[2], p.trans_max_mm[2])},
          {"step_median_px_at_1024", p.step_median_px1024},
          {"step_p99_px_at_1024", p.step_p99_px1024},
          {"from_frame0_median_px_at_512", p.from0_median_px512},
          {"from_frame0_p95_px_at_512", p.from0_p95_px512}};
}

int run(const std::vector<std::string>& argv, const Globals& g) {
  Args a(argv,
         {"--frames", "--texture-size", "--seed", "--vertices", "--fps", "--noise", "--cameras",
          "--atlas-size", "--performance"},
         {"--no-holes", "--atlas"});
  if (a.positional().size() > 1) throw UsageError("synth takes one OUT_DIR");
  std::string out = a.positional_at(0, "OUT_DIR");
  synth::Options o;
  o.frames = a.get_int("--frames", o.frames);
  o.texture_size = a.get_int("--texture-size", o.texture_size);
  o.seed = static_cast<std::uint64_t>(a.get_int("--seed", static_cast<int>(o.seed)));
  o.vertices = a.get_int("--vertices", o.vertices);
  o.fps = a.get_double("--fps", o.fps);
  o.noise_mm = static_cast<float>(a.get_double("--noise", o.noise_mm));
  o.holes = !a.has("--no-holes");
  if (a.has("--performance")) {
    const std::string p = a.get_or("--performance", "gentle");
    if (p == "real")
      o.performance = synth::PerformanceKind::Real;
    else if (p != "gentle")
      throw UsageError("--performance must be gentle or real, not \"" + p + "\"");
  }
  if (o.frames < 1) throw UsageError("--frames must be at least 1");
  if (o.texture_size < 64 || o.texture_size > 8192)
    throw UsageError("--texture-size must be between 64 and 8192");
  if (o.vertices < 500 || o.vertices > 2000000)
    throw UsageError("--vertices must be between 500 and 2000000");
  if (o.fps <= 0) throw UsageError("--fps must be positive");
  if (o.noise_mm < 0) throw UsageError("--noise must not be negative");
  if (a.has("--atlas") && a.has("--cameras"))
    throw UsageError("give --atlas or --cameras, not both");
  if (a.has("--atlas-size") && !a.has("--atlas")) throw UsageError("--atlas-size needs --atlas");
  ingest::VariantOptions variant;
  variant.variant = a.has("--cameras") ? ingest::ScanVariant::Cameras : ingest::ScanVariant::Atlas;
  variant.atlas_size = a.get_int("--atlas-size", o.texture_size);
  variant.rig.cameras = a.get_int("--cameras", 3);
  variant.rig.image_size = {};  // 1.25 x the texture size
  variant.rig.seed = o.seed;
  if (variant.atlas_size < 64 || variant.atlas_size > 8192)
    throw UsageError("--atlas-size must be between 64 and 8192");
  if (variant.rig.cameras < 1 || variant.rig.cameras > 16)
    throw UsageError("--cameras must be between 1 and 16");

  const Progress progress = make_progress(g);
  synth::Summary s = synth::generate(out, o, progress);
  if (a.has("--atlas") || a.has("--cameras")) ingest::rewrite_scan_variant(out, variant, progress);
  finish_progress(g);
  if (g.json) {
    nlohmann::json j = {{"out_dir", out},
                        {"frames", s.frames},
                        {"min_vertices", s.min_vertices},
                        {"max_vertices", s.max_vertices},
                        {"named_points", s.named_points},
                        {"material_points", s.material_points},
                        {"performance", stats_json(s.stats)},
                        {"seconds", s.seconds}};
    print_json(j.dump(2));
  } else if (!g.quiet) {
    std::printf(
        "wrote %d frames to %s (%d..%d vertices, %d named + %d material points) in %.1f s\n",
        s.frames, out.c_str(), s.min_vertices, s.max_vertices, s.named_points, s.material_points,
        s.seconds);
    const synth::PerformanceStats& p = s.stats;
    std::printf(
        "performance: %.1f s; lips %.1f-%.1f mm apart; yaw %+.1f..%+.1f, pitch %+.1f..%+.1f, "
        "roll %+.1f..%+.1f deg; translation x %+.1f..%+.1f, y %+.1f..%+.1f, z %+.1f..%+.1f mm\n"
        "skin motion per frame (at 1024 px): median %.2f px, p99 %.1f px; from frame 0 (at 512 "
        "px): "
        "median %.1f px, p95 %.1f px\n",
        p.duration_s, p.lip_gap_min_mm, p.lip_gap_max_mm, p.rot_min_deg[0], p.rot_max_deg[0],
        p.rot_min_deg[1], p.rot_max_deg[1], p.rot_min_deg[2], p.rot_max_deg[2], p.trans_min_mm[0],
        p.trans_max_mm[0], p.trans_min_mm[1], p.trans_max_mm[1], p.trans_min_mm[2],
        p.trans_max_mm[2], p.step_median_px1024, p.step_p99_px1024, p.from0_median_px512,
        p.from0_p95_px512);
  }
  return kOk;
}

const Command kCommand{"synth", "write a synthetic scan sequence with ground truth", kHelp, &run,
                       10};

}  // namespace
}  // namespace hf::cli
