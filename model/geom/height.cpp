#include "model/geom/height.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>
#include <string>

#include "model/core/error.h"
#include "model/geom/surface.h"

namespace hf::geom {

struct ScanRayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  MatX3f V;  // copies for the closest-point callback
  MatX3i F;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

ScanRayCaster::ScanRayCaster(const Mesh& scan) : impl_(std::make_unique<Impl>()) {
  const Eigen::Index nv = scan.V.rows(), nf = scan.F.rows();
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      if (scan.F(f, k) < 0 || scan.F(f, k) >= nv)
        throw Error("height baking: face " + std::to_string(f) + " of the scan indexes vertex " +
                    std::to_string(scan.F(f, k)) + " of " + std::to_string(nv) +
                    "; the mesh is corrupt, re-export it.");
  impl_->V = scan.V;
  impl_->F = scan.F;
  impl_->device = rtcNewDevice("threads=0");
  if (!impl_->device) throw Error("height baking: Embree could not create a device.");
  impl_->scene = rtcNewScene(impl_->device);
  // Robust: rays through shared edges and vertices must not slip between triangles.
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  if (nf > 0) {
    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                           RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                           static_cast<size_t>(nv)));
    for (Eigen::Index i = 0; i < nv; ++i)
      for (int k = 0; k < 3; ++k) vb[3 * i + k] = scan.V(i, k);
    auto* ib = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), static_cast<size_t>(nf)));
    for (Eigen::Index f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) ib[3 * f + k] = static_cast<unsigned>(scan.F(f, k));
    rtcCommitGeometry(geom);
    rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(impl_->scene);
}

ScanRayCaster::~ScanRayCaster() = default;
ScanRayCaster::ScanRayCaster(ScanRayCaster&&) noexcept = default;
ScanRayCaster& ScanRayCaster::operator=(ScanRayCaster&&) noexcept = default;

float ScanRayCaster::cast(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float max_t) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = o.x();
  rh.ray.org_y = o.y();
  rh.ray.org_z = o.z();
  rh.ray.dir_x = d.x();
  rh.ray.dir_y = d.y();
  rh.ray.dir_z = d.z();
  rh.ray.tnear = 0.f;
  rh.ray.tfar = max_t;
  rh.ray.time = 0.f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1.f : rh.ray.tfar;
}

float ScanRayCaster::signed_hit(const Eigen::Vector3f& base, const Eigen::Vector3f& n,
                                float bound) const {
  const float up = cast(base, n, bound);
  // The inward ray only needs to beat the outward hit to matter.
  const float down = cast(base, -n, up >= 0 ? up : bound);
  if (down >= 0 && (up < 0 || down < up)) return -down;
  if (up >= 0) return up;
  return std::numeric_limits<float>::quiet_NaN();
}

namespace {

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
Eigen::Vector3f closest_on_triangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                    const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const float denom = 1.f / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

struct ClosestQuery {
  const MatX3f* V;
  const MatX3i* F;
  Eigen::Vector3f p;
  Eigen::Vector3f best;
  float dist;
};

bool closest_callback(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<ClosestQuery*>(args->userPtr);
  const unsigned f = args->primID;
  const auto& F = *q->F;
  const auto& V = *q->V;
  Eigen::Vector3f c = closest_on_triangle(q->p, V.row(F(f, 0)).transpose(),
                                          V.row(F(f, 1)).transpose(), V.row(F(f, 2)).transpose());
  const float d = (c - q->p).norm();
  if (d < q->dist) {
    q->dist = d;
    q->best = c;
    args->query->radius = d;
    return true;
  }
  return false;
}

}  // namespace

float ScanRayCaster::distance(const Eigen::Vector3f& p, float max_dist,
                              Eigen::Vector3f* closest) const {
  RTCPointQuery query;
  query.x = p.x();
  query.y = p.y();
  query.z = p.z();
  query.time = 0.f;
  query.radius = max_dist;
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  ClosestQuery q{&impl_->V, &impl_->F, p, p, std::numeric_limits<float>::infinity()};
  rtcPointQuery(impl_->scene, &query, &ctx, closest_callback, &q);
  if (closest && std::isfinite(q.dist)) *closest = q.best;
  return q.dist <= max_dist ? q.dist : std::numeric_limits<float>::infinity();
}

HeightImage bake_heights(const ScanRayCaster& scan, const CoarseTopology& topology,
                         const TexelMap& texel_map, const MatX3f& shape3d,
                         const HeightOptions& options, const Progress& progress) {
  if (shape3d.rows() != topology.num_landmarks())
    throw Error("height baking: the frame has " + std::to_string(shape3d.rows()) +
                " lifted landmarks, the topology " + std::to_string(topology.num_landmarks()) +
                ".");
  const int R = texel_map.triangle.rows, C = texel_map.triangle.cols;
  const CoarseSurface surf = make_coarse_surface(topology, shape3d);
  HeightImage out;
  out.height = cv::Mat(R, C, CV_32FC1, cv::Scalar(0));
  out.missing = cv::Mat(R, C, CV_8UC1, cv::Scalar(0));
  const int chunk = 32;
  for (int r0 = 0; r0 < R; r0 += chunk) {
    progress.step("height image", static_cast<double>(r0) / R);
    tbb::parallel_for(
        tbb::blocked_range<int>(r0, std::min(R, r0 + chunk)),
        [&](const tbb::blocked_range<int>& rows) {
          for (int i = rows.begin(); i < rows.end(); ++i) {
            const int* tri = texel_map.triangle.ptr<int>(i);
            const cv::Vec3f* bar = texel_map.barycentric.ptr<cv::Vec3f>(i);
            float* h = out.height.ptr<float>(i);
            uint8_t* miss = out.missing.ptr<uint8_t>(i);
            for (int j = 0; j < C; ++j) {
              if (tri[j] < 0) continue;
              Eigen::Vector3f base, n;
              base_and_normal(surf, tri[j], {bar[j][0], bar[j][1], bar[j][2]}, base, n);
              float v = scan.signed_hit(base, n, options.bound_mm);
              if (std::isnan(v))
                miss[j] = 255;
              else
                h[j] = v;
            }
          }
        });
  }
  progress.step("height image", 1.0);
  return out;
}

HeightImage bake_heights(const Mesh& scan, const CoarseTopology& topology,
                         const TexelMap& texel_map, const MatX3f& shape3d,
                         const HeightOptions& options, const Progress& progress) {
  return bake_heights(ScanRayCaster(scan), topology, texel_map, shape3d, options, progress);
}

cv::Mat rebuild_points(const CoarseTopology& topology, const TexelMap& texel_map,
                       const MatX3f& shape3d, const cv::Mat& height, const cv::Mat& missing) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int R = texel_map.triangle.rows, C = texel_map.triangle.cols;
  const CoarseSurface surf = make_coarse_surface(topology, shape3d);
  cv::Mat out(R, C, CV_32FC3, cv::Scalar(nan, nan, nan));
  tbb::parallel_for(0, R, [&](int i) {
    const int* tri = texel_map.triangle.ptr<int>(i);
    const cv::Vec3f* bar = texel_map.barycentric.ptr<cv::Vec3f>(i);
    const float* h = height.ptr<float>(i);
    const uint8_t* miss = missing.empty() ? nullptr : missing.ptr<uint8_t>(i);
    cv::Vec3f* o = out.ptr<cv::Vec3f>(i);
    for (int j = 0; j < C; ++j) {
      if (tri[j] < 0 || (miss && miss[j])) continue;
      Eigen::Vector3f base, n;
      base_and_normal(surf, tri[j], {bar[j][0], bar[j][1], bar[j][2]}, base, n);
      Eigen::Vector3f p = base + h[j] * n;
      o[j] = cv::Vec3f(p.x(), p.y(), p.z());
    }
  });
  return out;
}

}  // namespace hf::geom
