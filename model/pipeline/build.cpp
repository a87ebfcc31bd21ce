#include "model/pipeline/build.h"

#include <sys/resource.h>

#include <unistd.h>

#include <atomic>
#include <chrono>

#include <opencv2/imgproc.hpp>

#include "model/core/error.h"
#include "model/geom/mask.h"
#include "model/ingest/convert.h"
#include "model/pca/model_io.h"
#include "model/pipeline/memory.h"
#include "model/scan/scan_folder.h"
#include "model/track/scan_input.h"
#include "model/track/tracks.h"

namespace hf::pipeline {
namespace fs = std::filesystem;

namespace {

// The cylindrical folder the pipeline reads: `scan_dir` itself, or its
// conversion (hf::ingest::convert_to_cylindrical) in a temporary folder.
class IngestedScan {
 public:
  IngestedScan(const fs::path& scan_dir, const Progress& progress) : dir_(scan_dir) {
    if (ScanFolder(scan_dir).info().projection == TextureProjection::Cylindrical) return;
    static std::atomic<int> counter{0};
    tmp_ = fs::temp_directory_path() /
           ("heightface-ingest-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(tmp_);
    try {
      ingest::convert_to_cylindrical(scan_dir, tmp_, {}, progress);
    } catch (...) {
      std::error_code ec;
      fs::remove_all(tmp_, ec);
      throw;
    }
    dir_ = tmp_;
  }
  ~IngestedScan() {
    std::error_code ec;
    if (!tmp_.empty()) fs::remove_all(tmp_, ec);
  }
  IngestedScan(const IngestedScan&) = delete;
  IngestedScan& operator=(const IngestedScan&) = delete;
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_, tmp_;
};

double peak_rss_mib() {
  struct rusage ru {};
  ::getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

class Stopwatch {
 public:
  explicit Stopwatch(BuildSummary& s) : s_(s), t0_(clock::now()), start_(t0_) {}
  void lap(const std::string& stage) {
    auto now = clock::now();
    s_.times.push_back({stage, std::chrono::duration<double>(now - t0_).count()});
    t0_ = now;
  }
  double total() const { return std::chrono::duration<double>(clock::now() - start_).count(); }

 private:
  using clock = std::chrono::steady_clock;
  BuildSummary& s_;
  clock::time_point t0_, start_;
};

}  // namespace

cv::Mat model_mask(const geom::TexelMap& tm, const cv::Mat& carried, int band_px) {
  cv::Mat inside = tm.triangle >= 0;  // CV_8UC1 255 inside the face
  if (band_px > 0) {
    cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * band_px + 1, 2 * band_px + 1});
    cv::dilate(inside, inside, k);
  }
  cv::Mat mask;
  cv::bitwise_not(inside, mask);
  if (!carried.empty()) {
    if (carried.size() != mask.size() || carried.type() != CV_8UC1)
      throw Error("model mask: the carried scan mask is not an R x R 8-bit image");
    mask.setTo(255, carried != 0);
  }
  return mask;
}

BuildSummary build_model(const fs::path& scan_dir, const fs::path& model_dir, const BuildOptions& o,
                         const Progress& progress) {
  BuildSummary sum;
  sum.model_dir = model_dir;
  Stopwatch sw(sum);
  // Atlas and camera-rig folders (docs/scan-format-cameras.md) are converted
  // to a cylindrical folder first, in a temporary folder removed at the end.
  const IngestedScan ingested(scan_dir, progress);
  ScanFolder folder(ingested.dir());
  const int N = folder.num_frames();
  if (N < 2)
    throw Error(scan_dir.string() + ": a model needs at least 2 frames, the folder has " + std::to_string(N) +
                "; add frames to the folder");
  {
    // Refuse up front what the machine cannot hold, before hours of work.
    std::error_code ec;
    const auto mesh_bytes = fs::file_size(folder.frame_files(0).mesh, ec);
    MemoryEstimate est = estimate_build_memory(N, folder.texture_size().width, folder.texture_size().height,
                                               ec ? 0 : static_cast<std::size_t>(mesh_bytes),
                                               o.topology.image_size, o.tracks_file.empty(), o.pca);
    sum.estimated_mib = static_cast<double>(est.total()) / (1024.0 * 1024.0);
    check_build_memory(est, o.available_memory_bytes ? o.available_memory_bytes : available_memory(), scan_dir, N,
                       o.topology.image_size);
  }

  // 1. Landmark tracks.
  track::Tracks tracks;
  if (!o.tracks_file.empty()) {
    tracks = track::read_tracks(o.tracks_file);
    if (tracks.num_frames != N)
      throw Error(o.tracks_file.string() + ": the tracks cover " + std::to_string(tracks.num_frames) +
                  " frames but " + scan_dir.string() + " has " + std::to_string(N) +
                  "; track this folder again or pass the matching tracks file");
    const cv::Size tex = folder.texture_size();
    if (tracks.image_width != tex.width || tracks.image_height != tex.height)
      throw Error(o.tracks_file.string() + ": the tracks are on " + std::to_string(tracks.image_width) + " x " +
                  std::to_string(tracks.image_height) + " textures but " + scan_dir.string() + "'s are " +
                  std::to_string(tex.width) + " x " + std::to_string(tex.height) +
                  "; track this folder again or pass the matching tracks file");
    // A position off the texture would sample outside the scan: refuse it
    // rather than build a model from it.
    for (const track::Track& t : tracks.tracks) {
      if (t.status != track::TrackStatus::Kept) continue;
      for (int f = 0; f < N; ++f) {
        const Eigen::Vector2f& p = t.px[static_cast<std::size_t>(f)];
        if (p.x() < 0 || p.y() < 0 || p.x() > tex.width || p.y() > tex.height)
          throw Error(o.tracks_file.string() + ": landmark \"" + t.name + "\" is at (" + std::to_string(p.x()) +
                      ", " + std::to_string(p.y()) + ") in frame " + std::to_string(f) + ", off the " +
                      std::to_string(tex.width) + " x " + std::to_string(tex.height) +
                      " texture; correct it or mark the track rejected");
      }
    }
    sum.times.push_back({"reading textures", 0.0});
  } else {
    track::ScanTrackingInput in = track::read_for_tracking(folder, 5, progress.sub(0.0, 0.1));
    sw.lap("reading textures");
    tracks = track::track_sequence(in.sequence, in.input, o.track, progress.sub(0.1, 0.3)).tracks;
  }
  sw.lap("tracking");
  if (!o.save_tracks.empty()) track::write_tracks(o.save_tracks, tracks);
  std::vector<const track::Track*> kept;
  for (const track::Track& t : tracks.tracks)
    if (t.status == track::TrackStatus::Kept) kept.push_back(&t);
  const int L = static_cast<int>(kept.size());
  if (L < 3)
    throw Error(scan_dir.string() + ": only " + std::to_string(L) +
                " landmarks survived tracking; at least 3 are needed (place a few by hand in landmarks.json)");
  {
    // Hand landmarks are kept whatever their matches; a frame where nearly
    // all kept landmarks match weakly has lost the face (a black or noisy
    // texture, a cut): a model of it would be silently wrong.
    std::vector<int> weak(static_cast<std::size_t>(N), 0);
    for (const track::Track* t : kept)
      for (int f : t->weak_frames)
        if (f >= 0 && f < N) ++weak[static_cast<std::size_t>(f)];
    std::vector<int> lost;
    for (int f = 0; f < N; ++f)
      if (4 * weak[static_cast<std::size_t>(f)] >= 3 * L) lost.push_back(f);
    if (!lost.empty()) {
      std::string list;
      for (std::size_t i = 0; i < lost.size() && i < 8; ++i) list += (i ? ", " : "") + std::to_string(lost[i]);
      if (lost.size() > 8) list += ", ... (" + std::to_string(lost.size()) + " frames)";
      throw Error(scan_dir.string() + ": the landmarks are lost in frame(s) " + list + " (at least 3/4 of the " +
                  std::to_string(L) +
                  " kept landmarks match weakly there); check those frames' textures, correct the landmarks "
                  "and pass --tracks, or leave those frames out of the folder");
    }
  }
  std::vector<MatX2f> px(N, MatX2f(L, 2));
  for (int f = 0; f < N; ++f)
    for (int l = 0; l < L; ++l) px[f].row(l) = kept[l]->px[f].transpose();

  // 2. Coarse topology on the mean 2D shape (landmarks plus the Steiner
  // vertices of the refinement), its texel map and the model's mask.
  progress.step("topology", 0.0);
  cv::Mat scan_mask = folder.read_mask();
  if (o.refine.max_vertices > 0) {
    std::vector<Frame> frames;
    std::vector<geom::RefineSample> samples;
    const int S = std::max(1, std::min(o.refine_samples, N));
    for (int s = 0; s < S; ++s) frames.push_back(folder.read_frame(S == 1 ? 0 : s * (N - 1) / (S - 1)));
    for (int s = 0; s < S; ++s)
      samples.push_back({&frames[static_cast<std::size_t>(s)].mesh, &frames[static_cast<std::size_t>(s)].texture,
                         S == 1 ? 0 : s * (N - 1) / (S - 1)});
    geom::Refinement ref = geom::refine_coarse_vertices(px, samples, scan_mask, o.topology, o.encode, o.refine);
    px = std::move(ref.px);
    sum.steiner = ref.added;
    sum.max_height_before_mm = ref.max_height_before_mm;
    sum.max_height_after_mm = ref.max_height_after_mm;
  }
  geom::CoarseTopology topo = geom::build_coarse_topology(px, {}, o.topology);
  geom::TexelMap tm = geom::build_texel_map(topo);
  cv::Mat carried = scan_mask.empty() ? cv::Mat() : geom::carry_mask(scan_mask, tm, topo, px[0]);
  cv::Mat mask = model_mask(tm, carried, o.border_band_px);
  sw.lap("topology");

  // 3. Encode every frame, one in memory at a time, into the streaming builder.
  geom::EncodeOptions eo = o.encode;
  eo.mask = carried;
  pca::ModelBuilder builder(topo, mask, o.pca, N);
  for (int f = 0; f < N; ++f) {
    progress.step("encoding", static_cast<double>(f) / N);
    Frame fr = folder.read_frame(f);
    geom::EncodedFrame e = geom::encode_frame(fr.mesh, fr.texture, px[f], topo, tm, eo);
    e.frame = f;
    builder.add(e);
  }
  progress.step("encoding", 1.0);
  sw.lap("encoding");

  // 4. PCA.
  pca::AppearanceModel model;
  try {
    model = builder.build(progress.sub(0.85, 0.97));
  } catch (const Error& e) {
    throw Error(scan_dir.string() + ": " + e.what());  // name the folder the frames came from
  }
  model.fps = folder.info().fps;
  sw.lap("PCA");

  // 5. The model folder.
  progress.step("writing", 0.0);
  pca::save_model(model_dir, model);
  progress.step("writing", 1.0);
  sw.lap("writing");

  sum.frames = N;
  sum.landmarks = L;
  sum.triangles = topo.num_triangles();
  sum.image_size = topo.image_size;
  sum.texels = model.num_texels();
  sum.modes = model.num_modes();
  sum.rank = static_cast<int>(model.all_eigenvalues.size());
  const double total_variance = model.all_eigenvalues.sum();
  sum.variance_kept = total_variance > 0 ? model.eigenvalues.sum() / total_variance : 0.0;
  sum.store_on_disk = builder.on_disk();
  sum.seconds = sw.total();
  sum.peak_rss_mib = peak_rss_mib();
  return sum;
}

}  // namespace hf::pipeline
