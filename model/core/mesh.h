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

}  // namespace hf
