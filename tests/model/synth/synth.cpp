// The synthetic 4D scanner's truth holds: ground-truth points lie on the clean
// surface and project to their pixels, the skin moves with the texture, every
// frame is triangulated afresh with holes and noise, and a seed fixes the files.
#include "model/synth/synth.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <vector>

#include "model/core/atomic_file.h"
#include "model/core/cylinder.h"
#include "model/scan/ground_truth.h"
#include "model/scan/mesh_io.h"
#include "model/scan/scan_folder.h"
#include "tests/helpers.h"

namespace fs = std::filesystem;
using Eigen::Vector2f;
using Eigen::Vector3f;

namespace {

std::string frame_file(int f, const char* suffix) {
  char b[64];
  std::snprintf(b, sizeof b, "frame_%04d%s", f, suffix);
  return b;
}

// The scan readers' own parser reads the generator's points.json.
struct Truth {
  std::vector<std::string> names;
  std::vector<std::vector<std::optional<Vector2f>>> uv;
  std::vector<std::vector<std::optional<Vector3f>>> xyz;
};

Truth read_truth(const fs::path& dir) {
  hf::GroundTruthPoints g = hf::read_ground_truth_points(dir / "ground_truth" / "points.json");
  return {g.names, g.uv_px, g.xyz};
}

hf::Cylinder read_cylinder(const fs::path& dir) {
  auto j = nlohmann::json::parse(hf::read_file(dir / "sequence.json"));
  hf::Cylinder c;
  c.cx = j["cylinder"]["center"][0];
  c.cz = j["cylinder"]["center"][1];
  c.y0 = j["cylinder"]["y_range"][0];
  c.y1 = j["cylinder"]["y_range"][1];
  return c;
}

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
Vector3f closest_on_triangle(const Vector3f& p, const Vector3f& a, const Vector3f& b,
                             const Vector3f& c) {
  Vector3f ab = b - a, ac = c - a, ap = p - a;
  float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  Vector3f bp = p - b;
  float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  Vector3f cp = p - c;
  float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  float denom = 1.f / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Distance from p to a triangle mesh, brute force with a bounding-sphere cut.
struct MeshDistance {
  explicit MeshDistance(const hf::Mesh& m) : mesh(m) {
    for (int f = 0; f < m.num_faces(); ++f) {
      Vector3f a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
      Vector3f ctr = (a + b + c) / 3.f;
      centre.push_back(ctr);
      radius.push_back(std::max({(a - ctr).norm(), (b - ctr).norm(), (c - ctr).norm()}));
    }
  }
  float operator()(const Vector3f& p) const {
    float best = 1e30f;
    for (int f = 0; f < mesh.num_faces(); ++f) {
      float lower = (p - centre[f]).norm() - radius[f];
      if (lower >= best) continue;
      Vector3f q = closest_on_triangle(p, mesh.V.row(mesh.F(f, 0)), mesh.V.row(mesh.F(f, 1)),
                                       mesh.V.row(mesh.F(f, 2)));
      best = std::min(best, (q - p).norm());
    }
    return best;
  }
  const hf::Mesh& mesh;
  std::vector<Vector3f> centre;
  std::vector<float> radius;
};

cv::Mat gray(const fs::path& png) {
  cv::Mat m = cv::imread(png.string(), cv::IMREAD_GRAYSCALE);
  REQUIRE(!m.empty());
  cv::Mat f;
  m.convertTo(f, CV_32F);
  return f;
}

// NCC of the size x size patches of a and b centred at pa and pb (subpixel).
double ncc(const cv::Mat& a, Vector2f pa, const cv::Mat& b, Vector2f pb, int size) {
  cv::Mat A, B;
  // Pixel centres sit at integer + 0.5 in the texture convention.
  cv::getRectSubPix(a, cv::Size(size, size), cv::Point2f(pa.x() - 0.5f, pa.y() - 0.5f), A);
  cv::getRectSubPix(b, cv::Size(size, size), cv::Point2f(pb.x() - 0.5f, pb.y() - 0.5f), B);
  cv::Scalar ma, sa, mb, sb;
  cv::meanStdDev(A, ma, sa);
  cv::meanStdDev(B, mb, sb);
  if (sa[0] < 1e-6 || sb[0] < 1e-6) return 0.0;
  cv::Mat da = A - ma[0], db = B - mb[0];
  return cv::sum(da.mul(db))[0] / (size * size * sa[0] * sb[0]);
}

int find_name(const Truth& t, const std::string& name) {
  auto it = std::find(t.names.begin(), t.names.end(), name);
  REQUIRE(it != t.names.end());
  return static_cast<int>(it - t.names.begin());
}

}  // namespace

TEST_CASE("synth: writes a complete scan folder with ground truth", "[synth]") {
  const fs::path& dir = hf::test::small_synth_sequence();
  for (int f = 0; f < 6; ++f) {
    CHECK(fs::exists(dir / frame_file(f, ".obj")));
    CHECK(fs::exists(dir / frame_file(f, ".mtl")));
    CHECK(fs::exists(dir / frame_file(f, ".png")));
    CHECK(fs::exists(dir / "ground_truth" / frame_file(f, "_clean.obj")));
  }
  CHECK_FALSE(fs::exists(dir / frame_file(6, ".obj")));
  CHECK(hf::read_mtl_map_kd(dir / "frame_0003.mtl").filename() == "frame_0003.png");
  cv::Mat tex = cv::imread((dir / "frame_0000.png").string());
  CHECK(tex.cols == 256);
  CHECK(tex.rows == 256);
  cv::Mat mask = cv::imread((dir / "mask.png").string(), cv::IMREAD_GRAYSCALE);
  REQUIRE(mask.size() == tex.size());
  // The mask covers the eyes and the lip line: a small part of the face, not nothing.
  double white = cv::countNonZero(mask) / static_cast<double>(mask.total());
  CHECK(white > 0.002);
  CHECK(white < 0.05);

  hf::Cylinder cyl = read_cylinder(dir);
  CHECK(cyl.y1 > cyl.y0);
  auto lm = nlohmann::json::parse(hf::read_file(dir / "landmarks.json"));
  CHECK(lm["image_size"][0] == 256);
  CHECK(lm["landmarks"].size() >= 12);
  CHECK(lm["landmarks"].size() <= 20);

  // The project's scan-folder reader takes it as it is.
  hf::ScanFolder folder(dir);
  CHECK(folder.num_frames() == 6);
  CHECK(folder.info().y_range_given);
  CHECK(folder.info().cylinder.y0 == cyl.y0);
  CHECK(folder.texture_size() == cv::Size(256, 256));
  REQUIRE(folder.landmarks().has_value());
  CHECK(folder.landmarks()->landmarks.size() == lm["landmarks"].size());
  CHECK(folder.read_mask().size() == cv::Size(256, 256));
  hf::Frame fr = folder.read_frame(1);
  CHECK(fr.mesh.has_uv());
  CHECK(fr.texture.size() == cv::Size(256, 256));

  Truth t = read_truth(dir);
  REQUIRE(t.uv.size() == 6);
  CHECK(t.names.size() >= 12 + 250);
  // Landmarks are the named features of frame 0 as a person would click them.
  for (const auto& l : lm["landmarks"]) {
    int i = find_name(t, l["name"]);
    REQUIRE(t.uv[0][i]);
    Vector2f d = Vector2f(l["x"], l["y"]) - *t.uv[0][i];
    CHECK(d.norm() < 3.5f);
  }
}

TEST_CASE("synth: ground-truth points lie on the clean surface and project to their pixels",
          "[synth]") {
  const fs::path& dir = hf::test::small_synth_sequence();
  Truth t = read_truth(dir);
  hf::Cylinder cyl = read_cylinder(dir);
  int checked = 0;
  for (int f = 0; f < 6; ++f) {
    hf::Mesh clean = hf::read_obj(dir / "ground_truth" / frame_file(f, "_clean.obj")).mesh;
    REQUIRE(clean.num_faces() > 1000);
    MeshDistance dist(clean);
    int visible = 0;
    for (size_t p = 0; p < t.names.size(); ++p) {
      REQUIRE(t.uv[f][p].has_value() == t.xyz[f][p].has_value());
      if (!t.xyz[f][p]) continue;
      ++visible;
      Vector3f x = *t.xyz[f][p];
      // Mouth corners are the commissure, the midpoint of the two lips'
      // corner points: between the lips, not on either (in the opening when
      // the jaw is open).
      const bool commissure = t.names[p].rfind("mouth_", 0) == 0;
      if (commissure)
        CHECK(dist(x) < 10.0f);
      else
        CHECK(dist(x) < 0.01f);
      Vector2f px = cyl.pixel(x, 256, 256);
      CHECK((px - *t.uv[f][p]).norm() < 0.5f);
      ++checked;
    }
    // Most of the face is visible in every frame.
    CHECK(visible > 0.8 * t.names.size());
  }
  CHECK(checked > 1000);
}

TEST_CASE("synth: the skin moves with the texture", "[synth]") {
  const fs::path& dir = hf::test::small_synth_sequence();
  Truth t = read_truth(dir);
  cv::Mat f0 = gray(dir / "frame_0000.png");
  const int patch = 15;
  // Patches that reach into the mouth opening (mask.png's lip band, where
  // the teeth show once the lips part) change by more than the skin's motion.
  cv::Mat mouth = cv::imread((dir / "mask.png").string(), cv::IMREAD_GRAYSCALE), near_mouth;
  REQUIRE(!mouth.empty());
  cv::dilate(mouth, near_mouth,
             cv::getStructuringElement(cv::MORPH_RECT, cv::Size(patch + 4, patch + 4)));
  for (int f = 1; f < 6; ++f) {
    cv::Mat fk = gray(dir / frame_file(f, ".png"));
    std::vector<double> scores, shifted;
    for (size_t p = 0; p < t.names.size(); ++p) {
      if (!t.uv[0][p] || !t.uv[f][p]) continue;
      const cv::Point q0(static_cast<int>(t.uv[0][p]->x()), static_cast<int>(t.uv[0][p]->y()));
      if (cv::Rect(0, 0, near_mouth.cols, near_mouth.rows).contains(q0) &&
          near_mouth.at<uchar>(q0) > 0)
        continue;
      scores.push_back(ncc(f0, *t.uv[0][p], fk, *t.uv[f][p], patch));
      // Control: the same patch 5 px off its truth must match clearly worse.
      shifted.push_back(ncc(f0, *t.uv[0][p], fk, *t.uv[f][p] + Vector2f(5.f, 0.f), patch));
    }
    REQUIRE(scores.size() > 180);
    std::vector<double> sorted = scores;
    std::sort(sorted.begin(), sorted.end());
    double median = sorted[sorted.size() / 2];
    double low = sorted[sorted.size() / 10];  // 10th percentile
    double above = std::count_if(scores.begin(), scores.end(), [](double s) { return s >= 0.8; }) /
                   static_cast<double>(scores.size());
    INFO("frame " << f << ": median NCC " << median << ", 10th percentile " << low
                  << ", >= 0.8: " << above);
    CHECK(median > 0.95);
    CHECK(above > 0.95);
    std::sort(shifted.begin(), shifted.end());
    CHECK(shifted[shifted.size() / 2] < median - 0.2);
  }
}

TEST_CASE("synth: every frame is sampled and triangulated afresh", "[synth]") {
  const fs::path& dir = hf::test::small_synth_sequence();
  std::vector<hf::Mesh> scans;
  for (int f = 0; f < 6; ++f) scans.push_back(hf::read_obj(dir / frame_file(f, ".obj")).mesh);
  for (int f = 0; f < 6; ++f) {
    const hf::Mesh& m = scans[f];
    // About --vertices vertices.
    CHECK(m.num_vertices() > 6000);
    CHECK(m.num_vertices() < 10000);
    REQUIRE(m.has_uv());
    if (f == 0) continue;
    const hf::Mesh& prev = scans[f - 1];
    bool same = m.num_vertices() == prev.num_vertices() && m.num_faces() == prev.num_faces() &&
                m.F == prev.F;
    CHECK_FALSE(same);
    // Not the same sample positions either (the rest head's points would repeat).
    CHECK((m.V.row(0) - prev.V.row(0)).norm() > 1e-3f);
  }
}

TEST_CASE("synth: scans have the scanner's noise and holes", "[synth]") {
  const fs::path& dir = hf::test::small_synth_sequence();
  hf::Cylinder cyl = read_cylinder(dir);
  Truth t = read_truth(dir);
  for (int f : {0, 2}) {
    hf::Mesh scan = hf::read_obj(dir / frame_file(f, ".obj")).mesh;
    hf::Mesh clean = hf::read_obj(dir / "ground_truth" / frame_file(f, "_clean.obj")).mesh;
    MeshDistance dist(clean);
    // Noise: vertices sit off the true surface by N(0, 0.15 mm) along the normal.
    double ss = 0.0;
    int n = 0;
    for (int i = 0; i < scan.num_vertices(); i += 7, ++n) {
      double d = dist(scan.V.row(i).transpose());
      ss += d * d;
    }
    double rms = std::sqrt(ss / n);
    INFO("frame " << f << ": rms distance to the clean surface " << rms << " mm");
    CHECK(rms > 0.11);
    CHECK(rms < 0.19);
    // UVs are the cylindrical projection of the (noisy) vertices.
    for (int i = 0; i < scan.num_vertices(); i += 97)
      CHECK((cyl.uv(scan.V.row(i).transpose()) - scan.UV.row(i).transpose()).norm() < 1e-5f);
  }
  // Holes: nothing scanned at the middle of the eye slits (frame 0), nor
  // between the lips when the mouth is open (frame 2 of 6 is the widest).
  auto nearest_scan_vertex = [&](int f, const Vector3f& p) {
    hf::Mesh scan = hf::read_obj(dir / frame_file(f, ".obj")).mesh;
    float best = 1e30f;
    for (int i = 0; i < scan.num_vertices(); ++i)
      best = std::min(best, (scan.V.row(i).transpose() - p).norm());
    return best;
  };
  for (const char* eye : {"right", "left"}) {
    auto a = t.xyz[0][find_name(t, std::string("eye_") + eye + "_inner")];
    auto b = t.xyz[0][find_name(t, std::string("eye_") + eye + "_outer")];
    REQUIRE(a);
    REQUIRE(b);
    CHECK(nearest_scan_vertex(0, 0.5f * (*a + *b)) > 1.5f);
  }
  auto up = t.xyz[2][find_name(t, "lip_upper")];
  auto lo = t.xyz[2][find_name(t, "lip_lower")];
  REQUIRE(up);
  REQUIRE(lo);
  CHECK((*up - *lo).norm() > 18.f);  // the mouth is open (closed: about 13 mm)
  CHECK(nearest_scan_vertex(2, 0.5f * (*up + *lo)) > 3.f);
}

TEST_CASE("synth: the same seed writes the same files, another seed others", "[synth]") {
  hf::test::TempDir a("synth_a"), b("synth_b"), c("synth_c");
  hf::synth::Options o;
  o.frames = 2;
  o.texture_size = 128;
  o.vertices = 3000;
  o.seed = 7;
  hf::synth::generate(a.path(), o);
  hf::synth::generate(b.path(), o);
  o.seed = 8;
  hf::synth::generate(c.path(), o);
  for (const char* name :
       {"frame_0000.obj", "frame_0001.obj", "frame_0001.png", "landmarks.json", "mask.png",
        "ground_truth/points.json", "ground_truth/frame_0001_clean.obj"})
    CHECK(hf::read_file(a / name) == hf::read_file(b / name));
  CHECK(hf::read_file(a / "frame_0001.obj") != hf::read_file(c / "frame_0001.obj"));
  CHECK(hf::read_file(a / "frame_0001.png") != hf::read_file(c / "frame_0001.png"));
}

TEST_CASE("synth: refuses to write over a scan folder it did not write", "[synth]") {
  hf::test::TempDir d("synth_foreign");
  d.write("frame_0000.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  hf::synth::Options o;
  o.frames = 1;
  o.texture_size = 64;
  o.vertices = 1000;
  CHECK_THROWS_AS(hf::synth::generate(d.path(), o), hf::Error);
  CHECK(hf::read_file(d / "frame_0000.obj") == "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
}

TEST_CASE(
    "realistic performance: a long sequence keeps a real capture's fast moments (skin motion per "
    "frame at 1024 px: median about 1.5 px, 99th percentile at least 15 px)",
    "[synth][performance]") {
  // 335 frames, as the real capture; seeds whose 99th percentile was 14.0
  // and 14.7 px before a wide opening was made due after 3 s of speech.
  for (std::uint64_t seed : {9101u, 9105u}) {
    hf::test::TempDir dir("synth_long");
    hf::synth::Options o;
    o.frames = 335;
    o.texture_size = 128;  // the statistics are scaled to 1024 px
    o.vertices = 3000;
    o.seed = seed;
    o.performance = hf::synth::PerformanceKind::Real;
    const hf::synth::PerformanceStats st = hf::synth::generate(dir.path(), o).stats;
    INFO("seed " << seed << ": median " << st.step_median_px1024 << " px, p99 "
                 << st.step_p99_px1024 << " px");
    CHECK(st.step_median_px1024 > 1.2f);
    CHECK(st.step_median_px1024 < 2.5f);
    CHECK(st.step_p99_px1024 >= 15.0f);
  }
}
