#include "model/ingest/convert.h"

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/ingest/cameras.h"
#include "model/ingest/cylindrical.h"
#include "model/ingest/layout.h"
#include "model/scan/landmarks.h"
#include "model/scan/mesh_io.h"

namespace hf::ingest {
namespace fs = std::filesystem;
using nlohmann::json;

// How far off the surface (texels) a landmark may be and still be carried.
constexpr float kLandmarkReachPx = 12.f;

IngestSummary convert_to_cylindrical(const fs::path& scan_dir, const fs::path& out_dir,
                                     const IngestOptions& options, const Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const ScanFolder scan(scan_dir);
  const SequenceInfo& info = scan.info();
  if (info.projection == TextureProjection::Cylindrical)
    throw Error(scan_dir.string() +
                ": the folder is already cylindrical (sequence.json "
                "\"texture_projection\"); run the pipeline on it directly");
  if (fs::exists(out_dir) && fs::equivalent(out_dir, scan_dir))
    throw Error(out_dir.string() + ": write the converted folder somewhere else than the input");
  IngestSummary sum;
  sum.from = info.projection;
  const bool cams = info.projection == TextureProjection::Cameras;
  cv::Size size = options.texture_size;
  if (size.empty()) size = cams ? fused_texture_size(scan_dir) : scan.texture_size();
  sum.texture_size = size;
  std::vector<Camera> cameras;
  if (cams) {
    const fs::path cj = scan_dir / "cameras.json";
    if (!fs::exists(cj))
      throw Error(cj.string() +
                  ": a \"cameras\" scan folder needs its rig's calibration in "
                  "cameras.json (see docs/scan-format-cameras.md)");
    cameras = read_cameras_json(cj);
  }

  Mesh first_atlas, first_cyl;
  for (int i = 0; i < scan.num_frames(); ++i) {
    progress.step("ingesting frames", double(i) / scan.num_frames());
    Frame fr = scan.read_frame(i);
    Mesh mesh;
    cv::Mat texture;
    try {
      if (cams) {
        const std::vector<cv::Mat> images = read_camera_images(fr.files.mesh, cameras);
        FusedFrame f = fuse_cameras(fr.mesh, cameras, images, info.cylinder, size, options.fusion);
        sum.mean_seen +=
            cv::countNonZero(f.seen) / std::max(1.0, double(cv::countNonZero(f.covered)));
        mesh = std::move(f.mesh);
        texture = std::move(f.texture);
      } else {
        CylindricalFrame c =
            reproject_atlas(fr.mesh, fr.texture, info.cylinder, size, options.atlas);
        mesh = std::move(c.mesh);
        texture = std::move(c.texture);
      }
    } catch (const Cancelled&) {
      throw;
    } catch (const Error& e) {
      throw Error(in_frame(fr, e.what()));
    }
    if (i == 0) {
      first_atlas = fr.mesh;
      first_cyl = mesh;
    }
    char stem_buf[32];
    std::snprintf(stem_buf, sizeof stem_buf, "frame_%04d", i);
    const std::string stem = stem_buf;
    write_image_atomic(out_dir / (stem + ".png"), texture);
    write_obj(out_dir / (stem + ".obj"), mesh, stem + ".png");
    ++sum.frames;
  }

  // sequence.json: the input's, now cylindrical, with the cylinder spelled out.
  json seq = json::object();
  if (fs::exists(scan_dir / "sequence.json"))
    seq = json::parse(read_file(scan_dir / "sequence.json"));
  seq["texture_projection"] = "cylindrical";
  seq.erase("texture_size");
  seq["cylinder"] = {{"center", {info.cylinder.cx, info.cylinder.cz}},
                     {"y_range", {info.cylinder.y0, info.cylinder.y1}}};
  write_file_atomic(out_dir / "sequence.json", seq.dump(2) + "\n");

  if (scan.landmarks()) {
    LandmarkSet lm = *scan.landmarks();
    if (!cams) {
      const cv::Size atlas_size = scan.texture_size();
      for (Landmark& l : lm.landmarks) {
        // A landmark at the edge of a hole (eye corners) may sit just off the surface.
        const auto where =
            locate_uv(first_atlas, pixel_to_uv(l.px, atlas_size.width, atlas_size.height),
                      kLandmarkReachPx / atlas_size.width);
        if (!where)
          throw Error((scan_dir / "landmarks.json").string() + ": landmark \"" + l.name +
                      "\" at (" + std::to_string(l.px.x()) + ", " + std::to_string(l.px.y()) +
                      ") lies on no triangle of frame 0's atlas; move it onto the face");
        Eigen::Vector2f uv = uv_at(first_cyl, *where);
        uv.x() -= std::floor(uv.x());
        l.px = uv_to_pixel(uv, size.width, size.height);
      }
    }
    lm.image_width = size.width;
    lm.image_height = size.height;
    write_landmarks_json(out_dir / "landmarks.json", lm);
    sum.landmarks = static_cast<int>(lm.landmarks.size());
  }
  if (cv::Mat mask = scan.read_mask(); !mask.empty()) {
    if (!cams) {
      mask = transfer_image(first_atlas, mask, false, first_cyl, size);
      mask = mask >= 128;
      mask_holes(mask, rasterise_cylindrical(first_cyl, info.cylinder, size).covered());
    }
    write_image_atomic(out_dir / "mask.png", mask);
    sum.mask = true;
  }
  if (fs::is_directory(scan_dir / "ground_truth")) {
    for (const auto& e : fs::directory_iterator(scan_dir / "ground_truth")) {
      if (!e.is_regular_file()) continue;
      write_file_atomic(out_dir / "ground_truth" / e.path().filename(), read_file(e.path()));
    }
  }
  if (cams && sum.frames > 0) sum.mean_seen /= sum.frames;
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.step("ingesting frames", 1.0);
  return sum;
}

}  // namespace hf::ingest
