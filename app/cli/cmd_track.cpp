// heightface-cli track: landmarks tracked through a scan sequence.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/cli/cli.h"
#include "model/core/atomic_file.h"
#include "model/scan/landmarks.h"
#include "model/scan/scan_folder.h"
#include "model/track/preview.h"
#include "model/track/scan_input.h"
#include "model/track/track.h"

namespace hf::cli {
namespace {

const char* kHelp =
    "usage: heightface-cli track SCAN_DIR [--landmarks F] [--candidates F] [-o tracks.json]\n"
    "                            [--preview out.png] [--count N] [--target N] [--max-error PX]\n"
    "                            [--all] [--no-search] [--template-size PX] [--search-radius PX]\n"
    "                            [--levels L] [--update fixed|previous|anchored] [--border PX]\n\n"
    "Tracks landmarks through every frame's texture (the paper's first stage):\n"
    "about 1000 candidates seeded on frame 0 where the scan covers it (minus mask.png)\n"
    "are tracked forward and back by coarse-to-fine NCC, each match refined by an affine\n"
    "warp of the frame-0 patch; the forward-backward error and how far the refinement\n"
    "moved the match reject the unreliable ones and choose the tracker's parameters;\n"
    "hand-placed landmarks (landmarks.json) are tracked by Nelder-Mead under a local\n"
    "affine warp and always kept, with weak frames flagged; the survivors are thinned\n"
    "to a well-spread set. Writes the tracks file (docs/tracks-format.md).\n\n"
    "  --landmarks F      hand-placed landmarks (default SCAN_DIR/landmarks.json if any)\n"
    "  --candidates F     track these frame-0 points (landmarks.json or .pts format)\n"
    "                     instead of seeding; all of them are written, kept or rejected\n"
    "  -o FILE            tracks file to write (default SCAN_DIR/tracks.json)\n"
    "  --preview FILE     also draw the tracks on a contact sheet of frames (PNG)\n"
    "  --count N          candidates to seed (default 1000)\n"
    "  --target N         landmarks after thinning (default 100)\n"
    "  --max-error PX     tracking error (forward-backward and warp check) above which\n"
    "                     a candidate is rejected (1.5)\n"
    "  --border PX        landmarks along the scanned face's edge, PX in (default 3;\n"
    "                     0: none), moving with their tracked neighbours\n"
    "  --all              write every candidate (kept and rejected), unthinned\n"
    "  --no-search        skip the parameter search; use the parameters given below\n"
    "  --template-size PX, --search-radius PX, --levels L, --update POLICY\n"
    "                     tracker parameters (defaults 15, 4, 3, anchored; imply --no-search)\n";

track::UpdatePolicy parse_policy(const std::string& s) {
  if (s == "fixed") return track::UpdatePolicy::Fixed;
  if (s == "previous") return track::UpdatePolicy::Previous;
  if (s == "anchored") return track::UpdatePolicy::Anchored;
  throw UsageError("--update must be fixed, previous or anchored, not '" + s + "'");
}

int run(const std::vector<std::string>& argv, const Globals& g) {
  Args a(argv,
         {"--landmarks", "--candidates", "-o", "--preview", "--count", "--target", "--max-error",
          "--template-size", "--search-radius", "--levels", "--update", "--border"},
         {"--all", "--no-search"});
  if (a.positional().size() > 1) throw UsageError("track takes one SCAN_DIR");
  const std::string dir = a.positional_at(0, "SCAN_DIR");
  track::TrackOptions o;
  o.seeding.count = a.get_int("--count", o.seeding.count);
  o.target_count = a.get_int("--target", o.target_count);
  o.max_error = static_cast<float>(a.get_double("--max-error", o.max_error));
  o.params.template_size = a.get_int("--template-size", o.params.template_size);
  o.params.search_radius = a.get_int("--search-radius", o.params.search_radius);
  o.params.levels = a.get_int("--levels", o.params.levels);
  if (auto u = a.get("--update")) o.params.update = parse_policy(*u);
  if (a.has("--no-search") || a.has("--template-size") || a.has("--search-radius") ||
      a.has("--levels") || a.has("--update"))
    o.search.enabled = false;
  o.border_px = static_cast<float>(a.get_double("--border", o.border_px));
  if (!(o.border_px >= 0 && o.border_px <= 64))
    throw UsageError("--border must be between 0 and 64 px");
  if (o.seeding.count < 1 || o.seeding.count > 100000)
    throw UsageError("--count must be between 1 and 100000");
  if (o.target_count < 1) throw UsageError("--target must be at least 1");
  if (o.max_error <= 0) throw UsageError("--max-error must be positive");
  if (o.params.template_size < 5 || o.params.template_size > 101 || o.params.template_size % 2 == 0)
    throw UsageError("--template-size must be odd, between 5 and 101");
  if (o.params.search_radius < 1 || o.params.search_radius > 64)
    throw UsageError("--search-radius must be between 1 and 64");
  if (o.params.levels < 1 || o.params.levels > 5)
    throw UsageError("--levels must be between 1 and 5");

  ScanFolder folder(dir);
  Progress progress = make_progress(g);
  track::ScanTrackingInput in = track::read_for_tracking(folder, 5, progress.sub(0.0, 0.2));
  const cv::Size size = folder.texture_size();
  if (auto lm = a.get("--landmarks")) {
    LandmarkSet s = read_landmarks(*lm);
    check_landmarks_on_image(s, size.width, size.height, *lm);
    in.input.hand = s.landmarks;
  }
  bool write_all = a.has("--all");
  if (auto c = a.get("--candidates")) {
    LandmarkSet s = read_landmarks(*c);
    check_landmarks_on_image(s, size.width, size.height, *c);
    in.input.candidates = s.landmarks;
    write_all = true;
  }
  track::TrackResult r = track::track_sequence(in.sequence, in.input, o, progress.sub(0.2, 1.0));
  const std::string out = a.get_or("-o", (std::filesystem::path(dir) / "tracks.json").string());
  const track::Tracks& written = write_all ? r.candidates : r.tracks;
  track::write_tracks(out, written);
  if (auto pv = a.get("--preview")) {
    cv::Mat sheet = track::draw_preview(written, [&](int f) { return folder.read_texture(f); });
    write_image_atomic(*pv, sheet);
  }
  finish_progress(g);

  const track::TrackReport& rep = r.report;
  if (g.json) {
    nlohmann::json search = nlohmann::json::array();
    for (const auto& row : rep.search)
      search.push_back({{"template_size", row.params.template_size},
                        {"search_radius", row.params.search_radius},
                        {"levels", row.params.levels},
                        {"update", track::to_string(row.params.update)},
                        {"error_quantile", row.statistic}});
    nlohmann::json j = {
        {"tracks", out},
        {"frames", in.sequence.num_frames()},
        {"candidates", rep.candidates},
        {"survivors", rep.survivors},
        {"hand", rep.hand},
        {"weak_hand_frames", rep.weak_hand_frames},
        {"written", written.tracks.size()},
        {"error_px", {{"p50", rep.error_p50}, {"p80", rep.error_p80}, {"p95", rep.error_p95}}},
        {"max_error", o.max_error},
        {"parameters",
         {{"template_size", rep.chosen.template_size},
          {"search_radius", rep.chosen.search_radius},
          {"levels", rep.chosen.levels},
          {"update", track::to_string(rep.chosen.update)}}},
        {"search", search},
        {"seconds", rep.seconds}};
    print_json(j.dump(2));
  } else if (!g.quiet) {
    std::printf(
        "tracked %d candidates over %d frames: %d survive (forward-backward and warp error <= %.2f "
        "px)\n"
        "error percentiles over all candidates: p50 %.2f  p80 %.2f  p95 %.2f px\n"
        "parameters: template %d px, search radius %d px, %d levels, %s update%s\n"
        "%d hand landmarks (%d weak frames to look at)\n"
        "wrote %zu landmarks to %s in %.1f s\n",
        rep.candidates, in.sequence.num_frames(), rep.survivors, o.max_error, rep.error_p50,
        rep.error_p80, rep.error_p95, rep.chosen.template_size, rep.chosen.search_radius,
        rep.chosen.levels, track::to_string(rep.chosen.update),
        rep.search.empty() ? " (given)" : " (chosen by the round trip)", rep.hand,
        rep.weak_hand_frames, written.tracks.size(), out.c_str(), rep.seconds);
  }
  return kOk;
}

const Command kCommand{"track", "track landmarks through a scan sequence", kHelp, &run, 20};

}  // namespace
}  // namespace hf::cli
