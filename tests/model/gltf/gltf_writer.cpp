// glTF writer: round trips through tinygltf, the Khronos validator and three.js.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/gltf/gltf_io.h"
#include "model/gltf/morph_mesh.h"
#include "tests/helpers.h"
#include "tests/model/gltf/node_tools.h"
#include "tests/model/gltf/synthetic_face.h"

using namespace hf;
using Catch::Matchers::Contains;

namespace {

// A performance of `frames` frames at 25 fps: every mode swings through most
// of its range, the head turns and nods.
gltf::Animation performance(const gltf::LinearFace& f, gltf::WeightMapping mapping, int frames,
                            Eigen::MatrixXf* params_out = nullptr) {
  gltf::Animation a;
  const int K = f.num_modes();
  Eigen::MatrixXf params(frames, K);
  const int T = mapping == gltf::WeightMapping::SplitSigned ? 2 * K : K;
  a.weights.resize(frames, T);
  a.translation.resize(frames, 3);
  for (int i = 0; i < frames; ++i) {
    a.times.push_back(i / 25.0f);
    for (int k = 0; k < K; ++k) params(i, k) = 0.9f * f.upper[k] * std::sin(0.3f * i + k);
    a.weights.row(i) = gltf::to_weights(f, mapping, params.row(i).transpose()).transpose();
    a.translation.row(i) << 2.0f * std::sin(0.1f * i), 0.5f * i / frames, -3.0f;
    a.scale.push_back(1.0f + 0.01f * std::sin(0.5f * i));
    a.rotation.push_back(
        Eigen::Quaternionf(Eigen::AngleAxisf(0.2f * std::sin(0.2f * i), Eigen::Vector3f::UnitY()) *
                           Eigen::AngleAxisf(0.05f * i / frames, Eigen::Vector3f::UnitX())));
  }
  if (params_out) *params_out = params;
  return a;
}

template <typename A, typename B>
float max_abs_diff(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

// Writes, reads back with tinygltf, and checks positions at sampled weights
// against the linear synthesis; returns the largest error in mm.
float round_trip_error(const gltf::LinearFace& face, gltf::WeightMapping mapping,
                       gltf::Encoding enc, const std::filesystem::path& file) {
  gltf::Asset asset;
  asset.mesh = gltf::to_morph_mesh(face, mapping);
  Eigen::MatrixXf params;
  asset.animations.push_back(performance(face, mapping, 12, &params));
  gltf::WriteOptions o;
  o.encoding = enc;
  gltf::write_gltf(file, asset, o);
  const gltf::Asset back = gltf::read_gltf(file);
  REQUIRE(back.mesh.num_vertices() == face.mean.rows());
  REQUIRE(back.mesh.num_targets() == asset.mesh.num_targets());
  REQUIRE(back.animations.size() == 1);
  REQUIRE(back.animations[0].weights.rows() == 12);
  float worst = 0;
  for (int i = 0; i < 12; ++i) {
    const Eigen::VectorXf w = back.animations[0].weights.row(i).transpose();
    const MatX3f x = gltf::morphed_positions(back.mesh, w);
    const MatX3f want = gltf::linear_positions(face, params.row(i).transpose());
    worst = std::max(worst, max_abs_diff(x, want));
  }
  return worst;
}

}  // namespace

TEST_CASE("morph mesh: [0,1] weights reproduce the signed linear model", "[gltf]") {
  const gltf::LinearFace f = test::synthetic_face(9, 4);
  const gltf::MorphMesh m = gltf::to_morph_mesh(f, gltf::WeightMapping::ShiftToLower);
  REQUIRE(m.num_targets() == 4);
  CHECK(m.targets[2].name == "mode_3");
  // Base = every mode at its lower limit.
  CHECK(max_abs_diff(m.positions, gltf::linear_positions(f, f.lower)) < 1e-4f);
  // The mean face is the default: weights 0.5 for symmetric ranges.
  for (float w : m.default_weights) CHECK(w == Approx(0.5f));
  CHECK(max_abs_diff(gltf::morphed_positions(
                         m, Eigen::Map<const Eigen::VectorXf>(m.default_weights.data(), 4)),
                     f.mean) < 1e-4f);
  const Eigen::VectorXf p = (Eigen::VectorXf(4) << 11.0f, -5.0f, 0.3f, -1.9f).finished();
  const Eigen::VectorXf w = gltf::to_weights(f, gltf::WeightMapping::ShiftToLower, p);
  CHECK(w.minCoeff() >= 0.0f);
  CHECK(w.maxCoeff() <= 1.0f);
  CHECK(w[0] == Approx((11.0f + 12.0f) / 24.0f));
  CHECK(max_abs_diff(gltf::morphed_positions(m, w), gltf::linear_positions(f, p)) < 1e-4f);
  // Beyond the range the weight clamps at 1.
  CHECK(gltf::to_weights(f, gltf::WeightMapping::ShiftToLower, Eigen::VectorXf::Constant(4, 100.0f))
            .minCoeff() == 1.0f);

  const gltf::MorphMesh s = gltf::to_morph_mesh(f, gltf::WeightMapping::SplitSigned);
  REQUIRE(s.num_targets() == 8);
  CHECK(s.targets[0].name == "mode_1+");
  CHECK(s.targets[1].name == "mode_1-");
  const Eigen::VectorXf ws = gltf::to_weights(f, gltf::WeightMapping::SplitSigned, p);
  CHECK(ws.minCoeff() >= 0.0f);
  CHECK(ws.maxCoeff() <= 1.0f);
  CHECK(ws[1] == 0.0f);
  CHECK(ws[3] == Approx(5.0f / 6.0f));
  CHECK(max_abs_diff(gltf::morphed_positions(s, ws), gltf::linear_positions(f, p)) < 1e-4f);
  CHECK(max_abs_diff(s.positions, f.mean) == 0.0f);
}

TEST_CASE("morph mesh: the normals are the mean face's, linearised there, in both mappings",
          "[gltf]") {
  const gltf::LinearFace f = test::synthetic_face(9, 3);
  // The largest angle (degrees) between the morphed normals at parameters p,
  // renormalised as engines do, and the normals of the linear positions there.
  auto worst_angle = [&](const gltf::MorphMesh& m, gltf::WeightMapping map,
                         const Eigen::VectorXf& p) {
    const Eigen::VectorXf w = gltf::to_weights(f, map, p);
    MatX3f n = m.normals;
    for (int k = 0; k < m.num_targets(); ++k) n += w[k] * m.targets[k].d_normal;
    const MatX3f truth = gltf::vertex_normals(gltf::linear_positions(f, p), f.triangles);
    double worst = 0;
    for (Eigen::Index v = 0; v < n.rows(); ++v) {
      const double c = n.row(v).normalized().dot(truth.row(v).normalized());
      worst = std::max(worst, std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / 3.14159265358979);
    }
    return worst;
  };
  for (gltf::WeightMapping map :
       {gltf::WeightMapping::ShiftToLower, gltf::WeightMapping::SplitSigned}) {
    const gltf::MorphMesh m = gltf::to_morph_mesh(f, map);
    // glTF's base normals are unit vectors.
    for (Eigen::Index v = 0; v < m.normals.rows(); ++v)
      CHECK(m.normals.row(v).norm() == Approx(1.0f).margin(1e-5));
    // Exact at the mean face; first order around it: a tenth of the range
    // off by a small fraction of the half range's error.
    CHECK(worst_angle(m, map, Eigen::VectorXf::Zero(3)) < 0.05);
    const Eigen::VectorXf half = 0.5f * f.upper, tenth = 0.1f * f.upper;
    const double a_half = worst_angle(m, map, half), a_tenth = worst_angle(m, map, tenth);
    INFO("worst angle at 0.1 / 0.5 of the upper limits: " << a_tenth << " / " << a_half);
    CHECK(a_half < 5.0);
    CHECK(a_tenth < 0.1 * a_half + 0.05);
  }
}

TEST_CASE("morph mesh: rejects a mode range that is empty", "[gltf]") {
  gltf::LinearFace f = test::synthetic_face(5, 2);
  f.upper[1] = f.lower[1];
  CHECK_THROWS_WITH(gltf::to_morph_mesh(f, gltf::WeightMapping::ShiftToLower), Contains("mode 2"));
  f = test::synthetic_face(5, 2);
  f.lower[0] = 0.5f;
  CHECK_THROWS_WITH(gltf::to_morph_mesh(f, gltf::WeightMapping::SplitSigned),
                    Contains("split-signed"));
}

TEST_CASE("glTF: a float .glb round-trips through tinygltf within 1e-3 mm", "[gltf]") {
  test::TempDir dir("gltf");
  const gltf::LinearFace f = test::synthetic_face(17, 5);
  const float err = round_trip_error(f, gltf::WeightMapping::ShiftToLower, gltf::Encoding::Float,
                                     dir / "face.glb");
  INFO("largest position error " << err << " mm");
  CHECK(err < 1e-3f);
  const gltf::Asset back = gltf::read_gltf(dir / "face.glb");
  CHECK(back.mesh.targets[4].name == "mode_5");
  CHECK(back.mesh.base_color.cols == 64);
  CHECK(back.mesh.base_color.at<cv::Vec3b>(10, 20) == cv::Vec3b(110, 130, 200));
  CHECK(back.animations[0].duration() == Approx(11 / 25.0f));
  CHECK(back.animations[0].rotation.size() == 12);
  CHECK(back.animations[0].translation(3, 0) == Approx(2.0f * std::sin(0.3f)));
  CHECK(back.animations[0].scale[2] == Approx(1.0f + 0.01f * std::sin(1.0f)));
  CHECK(max_abs_diff(back.mesh.uvs, f.uvs) == 0.0f);
}

TEST_CASE("glTF: split-signed targets and a .gltf with separate files round-trip", "[gltf]") {
  test::TempDir dir("gltf");
  const gltf::LinearFace f = test::synthetic_face(11, 3);
  const float err = round_trip_error(f, gltf::WeightMapping::SplitSigned, gltf::Encoding::Float,
                                     dir / "face.gltf");
  CHECK(err < 1e-3f);
  CHECK(std::filesystem::exists(dir / "face.bin"));
  CHECK(std::filesystem::exists(dir / "face_basecolor.png"));
  const auto j = nlohmann::json::parse(read_file(dir / "face.gltf"));
  CHECK(j["buffers"][0]["uri"] == "face.bin");
  CHECK(j["images"][0]["uri"] == "face_basecolor.png");
  CHECK(j["meshes"][0]["extras"]["targetNames"].size() == 6);
}

TEST_CASE("glTF: KHR_mesh_quantization keeps positions within a few micrometres", "[gltf]") {
  test::TempDir dir("gltf");
  const gltf::LinearFace f = test::synthetic_face(17, 5);
  const float err = round_trip_error(f, gltf::WeightMapping::ShiftToLower,
                                     gltf::Encoding::Quantized, dir / "q.glb");
  INFO("largest position error " << err << " mm");
  // Grid step ~ 60 mm / 32767 = 1.8 um; base plus 5 targets round to half a step each.
  CHECK(err < 0.01f);
  CHECK(err > 0.0f);
  const std::string bytes = read_file(dir / "q.glb");
  CHECK(bytes.find("KHR_mesh_quantization") != std::string::npos);
  const gltf::Asset back = gltf::read_gltf(dir / "q.glb");
  // BYTE normals: within 1/127 of the float ones.
  const gltf::MorphMesh m = gltf::to_morph_mesh(f, gltf::WeightMapping::ShiftToLower);
  CHECK(max_abs_diff(back.mesh.normals, m.normals) < 0.01f);
  CHECK(max_abs_diff(back.mesh.uvs, f.uvs) < 1e-4f);
}

TEST_CASE("glTF: warns above 8 morphed attributes and above 256 targets", "[gltf]") {
  gltf::MorphMesh m =
      gltf::to_morph_mesh(test::synthetic_face(4, 4), gltf::WeightMapping::ShiftToLower);
  CHECK(gltf::target_warnings(m).size() == 0);  // 4 targets x 2 attributes = 8
  m = gltf::to_morph_mesh(test::synthetic_face(4, 5), gltf::WeightMapping::ShiftToLower);
  REQUIRE(gltf::target_warnings(m).size() == 1);
  CHECK_THAT(gltf::target_warnings(m)[0], Contains("10 morphed attributes"));
  m.targets.resize(257, m.targets[0]);
  CHECK(gltf::target_warnings(m).size() == 2);
}

TEST_CASE("glTF: malformed assets are refused with a message", "[gltf]") {
  gltf::Asset a;
  a.mesh = gltf::to_morph_mesh(test::synthetic_face(5, 2), gltf::WeightMapping::ShiftToLower);
  gltf::Animation an;
  an.times = {0.0f, 0.1f, 0.1f};
  a.animations.push_back(an);
  CHECK_THROWS_WITH(gltf::encode_glb(a), Contains("strictly increasing"));
  a.animations[0].times = {0.0f, 0.1f};
  a.animations[0].weights = Eigen::MatrixXf::Zero(2, 3);
  CHECK_THROWS_WITH(gltf::encode_glb(a), Contains("2 frames x 2 targets"));
  a.animations.clear();
  a.mesh.targets[1].d_normal.resize(0, 3);
  CHECK_THROWS_WITH(gltf::encode_glb(a), Contains("same set"));
  test::TempDir dir("gltf");
  CHECK_THROWS_WITH(gltf::write_gltf(dir / "face.fbx", a), Contains(".glb"));
}

TEST_CASE("glTF reader: rejects truncated and corrupted files", "[gltf]") {
  gltf::Asset a;
  a.mesh = gltf::to_morph_mesh(test::synthetic_face(6, 2), gltf::WeightMapping::ShiftToLower);
  const std::string glb = gltf::encode_glb(a);
  CHECK_NOTHROW(gltf::parse_gltf(glb, "ok.glb"));
  CHECK_THROWS_AS(gltf::parse_gltf(glb.substr(0, glb.size() / 2), "half.glb"), Error);
  CHECK_THROWS_AS(gltf::parse_gltf("{\"asset\":{\"version\":\"2.0\"}}", "empty.gltf"), Error);
  CHECK_THROWS_AS(gltf::parse_gltf("not json", "junk.gltf"), Error);
  // An accessor that reaches past its buffer.
  const std::string bad =
      R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":12,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAA"}],)"
      R"("bufferViews":[{"buffer":0,"byteLength":12}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",)"
      R"("min":[0,0,0],"max":[0,0,0]}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}]})";
  CHECK_THROWS_WITH(gltf::parse_gltf(bad, "bad.gltf"), Contains("bad.gltf"));
  // External files are refused when reading from memory.
  const std::string ext =
      R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":12,"uri":"../../etc/passwd"}]})";
  CHECK_THROWS_AS(gltf::parse_gltf(ext, "ext.gltf"), Error);
}

TEST_CASE("glTF: exports pass the Khronos glTF-Validator with no errors, warnings or infos",
          "[gltf][node]") {
  test::TempDir dir("gltf_val");
  if (!test::node_tools_ready(dir.path())) return;
  const gltf::LinearFace f = test::synthetic_face(15, 5, true);
  struct Case {
    const char* file;
    gltf::WeightMapping mapping;
    gltf::Encoding encoding;
    bool colors;
  };
  const Case cases[] = {
      {"plain.glb", gltf::WeightMapping::ShiftToLower, gltf::Encoding::Float, false},
      {"quantized.glb", gltf::WeightMapping::ShiftToLower, gltf::Encoding::Quantized, false},
      {"split.glb", gltf::WeightMapping::SplitSigned, gltf::Encoding::Float, false},
      {"colors.glb", gltf::WeightMapping::ShiftToLower, gltf::Encoding::Quantized, true},
      {"separate.gltf", gltf::WeightMapping::ShiftToLower, gltf::Encoding::Float, true},
  };
  for (const Case& c : cases) {
    gltf::LinearFace face = f;
    if (!c.colors) {
      face.mean_color.resize(0, 3);
      face.color_modes.clear();
    }
    gltf::Asset a;
    a.mesh = gltf::to_morph_mesh(face, c.mapping);
    a.animations.push_back(performance(face, c.mapping, 20));
    gltf::WriteOptions o;
    o.encoding = c.encoding;
    gltf::write_gltf(dir / c.file, a, o);
    const test::CommandResult r =
        test::run_node("validate.mjs", dir / c.file, dir / "validate.log");
    INFO(c.file << ":\n" << r.output);
    CHECK(r.status == 0);
    CHECK_THAT(r.output, Contains("0 errors, 0 warnings, 0 infos"));
  }
}

TEST_CASE("glTF: three.js GLTFLoader sees the morph targets, their names and the animation",
          "[gltf][node]") {
  test::TempDir dir("gltf_three");
  if (!test::node_tools_ready(dir.path())) return;
  const gltf::LinearFace f = test::synthetic_face(15, 6, true);
  for (const auto enc : {gltf::Encoding::Float, gltf::Encoding::Quantized}) {
    gltf::Asset a;
    a.mesh = gltf::to_morph_mesh(f, gltf::WeightMapping::ShiftToLower);
    a.animations.push_back(performance(f, gltf::WeightMapping::ShiftToLower, 30));
    gltf::WriteOptions o;
    o.encoding = enc;
    gltf::write_gltf(dir / "face.glb", a, o);
    const test::CommandResult r =
        test::run_node("load_three.mjs", dir / "face.glb", dir / "three.log");
    INFO(r.output);
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
    REQUIRE(j["meshes"].size() == 1);
    const auto& m = j["meshes"][0];
    CHECK(m["vertices"] == 15 * 15);
    CHECK(m["morphTargets"] == 6);
    CHECK(m["targetNames"] ==
          nlohmann::json({"mode_1", "mode_2", "mode_3", "mode_4", "mode_5", "mode_6"}));
    CHECK(m["morphAttributes"] == nlohmann::json({"position", "normal", "color"}));
    CHECK(m["hasMap"] == true);
    CHECK(m["mapWidth"] == 64);
    REQUIRE(j["animations"].size() == 1);
    CHECK(j["animations"][0]["name"] == "performance");
    CHECK(j["animations"][0]["duration"].get<double>() == Approx(29 / 25.0));
    CHECK(j["animations"][0]["tracks"].size() == 4);  // weights, translation, rotation, scale
  }
}

TEST_CASE("morph mesh: colour factors above 1 move into the texture", "[gltf]") {
  const gltf::LinearFace f = test::synthetic_face(9, 3, true);
  const cv::Mat before = f.texture.clone();
  const gltf::MorphMesh m = gltf::to_morph_mesh(f, gltf::WeightMapping::ShiftToLower);
  // Blue factor at the lower limits: 0.8 + 0.01 v (12 + 6 + 4), up to 1.02.
  const float s = 0.8f + 0.01f * 22.0f;
  CHECK(m.colors.maxCoeff() == Approx(1.0f));
  CHECK(m.colors(80, 2) == Approx(1.0f));
  CHECK(m.colors(0, 0) == Approx(0.8f / s));
  CHECK(m.targets[0].d_color(80, 0) == Approx(0.01f * 24.0f / s));
  // The caller's texture is untouched, the exported one brighter by s in
  // linear light: BGR (90, 120, 200) -> about (91, 121, 202).
  CHECK(cv::norm(before, f.texture, cv::NORM_INF) == 0.0);
  const cv::Vec3b px = m.base_color.at<cv::Vec3b>(0, 0);
  CHECK(int(px[0]) == 91);
  CHECK(int(px[1]) == 121);
  CHECK(int(px[2]) == 202);
}

TEST_CASE("glTF reader: refuses an image whose bufferView leaves the buffer (fuzz regression)",
          "[gltf]") {
  // Once a heap use-after-free inside tinygltf 2.7, which trusts the view.
  const auto file = std::filesystem::path(HEIGHTFACE_ASSETS_DIR).parent_path() / "tests" / "fuzz" /
                    "regressions" / "gltf_import" / "image_bufferview_past_buffer.glb";
  CHECK_THROWS_AS(gltf::parse_gltf(read_file(file), file.filename()), Error);
  // A GLB whose header lies about its length.
  gltf::Asset a;
  a.mesh = gltf::to_morph_mesh(test::synthetic_face(4, 1), gltf::WeightMapping::ShiftToLower);
  std::string glb = gltf::encode_glb(a);
  glb[8] ^= 1;
  CHECK_THROWS_WITH(gltf::parse_gltf(glb, "lie.glb"), Contains("length"));
}

TEST_CASE("glTF: EXT_meshopt_compression shrinks the file and decodes to the same mesh",
          "[gltf][meshopt]") {
  test::TempDir dir("gltf_meshopt");
  const gltf::LinearFace f = test::synthetic_face(40, 4);
  gltf::Asset a;
  a.mesh = gltf::to_morph_mesh(f, gltf::WeightMapping::ShiftToLower);
  a.animations.push_back(performance(f, gltf::WeightMapping::ShiftToLower, 10));
  gltf::WriteOptions o;
  o.encoding = gltf::Encoding::Quantized;
  gltf::write_gltf(dir / "q.glb", a, o);
  o.compression = gltf::Compression::Meshopt;
  gltf::write_gltf(dir / "qc.glb", a, o);
  const auto plain = std::filesystem::file_size(dir / "q.glb");
  const auto packed = std::filesystem::file_size(dir / "qc.glb");
  INFO("quantized " << plain << " bytes, + meshopt " << packed << " bytes");
  CHECK(packed < plain / 2);
  const gltf::Asset q = gltf::read_gltf(dir / "q.glb");
  const gltf::Asset qc = gltf::read_gltf(dir / "qc.glb");
  CHECK(max_abs_diff(q.mesh.positions, qc.mesh.positions) == 0.0f);
  CHECK(max_abs_diff(q.mesh.normals, qc.mesh.normals) == 0.0f);
  CHECK(q.mesh.triangles == qc.mesh.triangles);
  for (int k = 0; k < 4; ++k)
    CHECK(max_abs_diff(q.mesh.targets[k].d_position, qc.mesh.targets[k].d_position) == 0.0f);
  CHECK(qc.animations[0].weights == q.animations[0].weights);
  CHECK(qc.mesh.base_color.cols == 64);
  // A stream with a broken header (the BIN chunk starts with the positions'
  // stream, whose first byte is the codec's 0xa0) is refused.
  std::string bytes = read_file(dir / "qc.glb");
  uint32_t json_len;
  std::memcpy(&json_len, bytes.data() + 12, 4);
  REQUIRE(static_cast<unsigned char>(bytes[20 + json_len + 8]) == 0xa0);
  bytes[20 + json_len + 8] = 0x13;
  CHECK_THROWS_WITH(gltf::parse_gltf(bytes, "broken.glb"), Contains("does not decode"));
  if (test::node_tools_ready(dir.path())) {
    const test::CommandResult r =
        test::run_node("load_three.mjs", dir / "qc.glb", dir / "three.log");
    INFO(r.output);
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
    CHECK(j["meshes"][0]["vertices"] == 1600);
    CHECK(j["meshes"][0]["morphTargets"] == 4);
  }
}
