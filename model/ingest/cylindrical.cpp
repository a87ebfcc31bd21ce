#include "model/ingest/cylindrical.h"

#include <cmath>
#include <vector>

#include "model/ingest/image_ops.h"

namespace hf::ingest {

Mesh with_cylindrical_uv(const Mesh& mesh, const Cylinder& cylinder) {
  Mesh out;
  out.V = mesh.V;
  out.F = mesh.F;
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  std::vector<Eigen::Vector2f> uv(nv);
  for (int i = 0; i < nv; ++i) uv[i] = cylinder.uv(mesh.V.row(i).transpose());
  out.FUV = mesh.F;
  for (int f = 0; f < nf; ++f) {
    float lo = 2.f, hi = -2.f;
    for (int k = 0; k < 3; ++k) {
      const float u = uv[mesh.F(f, k)].x();
      lo = std::min(lo, u);
      hi = std::max(hi, u);
    }
    if (hi - lo <= 0.5f) continue;
    // Straddles the seam: move the corners on the u < 0.5 side past u = 1.
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2f t = uv[mesh.F(f, k)];
      if (t.x() < 0.5f) {
        out.FUV(f, k) = static_cast<int>(uv.size());
        uv.push_back({t.x() + 1.f, t.y()});
      }
    }
  }
  out.UV.resize(static_cast<Eigen::Index>(uv.size()), 2);
  for (size_t i = 0; i < uv.size(); ++i)
    out.UV.row(static_cast<Eigen::Index>(i)) = uv[i].transpose();
  return out;
}

CylindricalRaster rasterise_cylindrical(const Mesh& mesh, const Cylinder& cylinder, cv::Size size) {
  CV_Assert(size.width > 0 && size.height > 0);
  const Mesh cyl = with_cylindrical_uv(mesh, cylinder);
  CylindricalRaster r;
  r.face = cv::Mat(size, CV_32SC1, cv::Scalar(-1));
  r.bary = cv::Mat(size, CV_32FC3, cv::Scalar(0, 0, 0));
  r.radius = cv::Mat(size, CV_32FC1, cv::Scalar(-1));
  const int W = size.width, H = size.height;
  std::vector<float> rad(mesh.num_vertices());
  for (int i = 0; i < mesh.num_vertices(); ++i)
    rad[i] = std::hypot(mesh.V(i, 0) - cylinder.cx, mesh.V(i, 2) - cylinder.cz);

  for (int f = 0; f < cyl.num_faces(); ++f) {
    Eigen::Vector2f p[3];
    float rc[3];
    bool past_seam = false;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2f t = cyl.UV.row(cyl.FUV(f, k)).transpose();
      p[k] = uv_to_pixel(t, W, H);
      rc[k] = rad[cyl.F(f, k)];
      past_seam |= t.x() > 1.f;
    }
    auto draw = [&](float dx) {
      const Eigen::Vector2f o(dx, 0.f);
      rasterise_triangle(p[0] + o, p[1] + o, p[2] + o, W, H,
                         [&](int x, int y, float b0, float b1, float b2) {
                           const float rr = b0 * rc[0] + b1 * rc[1] + b2 * rc[2];
                           float& best = r.radius.at<float>(y, x);
                           if (rr <= best) return;
                           best = rr;
                           r.face.at<int>(y, x) = f;
                           r.bary.at<cv::Vec3f>(y, x) = cv::Vec3f(b0, b1, b2);
                         });
    };
    draw(0.f);
    if (past_seam) draw(-static_cast<float>(W));
  }
  return r;
}

Eigen::Vector3f surface_point(const Mesh& mesh, const CylindricalRaster& raster, int x, int y) {
  const int f = raster.face.at<int>(y, x);
  const cv::Vec3f b = raster.bary.at<cv::Vec3f>(y, x);
  Eigen::Vector3f p = Eigen::Vector3f::Zero();
  for (int k = 0; k < 3; ++k) p += b[k] * mesh.V.row(mesh.F(f, k)).transpose();
  return p;
}

}  // namespace hf::ingest
