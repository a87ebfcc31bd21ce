#include "model/pipeline/build.h"

#include <sys/resource.h>

#include <chrono>

#include <opencv2/imgproc.hpp>

#include "model/core/error.h"
#include "model/geom/mask.h"
#include "model/pca/model_io.h"
#include "model/scan/scan_folder.h"
#include "model/track/scan_input.h"
#include "model/track/tracks.h"

namespace hf::pipeline {
namespace fs = std::filesystem;

namespace {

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
  ScanFolder folder(scan_dir);
  const int N = folder.num_frames();
  if (N < 2) throw Error(scan_dir.string() + ": a model needs at least 2 frames, the folder has " + std::to_string(N));

  // 1. Landmark tracks.
  track::Tracks tracks;
  if (!o.tracks_file.empty()) {
    tracks = track::read_tracks(o.tracks_file);
    if (tracks.num_frames != N)
      throw Error(o.tracks_file.string() + ": the tracks cover " + std::to_string(tracks.num_frames) +
                  " frames but " + scan_dir.string() + " has " + std::to_string(N) +
                  "; track this folder again or pass the matching tracks file");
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
  std::vector<MatX2f> px(N, MatX2f(L, 2));
  for (int f = 0; f < N; ++f)
    for (int l = 0; l < L; ++l) px[f].row(l) = kept[l]->px[f].transpose();

  // 2. Coarse topology on the mean 2D shape, its texel map and the model's mask.
  progress.step("topology", 0.0);
  geom::CoarseTopology topo = geom::build_coarse_topology(px, {}, o.topology);
  geom::TexelMap tm = geom::build_texel_map(topo);
  cv::Mat scan_mask = folder.read_mask();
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
  pca::AppearanceModel model = builder.build(progress.sub(0.85, 0.97));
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
  sum.variance_kept = model.eigenvalues.sum() / model.all_eigenvalues.sum();
  sum.store_on_disk = builder.on_disk();
  sum.seconds = sw.total();
  sum.peak_rss_mib = peak_rss_mib();
  return sum;
}

}  // namespace hf::pipeline
