// Tracking against truth on a generated sequence (issue 3's Done-when
// figures), ours against OpenCV's pyramidal Lucas-Kanade under the same
// forward-backward rejection, then the speed of both. The report printed
// before the benchmarks ends with a one-line summary: AUC, median, p95,
// survival, hand median and max, frames/s of ours and of LK.
//
// The sequence: `heightface-cli synth` with 60 frames at 512^2, seed 1001 (a
// seed never used to tune the tracker; $HEIGHTFACE_BENCH_TRACK_SEED for
// another), generated once into $HEIGHTFACE_BENCH_TRACK_DIR or
// /tmp/heightface-bench-track-SEED. Every
// track is seeded at a ground_truth/points.json material point's frame-0
// position and compared with the same point in every frame where it is
// visible; the named features are tracked as hand landmarks from their true
// frame-0 positions, and again as a build tracks them (from landmarks.json,
// guided by the candidates it seeds).
#include "model/track/track.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <opencv2/video/tracking.hpp>
#include <regex>

#include "model/geom/coarse.h"
#include "model/geom/lift.h"
#include "model/scan/ground_truth.h"
#include "model/scan/mesh_io.h"
#include "model/scan/scan_folder.h"
#include "model/synth/synth.h"
#include "model/track/head_fixed.h"
#include "model/track/scan_input.h"
#include "tests/model/track/evaluate.h"

namespace fs = std::filesystem;
using namespace hf::track;

namespace {

// HEIGHTFACE_BENCH_TRACK_SEED picks another sequence (e.g. 2024, the second
// unseen seed of the note); the tracker was tuned on seeds 7 and 8.
// HEIGHTFACE_BENCH_TRACK_PERFORMANCE=real generates the realistic
// performance (issue 14) instead of the gentle one; _FRAMES and _SIZE set
// its length and texture size (defaults 60 and 512; issue 14 checks 120 at
// 512 and 300 at 1024).
std::uint64_t bench_seed() {
  const char* s = std::getenv("HEIGHTFACE_BENCH_TRACK_SEED");
  return s ? std::strtoull(s, nullptr, 10) : 1001;
}
int env_int(const char* name, int fallback) {
  const char* s = std::getenv(name);
  return s ? std::atoi(s) : fallback;
}
bool bench_real() {
  const char* s = std::getenv("HEIGHTFACE_BENCH_TRACK_PERFORMANCE");
  return s && std::string(s) == "real";
}
const int kFrames = env_int("HEIGHTFACE_BENCH_TRACK_FRAMES", 60);
const int kSize = env_int("HEIGHTFACE_BENCH_TRACK_SIZE", 512);

struct Fixture {
  fs::path dir;
  Sequence seq;
  hf::GroundTruthPoints gt;
  std::vector<hf::Landmark> material, named;     // truth frame-0 positions
  std::vector<int> material_index, named_index;  // into gt
  TrackerParams chosen;
  std::vector<Eigen::Vector2f> seeds1000;        // the trackers' pixel centres (ncc.h)
  std::vector<Eigen::Vector2f> seeds1000_files;  // the same in the files' (track_lk's input)
  std::shared_ptr<const HeadFixedFrames>
      head_fixed;  // null with HEIGHTFACE_BENCH_TRACK_NO_HEAD_FIXED
  // What a build tracks from: frame 0's scanned face and mask.png (where it
  // seeds), landmarks.json (the named features as a person placed them, up
  // to 1.5 px from the truth), the head-fixed frames.
  TrackInput as_built;
};

Fixture& fixture() {
  static Fixture fx = [] {
    Fixture f;
    const char* env = std::getenv("HEIGHTFACE_BENCH_TRACK_DIR");
    f.dir = env ? fs::path(env)
                : fs::temp_directory_path() /
                      ("heightface-bench-track-" + std::string(bench_real() ? "real-" : "") +
                       std::to_string(bench_seed()) +
                       (kFrames != 60 || kSize != 512
                            ? "-" + std::to_string(kFrames) + "x" + std::to_string(kSize)
                            : std::string()));
    if (!fs::exists(f.dir / "ground_truth" / "points.json")) {
      hf::synth::Options o;
      o.frames = kFrames;
      o.texture_size = kSize;
      o.seed = bench_seed();
      if (bench_real()) o.performance = hf::synth::PerformanceKind::Real;
      std::fprintf(stderr, "generating %s ...\n", f.dir.c_str());
      hf::synth::generate(f.dir, o);
    }
    hf::ScanFolder folder(f.dir);
    // HEIGHTFACE_BENCH_TRACK_NO_HEAD_FIXED=1: tracked in the textures as they are (as before issue
    // 14).
    const auto t_read = std::chrono::steady_clock::now();
    ScanTrackingInput in = read_for_tracking(folder, 5, hf::no_progress(),
                                             !std::getenv("HEIGHTFACE_BENCH_TRACK_NO_HEAD_FIXED"));
    std::printf("reading %d frames%s took %.1f s\n", folder.num_frames(),
                in.input.head_fixed ? " (with head poses and head-fixed textures)" : "",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t_read).count());
    f.head_fixed = in.input.head_fixed;
    f.as_built = in.input;
    f.seq = std::move(in.sequence);
    // HEIGHTFACE_BENCH_TRACK_NO_PRIOR=1: the trackers without the dense motion prior (as before
    // issue 14).
    if (std::getenv("HEIGHTFACE_BENCH_TRACK_NO_PRIOR")) f.seq.set_motion_prior(false);
    f.gt = hf::read_ground_truth_points(f.dir / "ground_truth" / "points.json");
    const std::regex material_name("m[0-9]+");
    for (size_t i = 0; i < f.gt.names.size(); ++i) {
      const auto& p0 = f.gt.uv_px[0][i];
      if (!p0) continue;
      bool mat = std::regex_match(f.gt.names[i], material_name);
      (mat ? f.material : f.named).push_back({f.gt.names[i], *p0});
      (mat ? f.material_index : f.named_index).push_back(static_cast<int>(i));
    }
    f.seeds1000 = seed_candidates(f.seq.level(0, 0), in.input.region, {});
    for (const Eigen::Vector2f& p : f.seeds1000) f.seeds1000_files.push_back(from_centred(p));
    return f;
  }();
  return fx;
}

// Forward-backward pyramidal LK, frame to frame (21x21 window, 4 levels), the
// same error and threshold as ours; positions converted to OpenCV's pixel
// centres and back, as ours are (to_centred).
std::vector<Track> track_lk(const Sequence& seq, const std::vector<Eigen::Vector2f>& start,
                            const TrackOptions& o) {
  const int n = seq.num_frames();
  auto pass = [&](std::vector<cv::Point2f> pts, int from, int to,
                  std::vector<std::vector<cv::Point2f>>& out, std::vector<char>& lost) {
    const int dir = to >= from ? 1 : -1;
    out.assign(n, {});
    out[from] = pts;
    for (int f = from + dir; f != to + dir; f += dir) {
      std::vector<cv::Point2f> next;
      std::vector<uchar> status;
      std::vector<float> err;
      cv::calcOpticalFlowPyrLK(
          seq.level(f - dir, 0), seq.level(f, 0), pts, next, status, err, cv::Size(21, 21), 3,
          cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01));
      for (size_t i = 0; i < pts.size(); ++i)
        if (!status[i]) lost[i] = 1, next[i] = pts[i];
      out[f] = next;
      pts = next;
    }
  };
  std::vector<cv::Point2f> p0;
  for (const auto& p : start) {
    const Eigen::Vector2f c = to_centred(p, seq.size());
    p0.emplace_back(c.x(), c.y());
  }
  std::vector<std::vector<cv::Point2f>> fwd, bwd;
  std::vector<char> lost(start.size(), 0);
  pass(p0, 0, n - 1, fwd, lost);
  pass(fwd[n - 1], n - 1, 0, bwd, lost);
  std::vector<Track> tracks(start.size());
  for (size_t i = 0; i < start.size(); ++i) {
    Track& t = tracks[i];
    float m = 0;
    for (int f = 0; f < n; ++f) {
      t.px.push_back(from_centred(Eigen::Vector2f(fwd[f][i].x, fwd[f][i].y)));
      const Eigen::Vector2f b = from_centred(Eigen::Vector2f(bwd[f][i].x, bwd[f][i].y));
      m = std::max(m, (t.px.back() - b).norm());
    }
    t.fb_error = m;
    t.round_trip_error =
        (from_centred(Eigen::Vector2f(bwd[0][i].x, bwd[0][i].y)) - start[i]).norm();
    float e = o.measure == ErrorMeasure::RoundTrip ? t.round_trip_error : t.fb_error;
    t.error = e;
    t.status = !lost[i] && e <= o.max_error ? TrackStatus::Kept : TrackStatus::Rejected;
  }
  return tracks;
}

void print_auto(const char* who, const testing::AutoScore& s) {
  std::printf(
      "%-5s kept %3d/%3d  unoccluded survival %5.1f %% (%d/%d)  true error of kept: median %.3f  "
      "p95 %.3f px  "
      "ROC AUC %.3f (%d tracks > 1 px)\n",
      who, s.kept, s.candidates, 100.0 * s.survival(), s.unoccluded_kept, s.unoccluded, s.median,
      s.p95, s.auc, s.positives);
}

// Frames per second of a round trip (forward N-1 frames + back N-1) of the
// 1000 seeded candidates, best of two runs: by the wall clock (all cores) and
// per CPU second (process CPU time, steadier on a shared machine).
struct Speed {
  double wall = 0, cpu = 0;
};
template <class F>
Speed frames_per_s(const Sequence& seq, F&& round_trip) {
  double best_wall = 1e30, best_cpu = 1e30;
  for (int k = 0; k < 2; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    round_trip();
    best_cpu = std::min(best_cpu, static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    best_wall = std::min(
        best_wall, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  const double frames = 2.0 * (seq.num_frames() - 1);
  return {frames / best_wall, frames / best_cpu};
}

void report_accuracy() {
  Fixture& fx = fixture();
  TrackOptions o;
  // HEIGHTFACE_BENCH_TRACK_GAP: another TrackOptions::max_gap_fraction (tuning).
  if (const char* g = std::getenv("HEIGHTFACE_BENCH_TRACK_GAP"))
    o.max_gap_fraction = static_cast<float>(std::atof(g));
  // HEIGHTFACE_BENCH_TRACK_SLIP: TrackOptions::slip_weight (off by default).
  if (const char* v = std::getenv("HEIGHTFACE_BENCH_TRACK_SLIP"))
    o.slip_weight = static_cast<float>(std::atof(v));
  // Hand tracker settings (tuning): _HAND_SMOOTH, _HAND_RADIUS, _HAND_ANCHOR, _HAND_NO_SEAM,
  // _HAND_FINE (fine_weight), _HAND_FINE_GREY (fine_grey_sigma).
  if (const char* v = std::getenv("HEIGHTFACE_BENCH_TRACK_HAND_SMOOTH"))
    o.hand.smoothness = static_cast<float>(std::atof(v));
  if (const char* v = std::getenv("HEIGHTFACE_BENCH_TRACK_HAND_RADIUS"))
    o.hand.patch_radius = std::atoi(v);
  if (const char* v = std::getenv("HEIGHTFACE_BENCH_TRACK_HAND_ANCHOR"))
    o.hand.anchor_weight = static_cast<float>(std::atof(v));
  if (std::getenv("HEIGHTFACE_BENCH_TRACK_HAND_NO_SEAM")) o.hand.seam = HandSeam::Off;
  if (const char* v = std::getenv("HEIGHTFACE_BENCH_TRACK_HAND_FINE"))
    o.hand.fine_weight = static_cast<float>(std::atof(v));
  if (const char* v = std::getenv("HEIGHTFACE_BENCH_TRACK_HAND_FINE_GREY"))
    o.hand.fine_grey_sigma = static_cast<float>(std::atof(v));
  TrackInput in;
  in.candidates = fx.material;
  // HEIGHTFACE_BENCH_TRACK_NUDGE=d: every candidate moved d px right of its
  // true point (how much the figures move when nothing but that changes).
  if (const char* v = std::getenv("HEIGHTFACE_BENCH_TRACK_NUDGE"))
    for (hf::Landmark& l : *in.candidates) l.px.x() += static_cast<float>(std::atof(v));
  in.hand = fx.named;
  in.head_fixed = fx.head_fixed;
  auto t0 = std::chrono::steady_clock::now();
  TrackResult r = track_sequence(fx.seq, in, o);
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fx.chosen = r.report.chosen;
  std::printf("\nsequence %s: %d frames %dx%d, %zu material points visible in frame 0, %zu named\n",
              fx.dir.c_str(), fx.seq.num_frames(), fx.seq.size().width, fx.seq.size().height,
              fx.material.size(), fx.named.size());
  std::printf("chosen: template %d, radius %d, levels %d, update %s; stage took %.1f s\n",
              r.report.chosen.template_size, r.report.chosen.search_radius, r.report.chosen.levels,
              to_string(r.report.chosen.update), secs);
  for (const SearchRow& row : r.report.search)
    std::printf("  search: template %2d radius %d levels %d %-8s -> q%.0f %.3f px\n",
                row.params.template_size, row.params.search_radius, row.params.levels,
                to_string(row.params.update), 100 * o.search.quantile, row.statistic);
  std::vector<Track> autos(r.candidates.tracks.begin() + fx.named.size(),
                           r.candidates.tracks.end());
  auto err = [](const Track& t) { return t.error; };
  auto fb = [](const Track& t) { return t.fb_error; };
  auto warp = [](const Track& t) { return t.warp_error; };
  auto rt = [](const Track& t) { return t.round_trip_error; };
  testing::AutoScore ours = testing::score_auto(autos, fx.gt, fx.material_index, err);
  // HEIGHTFACE_BENCH_TRACK_AUTO_CSV: every automatic track (status, errors,
  // weak frames, true worst frame) for a look at what the AUC misranks.
  if (const char* path = std::getenv("HEIGHTFACE_BENCH_TRACK_AUTO_CSV")) {
    if (FILE* csv = std::fopen(path, "w")) {
      std::fprintf(csv, "k,kept,error,fb,warp,slip,weak,true_max,true_max_frame\n");
      for (size_t k = 0; k < autos.size(); ++k) {
        const Track& t = autos[k];
        const testing::TrackTruth tt = testing::truth_of(t, fx.gt, fx.material_index[k]);
        size_t wf = 0;  // the frame of the worst true error
        float worst_f = -1.0f;
        for (size_t f = 0; f < t.px.size() && f < fx.gt.uv_px.size(); ++f)
          if (const auto& g = fx.gt.uv_px[f][fx.material_index[k]];
              g && (t.px[f] - *g).norm() > worst_f)
            worst_f = (t.px[f] - *g).norm(), wf = f;
        std::fprintf(csv, "%zu,%d,%.3f,%.3f,%.3f,%.3f,%zu,%.3f,%zu\n", k,
                     t.status == TrackStatus::Kept ? 1 : 0, t.error, t.fb_error, t.warp_error,
                     t.slip_error, t.weak_frames.size(), tt.max_err(), wf);
      }
      std::fclose(csv);
    }
  }
  // HEIGHTFACE_BENCH_TRACK_AUTO_FRAMES_CSV: every automatic track's frames
  // (k, frame, tracked x y, true x y, NCC, weak, and both in the head-fixed
  // frames where there are some, in the trackers' pixel centres) for a look
  // at where it errs.
  if (const char* path = std::getenv("HEIGHTFACE_BENCH_TRACK_AUTO_FRAMES_CSV")) {
    if (FILE* csv = std::fopen(path, "w")) {
      std::fprintf(csv,
                   "k,frame,x,y,true_x,true_y,ncc,weak,hf_x,hf_y,hf_true_x,hf_true_y,hf_miss\n");
      for (size_t k = 0; k < autos.size(); ++k) {
        const Track& t = autos[k];
        for (size_t f = 0; f < t.px.size() && f < fx.gt.uv_px.size(); ++f) {
          const auto& g = fx.gt.uv_px[f][fx.material_index[k]];
          if (!g) continue;
          const bool weak =
              std::binary_search(t.weak_frames.begin(), t.weak_frames.end(), static_cast<int>(f));
          // The head-fixed map works in the trackers' pixel centres (ncc.h).
          const int fi = static_cast<int>(f);
          const cv::Size size = fx.seq.size();
          const Eigen::Vector2f pc = to_centred(t.px[f], size), gc = to_centred(*g, size);
          const Eigen::Vector2f h = fx.head_fixed ? fx.head_fixed->to_head_fixed(fi, pc) : pc;
          const Eigen::Vector2f hg = fx.head_fixed ? fx.head_fixed->to_head_fixed(fi, gc) : gc;
          // How far the head-fixed truth maps back from the truth (0 where the
          // inverse map converged).
          const float miss = fx.head_fixed ? (fx.head_fixed->to_texture(fi, hg) - gc).norm() : 0;
          std::fprintf(csv, "%zu,%zu,%.3f,%.3f,%.3f,%.3f,%.3f,%d,%.3f,%.3f,%.3f,%.3f,%.3f\n", k, f,
                       t.px[f].x(), t.px[f].y(), g->x(), g->y(), t.confidence[f], weak ? 1 : 0,
                       h.x(), h.y(), hg.x(), hg.y(), miss);
        }
      }
      std::fclose(csv);
    }
  }
  print_auto("ours", ours);
  std::printf(
      "      ROC AUC of the forward-backward error alone: %.3f, of the warp error alone: %.3f, "
      "of the frame-0 round-trip error alone: %.3f\n",
      testing::score_auto(autos, fx.gt, fx.material_index, fb).auc,
      testing::score_auto(autos, fx.gt, fx.material_index, warp).auc,
      testing::score_auto(autos, fx.gt, fx.material_index, rt).auc);
  // HEIGHTFACE_BENCH_TRACK_QUICK=1 (tuning): ours and the hand landmarks only,
  // no NCC-alone or LK comparison and no speed figures.
  const bool quick = std::getenv("HEIGHTFACE_BENCH_TRACK_QUICK") != nullptr;
  // The NCC tracker alone (no affine refinement), same parameters and threshold.
  if (!quick) {
    TrackOptions plain = o;
    plain.round_trip.refinement = Refinement::None;
    std::vector<Eigen::Vector2f> start;
    for (const auto& l : fx.material) start.push_back(l.px);
    testing::AutoScore s = testing::score_auto(track_candidates(fx.seq, start, fx.chosen, plain),
                                               fx.gt, fx.material_index, err);
    print_auto("NCC", s);
  }
  testing::AutoScore lk;
  if (!quick) {
    std::vector<Eigen::Vector2f> start;
    for (const auto& l : fx.material) start.push_back(l.px);
    lk = testing::score_auto(track_lk(fx.seq, start, o), fx.gt, fx.material_index, fb);
    print_auto("LK", lk);
  }

  std::vector<float> all;
  float worst = 0;
  for (size_t h = 0; h < fx.named.size(); ++h) {
    testing::TrackTruth tt = testing::truth_of(r.candidates.tracks[h], fx.gt, fx.named_index[h]);
    all.insert(all.end(), tt.err.begin(), tt.err.end());
    worst = std::max(worst, tt.max_err());
    std::printf("  hand %-16s median %.3f  max %.3f px  weak frames %zu\n",
                fx.named[h].name.c_str(), testing::pct(tt.err, 0.5), tt.max_err(),
                r.candidates.tracks[h].weak_frames.size());
  }
  std::printf("hand landmarks: median %.3f px, max %.3f px\n", testing::pct(all, 0.5), worst);
  // The hand landmarks as a build tracks them: from landmarks.json, guided by
  // the candidates it seeds itself (and their coverage and border), not by
  // the true material points, which are denser near the lips than what
  // survives of a seeding. Their error includes the placement's.
  float worst_built = 0;
  {
    const TrackResult rb = track_sequence(fx.seq, fx.as_built, o);
    std::printf("hand landmarks guided by seeded candidates (as a build):");
    for (size_t h = 0; h < fx.named.size(); ++h) {
      const testing::TrackTruth tt =
          testing::truth_of(rb.tracks.tracks[h], fx.gt, fx.named_index[h]);
      worst_built = std::max(worst_built, tt.max_err());
      if (tt.max_err() > 3.0f) std::printf(" %s %.1f", fx.named[h].name.c_str(), tt.max_err());
    }
    std::printf("%s max %.3f px\n", worst_built > 3.0f ? " over 3 px;" : "", worst_built);
    // HEIGHTFACE_BENCH_TRACK_BUILT_CSV: every landmark of the build's final
    // set (the coarse mesh's vertices) in every frame, with its truth: the
    // clean surfaces have the same faces in every frame, so its frame-0
    // position's face and barycentric coordinates there give it in frame f
    // (-1 where frame 0's clean surface has none). Where gap fills and border
    // points go wrong.
    if (const char* path = std::getenv("HEIGHTFACE_BENCH_TRACK_BUILT_CSV"))
      if (FILE* csv = std::fopen(path, "w")) {
        auto clean = [&](size_t f) {
          char name[64];
          std::snprintf(name, sizeof name, "frame_%04zu_clean.obj", f);
          return hf::read_obj(fx.dir / "ground_truth" / name).mesh;
        };
        const cv::Size size = fx.seq.size();
        const hf::Mesh mesh0 = clean(0);
        // Frame 0's face under each landmark: where the cylinder meets the
        // surface twice (under the chin, the ears), the outer one, which the
        // texture shows.
        const hf::geom::UvTriangleIndex index0(mesh0, size.width, size.height);
        const hf::Cylinder cyl = hf::ScanFolder(fx.dir).info().cylinder;
        std::vector<hf::geom::UvTriangleIndex::Hit> hit(rb.tracks.tracks.size());
        for (size_t k = 0; k < hit.size(); ++k) {
          const Eigen::Vector2f p = rb.tracks.tracks[k].px[0];
          float outer = -1;
          for (int face = 0; face < mesh0.num_faces(); ++face) {
            const Eigen::Vector2f a = index0.corner_px(face, 0), b = index0.corner_px(face, 1),
                                  c = index0.corner_px(face, 2);
            Eigen::Vector3f l;
            if ((a.cwiseMax(b).cwiseMax(c) - a.cwiseMin(b).cwiseMin(c)).x() > size.width / 2 ||
                !hf::geom::barycentric_2d(p, a, b, c, l) || l.minCoeff() < -1e-4f)
              continue;  // across the seam, degenerate, or not containing p
            float r = 0;
            for (int v = 0; v < 3; ++v)
              r += Eigen::Vector2f(mesh0.V(mesh0.F(face, v), 0) - cyl.cx,
                                   mesh0.V(mesh0.F(face, v), 2) - cyl.cz)
                       .norm();
            if (r > outer) outer = r, hit[k] = {face, l};
          }
        }
        std::fprintf(csv, "name,frame,x,y,true_x,true_y,weak\n");
        for (size_t f = 0; f < fx.gt.uv_px.size(); ++f) {
          const hf::Mesh mesh = clean(f);
          const hf::geom::UvTriangleIndex index(mesh, size.width, size.height);
          for (size_t k = 0; k < rb.tracks.tracks.size(); ++k) {
            const Track& t = rb.tracks.tracks[k];
            if (f >= t.px.size()) continue;
            Eigen::Vector2f truth(-1, -1);
            if (hit[k].face >= 0) {
              truth.setZero();
              for (int c = 0; c < 3; ++c) truth += hit[k].bary[c] * index.corner_px(hit[k].face, c);
            }
            const bool weak =
                std::binary_search(t.weak_frames.begin(), t.weak_frames.end(), static_cast<int>(f));
            std::fprintf(csv, "%s,%zu,%.2f,%.2f,%.2f,%.2f,%d\n", t.name.c_str(), f, t.px[f].x(),
                         t.px[f].y(), truth.x(), truth.y(), weak ? 1 : 0);
          }
        }
        std::fclose(csv);
      }
  }
  // HEIGHTFACE_BENCH_TRACK_HAND_CSV: every hand landmark's frames (name, frame,
  // tracked x y, true x y, weak) for a plot of where a landmark is lost.
  if (const char* path = std::getenv("HEIGHTFACE_BENCH_TRACK_HAND_CSV")) {
    if (FILE* csv = std::fopen(path, "w")) {
      std::fprintf(csv, "name,frame,x,y,true_x,true_y,weak,prior_x,prior_y\n");
      std::vector<Track> guides;  // as track_sequence's prior: every kept track
      for (const Track& t : autos)
        if (t.status == TrackStatus::Kept) guides.push_back(t);
      for (size_t h = 0; h < fx.named.size(); ++h) {
        const Track& t = r.candidates.tracks[h];
        const std::vector<Eigen::Vector2f> prior = neighbour_motion(guides, t.px[0]);
        for (size_t f = 0; f < t.px.size() && f < fx.gt.uv_px.size(); ++f) {
          const auto& g = fx.gt.uv_px[f][fx.named_index[h]];
          if (!g) continue;
          const bool weak = std::find(t.weak_frames.begin(), t.weak_frames.end(),
                                      static_cast<int>(f)) != t.weak_frames.end();
          std::fprintf(csv, "%s,%zu,%.2f,%.2f,%.2f,%.2f,%d,%.2f,%.2f\n", fx.named[h].name.c_str(),
                       f, t.px[f].x(), t.px[f].y(), g->x(), g->y(), weak ? 1 : 0, prior[f].x(),
                       prior[f].y());
        }
      }
      std::fclose(csv);
    }
  }

  if (quick) {
    std::printf(
        "summary (quick): AUC %.3f  median %.3f  p95 %.3f px  survival %.1f %%  hand median "
        "%.3f max %.3f px (as a build %.3f px)\n\n",
        ours.auc, ours.median, ours.p95, 100 * ours.survival(), testing::pct(all, 0.5), worst,
        worst_built);
    std::fflush(stdout);
    return;
  }
  const Speed ours_s =
      frames_per_s(fx.seq, [&] { track_round_trip(fx.seq, fx.seeds1000, fx.chosen); });
  const Speed ncc_s = frames_per_s(
      fx.seq, [&] { track_round_trip(fx.seq, fx.seeds1000, fx.chosen, {Refinement::None}); });
  const Speed lk_s = frames_per_s(fx.seq, [&] { track_lk(fx.seq, fx.seeds1000_files, o); });
  const double fps_ours = ours_s.wall, fps_lk = lk_s.wall;
  std::printf(
      "speed, %zu seeded candidates, round trip, frames/s (per CPU second): ours %.1f (%.1f), NCC "
      "alone "
      "%.1f (%.1f), LK %.1f (%.1f)\n",
      fx.seeds1000.size(), ours_s.wall, ours_s.cpu, ncc_s.wall, ncc_s.cpu, lk_s.wall, lk_s.cpu);
  std::printf(
      "summary: AUC %.3f  median %.3f  p95 %.3f px  survival %.1f %%  hand median %.3f max %.3f px "
      " "
      "ours %.1f frames/s | LK: AUC %.3f  median %.3f  p95 %.3f px  survival %.1f %%  %.1f "
      "frames/s\n",
      ours.auc, ours.median, ours.p95, 100 * ours.survival(), testing::pct(all, 0.5), worst,
      fps_ours, lk.auc, lk.median, lk.p95, 100 * lk.survival(), fps_lk);
  std::printf(
      "done-when: auto median <= 0.5 [%s], p95 <= 1.5 [%s], survival >= 70 %% [%s], "
      "AUC >= 0.9 [%s], hand median <= 1 [%s], hand max <= 3 (as a build too) [%s], ours at "
      "least as accurate as LK [%s], as fast [%s]\n\n",
      ours.median <= 0.5 ? "ok" : "NO", ours.p95 <= 1.5 ? "ok" : "NO",
      ours.survival() >= 0.7 ? "ok" : "NO", ours.auc >= 0.9 ? "ok" : "NO",
      testing::pct(all, 0.5) <= 1.0 ? "ok" : "NO",
      std::max(worst, worst_built) <= 3.0 ? "ok" : "NO",
      ours.median <= lk.median && ours.p95 <= lk.p95 ? "ok" : "NO",
      fps_ours >= fps_lk ? "ok" : "NO");
  std::fflush(stdout);
}

// Round trips of 1000 seeded candidates (forward 59 frames + back 59).
void BM_TrackOursRoundTrip(benchmark::State& state) {
  Fixture& fx = fixture();
  for (auto _ : state) {
    RoundTrip rt = track_round_trip(fx.seq, fx.seeds1000, fx.chosen);
    benchmark::DoNotOptimize(rt.fb_error.data());
  }
  state.counters["points"] = static_cast<double>(fx.seeds1000.size());
  state.counters["frames_per_s"] = benchmark::Counter(
      2.0 * (fx.seq.num_frames() - 1) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrackOursRoundTrip)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_TrackLKRoundTrip(benchmark::State& state) {
  Fixture& fx = fixture();
  TrackOptions o;
  for (auto _ : state) {
    auto t = track_lk(fx.seq, fx.seeds1000_files, o);
    benchmark::DoNotOptimize(t.data());
  }
  state.counters["points"] = static_cast<double>(fx.seeds1000.size());
  state.counters["frames_per_s"] = benchmark::Counter(
      2.0 * (fx.seq.num_frames() - 1) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrackLKRoundTrip)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// The whole stage (parameter search included) on 1000 seeded candidates.
void BM_TrackStage(benchmark::State& state) {
  Fixture& fx = fixture();
  for (auto _ : state) {
    TrackInput in;
    in.head_fixed = fx.head_fixed;
    TrackResult r = track_sequence(fx.seq, in, {});
    benchmark::DoNotOptimize(r.report.survivors);
  }
}
BENCHMARK(BM_TrackStage)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  // HEIGHTFACE_BENCH_TRACK_SPEED_ONLY=T,R,L (profiling): no accuracy report;
  // the speed benchmarks use template T, radius R, L levels, anchored (21,6,2
  // if not given: what the search picks on the realistic seeds).
  if (const char* s = std::getenv("HEIGHTFACE_BENCH_TRACK_SPEED_ONLY")) {
    TrackerParams p{21, 6, 2, UpdatePolicy::Anchored};
    std::sscanf(s, "%d,%d,%d", &p.template_size, &p.search_radius, &p.levels);
    fixture().chosen = p;
    fixture().seq.predict(0, 1, {0, 0});  // computes the dense motion prior, as the report would
  } else
    report_accuracy();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
