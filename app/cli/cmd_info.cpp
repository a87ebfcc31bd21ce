// heightface-cli info: what a scan folder or a model folder holds, as the
// readers see it.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/cli/cli.h"
#include "model/geom/lod.h"
#include "model/pca/model_io.h"
#include "model/pipeline/project_paths.h"
#include "model/scan/scan_folder.h"

namespace hf::cli {
namespace {

const char* kHelp =
    "usage: heightface-cli info SCAN_DIR [--frame N | --all]\n"
    "       heightface-cli info MODEL_DIR [--lod L]\n\n"
    "Opens a scan folder the way every other command does, checks it and prints what it\n"
    "holds: the frames, fps, texture projection, cylinder, texture size, landmarks and\n"
    "mask, and the vertex and face counts of the first frames (reading each one fully, so\n"
    "a broken frame is reported here). Exit status 1 names the first problem found.\n\n"
    "A model folder (one with model.json) is summarised instead: its training\n"
    "frames, modes and the variance they keep, the mean-shape image, the coarse\n"
    "mesh and its size at LOD L, and the scan folder and tracks file it was built\n"
    "from (model.json's record, else the layout; docs/model-format.md).\n\n"
    "  --frame N   report frame N (0-based) only\n"
    "  --all       report every frame (reads the whole sequence)\n"
    "  --lod L     MODEL_DIR: the level of detail to count vertices at, 1..64 (default 8)\n";

int run_model(const Args& a, const Globals& g, const std::filesystem::path& dir) {
  if (a.has("--frame") || a.has("--all")) throw UsageError("--frame and --all are for a SCAN_DIR");
  const int lod = a.get_int("--lod", 8);
  if (lod < 1 || lod > 64) throw UsageError("--lod must be between 1 and 64");
  // Checks the folder; the mode images stay on disk.
  const pca::ModelReading r = pca::read_model_start(dir);
  const pca::AppearanceModel& m = r.model;
  const pipeline::ModelSources src = pipeline::model_sources(dir);
  const geom::LodGrid grid = geom::build_lod_grid(m.topology, lod);
  const double total = m.all_eigenvalues.sum();
  const double kept = total > 0 ? m.eigenvalues.sum() / total : 0.0;
  const char* how = src.recorded ? "model.json" : "layout";
  if (g.json) {
    nlohmann::json j = {
        {"model_dir", dir.string()},
        {"frames", m.num_frames()},
        {"fps", m.fps},
        {"modes", m.num_modes()},
        {"rank", m.all_eigenvalues.size()},
        {"variance_kept", kept},
        {"image_size", m.image_size()},
        {"texels", m.num_texels()},
        {"landmarks", m.num_landmarks()},
        {"coarse_triangles", m.topology.num_triangles()},
        {"lod", {{"level", lod}, {"vertices", grid.num_points()}, {"triangles", grid.num_faces()}}},
        {"scan_dir",
         src.scan_dir.empty() ? nlohmann::json() : nlohmann::json(src.scan_dir.string())},
        {"tracks", src.tracks.empty() ? nlohmann::json() : nlohmann::json(src.tracks.string())},
        {"sources_from", how},
        {"masked_fill", !m.masked_fill.empty()}};
    print_json(j.dump(2));
    return kOk;
  }
  std::printf("model folder  %s\n", dir.string().c_str());
  std::printf("frames        %d training frames at %g fps\n", m.num_frames(), m.fps);
  std::printf("modes         %d of %d, %.1f %% of the variance\n", m.num_modes(),
              static_cast<int>(m.all_eigenvalues.size()), 100.0 * kept);
  std::printf("image         %d x %d texels, %d modelled\n", m.image_size(), m.image_size(),
              m.num_texels());
  std::printf("coarse mesh   %d landmarks, %d triangles\n", m.num_landmarks(),
              m.topology.num_triangles());
  std::printf("LOD %-9d %d vertices, %d triangles\n", lod, grid.num_points(), grid.num_faces());
  std::printf("scan folder   %s\n", src.scan_dir.empty()
                                        ? "(not found)"
                                        : (src.scan_dir.string() + " (" + how + ")").c_str());
  std::printf("tracks        %s\n", src.tracks.empty()
                                        ? "(not found)"
                                        : (src.tracks.string() + " (" + how + ")").c_str());
  return kOk;
}

constexpr int kDefaultFramesShown = 3;

int run(const std::vector<std::string>& argv, const Globals& g) {
  Args a(argv, {"--frame", "--lod"}, {"--all"});
  if (a.positional().size() > 1) throw UsageError("info takes one SCAN_DIR or MODEL_DIR");
  const std::string dir = a.positional_at(0, "SCAN_DIR or MODEL_DIR");
  if (pipeline::is_model_dir(dir)) return run_model(a, g, dir);
  if (a.has("--lod")) throw UsageError("--lod is for a MODEL_DIR; " + dir + " holds no model.json");
  ScanFolder scan(dir);
  const SequenceInfo& info = scan.info();

  int first = 0, last = std::min(scan.num_frames(), kDefaultFramesShown) - 1;
  if (a.has("--all")) last = scan.num_frames() - 1;
  if (auto f = a.get("--frame")) {
    if (a.has("--all")) throw UsageError("give --frame or --all, not both");
    int n = a.get_int("--frame", 0);
    if (n < 0 || n >= scan.num_frames())
      throw UsageError("--frame must be between 0 and " + std::to_string(scan.num_frames() - 1));
    first = last = n;
  }

  struct Row {
    int index, vertices, faces;
    float y_min, y_max;
  };
  std::vector<Row> rows;
  const Progress progress = make_progress(g);
  for (int i = first; i <= last; ++i) {
    Frame fr = scan.read_frame(i);
    rows.push_back({i, fr.mesh.num_vertices(), fr.mesh.num_faces(), fr.mesh.V.col(1).minCoeff(),
                    fr.mesh.V.col(1).maxCoeff()});
    if (a.has("--all")) progress.step("reading frames", double(i - first + 1) / (last - first + 1));
  }
  finish_progress(g);

  const char* projection =
      info.projection == TextureProjection::Cylindrical ? "cylindrical" : "atlas";
  const int n_landmarks =
      scan.landmarks() ? static_cast<int>(scan.landmarks()->landmarks.size()) : 0;
  if (g.json) {
    nlohmann::json frames = nlohmann::json::array();
    for (const Row& r : rows) {
      const FrameFiles& f = scan.frame_files(r.index);
      frames.push_back({{"index", r.index},
                        {"number", f.number},
                        {"mesh", f.mesh.filename().string()},
                        {"texture", f.texture.filename().string()},
                        {"vertices", r.vertices},
                        {"faces", r.faces},
                        {"y_range", {r.y_min, r.y_max}}});
    }
    nlohmann::json j = {{"scan_dir", dir},
                        {"frames", scan.num_frames()},
                        {"fps", info.fps},
                        {"units", info.units},
                        {"texture_projection", projection},
                        {"cylinder",
                         {{"center", {info.cylinder.cx, info.cylinder.cz}},
                          {"y_range", {info.cylinder.y0, info.cylinder.y1}},
                          {"y_range_from", info.y_range_given ? "sequence.json" : "frame 0"}}},
                        {"texture_size", {scan.texture_size().width, scan.texture_size().height}},
                        {"landmarks", n_landmarks},
                        {"mask", scan.has_mask()},
                        {"frame_details", frames}};
    print_json(j.dump(2));
    return kOk;
  }
  std::printf("scan folder   %s\n", dir.c_str());
  std::printf("frames        %d (%s .. %s)\n", scan.num_frames(),
              scan.frame_files(0).mesh.filename().c_str(),
              scan.frame_files(scan.num_frames() - 1).mesh.filename().c_str());
  std::printf("fps           %g\n", info.fps);
  std::printf("projection    %s\n", projection);
  std::printf("cylinder      axis x = %g, z = %g mm; y %g .. %g mm (%s)\n", info.cylinder.cx,
              info.cylinder.cz, info.cylinder.y0, info.cylinder.y1,
              info.y_range_given ? "sequence.json" : "frame 0's bounding box + 5 %");
  std::printf("texture       %d x %d px\n", scan.texture_size().width, scan.texture_size().height);
  std::printf("landmarks     %d\n", n_landmarks);
  std::printf("mask          %s\n", scan.has_mask() ? "yes" : "no");
  std::printf("\n%6s  %-20s %-20s %9s %9s  %s\n", "frame", "mesh", "texture", "vertices", "faces",
              "y range (mm)");
  for (const Row& r : rows) {
    const FrameFiles& f = scan.frame_files(r.index);
    std::printf("%6d  %-20s %-20s %9d %9d  %.1f .. %.1f\n", r.index, f.mesh.filename().c_str(),
                f.texture.filename().c_str(), r.vertices, r.faces, r.y_min, r.y_max);
  }
  if (static_cast<int>(rows.size()) < scan.num_frames() && !a.get("--frame"))
    std::printf("(%d more; --all lists every frame)\n",
                scan.num_frames() - static_cast<int>(rows.size()));
  return kOk;
}

const Command kCommand{"info", "check a scan folder or a model folder and print what it holds",
                       kHelp, &run, 5};

}  // namespace
}  // namespace hf::cli
