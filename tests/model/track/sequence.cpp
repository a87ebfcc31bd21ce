// The tracking stage on a small generated sequence (24 frames at 256^2, seed
// 31, not a seed used for tuning), checked against ground_truth/points.json:
// every track is seeded at a truth point's frame-0 position and compared
// with that same point in every frame where it is visible. The full-size
// figures (60 frames at 512^2) are in bench_track.
#include <sys/wait.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "model/core/atomic_file.h"
#include "model/scan/ground_truth.h"
#include "model/scan/landmarks.h"
#include "model/scan/scan_folder.h"
#include "model/synth/synth.h"
#include "model/track/edit.h"
#include "model/track/scan_input.h"
#include "model/track/track.h"
#include "tests/helpers.h"
#include "tests/model/track/evaluate.h"

using namespace hf::track;

namespace {

struct Generated {
  hf::test::TempDir dir{"track_seq"};
  hf::GroundTruthPoints gt;
  std::vector<hf::Landmark> material, named;
  std::vector<int> material_index, named_index;
  Generated() {
    hf::synth::Options o;
    o.frames = 24;
    o.texture_size = 256;
    o.seed = 31;
    o.vertices = 8000;
    hf::synth::generate(dir.path(), o);
    gt = hf::read_ground_truth_points(dir.path() / "ground_truth" / "points.json");
    const std::regex material_name("m[0-9]+");
    for (size_t i = 0; i < gt.names.size(); ++i) {
      if (!gt.uv_px[0][i]) continue;
      bool mat = std::regex_match(gt.names[i], material_name);
      (mat ? material : named).push_back({gt.names[i], *gt.uv_px[0][i]});
      (mat ? material_index : named_index).push_back(static_cast<int>(i));
    }
  }
};

Generated& generated() {
  static Generated g;
  return g;
}

}  // namespace

TEST_CASE(
    "tracking a generated sequence: survivors follow the truth, the round trip predicts errors",
    "[track][sequence]") {
  Generated& g = generated();
  hf::ScanFolder folder(g.dir.path());
  ScanTrackingInput in = read_for_tracking(folder);
  REQUIRE(in.sequence.num_frames() == 24);
  REQUIRE(g.material.size() > 150);
  // The face region excludes the generator's background and covers the truth points.
  int inside = 0;
  for (const auto& l : g.material)
    inside += in.input.region.at<uchar>(cvRound(l.px.y()), cvRound(l.px.x())) == 255;
  CHECK(inside > 0.97 * g.material.size());
  CHECK(cv::countNonZero(in.input.region) < 0.6 * 256 * 256);

  TrackInput ti;
  ti.candidates = g.material;
  ti.hand = g.named;
  TrackOptions o;
  o.search.subset = 60;
  TrackResult r = track_sequence(in.sequence, ti, o);
  REQUIRE(r.candidates.tracks.size() == g.named.size() + g.material.size());
  std::vector<Track> autos(r.candidates.tracks.begin() + g.named.size(), r.candidates.tracks.end());
  testing::AutoScore s =
      testing::score_auto(autos, g.gt, g.material_index, [](const Track& t) { return t.error; });
  const double auc_fb = testing::score_auto(autos, g.gt, g.material_index, [](const Track& t) {
                          return t.fb_error;
                        }).auc;
  const double auc_warp = testing::score_auto(autos, g.gt, g.material_index, [](const Track& t) {
                            return t.warp_error;
                          }).auc;
  INFO("kept " << s.kept << "/" << s.candidates << ", survival " << s.survival() << ", median "
               << s.median << ", p95 " << s.p95 << ", AUC " << s.auc << " (" << s.positives
               << " bad), AUC of the forward-backward error alone " << auc_fb
               << ", of the warp error alone " << auc_warp);
  // Measured (seed 31, 256^2): median 0.066, p95 0.43, survival 0.917, AUC
  // 0.936 of the error (max of forward-backward and warp error, 31 tracks
  // above 1 px), 0.925 of the forward-backward error alone, 0.921 of the
  // warp error alone. With the file's positions handed to the trackers
  // unconverted (their pixel centres are on integers, ncc.h): median 0.080,
  // survival 0.946, AUC 0.942 (26 above 1 px). With a few dozen bad tracks
  // the AUC moves by 0.02-0.03 when every start moves by 0.05 px
  // (bench_track, HEIGHTFACE_BENCH_TRACK_NUDGE), hence its margin. Before
  // the affine refinement (NCC + scale check): median 0.11, p95 0.56, AUC 0.81.
  CHECK(s.median < 0.075f);
  CHECK(s.p95 < 0.5f);
  CHECK(s.kept == r.report.survivors);
  CHECK(s.survival() > 0.8);
  // At 256^2 "more than 1 px" is twice as strict as at 512^2 (bench_track
  // measures the figure there).
  REQUIRE(s.positives >= 10);
  CHECK(s.auc > 0.91);
  CHECK(s.auc >= auc_fb);  // the warp error adds, never takes away
  CHECK(auc_warp > 0.9);   // and on its own sees the bias both passes share

  // Hand landmarks (the named features, from their true frame-0 positions).
  std::vector<float> all;
  for (size_t h = 0; h < g.named.size(); ++h) {
    const Track& t = r.candidates.tracks[h];
    CHECK(t.kind == LandmarkKind::Hand);
    CHECK(t.name == g.named[h].name);
    testing::TrackTruth tt = testing::truth_of(t, g.gt, g.named_index[h]);
    all.insert(all.end(), tt.err.begin(), tt.err.end());
    INFO(t.name << ": median " << testing::pct(tt.err, 0.5) << ", max " << tt.max_err());
    // Mouth corners are the commissure (midway between the lips), eye and
    // mouth corners are tracked with a crack along their seam.
    CHECK(tt.max_err() < 3.0f);
  }
  CHECK(testing::pct(all, 0.5) < 0.5f);

  // Correcting a landmark in a middle frame to its truth keeps it on the truth.
  const int k = static_cast<int>(g.named.size()) + 5;
  const int point = g.material_index[5];
  if (g.gt.uv_px[6][point]) {
    Tracks t = r.candidates;
    set_landmark(t, k, 6, *g.gt.uv_px[6][point], in.sequence);
    CHECK(t.tracks[k].locks == std::vector<int>{6});
    for (int f = 0; f < 24; ++f)
      if (g.gt.uv_px[f][point]) CHECK((t.tracks[k].px[f] - *g.gt.uv_px[f][point]).norm() < 1.0f);
  }
}

TEST_CASE("heightface-cli track: writes a tracks file, a preview and a JSON summary",
          "[track][sequence][cli]") {
  Generated& g = generated();
  hf::test::TempDir out("track_cli");
  const std::string cmd = std::string(HEIGHTFACE_CLI_PATH) + " track " + g.dir.path().string() +
                          " --json --count 300 --target 40 -o " + (out / "tracks.json").string() +
                          " --preview " + (out / "preview.png").string() + " 2>/dev/null";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::string text;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) text.append(buf, n);
  int st = ::pclose(p);
  REQUIRE(WIFEXITED(st));
  CHECK(WEXITSTATUS(st) == 0);
  auto j = nlohmann::json::parse(text);
  CHECK(j["candidates"].get<int>() > 250);
  CHECK(j["survivors"].get<int>() > 0.7 * j["candidates"].get<int>());
  CHECK(j["frames"] == 24);
  Tracks t = read_tracks(out / "tracks.json");
  CHECK(t.num_frames == 24);
  // About the target, plus the border landmarks (default 3 px in) along the face's edge.
  const auto border =
      std::count_if(t.tracks.begin(), t.tracks.end(), [](const Track& k) { return k.border(); });
  CHECK(border >= 5);
  CHECK(t.tracks.size() - border >= 40);
  CHECK(t.tracks.size() - border <= 40 + 17);
  // The folder's landmarks.json (the named features, as clicked) come first, as hand landmarks.
  CHECK(t.tracks[0].kind == LandmarkKind::Hand);
  cv::Mat prev = cv::imread((out / "preview.png").string());
  CHECK(prev.cols > 0);

  // A broken candidates file exits 1 naming it.
  hf::write_file_atomic(out / "bad.json", "{ \"landmarks\": 3 }");
  std::string bad = std::string(HEIGHTFACE_CLI_PATH) + " track " + g.dir.path().string() +
                    " --candidates " + (out / "bad.json").string() + " -o " +
                    (out / "t2.json").string() + " 2>&1";
  p = ::popen(bad.c_str(), "r");
  text.clear();
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) text.append(buf, n);
  st = ::pclose(p);
  CHECK(WEXITSTATUS(st) == 1);
  CHECK(text.find("bad.json") != std::string::npos);
}
