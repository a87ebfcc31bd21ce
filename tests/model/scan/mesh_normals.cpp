// hf::vertex_normals, the one area-weighted vertex-normal kernel (fusion, the
// coarse surface, the generator, glTF): weights and the degenerate rule.
#include <catch2/catch.hpp>

#include "model/core/mesh.h"

using namespace hf;

TEST_CASE("vertex normals: area weighted, zero where a vertex has no face with area",
          "[scan][normals]") {
  // Two faces sharing the edge 0-1: one in z = 0 (area 2, normal +z) and one
  // in x = 0 (area 1, normal -x); vertex 4 is on no face, vertex 5 only on a
  // face of zero area (5, 5, 0 repeated points are degenerate by position).
  Mesh m;
  m.V.resize(7, 3);
  m.V << 0, 0, 0,  //
      0, 2, 0,     //
      2, 0, 0,     //
      0, 0, 1,     //
      9, 9, 9,     //
      5, 5, 5,     //
      5, 5, 5;
  m.F.resize(3, 3);
  m.F << 0, 2, 1,  // (2,0,0) x (0,2,0) = (0,0,4): +z, twice the area 2
      0, 1, 3,     // (0,2,0) x (0,0,1) = (2,0,0): +x, twice the area 1
      5, 6, 5;
  const MatX3f N = vertex_normals(m);
  REQUIRE(N.rows() == 7);
  // Vertices 0 and 1: (2, 0, 4) normalised; 2 only +z; 3 only +x.
  const Eigen::RowVector3f shared = Eigen::RowVector3f(2, 0, 4).normalized();
  CHECK((N.row(0) - shared).norm() < 1e-6f);
  CHECK((N.row(1) - shared).norm() < 1e-6f);
  CHECK((N.row(2) - Eigen::RowVector3f(0, 0, 1)).norm() < 1e-6f);
  CHECK((N.row(3) - Eigen::RowVector3f(1, 0, 0)).norm() < 1e-6f);
  // The one rule for degenerate vertices: a zero row.
  CHECK(N.row(4).isZero(0));
  CHECK(N.row(5).isZero(0));
  CHECK(N.row(6).isZero(0));
  // The V, F overload is the same kernel.
  CHECK(vertex_normals(m.V, m.F) == N);
}
