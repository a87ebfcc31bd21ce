#pragma once
// The base head of the synthetic scanner: the LeePerrySmith scan loaded from
// its glTF, welded, converted to millimetres (y up, facing +z, the cylinder
// axis x = 0, z = 0 through the head), cropped to what a frontal three-camera
// rig sees, with the anatomy the performance and the skin need.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "model/core/cylinder.h"
#include "model/core/mesh.h"

namespace hf::synth {

// A point of the rest surface: triangle and barycentric coordinates. It keeps
// its material identity under any deformation of the vertices.
struct SurfacePoint {
  int tri = -1;
  Eigen::Vector3f bary = Eigen::Vector3f(1.f / 3, 1.f / 3, 1.f / 3);
};

// A polyline in the rest head's frontal (x, y) plane, mm.
using Polyline2 = std::vector<Eigen::Vector2f>;

// Anatomy of the rest head, mm. "left"/"right" are the subject's: left is +x.
struct Anatomy {
  Polyline2 lip_line;                 // mouth corner (right, -x) to mouth corner (left, +x)
  std::array<Polyline2, 2> eye_slit;  // [right, left], inner to outer corner
  std::array<Polyline2, 2> brow;      // [right, left], inner to outer end
  Eigen::Vector2f mouth_center{0, 0};
  float mouth_half_width = 20.f;
  Eigen::Vector3f nose_tip{0, 0, 0};
  float chin_y = -55.f;                    // pogonion height
  Eigen::Vector2f jaw_axis_yz{5.f, -5.f};  // the jaw's hinge: the line y, z = these, along x
};

// Named features, in the order they appear in landmarks.json and points.json.
// A feature is a material point, or (`between` set) the midpoint of two:
// a mouth corner is the commissure, where the upper and the lower lip meet,
// so it is the midpoint of the upper lip's and the lower lip's corner points
// and moves with both lips when the jaw opens (a material point of either
// lip would stay on that lip and leave the corner).
struct NamedFeature {
  std::string name;
  SurfacePoint where;
  std::optional<SurfacePoint> between;  // the second point of a midpoint feature
};

enum class TriangleKind : std::uint8_t { Skin = 0, InnerMouth = 1 };

struct Head {
  MatX3f V;                        // #V x 3 rest positions, mm
  MatX3f N;                        // #V x 3 rest unit normals
  MatX3i F;                        // #F x 3 triangles, counter-clockwise seen from outside
  std::vector<TriangleKind> kind;  // #F; InnerMouth triangles are rendered, never scanned
  std::vector<float> jaw_side;     // #V: 1 below the lip line (moves with the jaw), 0 above
  Anatomy anatomy;
  std::vector<NamedFeature> features;
  Cylinder cylinder;  // axis and y range of the sequence's textures

  Eigen::Vector3f point(const SurfacePoint& s) const {
    return s.bary[0] * V.row(F(s.tri, 0)).transpose() + s.bary[1] * V.row(F(s.tri, 1)).transpose() +
           s.bary[2] * V.row(F(s.tri, 2)).transpose();
  }
};

// Loads the glb (empty path: assets/LeePerrySmith.glb). Throws hf::Error when
// the file is missing or holds no triangle mesh.
Head load_head(const std::filesystem::path& glb);

// Front-most surface point of the rest head's skin along the ray (x, y, +inf) -> -z.
SurfacePoint snap_frontal(const Head& head, float x, float y);
// The same restricted to skin triangles all of whose vertices lie on one side
// of the lip line (jaw_side == side: 0 upper lip, 1 lower lip); tri = -1
// when there is none there.
SurfacePoint snap_frontal_on_side(const Head& head, float x, float y, float side);

// Distance from p to a polyline in the plane, and the signed side (+ left of travel).
float polyline_distance(const Polyline2& line, const Eigen::Vector2f& p);
// Height of a polyline (monotone in x) at x; clamped at the ends.
float polyline_y_at(const Polyline2& line, float x);

}  // namespace hf::synth
