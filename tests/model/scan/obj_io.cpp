// OBJ reader and writer: golden and malformed cases.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/scan/mesh_io.h"
#include "tests/helpers.h"

using Catch::Matchers::Contains;

namespace {

hf::Mesh obj(const std::string& text) { return hf::parse_obj(text, "golden.obj").mesh; }

// The error message parse_obj gives for `text` ("" when it does not throw).
std::string obj_error(const std::string& text) {
  try {
    hf::parse_obj(text, "bad.obj");
  } catch (const hf::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("obj: reads v/vt triangles exactly", "[obj]") {
  hf::Mesh m =
      obj("# a comment\n"
          "mtllib frame_0000.mtl\n"
          "v 1.5 -2.25 3e2\n"
          "v 0 0 0\n"
          "v +4 5 6\n"
          "vt 0.25 0.75\n"
          "vt 1 0\n"
          "vt 0 1\n"
          "f 1/1 2/2 3/3\n");
  REQUIRE(m.num_vertices() == 3);
  REQUIRE(m.num_faces() == 1);
  REQUIRE(m.has_uv());
  CHECK(m.V(0, 0) == 1.5f);
  CHECK(m.V(0, 1) == -2.25f);
  CHECK(m.V(0, 2) == 300.f);
  CHECK(m.V(2, 0) == 4.f);
  CHECK(m.UV(0, 0) == 0.25f);
  CHECK(m.UV(0, 1) == 0.75f);
  CHECK(m.F.row(0) == Eigen::RowVector3i(0, 1, 2));
  CHECK(m.FUV.row(0) == Eigen::RowVector3i(0, 1, 2));
  CHECK(hf::parse_obj("mtllib  my file.mtl  \r\nv 0 0 0\n", "x.obj").mtllib == "my file.mtl");
}

TEST_CASE("obj: fan-triangulates quads and polygons", "[obj]") {
  hf::Mesh m =
      obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\n"
          "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.1 0.5\n"
          "f 1/1 2/2 3/3 4/4\n"
          "f 1/1 4/4 5/5 2/2 3/3\n");
  REQUIRE(m.num_faces() == 2 + 3);
  CHECK(m.F.row(0) == Eigen::RowVector3i(0, 1, 2));
  CHECK(m.F.row(1) == Eigen::RowVector3i(0, 2, 3));
  CHECK(m.F.row(2) == Eigen::RowVector3i(0, 3, 4));
  CHECK(m.F.row(3) == Eigen::RowVector3i(0, 4, 1));
  CHECK(m.F.row(4) == Eigen::RowVector3i(0, 1, 2));
  CHECK(m.FUV == m.F);
}

TEST_CASE("obj: resolves negative indices relative to the current line", "[obj]") {
  hf::Mesh m =
      obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
          "f -3/-3 -2/-2 -1/-1\n"
          "v 5 5 5\nvt 0.5 0.5\n"
          "f -4/-1 -1/-2 -2/-3\n");
  REQUIRE(m.num_faces() == 2);
  CHECK(m.F.row(0) == Eigen::RowVector3i(0, 1, 2));
  CHECK(m.FUV.row(0) == Eigen::RowVector3i(0, 1, 2));
  CHECK(m.F.row(1) == Eigen::RowVector3i(0, 3, 2));
  CHECK(m.FUV.row(1) == Eigen::RowVector3i(3, 2, 1));
}

TEST_CASE("obj: accepts v//vn and v/vt/vn and ignores groups, smoothing, materials", "[obj]") {
  hf::Mesh a =
      obj("o head\ng skin\ns 1\nusemtl m\n"
          "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\n"
          "f 1//1 2//1 3//1\n");
  REQUIRE(a.num_faces() == 1);
  CHECK_FALSE(a.has_uv());
  CHECK(a.UV.rows() == 0);

  hf::Mesh b =
      obj("v 0 0 0 1.0\nv 1 0 0\nv 0 1 0 0.5 0.5 0.5\nvt 0 0\nvt 1 0\nvt 0 1 0\nvn 0 0 1\n"
          "f 1/3/1 2/2/1 3/1/1   # trailing comment\n");
  REQUIRE(b.num_faces() == 1);
  REQUIRE(b.has_uv());
  CHECK(b.FUV.row(0) == Eigen::RowVector3i(2, 1, 0));
  CHECK(b.V(2, 1) == 1.f);

  hf::Mesh c = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  CHECK(c.num_faces() == 1);
  CHECK_FALSE(c.has_uv());
}

TEST_CASE("obj: a file without faces parses to an empty mesh", "[obj]") {
  hf::Mesh m = obj("v 0 0 0\nvt 0 0\n");
  CHECK(m.num_vertices() == 1);
  CHECK(m.num_faces() == 0);
  CHECK(obj("").num_vertices() == 0);
}

TEST_CASE("obj: malformed input names the file, the line and the problem", "[obj]") {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n";  // lines 1-6
  // Truncated lines.
  CHECK_THAT(obj_error("v 1 2 3\nv 1 2"), Contains("bad.obj:2:") && Contains("truncated"));
  CHECK_THAT(obj_error(tri + "vt 0.5\n"), Contains("bad.obj:7:") && Contains("truncated"));
  CHECK_THAT(obj_error(tri + "f 1/1 2/2\n"), Contains("bad.obj:7:") && Contains("at least 3"));
  CHECK_THAT(obj_error(tri + "f 1/1 2/2 3/\n"), Contains("bad.obj:7:") && Contains("corner 3"));
  CHECK_THAT(obj_error("v 1 2 3x\n"), Contains("bad.obj:1:") && Contains("'3x'"));
  // Indices.
  CHECK_THAT(obj_error(tri + "f 1/1 2/2 4/3\n"),
             Contains("bad.obj:7:") && Contains("vertex 4") && Contains("only 3 vertices"));
  CHECK_THAT(obj_error(tri + "f 1/1 2/2 3/7\n"),
             Contains("bad.obj:7:") && Contains("texture coordinate 7"));
  CHECK_THAT(obj_error(tri + "f 0/1 2/2 3/3\n"), Contains("bad.obj:7:") && Contains("index 0"));
  CHECK_THAT(obj_error(tri + "f -4/1 2/2 3/3\n"), Contains("bad.obj:7:") && Contains("vertex -4"));
  CHECK_THAT(obj_error(tri + "f 1//2 2//1 3//1\n"), Contains("bad.obj:7:") && Contains("normal"));
  CHECK_THAT(obj_error(tri + "f 99999999999999999999/1 2/2 3/3\n"), Contains("bad.obj:7:"));
  // Mixed corners.
  CHECK_THAT(obj_error(tri + "f 1/1 2 3/3\n"), Contains("bad.obj:7:") && Contains("mixes"));
  CHECK_THAT(obj_error(tri + "f 1/1 2/2 3/3\nf 1 2 3\n"),
             Contains("bad.obj:8:") && Contains("line 7"));
  // Non-finite numbers.
  CHECK_THAT(obj_error("v 0 0 0\nv nan 0 0\n"), Contains("bad.obj:2:") && Contains("NaN"));
  CHECK_THAT(obj_error("v 0 inf 0\n"), Contains("bad.obj:1:") && Contains("finite"));
  CHECK_THAT(obj_error("v 0 0 1e60\n"), Contains("bad.obj:1:") && Contains("out of range"));
  CHECK_THAT(obj_error("vt nan 0\n"), Contains("bad.obj:1:"));
  CHECK_THAT(obj_error("mtllib\n"), Contains("bad.obj:1:") && Contains("mtllib"));
}

TEST_CASE("obj: write_obj then read_obj round-trips exactly", "[obj]") {
  hf::test::TempDir dir("obj");
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> pos(-150.f, 150.f), tex(0.f, 1.f);
  hf::Mesh m;
  m.V.resize(200, 3);
  m.UV.resize(150, 2);
  m.F.resize(300, 3);
  m.FUV.resize(300, 3);
  for (int i = 0; i < 200; ++i) m.V.row(i) << pos(rng), pos(rng), pos(rng) * 1e-4f;
  for (int i = 0; i < 150; ++i) m.UV.row(i) << tex(rng), tex(rng);
  for (int i = 0; i < 300; ++i)
    for (int c = 0; c < 3; ++c) {
      m.F(i, c) = static_cast<int>(rng() % 200);
      m.FUV(i, c) = static_cast<int>(rng() % 150);
    }
  m.V.row(0) << 0.f, -0.f, 1e-30f;

  hf::write_obj(dir / "frame_0003.obj", m, "frame_0003.png");
  hf::ObjResult r = hf::read_obj(dir / "frame_0003.obj");
  CHECK(r.mtllib == "frame_0003.mtl");
  CHECK(r.mesh.V == m.V);
  CHECK(r.mesh.UV == m.UV);
  CHECK(r.mesh.F == m.F);
  CHECK(r.mesh.FUV == m.FUV);
  CHECK(hf::read_mtl_map_kd(dir / "frame_0003.mtl") == dir / "frame_0003.png");

  // Without uv and without a texture: f v v v, no .mtl.
  hf::Mesh plain;
  plain.V = m.V;
  plain.F = m.F;
  hf::write_obj(dir / "plain.obj", plain);
  hf::ObjResult p = hf::read_obj(dir / "plain.obj");
  CHECK(p.mtllib.empty());
  CHECK(p.mesh.V == m.V);
  CHECK(p.mesh.F == m.F);
  CHECK_FALSE(p.mesh.has_uv());
  CHECK_FALSE(std::filesystem::exists(dir / "plain.mtl"));
}

TEST_CASE("obj: read_mtl_map_kd skips texture options and resolves against the .mtl folder",
          "[obj]") {
  hf::test::TempDir dir("mtl");
  dir.write("a.mtl",
            "newmtl x\nKd 1 1 1\n  map_Kd -o 0 0 0 -s 1 1 1 -clamp on tex\\skin 1.png\r\n");
  CHECK(hf::read_mtl_map_kd(dir / "a.mtl") == dir / "tex/skin 1.png");
  dir.write("b.mtl", "newmtl x\nKd 1 1 1\n");
  CHECK(hf::read_mtl_map_kd(dir / "b.mtl").empty());
  CHECK_THROWS_WITH(hf::read_mtl_map_kd(dir / "missing.mtl"), Contains("missing.mtl"));
  CHECK_THROWS_WITH(hf::read_obj(dir / "missing.obj"), Contains("missing.obj"));
}
