#include "model/ingest/atlas.h"

#include <tbb/parallel_for.h>

#include "model/core/error.h"
#include "model/ingest/cylindrical.h"
#include "model/ingest/image_ops.h"

namespace hf::ingest {

void check_atlas_input(const Mesh& mesh, const cv::Mat& atlas_texture) {
  if (!mesh.has_uv())
    throw Error(
        "the mesh has no texture coordinates, so its atlas texture cannot be "
        "reprojected; give every face vt indices, or mark the sequence "
        "\"texture_projection\": \"cylindrical\"");
  if (atlas_texture.empty() || atlas_texture.type() != CV_8UC3)
    throw Error("the atlas texture is empty or not an 8-bit colour image");
}

CylindricalFrame reproject_atlas(const Mesh& mesh, const cv::Mat& atlas_texture,
                                 const Cylinder& cylinder, cv::Size size,
                                 const AtlasOptions& options) {
  check_atlas_input(mesh, atlas_texture);
  const CylindricalRaster raster = rasterise_cylindrical(mesh, cylinder, size);
  CylindricalFrame out;
  out.mesh = with_cylindrical_uv(mesh, cylinder);
  out.texture = cv::Mat(size, CV_8UC3, cv::Scalar(0, 0, 0));
  out.covered = raster.covered();
  const int Wa = atlas_texture.cols, Ha = atlas_texture.rows;
  tbb::parallel_for(0, size.height, [&](int y) {
    for (int x = 0; x < size.width; ++x) {
      const int f = raster.face.at<int>(y, x);
      if (f < 0) continue;
      const cv::Vec3f b = raster.bary.at<cv::Vec3f>(y, x);
      Eigen::Vector2f uv = Eigen::Vector2f::Zero();
      for (int k = 0; k < 3; ++k) uv += b[k] * mesh.UV.row(mesh.FUV(f, k)).transpose();
      const Eigen::Vector2f px = uv_to_pixel(uv, Wa, Ha);
      const Eigen::Vector3f c = sample_bilinear(atlas_texture, px.x(), px.y());
      out.texture.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                    cv::saturate_cast<uchar>(c[2]));
    }
  });
  if (options.fill == HoleFill::PushPull) fill_push_pull(out.texture, out.covered);
  return out;
}

void to_cylindrical(Frame& frame, const SequenceInfo& info, cv::Size size,
                    const AtlasOptions& options) {
  if (info.projection != TextureProjection::Atlas) return;
  if (size.empty()) size = frame.texture.size();
  try {
    CylindricalFrame c = reproject_atlas(frame.mesh, frame.texture, info.cylinder, size, options);
    frame.mesh = std::move(c.mesh);
    frame.texture = std::move(c.texture);
  } catch (const Error& e) {
    throw Error(frame.files.mesh.string() + " (frame " + std::to_string(frame.index) +
                ", texture " + frame.files.texture.string() + "): " + e.what());
  }
}

}  // namespace hf::ingest
