// The synthetic 4D scanner: orchestration and files (synth.h).
#include "model/synth/synth.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/scan/ground_truth.h"
#include "model/scan/landmarks.h"
#include "model/scan/mesh_io.h"
#include "model/synth/head.h"
#include "model/synth/performance.h"
#include "model/synth/random.h"
#include "model/synth/raster.h"
#include "model/synth/scanner.h"
#include "model/synth/skin.h"
#include "model/synth/truth.h"

namespace hf::synth {
namespace fs = std::filesystem;
namespace {

// Texture antialiasing: 2 samples per pixel along u. Along v the pixels are
// already about 3 times finer on the face (0.4 mm against 1.2 mm at 512^2).
constexpr int kSupersampleU = 2, kSupersampleV = 1;
constexpr int kMaterialPoints = 300;
constexpr const char* kGeneratorTag = "heightface synth";

std::string frame_name(int f, const char* suffix) {
  char b[64];
  std::snprintf(b, sizeof b, "frame_%04d%s", f, suffix);
  return b;
}

// Refuses to write over a scan folder the generator did not write; clears the
// frames a previous run of the generator left (a shorter run must not leave
// stale frames behind).
void prepare_out_dir(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir)) {
    fs::create_directories(dir, ec);
    if (ec) throw Error(dir.string() + ": cannot create the folder (" + ec.message() + ")");
    return;
  }
  if (!fs::is_directory(dir))
    throw Error(dir.string() + ": exists and is not a folder; choose another OUT_DIR");
  const std::regex ours(R"(frame_\d{4}(\.obj|\.mtl|\.png|_clean\.obj|_clean\.mtl))");
  bool has_frames = false;
  for (const auto& e : fs::directory_iterator(dir))
    if (std::regex_match(e.path().filename().string(), ours)) has_frames = true;
  if (!has_frames) return;
  bool generated = false;
  try {
    auto j = nlohmann::json::parse(read_file(dir / "sequence.json"));
    generated = j.value("generator", "") == kGeneratorTag;
  } catch (const std::exception&) {
  }
  if (!generated)
    throw Error(dir.string() +
                ": already holds scan frames not written by `synth`; choose an empty "
                "or new OUT_DIR");
  for (const fs::path& d : {dir, dir / "ground_truth"}) {
    if (!fs::is_directory(d)) continue;
    for (const auto& e : fs::directory_iterator(d))
      if (std::regex_match(e.path().filename().string(), ours)) fs::remove(e.path(), ec);
  }
}

// Mesh of the skin only (no mouth backdrop), with cylindrical UVs.
struct SkinSubset {
  std::vector<int> vertices;  // head vertex of each output vertex
  MatX3i F;
};

SkinSubset skin_subset(const Head& head) {
  SkinSubset s;
  std::vector<int> remap(head.V.rows(), -1);
  std::vector<Eigen::Vector3i> faces;
  for (int f = 0; f < head.F.rows(); ++f) {
    if (head.kind[f] != TriangleKind::Skin) continue;
    Eigen::Vector3i t;
    for (int k = 0; k < 3; ++k) {
      int v = head.F(f, k);
      if (remap[v] < 0) {
        remap[v] = static_cast<int>(s.vertices.size());
        s.vertices.push_back(v);
      }
      t[k] = remap[v];
    }
    faces.push_back(t);
  }
  s.F.resize(static_cast<int>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) s.F.row(i) = faces[i].transpose();
  return s;
}

// mask.png: eyes and the closed mouth's lip band (the inner mouth) on frame 0's texture.
cv::Mat make_mask(const Head& head, const CylRaster& r, cv::Size size) {
  cv::Mat hi(r.height, r.width, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      size_t k = static_cast<size_t>(y) * r.width + x;
      int f = r.tri[k];
      if (f < 0) continue;
      bool hole = head.kind[f] == TriangleKind::InnerMouth;
      if (!hole) {
        float l0 = r.l0[k], l1 = r.l1[k];
        Eigen::Vector3f rest = l0 * head.V.row(head.F(f, 0)) + l1 * head.V.row(head.F(f, 1)) +
                               (1.f - l0 - l1) * head.V.row(head.F(f, 2));
        hole = is_eye_hole(head.anatomy, rest) || is_lip_band(head.anatomy, rest);
      }
      if (hole) hi.at<uchar>(y, x) = 255;
    }
  const int fx = r.width / size.width, fy = r.height / size.height;
  cv::Mat lo(size, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < lo.rows; ++y)
    for (int x = 0; x < lo.cols; ++x) {
      uchar m = 0;
      for (int dy = 0; dy < fy; ++dy)
        for (int dx = 0; dx < fx; ++dx) m = std::max(m, hi.at<uchar>(y * fy + dy, x * fx + dx));
      lo.at<uchar>(y, x) = m;
    }
  cv::dilate(lo, lo, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
  return lo;
}

float quantile_of(std::vector<float> v, double q) {
  if (v.empty()) return 0.f;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

PerformanceStats performance_stats(const std::vector<FrameState>& perf,
                                   const std::vector<float>& lip_gap, const GroundTruthPoints& gt,
                                   int named, int W, double fps) {
  PerformanceStats st;
  const int n = static_cast<int>(perf.size());
  st.duration_s = n > 1 ? (n - 1) / fps : 0.0;
  st.lip_gap_min_mm = *std::min_element(lip_gap.begin(), lip_gap.end());
  st.lip_gap_max_mm = *std::max_element(lip_gap.begin(), lip_gap.end());
  st.rot_min_deg = st.rot_max_deg = Eigen::Vector3f::Zero();
  st.trans_min_mm = st.trans_max_mm = Eigen::Vector3f::Zero();
  for (const FrameState& s : perf) {
    const Eigen::Vector3f ypr = yaw_pitch_roll_deg(s.pose.R);
    st.rot_min_deg = st.rot_min_deg.cwiseMin(ypr);
    st.rot_max_deg = st.rot_max_deg.cwiseMax(ypr);
    st.trans_min_mm = st.trans_min_mm.cwiseMin(s.pose.t);
    st.trans_max_mm = st.trans_max_mm.cwiseMax(s.pose.t);
  }
  std::vector<float> step, from0;
  const float to1024 = 1024.f / W, to512 = 512.f / W;
  for (int f = 1; f < n; ++f)
    for (size_t i = named; i < gt.names.size(); ++i) {
      const auto& a = gt.uv_px[f - 1][i];
      const auto& b = gt.uv_px[f][i];
      const auto& z = gt.uv_px[0][i];
      if (a && b) step.push_back((*b - *a).norm() * to1024);
      if (z && b) from0.push_back((*b - *z).norm() * to512);
    }
  st.step_median_px1024 = quantile_of(step, 0.5);
  st.step_p99_px1024 = quantile_of(step, 0.99);
  st.from0_median_px512 = quantile_of(from0, 0.5);
  st.from0_p95_px512 = quantile_of(from0, 0.95);
  return st;
}

}  // namespace

Summary generate(const fs::path& out_dir, const Options& o, const Progress& progress) {
  if (o.frames < 1 || o.texture_size < 16 || o.vertices < 3)
    throw Error("synth: frames, texture size and vertices must be positive");
  const auto t0 = std::chrono::steady_clock::now();
  progress.step("synth: loading the head", 0.0);
  Head head = load_head(o.head_glb);
  // The realistic performance moves the head +-16 mm and tilts it 12
  // degrees: a scanner's capture volume leaves room for that, so the
  // cylinder reaches 30 mm further up and down (the chin never leaves the
  // texture).
  if (o.performance == PerformanceKind::Real) {
    head.cylinder.y0 -= 30.f;
    head.cylinder.y1 += 30.f;
  }
  const Rig rig = make_rig(head);
  const std::vector<FrameState> perf = make_performance(o.frames, o.seed, o.performance, o.fps);
  const SkinMaterial skin(head.anatomy, o.seed);
  const SkinSubset clean_subset = skin_subset(head);
  // What may turn behind the cylinder's axis when the jaw opens wide: the
  // inside of the mouth and the lips' inner skin (rest radius under 75 mm
  // around the mouth).
  std::vector<bool> inner_mouth(head.kind.size());
  for (int f = 0; f < static_cast<int>(head.kind.size()); ++f) {
    const Eigen::Vector3f c =
        (head.V.row(head.F(f, 0)) + head.V.row(head.F(f, 1)) + head.V.row(head.F(f, 2))) / 3.f;
    const Anatomy& an = head.anatomy;
    const bool by_mouth = std::abs(c.x() - an.mouth_center.x()) < an.mouth_half_width + 12.f &&
                          std::abs(c.y() - an.mouth_center.y()) < 30.f &&
                          std::hypot(c.x() - head.cylinder.cx, c.z() - head.cylinder.cz) < 75.f;
    inner_mouth[f] = head.kind[f] == TriangleKind::InnerMouth || by_mouth;
  }
  const int W = o.texture_size;
  const int RW = W * kSupersampleU, RH = W * kSupersampleV;

  std::vector<SurfacePoint> points;
  std::vector<std::optional<SurfacePoint>> between;  // midpoint features' second point
  std::vector<std::string> names;
  for (const auto& nf : head.features) {
    points.push_back(nf.where);
    between.push_back(nf.between);
    names.push_back(nf.name);
  }
  const int named = static_cast<int>(points.size());
  for (const auto& s : select_material_points(head, kMaterialPoints, o.seed)) {
    points.push_back(s);
    char b[32];
    std::snprintf(b, sizeof b, "m%03d", static_cast<int>(points.size()) - named - 1);
    names.push_back(b);
  }

  prepare_out_dir(out_dir);
  nlohmann::json seq = {{"fps", o.fps},
                        {"units", "mm"},
                        {"texture_projection", "cylindrical"},
                        {"cylinder",
                         {{"center", {head.cylinder.cx, head.cylinder.cz}},
                          {"y_range", {head.cylinder.y0, head.cylinder.y1}}}},
                        {"generator", kGeneratorTag},
                        {"performance", o.performance == PerformanceKind::Real ? "real" : "gentle"},
                        {"seed", o.seed},
                        {"frames", o.frames}};
  write_file_atomic(out_dir / "sequence.json", seq.dump(2) + "\n");

  GroundTruthPoints gt;
  gt.names = names;
  gt.uv_px.resize(o.frames);
  gt.xyz.resize(o.frames);
  std::vector<int> nverts(o.frames, 0);
  std::vector<float> lip_gap(o.frames, 0.f);
  const auto named_index = [&](const char* n) {
    auto it = std::find(names.begin(), names.begin() + named, n);
    return it == names.begin() + named ? -1 : static_cast<int>(it - names.begin());
  };
  const int lip_upper = named_index("lip_upper"), lip_lower = named_index("lip_lower");
  std::mutex mu;
  std::atomic<int> done{0};
  ScanOptions so;
  so.vertices = o.vertices;
  so.noise_mm = o.noise_mm;
  so.random_holes = o.holes;
  const std::uint64_t seed = o.seed;

  tbb::parallel_for(0, o.frames, [&](int f) {
    progress.check_cancel();
    const MatX3f V = deform(head, rig, perf[f]);
    const MatX3f N = vertex_normals(V, head.F);
    const CylRaster r = rasterise(V, head.F, head.cylinder, RW, RH, &inner_mouth);
    cv::Mat tex = render_texture(r, head, N, skin, cv::Size(W, W));
    const std::string png = frame_name(f, ".png");
    write_image_atomic(out_dir / png, tex);

    Mesh scan =
        scan_frame(head, V, N, r, so, mix64(seed, static_cast<std::uint64_t>(f), 0x6672ull));
    if (scan.num_faces() == 0)
      throw Error("synth: frame " + std::to_string(f) + " scanned empty; raise --vertices");
    write_obj(out_dir / frame_name(f, ".obj"), scan, png);
    nverts[f] = scan.num_vertices();

    Mesh clean;
    clean.V.resize(static_cast<int>(clean_subset.vertices.size()), 3);
    clean.UV.resize(clean.V.rows(), 2);
    for (int i = 0; i < clean.V.rows(); ++i) {
      Eigen::Vector3f p = V.row(clean_subset.vertices[i]);
      clean.V.row(i) = p.transpose();
      clean.UV.row(i) = head.cylinder.uv(p).transpose();
    }
    clean.F = clean_subset.F;
    clean.FUV = clean.F;
    write_obj(out_dir / "ground_truth" / frame_name(f, "_clean.obj"), clean, "../" + png);

    if (lip_upper >= 0 && lip_lower >= 0)
      lip_gap[f] = (surface_point(head.F, V, points[lip_upper]) -
                    surface_point(head.F, V, points[lip_lower]))
                       .norm();
    auto& uv = gt.uv_px[f];
    auto& xyz = gt.xyz[f];
    uv.resize(points.size());
    xyz.resize(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      Eigen::Vector3f p = surface_point(head.F, V, points[i]);
      if (i < between.size() && between[i]) {
        // A midpoint feature (mouth corner): seen while both lip points face
        // the scanner (the seam between them is what it marks, not an occluder).
        if (!point_facing(head, V, N, r, points[i]) || !point_facing(head, V, N, r, *between[i]))
          continue;
        p = 0.5f * (p + surface_point(head.F, V, *between[i]));
      } else if (!point_visible(head, V, N, r, points[i])) {
        continue;
      }
      xyz[i] = p;
      uv[i] = head.cylinder.pixel(p, W, W);
    }
    if (f == 0) write_image_atomic(out_dir / "mask.png", make_mask(head, r, cv::Size(W, W)));

    int d = ++done;
    std::lock_guard lock(mu);
    progress.step("synth: frames", static_cast<double>(d) / o.frames);
  });

  write_ground_truth_points(out_dir / "ground_truth" / "points.json", gt);

  // landmarks.json: the named features on frame 0, placed as a person would
  // click them (about 1 px of scatter).
  LandmarkSet lm;
  lm.image_width = W;
  lm.image_height = W;
  Rng click(mix64(seed, 0x6C6D6Bull));  // "lmk"
  for (int i = 0; i < named; ++i) {
    if (!gt.uv_px[0][i]) continue;
    Eigen::Vector2f px = *gt.uv_px[0][i];
    px += Eigen::Vector2f(static_cast<float>(click.normal(0.0, 0.7)),
                          static_cast<float>(click.normal(0.0, 0.7)));
    lm.landmarks.push_back({names[i], px});
  }
  write_landmarks_json(out_dir / "landmarks.json", lm);

  Summary s;
  s.frames = o.frames;
  s.min_vertices = *std::min_element(nverts.begin(), nverts.end());
  s.max_vertices = *std::max_element(nverts.begin(), nverts.end());
  s.named_points = named;
  s.material_points = static_cast<int>(points.size()) - named;
  s.stats = performance_stats(perf, lip_gap, gt, named, W, o.fps);
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace hf::synth
