#include "model/geom/encode_folder.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/geom/geom_io.h"
#include "model/geom/lift.h"
#include "model/geom/lod.h"
#include "model/geom/mask.h"
#include "model/scan/mesh_io.h"

namespace hf::geom {

namespace fs = std::filesystem;
using nlohmann::json;

std::string encoded_frame_stem(int frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%04d", frame);
  return buf;
}

double short_decimal(float value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", static_cast<double>(value));  // a float holds ~7 digits
  return std::strtod(buf, nullptr);
}

namespace {

// The coarse 3D mesh of one frame with UVs into its shape-free texture.
Mesh coarse_mesh(const CoarseTopology& topo, const MatX3f& shape3d) {
  Mesh m;
  m.V = shape3d;
  m.F = topo.triangles;
  m.UV.resize(topo.num_landmarks(), 2);
  const float R = static_cast<float>(topo.image_size);
  for (int i = 0; i < topo.num_landmarks(); ++i)
    m.UV.row(i) << topo.mean_img(i, 0) / R, 1.f - topo.mean_img(i, 1) / R;  // OBJ: v up
  m.FUV = m.F;
  return m;
}

}  // namespace

std::vector<int> spread_frames(int n, int samples) {
  const int S = std::max(1, std::min(samples, n));
  std::vector<int> out;
  for (int s = 0; s < S; ++s) out.push_back(S == 1 ? 0 : s * (n - 1) / (S - 1));
  return out;
}

int flip_to_folder(CoarseTopology& topology, const ScanFolder& folder,
                   const std::vector<MatX2f>& px, const std::vector<ValidMask>& valid,
                   int samples) {
  if (px.empty() || samples < 1) return 0;
  const cv::Size tex = folder.texture_size();
  std::vector<MatX3f> surface;
  for (const int f : spread_frames(static_cast<int>(px.size()), samples)) {
    const std::size_t i = static_cast<std::size_t>(f);
    const Frame frame = folder.read_frame(f);
    try {
      const MatX2f at =
          valid.empty() ? px[i] : complete_landmarks(px[i], valid[i], topology.mean_px);
      surface.push_back(lift_landmarks(frame.mesh, tex.width, tex.height, at).xyz);
    } catch (const Error& e) {
      throw Error(in_frame(frame, e.what()));
    }
  }
  return flip_to_surface(topology, surface);
}

FolderEncodeSummary encode_folder(const ScanFolder& folder, const std::vector<MatX2f>& px,
                                  const std::vector<ValidMask>& valid,
                                  const std::vector<std::string>& names, const fs::path& out_dir,
                                  const FolderEncodeOptions& o, const Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const int N = folder.num_frames();
  const std::string where = folder.dir().string();
  if (static_cast<int>(px.size()) != N)
    throw Error(where + ": " + std::to_string(px.size()) + " frames of landmarks for " +
                std::to_string(N) + " scan frames; track this folder again or pass its own tracks");
  if (!valid.empty() && static_cast<int>(valid.size()) != N)
    throw Error(where + ": landmark validity given for " + std::to_string(valid.size()) + " of " +
                std::to_string(N) + " frames");
  if (folder.info().projection != TextureProjection::Cylindrical)
    throw Error(
        where + ": the folder's textures are not cylindrical (" +
        (folder.info().projection == TextureProjection::Atlas ? "a UV atlas" : "camera images") +
        "); convert it with `heightface-cli ingest` first");
  const int L = N > 0 ? static_cast<int>(px[0].rows()) : 0;
  for (int f = 0; f < N; ++f)
    if (px[f].rows() != L)
      throw Error(where + ": frame " + std::to_string(f) + " has " + std::to_string(px[f].rows()) +
                  " landmarks, frame 0 has " + std::to_string(L));
  if (!names.empty() && static_cast<int>(names.size()) != L)
    throw Error(where + ": " + std::to_string(names.size()) + " landmark names for " +
                std::to_string(L) + " landmarks");
  auto valid_of = [&](int f) {
    return valid.empty() ? ValidMask() : valid[static_cast<size_t>(f)];
  };

  // 1. Topology on the mean shape, limited to what frame 0 scanned.
  progress.step("topology", 0.0);
  const cv::Size tex = folder.texture_size();
  TopologyOptions topt = o.topology;
  Frame f0 = folder.read_frame(0);
  if (topt.coverage.empty()) topt.coverage = scan_coverage(f0.mesh, tex.width, tex.height);
  CoarseTopology topo = build_coarse_topology(px, valid, topt);
  // Flipped to the face's Delaunay where the texture foreshortens it, as the build does.
  if (topt.surface_flips) flip_to_folder(topo, folder, px, valid);
  const TexelMap map = build_texel_map(topo);
  EncodeOptions eo = o.encode;
  if (folder.has_mask())
    eo.mask = carry_mask(folder.read_mask(), map, topo,
                         complete_landmarks(px[0], valid_of(0), topo.mean_px));
  fs::create_directories(out_dir);
  fs::remove(out_dir / "mask.png");  // write_encoded_frame keeps an existing one: no stale mask
  write_topology(out_dir / "topology.json", topo);
  progress.step("topology", 1.0);

  // 2. Every frame, one at a time.
  FolderEncodeSummary sum;
  json numbers = json::array();
  for (int f = 0; f < N; ++f) {
    progress.step("encoding", static_cast<double>(f) / N);
    Frame fr = f == 0 ? std::move(f0) : folder.read_frame(f);
    EncodedFrame e;
    try {
      e = encode_frame(fr.mesh, fr.texture, px[f], topo, map, eo, valid_of(f));
    } catch (const Cancelled&) {
      throw;
    } catch (const Error& err) {
      throw Error(in_frame(fr, err.what()));
    }
    e.frame = fr.files.number;
    write_encoded_frame(out_dir, e);
    if (o.write_coarse_obj) {
      const std::string stem = encoded_frame_stem(e.frame);
      write_obj(out_dir / (stem + "_coarse.obj"), coarse_mesh(topo, e.shape3d),
                stem + "_texture.png");
    }
    numbers.push_back(e.frame);
    sum.missing_texels += cv::countNonZero(e.missing);
    for (LiftStatus s : e.status) sum.landmarks_in_holes += s == LiftStatus::InHole;
  }
  progress.step("encoding", 1.0);

  json j;
  j["scan_dir"] = fs::absolute(folder.dir()).lexically_normal().string();
  j["frames"] = numbers;
  j["image_size"] = topo.image_size;
  j["landmarks"] = names.empty() ? json::array() : json(names);
  j["height_png"] = {{"scale_mm", short_decimal(kHeightScaleMm)},
                     {"offset_mm", short_decimal(kHeightOffsetMm)},
                     {"meaning",
                      "h_mm = offset_mm + scale_mm * value, signed elevation along the coarse "
                      "mesh's interpolated normal, positive outward"}};
  write_file_atomic(out_dir / "encoding.json", j.dump(1) + "\n");

  sum.frames = N;
  sum.landmarks = L;
  sum.triangles = topo.num_triangles();
  sum.image_size = topo.image_size;
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

std::vector<int> encoded_frame_numbers(const fs::path& enc_dir) {
  const fs::path p = enc_dir / "encoding.json";
  if (!fs::exists(p))
    throw Error(enc_dir.string() +
                ": not an encoded folder (no encoding.json); write one with "
                "`heightface-cli encode SCAN_DIR -o " +
                enc_dir.string() + "`");
  std::vector<int> out;
  try {
    const json j = json::parse(read_file(p));
    for (const auto& v : j.at("frames")) out.push_back(v.get<int>());
  } catch (const json::exception& e) {
    throw parse_error(p, 0, std::string("malformed encoding.json (") + e.what() + ")");
  }
  return out;
}

Mesh regenerate_encoded(const fs::path& enc_dir, int frame, int level) {
  const std::vector<int> frames = encoded_frame_numbers(enc_dir);
  bool found = false;
  for (int f : frames) found |= f == frame;
  if (!found) {
    std::string range = frames.empty()
                            ? "none"
                            : std::to_string(frames.front()) + ".." + std::to_string(frames.back());
    throw Error(enc_dir.string() + ": frame " + std::to_string(frame) +
                " is not encoded there (frames " + range + "); pick one of those with --frame");
  }
  if (level < 1 || level > 64)
    throw Error("level of detail " + std::to_string(level) + " is outside 1..64");
  const CoarseTopology topo = read_topology(enc_dir / "topology.json");
  const EncodedFrame e = read_encoded_frame(enc_dir, frame);
  if (e.shape3d.rows() != topo.num_landmarks())
    throw Error((enc_dir / (encoded_frame_stem(frame) + ".json")).string() + ": " +
                std::to_string(e.shape3d.rows()) + " landmarks, the topology has " +
                std::to_string(topo.num_landmarks()) + "; encode the folder again");
  if (e.height.rows != topo.image_size || e.height.cols != topo.image_size)
    throw Error((enc_dir / (encoded_frame_stem(frame) + "_height.png")).string() + ": not " +
                std::to_string(topo.image_size) + " x " + std::to_string(topo.image_size) +
                " like the topology; encode the folder again");
  return regenerate_mesh(build_lod_grid(topo, level), topo, e.shape3d, e.height);
}

}  // namespace hf::geom
