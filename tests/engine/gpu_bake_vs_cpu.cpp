// The GPU height baking against geom's CPU reference (Embree, rays along the
// interpolated normals): how far apart they are, and that it is the ray
// direction that separates them (docs/gpu-baking.md).
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "engine/gpu/bake.h"
#include "gl_fixture.h"
#include "model/geom/coarse.h"
#include "model/geom/height.h"
#include "model/geom/surface.h"
#include "test_face.h"

using namespace hf;

namespace {

// A sphere of radius 60 mm with smooth bumps (+-1.5 mm), seg x seg/2 quads.
Mesh bumpy_sphere(int seg) {
  Mesh m;
  const int rings = seg / 2;
  m.V.resize((rings + 1) * seg, 3);
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i < seg; ++i) {
      const float th = float(M_PI) * j / rings, ph = 2 * float(M_PI) * i / seg;
      const Eigen::Vector3f d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                              std::cos(th));
      const float r = 60.0f + 1.5f * std::sin(9 * d.x()) * std::cos(7 * d.y());
      m.V.row(j * seg + i) = r * d;
    }
  std::vector<Eigen::Vector3i> f;
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < seg; ++i) {
      const int a = j * seg + i, b = j * seg + (i + 1) % seg, c = a + seg, d = b + seg;
      f.push_back({a, c, b});
      f.push_back({b, c, d});
    }
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t k = 0; k < f.size(); ++k) m.F.row(static_cast<Eigen::Index>(k)) = f[k].transpose();
  return m;
}

struct Diff {
  double rms = 0, max = 0;
  int n = 0;
};

}  // namespace

TEST_CASE("gpu baking vs CPU: agree where normals are parallel, differ by the normals' spread",
          "[gpu][bake][cpu]") {
  test::gl();
  const int R = 128;
  std::vector<double> rms;
  for (int n : {4, 7}) {  // coarse grid n x n: bigger triangles = more normal spread
    const engine::FaceData d = test::make_test_face(R, n, 0);
    geom::CoarseTopology topo = test::topology_of(d);
    // The paper's vertex normals: what the GPU bake approximates with flat
    // per-triangle rays (the smoothed ray directions differ more: 0.152 mm
    // rms, 0.67 mm max here).
    topo.ray_smoothing = 0;
    topo.ray_base = geom::RayBase::Linear;  // and rays from the flat triangles
    const geom::TexelMap tm = geom::build_texel_map(topo);
    MatX3f shape(d.num_landmarks(), 3);
    for (int i = 0; i < d.num_landmarks(); ++i) {
      const glm::vec3 p = glm::normalize(d.mean_shape[i]) * 59.0f;
      shape.row(i) << p.x, p.y, p.z;
    }
    const Mesh scan = bumpy_sphere(200);
    const geom::HeightImage cpu = geom::bake_heights(scan, topo, tm, shape);
    engine::HeightBaker baker(R);
    baker.set_scan(scan);
    const engine::GpuHeightImage gpu = baker.bake(topo, tm, shape);
    Diff all;
    for (int y = 0; y < R; ++y)
      for (int x = 0; x < R; ++x) {
        if (tm.triangle.at<int>(y, x) < 0 || cpu.missing.at<uchar>(y, x) ||
            gpu.missing.at<uchar>(y, x))
          continue;
        const double e = gpu.height.at<float>(y, x) - cpu.height.at<float>(y, x);
        all.rms += e * e;
        all.max = std::max(all.max, std::abs(e));
        ++all.n;
      }
    all.rms = std::sqrt(all.rms / std::max(all.n, 1));
    // The spread of the coarse normals: the angle between a triangle's face
    // normal and its corners' interpolated normals.
    const geom::CoarseSurface cs = geom::make_coarse_surface(topo, shape);
    double max_angle = 0;
    for (Eigen::Index t = 0; t < topo.triangles.rows(); ++t) {
      const Eigen::Vector3f a = shape.row(topo.triangles(t, 0)),
                            b = shape.row(topo.triangles(t, 1)),
                            c = shape.row(topo.triangles(t, 2));
      const Eigen::Vector3f fn = (b - a).cross(c - a).normalized();
      for (int k = 0; k < 3; ++k)
        max_angle =
            std::max(max_angle,
                     std::acos(std::clamp<double>(fn.dot(cs.N.row(topo.triangles(t, k))), -1, 1)));
    }
    std::printf(
        "gpu vs cpu baking, %dx%d coarse grid (max normal spread %.1f deg): RMS %.4f mm, max %.4f "
        "mm over %d texels\n",
        n, n, max_angle * 180 / M_PI, all.rms, all.max, all.n);
    CHECK(all.n > R * R / 3);
    // Same surface, different ray directions: the difference is a fraction of
    // the 1.5 mm bumps and grows with the normals' spread.
    CHECK(all.rms < 0.15);
    CHECK(all.max < 0.5);
    rms.push_back(all.rms);
  }
  CHECK(rms[0] > 2 * rms[1]);  // coarser mesh, wider normal spread, larger difference
}
