#include "model/ingest/fusion.h"

#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "model/core/error.h"
#include "model/ingest/cylindrical.h"
#include "model/ingest/image_ops.h"

namespace hf::ingest {

namespace {

// Distance (px) of every pixel to the nearest pixel that is off the surface
// or on a depth discontinuity.
cv::Mat edge_distance(const cv::Mat& depth, float jump_mm) {
  cv::Mat interior(depth.size(), CV_8UC1, cv::Scalar(255));
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const float d = depth.at<float>(y, x);
      bool edge = !std::isfinite(d);
      const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
      for (int k = 0; k < 4 && !edge; ++k) {
        if (nx[k] < 0 || ny[k] < 0 || nx[k] >= depth.cols || ny[k] >= depth.rows) continue;
        const float e = depth.at<float>(ny[k], nx[k]);
        edge = !std::isfinite(e) || std::abs(e - d) > jump_mm;
      }
      if (edge) interior.at<uchar>(y, x) = 0;
    }
  cv::Mat dist;
  cv::distanceTransform(interior, dist, cv::DIST_L2, 3);
  return dist;
}

std::vector<cv::Mat> laplacian_pyramid(const cv::Mat& img, int levels) {
  std::vector<cv::Mat> g{img};
  for (int l = 1; l < levels; ++l) {
    cv::Mat d;
    cv::pyrDown(g.back(), d);
    g.push_back(d);
  }
  std::vector<cv::Mat> lap(levels);
  for (int l = 0; l + 1 < levels; ++l) {
    cv::Mat up;
    cv::pyrUp(g[l + 1], up, g[l].size());
    lap[l] = g[l] - up;
  }
  lap[levels - 1] = g[levels - 1];
  return lap;
}

std::vector<cv::Mat> gaussian_pyramid(const cv::Mat& img, int levels) {
  std::vector<cv::Mat> g{img};
  for (int l = 1; l < levels; ++l) {
    cv::Mat d;
    cv::pyrDown(g.back(), d);
    g.push_back(d);
  }
  return g;
}

}  // namespace

FusedFrame fuse_cameras(const Mesh& mesh, const std::vector<Camera>& cameras,
                        const std::vector<cv::Mat>& images, const Cylinder& cylinder, cv::Size size,
                        const FusionOptions& opt, const Progress& progress) {
  if (cameras.empty()) throw Error("texture fusion needs at least one camera");
  if (images.size() != cameras.size())
    throw Error("texture fusion got " + std::to_string(images.size()) + " images for " +
                std::to_string(cameras.size()) + " cameras");
  for (size_t i = 0; i < cameras.size(); ++i)
    if (images[i].type() != CV_8UC3 || images[i].size() != cameras[i].image_size)
      throw Error("camera \"" + cameras[i].name + "\": its image is not an 8-bit colour image of " +
                  std::to_string(cameras[i].image_size.width) + "x" +
                  std::to_string(cameras[i].image_size.height) + " px as calibrated");
  const int K = static_cast<int>(cameras.size());
  const int W = size.width, H = size.height;

  FusedFrame out;
  const CylindricalRaster raster = rasterise_cylindrical(mesh, cylinder, size);
  out.mesh = with_cylindrical_uv(mesh, cylinder);
  out.covered = raster.covered();
  const MatX3f N = vertex_normals(mesh);

  // Surface point and normal of every covered texel.
  cv::Mat P(size, CV_32FC3, cv::Scalar(0, 0, 0)), Nt(size, CV_32FC3, cv::Scalar(0, 0, 0));
  tbb::parallel_for(0, H, [&](int y) {
    for (int x = 0; x < W; ++x) {
      const int f = raster.face.at<int>(y, x);
      if (f < 0) continue;
      const cv::Vec3f b = raster.bary.at<cv::Vec3f>(y, x);
      Eigen::Vector3f p = Eigen::Vector3f::Zero(), n = Eigen::Vector3f::Zero();
      for (int k = 0; k < 3; ++k) {
        p += b[k] * mesh.V.row(mesh.F(f, k)).transpose();
        n += b[k] * N.row(mesh.F(f, k)).transpose();
      }
      n.normalize();
      P.at<cv::Vec3f>(y, x) = cv::Vec3f(p.x(), p.y(), p.z());
      Nt.at<cv::Vec3f>(y, x) = cv::Vec3f(n.x(), n.y(), n.z());
    }
  });

  // Each camera's reprojection and weight.
  std::vector<cv::Mat> I(K);
  out.weights.resize(K);
  for (int c = 0; c < K; ++c) {
    progress.step("fusing camera images", 0.8 * c / K);
    const Camera& cam = cameras[c];
    const CameraRaster cr = rasterise_camera(mesh, cam);
    const cv::Mat dist = edge_distance(cr.depth, opt.depth_edge_mm);
    const Eigen::Vector3d C = cam.centre();
    const int iw = cam.image_size.width, ih = cam.image_size.height;
    I[c] = cv::Mat(size, CV_32FC3, cv::Scalar(0, 0, 0));
    out.weights[c] = cv::Mat(size, CV_32FC1, cv::Scalar(0));
    tbb::parallel_for(0, H, [&](int y) {
      for (int x = 0; x < W; ++x) {
        if (raster.face.at<int>(y, x) < 0) continue;
        const cv::Vec3f pv = P.at<cv::Vec3f>(y, x), nv = Nt.at<cv::Vec3f>(y, x);
        const Eigen::Vector3d p(pv[0], pv[1], pv[2]);
        double z = 0;
        const Eigen::Vector2d q = cam.project(p, &z);
        if (!(z > 1.0) || !(q.x() >= 0 && q.y() >= 0 && q.x() <= iw - 1 && q.y() <= ih - 1))
          continue;
        const int qx = static_cast<int>(std::lround(q.x())),
                  qy = static_cast<int>(std::lround(q.y()));
        const float d = cr.depth.at<float>(qy, qx);
        if (!(z <= d + opt.depth_tolerance_mm + 0.005 * z)) continue;  // occluded
        const Eigen::Vector3d view = (C - p).normalized();
        const double cosv = std::abs(view.dot(Eigen::Vector3d(nv[0], nv[1], nv[2])));
        const double wa = std::pow(std::clamp((cosv - opt.min_cos) / (1.0 - opt.min_cos), 0.0, 1.0),
                                   opt.angle_power);
        const double border = std::min({q.x(), q.y(), iw - 1 - q.x(), ih - 1 - q.y()});
        const double wb = std::clamp(border / opt.border_px, 0.0, 1.0);
        const double ws = std::clamp(double(dist.at<float>(qy, qx)) / opt.silhouette_px, 0.0, 1.0);
        const float w = static_cast<float>(wa * wb * ws);
        if (w <= 0) continue;
        out.weights[c].at<float>(y, x) = w;
        const Eigen::Vector3f col = sample_bilinear(images[c], static_cast<float>(q.x() + 0.5),
                                                    static_cast<float>(q.y() + 0.5)) /
                                    255.f;
        I[c].at<cv::Vec3f>(y, x) = cv::Vec3f(col[0], col[1], col[2]);
      }
    });
  }

  out.seen = cv::Mat(size, CV_8UC1, cv::Scalar(0));
  std::vector<double> total(K, 0.0);
  for (int c = 0; c < K; ++c) {
    out.seen |= out.weights[c] > 0;
    total[c] = cv::sum(out.weights[c])[0];
  }
  out.reference = static_cast<int>(std::max_element(total.begin(), total.end()) - total.begin());
  for (int c = 0; c < K; ++c)
    if (cameras[c].colour_reference) out.reference = c;

  // Gain compensation: log g_a + log mean_a(overlap ab) = log g_b + log mean_b(overlap ab).
  out.gains.assign(K, Eigen::Vector3f::Ones());
  if (opt.balance == ColourBalance::GainPerChannel && K > 1) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(K, K);
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(K, 3);
    double nmax = 0;
    for (int a = 0; a < K; ++a)
      for (int b = a + 1; b < K; ++b) {
        double n = 0;
        Eigen::Vector3d sa = Eigen::Vector3d::Zero(), sb = Eigen::Vector3d::Zero();
        for (int y = 0; y < H; ++y)
          for (int x = 0; x < W; ++x) {
            const float m =
                std::min(out.weights[a].at<float>(y, x), out.weights[b].at<float>(y, x));
            if (m <= 0) continue;
            const cv::Vec3f ia = I[a].at<cv::Vec3f>(y, x), ib = I[b].at<cv::Vec3f>(y, x);
            n += m;
            for (int k = 0; k < 3; ++k) {
              sa[k] += m * ia[k];
              sb[k] += m * ib[k];
            }
          }
        if (n <= 0 || sa.minCoeff() <= 0 || sb.minCoeff() <= 0) continue;
        nmax = std::max(nmax, n);
        for (int k = 0; k < 3; ++k) {
          const double delta = std::log(sa[k] / sb[k]);
          B(a, k) -= n * delta;
          B(b, k) += n * delta;
        }
        A(a, a) += n;
        A(b, b) += n;
        A(a, b) -= n;
        A(b, a) -= n;
      }
    // Cameras that overlap no other keep unit gain (weak prior); the
    // reference is pinned at 1.
    for (int c = 0; c < K; ++c) A(c, c) += 1e-6 * std::max(nmax, 1.0);
    A(out.reference, out.reference) += 1e9 * std::max(nmax, 1.0);
    const Eigen::MatrixXd L = A.ldlt().solve(B);
    for (int c = 0; c < K; ++c)
      for (int k = 0; k < 3; ++k) out.gains[c][k] = static_cast<float>(std::exp(L(c, k)));
    for (int c = 0; c < K; ++c)
      I[c] = I[c].mul(
          cv::Mat(size, CV_32FC3, cv::Scalar(out.gains[c][0], out.gains[c][1], out.gains[c][2])));
  }
  progress.step("fusing camera images", 0.85);

  cv::Mat fused(size, CV_32FC3, cv::Scalar(0, 0, 0));
  if (opt.blend == Blend::WeightedAverage) {
    cv::Mat wsum(size, CV_32FC1, cv::Scalar(0));
    for (int c = 0; c < K; ++c) {
      cv::Mat w3;
      cv::merge(std::vector<cv::Mat>{out.weights[c], out.weights[c], out.weights[c]}, w3);
      fused += I[c].mul(w3);
      wsum += out.weights[c];
    }
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        if (wsum.at<float>(y, x) > 0) fused.at<cv::Vec3f>(y, x) /= wsum.at<float>(y, x);
  } else if (opt.blend == Blend::BestCamera) {
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        float bw = 0;
        for (int c = 0; c < K; ++c)
          if (out.weights[c].at<float>(y, x) > bw) {
            bw = out.weights[c].at<float>(y, x);
            fused.at<cv::Vec3f>(y, x) = I[c].at<cv::Vec3f>(y, x);
          }
      }
  } else {
    int levels = std::max(1, opt.levels);
    while (levels > 1 && (std::min(W, H) >> (levels - 1)) < 8) --levels;
    // Winner-takes-all masks, slightly softened.
    std::vector<cv::Mat> mask(K);
    for (int c = 0; c < K; ++c) mask[c] = cv::Mat(size, CV_32FC1, cv::Scalar(0));
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        int best = -1;
        float bw = 0;
        for (int c = 0; c < K; ++c)
          if (out.weights[c].at<float>(y, x) > bw) {
            bw = out.weights[c].at<float>(y, x);
            best = c;
          }
        if (best >= 0) mask[best].at<float>(y, x) = 1.f;
      }
    std::vector<cv::Mat> num(levels), den(levels);
    for (int c = 0; c < K; ++c) {
      // Where this camera sees nothing its bands must still be plausible, so
      // extend its reprojection smoothly before building the pyramid.
      cv::Mat ext = I[c].clone();
      fill_push_pull(ext, out.weights[c] > 0);
      cv::Mat m0;
      cv::GaussianBlur(mask[c], m0, cv::Size(5, 5), 1.0);
      const auto lap = laplacian_pyramid(ext, levels);
      const auto gm = gaussian_pyramid(m0, levels);
      for (int l = 0; l < levels; ++l) {
        cv::Mat m3;
        cv::merge(std::vector<cv::Mat>{gm[l], gm[l], gm[l]}, m3);
        if (num[l].empty()) {
          num[l] = cv::Mat::zeros(lap[l].size(), CV_32FC3);
          den[l] = cv::Mat::zeros(lap[l].size(), CV_32FC1);
        }
        num[l] += lap[l].mul(m3);
        den[l] += gm[l];
      }
    }
    std::vector<cv::Mat> band(levels);
    for (int l = 0; l < levels; ++l) {
      band[l] = cv::Mat::zeros(num[l].size(), CV_32FC3);
      for (int y = 0; y < band[l].rows; ++y)
        for (int x = 0; x < band[l].cols; ++x) {
          const float d = den[l].at<float>(y, x);
          if (d > 1e-6f) band[l].at<cv::Vec3f>(y, x) = num[l].at<cv::Vec3f>(y, x) / d;
        }
    }
    fused = band[levels - 1];
    for (int l = levels - 2; l >= 0; --l) {
      cv::Mat up;
      cv::pyrUp(fused, up, band[l].size());
      fused = up + band[l];
    }
  }
  fused.convertTo(out.texture, CV_8UC3, 255.0);
  out.texture.setTo(cv::Scalar(0, 0, 0), out.seen == 0);
  if (opt.fill == HoleFill::PushPull) fill_push_pull(out.texture, out.seen);
  progress.step("fusing camera images", 1.0);
  return out;
}

}  // namespace hf::ingest
