#include "model/pipeline/build.h"

#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/geom/encode_folder.h"
#include "model/geom/lift.h"
#include "model/geom/mask.h"
#include "model/ingest/convert.h"
#include "model/pca/masked_fill.h"
#include "model/pca/model_io.h"
#include "model/pipeline/cache.h"
#include "model/pipeline/memory.h"
#include "model/pipeline/project_paths.h"
#include "model/pipeline/texture_folds.h"
#include "model/scan/scan_folder.h"
#include "model/track/kept.h"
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

cv::Mat carry_edited_mask(const cv::Mat& edited, const geom::CoarseTopology& old,
                          const geom::CoarseTopology& topo, const geom::TexelMap& tm,
                          const fs::path& file) {
  const int Ro = old.image_size, R = topo.image_size;
  if (edited.empty() || edited.rows != Ro || edited.cols != Ro || edited.depth() != CV_8U)
    throw Error(file.string() + ": the edited mask must be a " + std::to_string(Ro) + " x " +
                std::to_string(Ro) + " 8-bit image (the model's mean-shape image), found " +
                std::to_string(edited.cols) + " x " + std::to_string(edited.rows) +
                "; save it again from the mask editor or remove it");
  if (old.num_landmarks() != topo.num_landmarks())
    throw Error(file.string() + ": the edited mask was painted on a model of " +
                std::to_string(old.num_landmarks()) + " landmarks, this build has " +
                std::to_string(topo.num_landmarks()) +
                "; paint the mask again on the new model or remove the file");
  cv::Mat grey = edited;
  if (grey.channels() == 3) cv::cvtColor(edited, grey, cv::COLOR_BGR2GRAY);
  if (grey.channels() != 1)
    throw Error(file.string() +
                ": the edited mask must be a grey image; save it again from the mask editor");
  const geom::TexelMap old_tm = geom::build_texel_map(old);
  cv::Mat out = cv::Mat::zeros(R, R, CV_8UC1);
  for (int y = 0; y < R; ++y)
    for (int x = 0; x < R; ++x) {
      const int t = tm.triangle.at<int>(y, x);
      if (t < 0) continue;
      const cv::Vec3f b = tm.barycentric.at<cv::Vec3f>(y, x);
      Eigen::Vector2f p = Eigen::Vector2f::Zero();
      for (int c = 0; c < 3; ++c) p += b[c] * old.mean_img.row(topo.triangles(t, c)).transpose();
      const int xo = static_cast<int>(std::floor(p.x())), yo = static_cast<int>(std::floor(p.y()));
      if (xo < 0 || yo < 0 || xo >= Ro || yo >= Ro || old_tm.triangle.at<int>(yo, xo) < 0) continue;
      if (grey.at<uchar>(yo, xo)) out.at<uchar>(y, x) = 255;
    }
  return out;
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
    throw Error(scan_dir.string() + ": a model needs at least 2 frames, the folder has " +
                std::to_string(N) + "; add frames to the folder");
  bool store_on_disk = false;
  {
    // Refuse up front what the machine cannot hold, before hours of work.
    std::error_code ec;
    const auto mesh_bytes = fs::file_size(folder.frame_files(0).mesh, ec);
    const MemoryEstimate est =
        estimate_build_memory(N, folder.texture_size().width, folder.texture_size().height,
                              ec ? 0 : static_cast<std::size_t>(mesh_bytes), o.topology.image_size,
                              o.tracks_file.empty(), o.pca);
    sum.estimated_mib = static_cast<double>(est.total()) / (1024.0 * 1024.0);
    store_on_disk = est.store_on_disk;
    sum.estimated_peak_rss_mib =
        sum.estimated_mib + static_cast<double>(resident_memory()) / (1024.0 * 1024.0);
    check_build_memory(est,
                       o.available_memory_bytes ? o.available_memory_bytes : available_memory(),
                       scan_dir, N, o.topology.image_size);
  }

  // 1. Landmark tracks.
  const BuildCache cache(o.cache == CacheMode::Off ? fs::path()
                         : !o.cache_dir.empty()    ? o.cache_dir
                                                   : default_cache_dir(model_dir));
  std::uint64_t tracks_key = 0;
  track::Tracks tracks;
  if (!o.tracks_file.empty()) {
    tracks = track::read_tracks(o.tracks_file);
    sum.times.push_back({"reading textures", 0.0});
  } else {
    // Tracks depend on every texture, the seeds and the options only.
    Hasher h;
    h.add(std::string_view("tracks 1")).add(N).add(track_options_key(o.track));
    for (int f = 0; f < N; ++f) h.file_stamp(folder.frame_files(f).texture);
    for (const char* name : {"sequence.json", "landmarks.json", "landmarks.pts", "mask.png"})
      h.file_stamp(folder.dir() / name);
    tracks_key = h.value();
    if (auto cached = cache.load_tracks(tracks_key); cached && cached->num_frames == N) {
      tracks = std::move(*cached);
      sum.tracks_from_cache = true;
      sum.times.push_back({"reading textures", 0.0});
    } else {
      track::ScanTrackingInput in = track::read_for_tracking(folder, 5, progress.sub(0.0, 0.1));
      sw.lap("reading textures");
      tracks = track::track_sequence(in.sequence, in.input, o.track, progress.sub(0.1, 0.3)).tracks;
      sum.tracked = true;
      try {
        // Build from the tracks as stored (the file rounds them), so the next
        // build, reading them back, finds the same encodings.
        cache.save_tracks(tracks_key, tracks);
        if (auto back = cache.load_tracks(tracks_key)) tracks = std::move(*back);
      } catch (const Error& e) {
        sum.cache_note = e.what();
      }
    }
  }
  sw.lap("tracking");
  if (!o.save_tracks.empty()) track::write_tracks(o.save_tracks, tracks);
  const cv::Size tex = folder.texture_size();
  track::KeptLandmarks landmarks = track::kept_landmarks(
      tracks, N, tex.width, tex.height,
      o.tracks_file.empty() ? scan_dir.string() : o.tracks_file.string(), scan_dir.string());
  const std::vector<const track::Track*>& kept = landmarks.tracks;
  const int L = static_cast<int>(kept.size());
  {
    // Hand landmarks are kept whatever their matches; a frame where nearly
    // all kept landmarks match weakly has lost the face (a black or noisy
    // texture, a cut): a model of it would be silently wrong. Border
    // landmarks are weak by construction (never matched): they do not count.
    std::vector<int> weak(static_cast<std::size_t>(N), 0);
    int matched = 0;
    for (const track::Track* t : kept) {
      if (t->border()) continue;
      ++matched;
      for (int f : t->weak_frames)
        if (f >= 0 && f < N) ++weak[static_cast<std::size_t>(f)];
    }
    std::vector<int> lost;
    for (int f = 0; f < N; ++f)
      if (matched > 0 && 4 * weak[static_cast<std::size_t>(f)] >= 3 * matched) lost.push_back(f);
    if (!lost.empty()) {
      std::string list;
      for (std::size_t i = 0; i < lost.size() && i < 8; ++i)
        list += (i ? ", " : "") + std::to_string(lost[i]);
      if (lost.size() > 8) list += ", ... (" + std::to_string(lost.size()) + " frames)";
      throw Error(
          scan_dir.string() + ": the landmarks are lost in frame(s) " + list +
          " (at least 3/4 of the " + std::to_string(matched) +
          " kept matched landmarks match weakly there); check those frames' textures, correct the "
          "landmarks "
          "and pass --tracks, or leave those frames out of the folder");
    }
  }
  std::vector<MatX2f> px = std::move(landmarks.px);

  // 2. Coarse topology on the mean 2D shape, its texel map and the model's mask.
  progress.step("topology", 0.0);
  geom::TopologyOptions topt = o.topology;
  if (topt.coverage.empty())  // coarse triangles off the scanned region are dropped
    topt.coverage = geom::scan_coverage(folder.read_frame(0).mesh, folder.texture_size().width,
                                        folder.texture_size().height);
  // Steiner vertices where the surface stands far off the coarse mesh
  // (model/geom/refine.h): measured on a few frames spread over the
  // sequence. Their weights over the landmarks are cached by landmark names,
  // so a rebuild after hand corrections moves the same vertices with the
  // landmarks instead of choosing new ones (which would re-encode every frame).
  Eigen::MatrixXf steiner_weights;  // #Steiner x L, when there are some
  if (o.refine.max_vertices > 0) {
    const fs::path steiner_file = cache.enabled() ? cache.dir() / "steiner.json" : fs::path();
    const std::string key = hex(Hasher()
                                    .add(std::string_view("steiner 1"))
                                    .add(o.refine.max_vertices)
                                    .add(o.refine.per_round)
                                    .add(o.refine.rounds)
                                    .add(o.refine.min_height_mm)
                                    .add(o.refine.spacing)
                                    .add(o.refine.image_size)
                                    .add(o.refine_samples)
                                    .add(encode_options_key(o.encode))
                                    .value());
    std::vector<std::string> landmark_names;
    for (const track::Track* t : kept) landmark_names.push_back(t->name);
    std::optional<Eigen::MatrixXf> weights;
    if (!steiner_file.empty() && fs::exists(steiner_file)) {
      try {
        const nlohmann::json j = nlohmann::json::parse(read_file(steiner_file));
        if (j.at("key").get<std::string>() == key &&
            j.at("landmarks").get<std::vector<std::string>>() == landmark_names) {
          const auto rows = j.at("weights").get<std::vector<std::vector<float>>>();
          Eigen::MatrixXf w(static_cast<Eigen::Index>(rows.size()), L);
          for (std::size_t r = 0; r < rows.size(); ++r) {
            if (rows[r].size() != static_cast<std::size_t>(L)) throw Error("row size");
            for (int l = 0; l < L; ++l)
              w(static_cast<Eigen::Index>(r), l) = rows[r][static_cast<std::size_t>(l)];
          }
          weights = std::move(w);
          sum.steiner_from_cache = true;
        }
      } catch (const std::exception&) {
        weights.reset();  // a damaged cache file is a miss
      }
    }
    if (!weights) {
      std::vector<Frame> frames;
      std::vector<geom::RefineSample> samples;
      for (const int f : geom::spread_frames(N, o.refine_samples))
        frames.push_back(folder.read_frame(f));
      for (std::size_t s = 0; s < frames.size(); ++s)
        samples.push_back({&frames[s].mesh, &frames[s].texture, frames[s].index});
      const geom::Refinement ref =
          geom::refine_coarse_vertices(px, samples, folder.read_mask(), topt, o.encode, o.refine);
      weights = ref.weights;
      sum.max_height_before_mm = ref.max_height_before_mm;
      sum.max_height_after_mm = ref.max_height_after_mm;
      if (!steiner_file.empty()) {
        nlohmann::json rows = nlohmann::json::array();
        for (Eigen::Index r = 0; r < weights->rows(); ++r) {
          std::vector<float> row(static_cast<std::size_t>(L));
          for (int l = 0; l < L; ++l) row[static_cast<std::size_t>(l)] = (*weights)(r, l);
          rows.push_back(row);
        }
        try {
          fs::create_directories(cache.dir());
          write_file_atomic(
              steiner_file,
              nlohmann::json{{"key", key}, {"landmarks", landmark_names}, {"weights", rows}}
                  .dump());
        } catch (const std::exception& e) {
          sum.cache_note = e.what();
        }
      }
    }
    px = geom::apply_steiner(px, *weights);
    steiner_weights = *weights;
    sum.steiner = static_cast<int>(weights->rows());
  }
  const int V =
      static_cast<int>(px[0].rows());  // coarse vertices: the landmarks, then the Steiner vertices
  std::vector<std::string> names;
  for (const track::Track* t : kept) names.push_back(t->name);
  for (int v = L; v < V; ++v) names.push_back("steiner " + std::to_string(v - L));
  {
    // The options that shape the topology, as one more "name".
    Hasher h;
    // ("2": triangulated in the image's space, obtuse hull slivers peeled;
    // "3": edges flipped to the face's Delaunay, geom::flip_to_folder; "4":
    // their landmarks in holes lifted from one piece of the scan.)
    h.add(std::string_view("topology options 4")).add(topt.image_size).add(topt.margin_fraction);
    h.add(topt.min_angle_deg).add(topt.max_angle_deg).add(topt.max_edge_factor).add(topt.placement);
    h.add(topt.surface_flips);
    h.add(topt.coverage);
    names.push_back("options " + hex(h.value()));
  }
  geom::CoarseTopology topo = geom::build_coarse_topology(px, {}, topt);
  // Under the chin the texture foreshortens the face, and the image's
  // triangles are slivers on it: flipped to the face's own Delaunay.
  if (topt.surface_flips) sum.surface_flips = geom::flip_to_folder(topo, folder, px);
  if (auto cached = cache.load_topology(names);
      cached && cached->image_size == topo.image_size &&
      cached->ray_smoothing == topo.ray_smoothing && cached->ray_base == topo.ray_base &&
      cached->num_landmarks() == topo.num_landmarks() &&
      (cached->mean_img - topo.mean_img).cwiseAbs().maxCoeff() <= o.topology_tolerance_px) {
    topo = std::move(*cached);
    sum.topology_from_cache = true;
  } else {
    try {
      cache.save_topology(topo, names);
    } catch (const Error& e) {
      sum.cache_note = e.what();
    }
  }
  // Per frame, the coarse vertices filled from their neighbours there.
  std::vector<std::vector<char>> movable_in;
  {
    // Landmarks filled from their neighbours (weak frames, border landmarks)
    // can cross in the widest openings and turn coarse triangles over: the
    // surface on them would fold along every edge. They are moved back;
    // matched and hand-placed positions never move (model/pipeline/texture_folds.h).
    movable_in.resize(static_cast<std::size_t>(N));
    for (int f = 0; f < N; ++f) {
      std::vector<char>& movable = movable_in[static_cast<std::size_t>(f)];
      movable = unfold_movable(kept, f, V);
      MatX2f& p = px[static_cast<std::size_t>(f)];
      const MatX2f before = p;
      const int left = geom::unfold_coarse_frame(p, topo, movable);
      if (V > L) p.bottomRows(V - L) = steiner_weights * p.topRows(L);  // they follow
      sum.unfolded_2d.add(f, (p - before).cwiseAbs().maxCoeff() > 0.f, left);
    }
  }
  geom::TexelMap tm = geom::build_texel_map(topo);
  cv::Mat scan_mask = folder.read_mask();
  cv::Mat carried = scan_mask.empty() ? cv::Mat() : geom::carry_mask(scan_mask, tm, topo, px[0]);
  // The mask editor's mask overrides mask.png's.
  const fs::path edited_file = model_dir / "mask_edited.png";
  if (fs::exists(edited_file)) {
    const fs::path old_json = model_dir / "model.json";
    if (!fs::exists(old_json))
      throw Error(edited_file.string() + ": an edited mask without the model it was painted on (" +
                  old_json.string() + " is missing); remove the file or restore the model");
    const pca::ModelHeader old = pca::parse_model_json(read_file(old_json), old_json);
    const cv::Mat edited = cv::imread(edited_file.string(), cv::IMREAD_UNCHANGED);
    carried = carry_edited_mask(edited, old.model.topology, topo, tm, edited_file);
    sum.mask_edited = true;
  }
  cv::Mat mask = model_mask(tm, carried, o.border_band_px);
  sw.lap("topology");

  // 3. Encode every frame, one in memory at a time, into the streaming
  // builder; a frame whose inputs are unchanged comes from the cache.
  geom::EncodeOptions eo = o.encode;
  eo.mask = carried;
  pca::ModelBuilder builder(topo, mask, o.pca, N);
  const std::vector<int> face = face_texels(tm, o.border_band_px);
  const std::size_t F = face.size();
  // 2-4: unfolded on the lifted triangles; 5: held near the scan's edge;
  // 6: unturned in 3D from frame 0's shape.
  const std::uint64_t frames_key = Hasher()
                                       .add(std::string_view("frame 6"))
                                       .add(topology_key(topo))
                                       .add(encode_options_key(eo))
                                       .add(o.border_band_px)
                                       .file_stamp(folder.dir() / "sequence.json")
                                       .value();
  bool save_frames = cache.enabled();
  if (save_frames) {
    // The cache's frames take 16 F bytes each: skip them (not an error) when
    // the disk cannot hold them besides the PCA's scratch file (16 M bytes a
    // frame, M <= F, when the training data go to disk) and 1 GiB to spare.
    std::error_code ec;
    fs::path where = cache.dir();
    while (!where.empty() && !fs::exists(where, ec)) where = where.parent_path();
    const fs::space_info sp = fs::space(where.empty() ? fs::path(".") : where, ec);
    const std::size_t need = static_cast<std::size_t>(N) * (16 * F * (store_on_disk ? 2 : 1) +
                                                            12 * static_cast<std::size_t>(V) + 64);
    if (!ec && sp.available < need + (std::size_t(1) << 30)) {
      save_frames = false;
      sum.cache_note =
          cache.dir().string() + ": not enough free space for the encoded frames' cache";
    }
  }
  std::vector<float> row;
  MatX3f shape;
  // Frame 0's lifted shape: where the filled landmarks of later frames were
  // (mostly) matched, for their moves in 3D (geom::unturn_in_3d).
  geom::Unturn3d unturn;
  for (int f = 0; f < N; ++f) {
    progress.step("encoding", static_cast<double>(f) / N);
    const FrameFiles& files = folder.frame_files(f);
    const std::uint64_t key = Hasher()
                                  .add(frames_key)
                                  .file_stamp(files.mesh)
                                  .file_stamp(files.texture)
                                  .add(f)
                                  .add_matrix(px[f])
                                  .add_matrix(unturn.reference)
                                  .value();
    geom::EncodedFrame e;
    if (cache.load_frame(f, key, V, F, shape, row)) {
      e.shape3d = shape;
      e.height = pca::texels_to_image(row.data(), 1, face, topo.image_size);
      e.texture = pca::texels_to_image(row.data() + F, 3, face, topo.image_size);
      ++sum.frames_from_cache;
    } else {
      Frame fr = folder.read_frame(f);
      // Triangles turned over on the face though not in the texture: their
      // filled corners moved back, judged on the lifted triangles; what is
      // still turned, those corners moved in 3D, off the scan.
      MatX2f pf = px[f];
      const std::vector<char>& movable = movable_in[static_cast<std::size_t>(f)];
      try {
        if (std::find(movable.begin(), movable.end(), 1) != movable.end()) {
          const geom::UvTriangleIndex index(fr.mesh, fr.texture.cols, fr.texture.rows);
          const MatX2f before = pf;
          geom::unfold_lifted_frame(index, fr.mesh, pf, topo, movable);
          if (V > L) pf.bottomRows(V - L) = steiner_weights * pf.topRows(L);
          unturn.movable = movable;
          e = geom::encode_frame(fr.mesh, fr.texture, pf, topo, tm, eo, {}, nullptr, no_progress(),
                                 unturn);
          std::vector<char> turned;
          const bool moved =
              (pf - before).cwiseAbs().maxCoeff() > 0.f ||
              std::count(e.status.begin(), e.status.end(), geom::LiftStatus::OffScan) > 0;
          sum.unfolded_3d.add(f, moved,
                              geom::turned_on_face(topo, e.shape3d, geom::kTurnedCos, turned));
        } else {
          e = geom::encode_frame(fr.mesh, fr.texture, pf, topo, tm, eo);
        }
      } catch (const Error& err) {
        throw Error(in_frame(fr, err.what()));
      }
      ++sum.frames_encoded;
      if (save_frames) {
        row.resize(4 * F);
        pca::image_to_texels(e.height, 1, face, row.data());
        pca::image_to_texels(e.texture, 3, face, row.data() + F);
        try {
          cache.save_frame(f, key, e.shape3d, row);
        } catch (const Error& err) {
          save_frames = false;
          sum.cache_note = err.what();
        }
      }
    }
    e.frame = f;
    if (f == 0) unturn.reference = e.shape3d;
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
  // The coarse vertices' names (the last entry of `names` keys the topology options).
  model.landmark_names.assign(names.begin(), names.begin() + V);
  sw.lap("PCA");

  // 5. What the renderer needs at the masked texels (the substitutes' fills),
  // once here instead of at every opening of the model.
  model.masked_fill = pca::prepare_masked_fill(model, {}, progress.sub(0.97, 0.99));
  sw.lap("renderer data");

  // 6. The model folder.
  progress.step("writing", 0.0);
  std::vector<pca::ExtraFile> extra;
  if (sum.mask_edited) extra.push_back({"mask_edited.png", mask, {}});  // in this model's space now
  // What the folder records of its sources (model.json "source"): the scan
  // folder, and the tracks file given or saved; without one (or given the
  // folder's own), the tracks go into the folder, so the model always knows them.
  model.source.scan_dir = path_from_model(model_dir, scan_dir);
  std::error_code same_ec;
  const fs::path own_tracks = model_dir / kTracksInModel;
  const bool own = !o.tracks_file.empty() && fs::exists(own_tracks) &&
                   fs::equivalent(o.tracks_file, own_tracks, same_ec);
  if (!o.save_tracks.empty()) {
    model.source.tracks = path_from_model(model_dir, o.save_tracks);
  } else if (!o.tracks_file.empty() && !own) {
    model.source.tracks = path_from_model(model_dir, o.tracks_file);
  } else {
    extra.push_back({kTracksInModel, {}, track::tracks_to_json(tracks)});
    model.source.tracks = kTracksInModel;
  }
  pca::save_model(model_dir, model, extra);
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
