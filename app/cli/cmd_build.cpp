// heightface-cli build: the whole pipeline from a scan folder to a model folder.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli/cli.h"
#include "model/pipeline/build.h"
#include "model/pipeline/project_paths.h"

namespace hf::cli {
namespace {

// Ascending frame numbers as ranges ("71-73, 80, 88"), the first `most`
// ranges and a count of the rest.
std::string frame_ranges(const std::vector<int>& frames, std::size_t most = 12) {
  std::string out;
  std::size_t shown = 0, k = 0;
  while (k < frames.size()) {
    std::size_t e = k;
    while (e + 1 < frames.size() && frames[e + 1] == frames[e] + 1) ++e;
    if (shown == most) {
      std::size_t rest = 0;
      for (std::size_t j = k; j < frames.size(); ++j)
        rest += j == k || frames[j] != frames[j - 1] + 1;
      out += ", and ";
      out += std::to_string(rest);
      out += " more";
      break;
    }
    if (!out.empty()) out += ", ";
    out += std::to_string(frames[k]);
    if (e > k) {
      out += '-';
      out += std::to_string(frames[e]);
    }
    ++shown;
    k = e + 1;
  }
  return out;
}

// One unfolding step's line: "N frame(s) where WHAT: moved back (M
// triangle-frames left HOW, in frames ...: correct the landmarks there)".
void print_unfolding(const pipeline::BuildSummary::Unfolding& u, const char* what,
                     const char* how) {
  if (u.frames_moved == 0 && u.triangles_left == 0) return;
  std::string left;
  if (u.triangles_left > 0) {
    left = " (";
    left += std::to_string(u.triangles_left);
    left += " triangle-frames left ";
    left += how;
    left += ", in frames ";
    left += frame_ranges(u.frames_left);
    left += ": correct the landmarks there)";
  }
  std::printf("  %d frame(s) where %s: moved back%s\n", u.frames_moved, what, left.c_str());
}

const char* kHelp =
    "usage: heightface-cli build SCAN_DIR [-o MODEL_DIR] [--tracks tracks.json] [--save-tracks F]\n"
    "                            [--resolution R] [--modes K | --variance F]\n"
    "                            [--weights S,H,T] [--similarity] [--memory-limit GIB] [--scratch "
    "DIR]\n"
    "                            [--cache DIR | --no-cache] [--steiner N]\n"
    "                            [--ray-smoothing N] [--ray-base pn|linear] [--border PX]\n"
    "                            [--no-surface-flips]\n\n"
    "Builds the appearance model of a scan folder: tracks the landmarks on the\n"
    "textures (or loads --tracks), triangulates the coarse mesh on their mean shape,\n"
    "encodes every frame (coarse 3D shape, shape-free texture, height image; one\n"
    "frame in memory at a time), aligns the coarse shapes (Procrustes) and runs PCA\n"
    "of the block-weighted state vectors by the N x N Gram method. Writes the model\n"
    "folder (docs/model-format.md). A rebuild redoes only what changed: tracks,\n"
    "topology and encoded frames are cached beside the model (MODEL_DIR.cache) and\n"
    "reused while their inputs are unchanged; MODEL_DIR/mask_edited.png (the app's\n"
    "mask editor) overrides the scan folder's mask.png. The model folder records\n"
    "where its scan folder and tracks file are (model.json \"source\", relative to\n"
    "it where possible), so info, regen and the app find them; without --tracks or\n"
    "--save-tracks the tracks used go into MODEL_DIR/tracks.json.\n\n"
    "  -o MODEL_DIR        output folder (default SCAN_DIR.model)\n"
    "  --tracks F          use these landmark tracks instead of tracking\n"
    "  --save-tracks F     write the tracks used to F\n"
    "  --resolution R      mean-shape image size, texels (default 512)\n"
    "  --modes K           keep K modes\n"
    "  --variance F        keep the fewest modes explaining the fraction F of the\n"
    "                      variance (default 0.98)\n"
    "  --weights S,H,T     manual block weights for shape, height, texture (default:\n"
    "                      each block scaled to unit total variance)\n"
    "  --similarity        align the coarse shapes with scale too (default rigid)\n"
    "  --memory-limit GIB  memory for the training data and modes (default half the RAM);\n"
    "                      beyond it the training data go to a scratch file\n"
    "  --scratch DIR       folder for that scratch file (default the system's temp folder)\n"
    "  --steiner N         at most N coarse vertices added where the surface stands far\n"
    "                      off the coarse mesh (nose, eye corners; default 0, none: they\n"
    "                      cut the largest heights but no longer lower the surface error)\n"
    "  --ray-smoothing N   how often the ray directions heights are measured along are\n"
    "                      averaged with their neighbours, 0..16 (default 8; 0: the\n"
    "                      paper's vertex normals)\n"
    "  --ray-base B        where the rays start: pn (default), the coarse triangles'\n"
    "                      PN patches (no kink along the coarse edges, where the flat\n"
    "                      triangles leave thin seams); linear, the flat triangles\n"
    "                      (the paper's)\n"
    "  --border PX         landmarks along the scanned face's edge, PX in (default 3;\n"
    "                      0: none), moving with their tracked neighbours, so\n"
    "                      the coarse mesh reaches the edge (docs/tracking.md)\n"
    "  --no-surface-flips  keep the coarse triangles Delaunay in the mean-shape image\n"
    "                      everywhere (by default edges are flipped where the texture\n"
    "                      foreshortens the face, under the chin: docs/geometry.md)\n"
    "  --cache DIR         the build cache folder (default MODEL_DIR.cache)\n"
    "  --no-cache          neither read nor write the build cache: redo everything\n";

int run(const std::vector<std::string>& argv, const Globals& g) {
  Args a(argv,
         {"-o", "--tracks", "--save-tracks", "--resolution", "--modes", "--variance", "--weights",
          "--memory-limit", "--scratch", "--cache", "--steiner", "--ray-smoothing", "--ray-base",
          "--border"},
         {"--similarity", "--no-cache", "--no-surface-flips"});
  if (a.positional().size() > 1) throw UsageError("build takes one SCAN_DIR");
  std::filesystem::path scan = a.positional_at(0, "SCAN_DIR");
  std::filesystem::path out = a.get_or("-o", "");
  if (out.empty()) out = pipeline::default_model_dir(scan);
  pipeline::BuildOptions o;
  o.tracks_file = a.get_or("--tracks", "");
  o.save_tracks = a.get_or("--save-tracks", "");
  o.topology.image_size = a.get_int("--resolution", o.topology.image_size);
  if (o.topology.image_size < 32 || o.topology.image_size > 8192)
    throw UsageError("--resolution must be between 32 and 8192");
  if (a.has("--modes") && a.has("--variance"))
    throw UsageError("give --modes or --variance, not both");
  o.pca.modes = a.get_int("--modes", 0);
  if (a.has("--modes") && o.pca.modes < 1) throw UsageError("--modes must be at least 1");
  o.pca.variance_fraction = a.get_double("--variance", o.pca.variance_fraction);
  if (!(o.pca.variance_fraction > 0 && o.pca.variance_fraction <= 1))
    throw UsageError("--variance must be in (0, 1]");
  if (auto w = a.get("--weights")) {
    std::stringstream ss(*w);
    std::string part;
    std::vector<double> v;
    while (std::getline(ss, part, ',')) {
      try {
        v.push_back(std::stod(part));
      } catch (const std::exception&) {
        throw UsageError("--weights expects three numbers S,H,T");
      }
    }
    if (v.size() != 3 || v[0] < 0 || v[1] < 0 || v[2] < 0)
      throw UsageError("--weights expects three non-negative numbers S,H,T");
    o.pca.weighting = pca::BlockWeighting::Manual;
    o.pca.weights = {v[0], v[1], v[2]};
  }
  if (a.has("--similarity")) o.pca.align.scaling = pca::Scaling::Similarity;
  if (a.has("--memory-limit")) {
    double gib = a.get_double("--memory-limit", 0);
    if (!(gib > 0)) throw UsageError("--memory-limit must be positive (GiB)");
    o.pca.memory_limit_bytes = static_cast<std::size_t>(gib * 1024.0 * 1024.0 * 1024.0);
  }
  o.pca.scratch_dir = a.get_or("--scratch", "");
  o.refine.max_vertices = a.get_int("--steiner", o.refine.max_vertices);
  if (o.refine.max_vertices < 0 || o.refine.max_vertices > 2000)
    throw UsageError("--steiner must be between 0 and 2000");
  if (a.has("--no-surface-flips")) o.topology.surface_flips = false;
  o.topology.ray_smoothing = a.get_int("--ray-smoothing", o.topology.ray_smoothing);
  if (a.has("--ray-base") &&
      !geom::ray_base_from_string(a.get_or("--ray-base", ""), &o.topology.ray_base))
    throw UsageError("--ray-base must be pn or linear");
  o.track.border_px = static_cast<float>(a.get_double("--border", o.track.border_px));
  if (!(o.track.border_px >= 0 && o.track.border_px <= 64))
    throw UsageError("--border must be between 0 and 64 px");
  if (o.topology.ray_smoothing < 0 || o.topology.ray_smoothing > 16)
    throw UsageError("--ray-smoothing must be between 0 and 16");
  if (a.has("--cache") && a.has("--no-cache"))
    throw UsageError("give --cache or --no-cache, not both");
  o.cache_dir = a.get_or("--cache", "");
  if (a.has("--no-cache")) o.cache = pipeline::CacheMode::Off;

  pipeline::BuildSummary s = pipeline::build_model(scan, out, o, make_progress(g));
  finish_progress(g);
  if (g.json) {
    nlohmann::json times = nlohmann::json::object();
    for (const auto& t : s.times) times[t.stage] = t.seconds;
    nlohmann::json j = {
        {"model_dir", s.model_dir.string()},
        {"frames", s.frames},
        {"landmarks", s.landmarks},
        {"steiner_vertices", s.steiner},
        {"steiner_from_cache", s.steiner_from_cache},
        {"surface_flips", s.surface_flips},
        {"max_height_mm", {{"before", s.max_height_before_mm}, {"after", s.max_height_after_mm}}},
        {"triangles", s.triangles},
        {"image_size", s.image_size},
        {"texels", s.texels},
        {"modes", s.modes},
        {"rank", s.rank},
        {"variance_kept", s.variance_kept},
        {"store_on_disk", s.store_on_disk},
        {"stage_seconds", times},
        {"seconds", s.seconds},
        {"peak_rss_mib", s.peak_rss_mib},
        {"estimated_mib", s.estimated_mib},
        {"estimated_peak_rss_mib", s.estimated_peak_rss_mib},
        {"tracked", s.tracked},
        {"tracks_from_cache", s.tracks_from_cache},
        {"topology_from_cache", s.topology_from_cache},
        {"frames_encoded", s.frames_encoded},
        {"frames_from_cache", s.frames_from_cache},
        {"mask_edited", s.mask_edited},
        {"frames_unfolded", s.unfolded_2d.frames_moved},
        {"triangles_left_folded", s.unfolded_2d.triangles_left},
        {"frames_unfolded_3d", s.unfolded_3d.frames_moved},
        {"triangles_left_turned", s.unfolded_3d.triangles_left},
        {"frames_left_folded", s.unfolded_2d.frames_left},
        {"frames_left_turned", s.unfolded_3d.frames_left},
        {"cache_note", s.cache_note}};
    print_json(j.dump(2));
  } else if (!g.quiet) {
    std::printf(
        "wrote %s: %d frames, %d landmarks, %d triangles, %d x %d image (%d texels), %d modes of "
        "%d "
        "(%.1f %% of the variance) in %.1f s, peak memory %.0f MiB\n",
        s.model_dir.string().c_str(), s.frames, s.landmarks, s.triangles, s.image_size,
        s.image_size, s.texels, s.modes, s.rank, 100.0 * s.variance_kept, s.seconds,
        s.peak_rss_mib);
    std::printf("  frames encoded %d, from the cache %d; tracks %s; topology %s%s\n",
                s.frames_encoded, s.frames_from_cache,
                s.tracked             ? "tracked"
                : s.tracks_from_cache ? "from the cache"
                                      : "from the file",
                s.topology_from_cache ? "from the cache" : "built",
                s.mask_edited ? "; mask from mask_edited.png" : "");
    if (!s.cache_note.empty()) std::printf("  cache: %s\n", s.cache_note.c_str());
    print_unfolding(s.unfolded_3d, "filled landmarks turned coarse triangles over on the face",
                    "turned");
    print_unfolding(s.unfolded_2d,
                    "landmarks filled from their neighbours had turned coarse triangles over",
                    "folded");
    if (s.steiner > 0 && s.steiner_from_cache)
      std::printf(
          "  %d coarse vertices added where the surface stands off the coarse mesh (from the build "
          "cache)\n",
          s.steiner);
    else if (s.steiner > 0)
      std::printf(
          "  %d coarse vertices added where the surface stood off the coarse mesh (largest median "
          "|height| %.1f -> %.1f mm)\n",
          s.steiner, s.max_height_before_mm, s.max_height_after_mm);
    if (s.surface_flips > 0)
      std::printf(
          "  %d coarse edges flipped where the texture foreshortens the face (under the chin)\n",
          s.surface_flips);
    for (const auto& t : s.times) std::printf("  %-18s %7.1f s\n", t.stage.c_str(), t.seconds);
  }
  return kOk;
}

const Command kCommand{"build", "build an appearance model from a scan folder", kHelp, &run, 30};

}  // namespace
}  // namespace hf::cli
