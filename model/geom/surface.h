#pragma once
// Small geometric helpers shared by the geometry stage: the coarse mesh's
// interpolated surface (base point and normal at a barycentric position;
// vertex normals: hf::vertex_normals in model/core/mesh.h), and bilinear sampling of float images
// in the pixel convention of encoded_frame.h.
#include <opencv2/core.hpp>
#include <vector>

#include "model/geom/encoded_frame.h"

namespace hf::geom {

// The ray directions of the coarse mesh (along which heights are measured and
// regenerated) as a fixed weighted sum of its unnormalised face normals
// (b-a) x (c-a): N_v = normalise(sum_k weight[k] n_triangle[k]) over the
// entries k with vertex[k] = v. With smoothing 0 these are the area-weighted
// vertex normals (weight 1 on each incident face); each further step replaces
// a vertex's weights by the mean of its own and its edge neighbours' mean
// (N <- (N + mean_neighbours N) / 2), which spreads them over one more ring,
// so neighbouring rays turn less between vertices and cross farther out. The
// weights depend on the triangles only (the GPU renderer uploads them once and
// sums the same entries). Entries sorted by vertex, then triangle; weights
// below 1e-4 of a vertex's largest are dropped.
struct NormalStencil {
  std::vector<int> vertex, triangle;
  std::vector<float> weight;
};
NormalStencil ray_normal_stencil(const MatX3i& triangles, int num_landmarks, int smoothing);

// The ray directions of one frame's coarse mesh (#L x 3 unit, zero for a
// vertex on no face): the stencil of topology.ray_smoothing applied to shape3d.
MatX3f ray_normals(const CoarseTopology& topology, const MatX3f& shape3d);
MatX3f ray_normals(const NormalStencil& stencil, const MatX3i& triangles, const MatX3f& shape3d);

// The coarse mesh of one frame, ready for interpolation: its landmarks in 3D
// (mm), their ray directions (ray_normals) and where the rays start.
struct CoarseSurface {
  const MatX3i* triangles = nullptr;  // the topology's triangles (not owned)
  MatX3f V;                           // #L x 3 mm
  MatX3f N;                           // #L x 3 unit normals
  RayBase base = RayBase::Linear;     // the topology's ray_base
};

// The point at barycentrics b = (w, u, v) of the PN triangle (Vlachos et al.
// 2001) with corners P[k] and unit normals N[k]: the cubic Bezier patch whose
// edge control points are the corners' thirds projected onto the corners'
// tangent planes. Each edge's curve depends on that edge's corners and
// normals only, so neighbouring patches meet without a gap; at b = corner it
// is that corner. shaders/face_displace.vert.glsl computes the same.
inline Eigen::Vector3f pn_triangle_point(const Eigen::Vector3f P[3], const Eigen::Vector3f N[3],
                                         const Eigen::Vector3f& b) {
  // Control point next to corner i on the edge toward corner j.
  auto edge = [&](int i, int j) {
    return (2.0f * P[i] + P[j] - (P[j] - P[i]).dot(N[i]) * N[i]) / 3.0f;
  };
  const Eigen::Vector3f b01 = edge(0, 1), b10 = edge(1, 0), b12 = edge(1, 2), b21 = edge(2, 1),
                        b20 = edge(2, 0), b02 = edge(0, 2);
  const Eigen::Vector3f e = (b01 + b10 + b12 + b21 + b20 + b02) / 6.0f;
  const Eigen::Vector3f centre = e + 0.5f * (e - (P[0] + P[1] + P[2]) / 3.0f);
  const float w = b[0], u = b[1], v = b[2];
  return P[0] * (w * w * w) + P[1] * (u * u * u) + P[2] * (v * v * v) +
         3.0f * (b01 * (w * w * u) + b10 * (w * u * u) + b02 * (w * w * v) + b12 * (u * u * v) +
                 b20 * (w * v * v) + b21 * (u * v * v)) +
         6.0f * (w * u * v) * centre;
}
CoarseSurface make_coarse_surface(const CoarseTopology& topology, const MatX3f& shape3d);

// Base point and the normalised interpolated normal of coarse triangle t at
// barycentrics b (paper section 3.2): the base is sum_k b_k V_k (Linear) or
// the PN triangle's point there (PnTriangles).
inline void base_and_normal(const CoarseSurface& s, int t, const Eigen::Vector3f& b,
                            Eigen::Vector3f& base, Eigen::Vector3f& normal) {
  const auto& T = *s.triangles;
  if (s.base == RayBase::PnTriangles) {
    const Eigen::Vector3f P[3] = {s.V.row(T(t, 0)).transpose(), s.V.row(T(t, 1)).transpose(),
                                  s.V.row(T(t, 2)).transpose()};
    const Eigen::Vector3f N[3] = {s.N.row(T(t, 0)).transpose(), s.N.row(T(t, 1)).transpose(),
                                  s.N.row(T(t, 2)).transpose()};
    base = pn_triangle_point(P, N, b);
  } else {
    base = b[0] * s.V.row(T(t, 0)).transpose() + b[1] * s.V.row(T(t, 1)).transpose() +
           b[2] * s.V.row(T(t, 2)).transpose();
  }
  normal = b[0] * s.N.row(T(t, 0)).transpose() + b[1] * s.N.row(T(t, 1)).transpose() +
           b[2] * s.N.row(T(t, 2)).transpose();
  float n = normal.norm();
  if (n > 0) normal /= n;
}

// Bilinear sample of a CV_32FC1 image at continuous pixel position (x, y)
// (texel centres at +0.5), clamped to the border (like GL_CLAMP_TO_EDGE).
float sample_bilinear(const cv::Mat& image, float x, float y);

// Average ratio of 3D coarse edge length (mm) to its mean-shape image length
// (texels): the scale of the mean-shape image on the face, in mm per texel.
float mm_per_texel(const CoarseTopology& topology, const MatX3f& shape3d);

// The same per image axis (x, y), for an image filled per axis
// (Placement::Fill): least squares of |edge_3d|^2 = (sx dx)^2 + (sy dy)^2 over
// the coarse edges. Falls back to the isotropic value when ill-conditioned.
Eigen::Vector2f mm_per_texel_xy(const CoarseTopology& topology, const MatX3f& shape3d);

}  // namespace hf::geom
