#pragma once
// A scan frame's triangle mesh, as read from disk. Topology is the frame's
// own: nothing is shared between frames.
#include <Eigen/Core>

namespace hf {

using MatX3f = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatX2f = Eigen::Matrix<float, Eigen::Dynamic, 2, Eigen::RowMajor>;
using MatX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

// Triangle mesh with per-corner texture coordinates (libigl's V/F/TC/FTC).
//   V   #V x 3  positions in millimetres, y up, subject looking toward +z
//   UV  #T x 2  texture coordinates, OBJ convention (v = 0 is the bottom row)
//   F   #F x 3  triangle corners, indices into V
//   FUV #F x 3  the same corners' indices into UV (empty when UV is empty)
struct Mesh {
  MatX3f V;
  MatX2f UV;
  MatX3i F;
  MatX3i FUV;

  int num_vertices() const { return static_cast<int>(V.rows()); }
  int num_faces() const { return static_cast<int>(F.rows()); }
  bool has_uv() const { return UV.rows() > 0 && FUV.rows() == F.rows(); }
};

// Area-weighted per-vertex normals (libigl per_vertex_normals, AREA): the sum
// of the unnormalised face normals (b - a) x (c - a) around each vertex, then
// normalised. V #V x 3, F #F x 3 (counter-clockwise seen from outside: the
// normals point outward); returns #V x 3. The one rule for a degenerate
// vertex (on no face, or only on faces of zero area, or a non-finite sum):
// its row is zero, so callers can tell it has no normal (a barycentric blend
// of normals then ignores it; glTF, which needs unit normals, substitutes +z).
MatX3f vertex_normals(const MatX3f& V, const MatX3i& F);
// The same for mesh.V and mesh.F.
MatX3f vertex_normals(const Mesh& mesh);

}  // namespace hf
