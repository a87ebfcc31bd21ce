// PLY reader and writer: golden files in all three encodings and malformed cases.
#include <bit>
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <random>

#include "model/core/error.h"
#include "model/scan/mesh_io.h"
#include "tests/helpers.h"

using Catch::Matchers::Contains;

namespace {

// Appends binary values in a chosen byte order.
struct Bytes {
  bool big = false;
  std::string s;
  template <typename T>
  Bytes& put(T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
    s.append(reinterpret_cast<const char*>(b), sizeof(T));
    return *this;
  }
};

std::string ply_error(const std::string& bytes) {
  try {
    hf::parse_ply(bytes, "bad.ply");
  } catch (const hf::Error& e) {
    return e.what();
  }
  return "";
}

// A binary file: double x y z, a skipped uchar and a skipped list per vertex,
// per-vertex texture_u/texture_v as float, faces with uint counts and ushort
// indices, then an extra element.
std::string binary_golden(bool big) {
  std::string h = std::string("ply\nformat ") +
                  (big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\ncomment golden\nelement vertex 4\nproperty double x\nproperty double y\n"
                  "property double z\nproperty uchar quality\nproperty list uchar short junk\n"
                  "property float texture_u\nproperty float texture_v\n"
                  "element face 2\nproperty list uint ushort vertex_index\nproperty int flags\n"
                  "element extra 1\nproperty list int float values\nend_header\n";
  Bytes b{big, h};
  const double xyz[4][3] = {{0.125, -1.5, 100.25}, {1e-3, 2, 3}, {-7, 8.5, 9}, {10, 11, -12.75}};
  const float uv[4][2] = {{0.f, 0.f}, {1.f, 0.f}, {1.f, 1.f}, {0.25f, 0.75f}};
  for (int i = 0; i < 4; ++i) {
    b.put(xyz[i][0]).put(xyz[i][1]).put(xyz[i][2]).put<uint8_t>(200);
    b.put<uint8_t>(2).put<int16_t>(-3).put<int16_t>(4);
    b.put(uv[i][0]).put(uv[i][1]);
  }
  b.put<uint32_t>(4)
      .put<uint16_t>(0)
      .put<uint16_t>(1)
      .put<uint16_t>(2)
      .put<uint16_t>(3)
      .put<int32_t>(9);
  b.put<uint32_t>(3).put<uint16_t>(3).put<uint16_t>(2).put<uint16_t>(1).put<int32_t>(-9);
  b.put<int32_t>(2).put(1.f).put(2.f);
  return b.s;
}

}  // namespace

TEST_CASE("ply: reads ascii with extra properties, a quad and per-vertex uv exactly", "[ply]") {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nobj_info x\r\n"
      "element vertex 4\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
      "property double nx\r\nproperty uchar red\r\nproperty float s\r\nproperty float t\r\n"
      "element face 1\r\nproperty list uchar int vertex_indices\r\n"
      "element edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\nend_header\r\n"
      "0 0 0 0.5 255 0 0\r\n"
      "1.5 0 0 0.5 255 1 0\r\n"
      "\r\n"
      "1.5 -2.25 0 0.5 255 1 1\r\n"
      "0 -2.25 3e2 0.5 255 0 1\r\n"
      "4 0 1 2 3\r\n"
      "0 1\r\n";
  hf::Mesh m = hf::parse_ply(text, "golden.ply");
  REQUIRE(m.num_vertices() == 4);
  REQUIRE(m.num_faces() == 2);
  REQUIRE(m.has_uv());
  CHECK(m.V.row(2) == Eigen::RowVector3f(1.5f, -2.25f, 0.f));
  CHECK(m.V(3, 2) == 300.f);
  CHECK(m.F.row(0) == Eigen::RowVector3i(0, 1, 2));
  CHECK(m.F.row(1) == Eigen::RowVector3i(0, 2, 3));
  CHECK(m.FUV == m.F);
  CHECK(m.UV.row(3) == Eigen::RowVector2f(0.f, 1.f));
}

TEST_CASE("ply: reads binary little and big endian with any types exactly", "[ply]") {
  for (bool big : {false, true}) {
    hf::Mesh m = hf::parse_ply(binary_golden(big), "golden.ply");
    INFO("big endian: " << big);
    REQUIRE(m.num_vertices() == 4);
    REQUIRE(m.num_faces() == 3);
    CHECK(m.V.row(0) == Eigen::RowVector3f(0.125f, -1.5f, 100.25f));
    CHECK(m.V(1, 0) == 1e-3f);
    CHECK(m.V(3, 2) == -12.75f);
    CHECK(m.F.row(0) == Eigen::RowVector3i(0, 1, 2));
    CHECK(m.F.row(1) == Eigen::RowVector3i(0, 2, 3));
    CHECK(m.F.row(2) == Eigen::RowVector3i(3, 2, 1));
    REQUIRE(m.has_uv());
    CHECK(m.UV.row(3) == Eigen::RowVector2f(0.25f, 0.75f));
  }
}

TEST_CASE("ply: per-face texcoord lists give per-corner uv", "[ply]") {
  Bytes b{
      false,
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar double texcoord\nproperty list uchar int vertex_indices\nend_header\n"};
  for (int i = 0; i < 3; ++i) b.put(float(i)).put(float(2 * i)).put(0.f);
  b.put<uint8_t>(6).put(0.1).put(0.2).put(0.3).put(0.4).put(0.5).put(0.6);
  b.put<uint8_t>(3).put<int32_t>(2).put<int32_t>(0).put<int32_t>(1);
  hf::Mesh m = hf::parse_ply(b.s, "t.ply");
  REQUIRE(m.has_uv());
  CHECK(m.F.row(0) == Eigen::RowVector3i(2, 0, 1));
  CHECK(m.UV(m.FUV(0, 0), 0) == 0.1f);
  CHECK(m.UV(m.FUV(0, 2), 1) == 0.6f);
}

TEST_CASE("ply: every encoding round-trips a mesh exactly", "[ply]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> d(-200.f, 200.f), t(0.f, 1.f);
  hf::Mesh m;
  m.V.resize(60, 3);
  m.UV.resize(40, 2);
  m.F.resize(90, 3);
  m.FUV.resize(90, 3);
  for (int i = 0; i < 60; ++i) m.V.row(i) << d(rng), d(rng) * 1e-3f, d(rng) * 1e3f;
  for (int i = 0; i < 40; ++i) m.UV.row(i) << t(rng), t(rng);
  for (int i = 0; i < 90; ++i)
    for (int c = 0; c < 3; ++c) {
      m.F(i, c) = static_cast<int>(rng() % 60);
      m.FUV(i, c) = static_cast<int>(rng() % 40);
    }
  hf::test::TempDir dir("ply");
  for (auto f :
       {hf::PlyFormat::Ascii, hf::PlyFormat::BinaryLittleEndian, hf::PlyFormat::BinaryBigEndian}) {
    hf::write_ply(dir / "m.ply", m, f);
    hf::Mesh r = hf::read_mesh(dir / "m.ply");
    CHECK(r.V == m.V);
    CHECK(r.F == m.F);
    REQUIRE(r.has_uv());
    bool same_uv = true;
    for (int i = 0; i < 90; ++i)
      for (int c = 0; c < 3; ++c) same_uv &= r.UV.row(r.FUV(i, c)) == m.UV.row(m.FUV(i, c));
    CHECK(same_uv);
  }
  hf::Mesh plain;
  plain.V = m.V;
  plain.F = m.F;
  hf::write_ply_binary(dir / "p.ply", plain);
  hf::Mesh r = hf::read_ply(dir / "p.ply");
  CHECK(r.V == plain.V);
  CHECK(r.F == plain.F);
  CHECK_FALSE(r.has_uv());
}

TEST_CASE("ply: malformed input names the file, the line or element, and the problem", "[ply]") {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\n";  // lines 10-12
  CHECK(hf::parse_ply(head + verts + "3 0 1 2\n", "ok.ply").num_faces() == 1);
  // Truncated ascii: a short line and a missing line.
  CHECK_THAT(ply_error(head + "0 0 0\n1 0\n"), Contains("bad.ply:11:") && Contains("vertex 1"));
  CHECK_THAT(ply_error(head + verts),
             Contains("bad.ply:13:") && Contains("face 0") && Contains("ends early"));
  CHECK_THAT(ply_error(head + verts + "3 0 1\n"),
             Contains("bad.ply:13:") && Contains("fewer values"));
  CHECK_THAT(ply_error(head + verts + "3 0 1 2 7\n"),
             Contains("bad.ply:13:") && Contains("more values"));
  CHECK_THAT(ply_error(head + verts + "3 0 1 3\n"),
             Contains("bad.ply:13:") && Contains("vertex 3") && Contains("3 vertices"));
  CHECK_THAT(ply_error(head + verts + "2 0 1\n"),
             Contains("bad.ply:13:") && Contains("at least 3"));
  CHECK_THAT(ply_error(head + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"),
             Contains("bad.ply:11:") && Contains("vertex 1") && Contains("NaN"));
  CHECK_THAT(ply_error(head + "0 0 0\n1 x 0\n"), Contains("bad.ply:11:") && Contains("'x'"));
  // Header problems.
  CHECK_THAT(ply_error("plx\n"), Contains("bad.ply:1:") && Contains("not a PLY"));
  CHECK_THAT(ply_error("ply\nformat ascii 1.0\nelement vertex 3\n"),
             Contains("bad.ply:4:") && Contains("end_header"));
  CHECK_THAT(
      ply_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n"),
      Contains("bad.ply") && Contains("'y'"));
  CHECK_THAT(
      ply_error("ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\n"),
      Contains("bad.ply:4:") && Contains("integers"));
  CHECK_THAT(ply_error("ply\nformat ascii 1.0\nelement vertex -1\n"), Contains("bad.ply:3:"));
  CHECK_THAT(ply_error("ply\nformat binary 1.0\n"), Contains("bad.ply:2:") && Contains("binary"));

  // Truncated binary: the message names the element that is cut.
  const std::string full = binary_golden(false);
  const size_t body = full.find("end_header\n") + 11;
  CHECK_THAT(ply_error(full.substr(0, body + 40)),
             Contains("bad.ply") && Contains("vertex 1") && Contains("ends early"));
  CHECK_THAT(ply_error(full.substr(0, full.size() - 2)),
             Contains("extra 0") && Contains("ends early"));
  std::string big_index = full;
  // First face's second index (ushort) set to 4: out of range.
  const size_t face0 = body + 4 * (3 * 8 + 1 + 1 + 4 + 8);
  big_index[face0 + 4 + 2] = 4;
  CHECK_THAT(ply_error(big_index),
             Contains("face 0") && Contains("vertex 4") && Contains("4 vertices"));
  // texcoord with the wrong number of values.
  Bytes b{
      false,
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nproperty list uchar float texcoord\nend_header\n"};
  for (int i = 0; i < 9; ++i) b.put(0.f);
  b.put<uint8_t>(3).put<int32_t>(0).put<int32_t>(1).put<int32_t>(2).put<uint8_t>(4);
  for (int i = 0; i < 4; ++i) b.put(0.5f);
  CHECK_THAT(ply_error(b.s), Contains("face 0") && Contains("texcoord has 4 values for 3 corners"));
}
