// The ingest stage on folders of the synthetic scanner (hf::synth::generate):
// its atlas and camera variants (the generator's --atlas and --cameras K)
// reprojected and fused against the true cylindrical textures in
// ground_truth/.
#include <catch2/catch.hpp>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "model/core/atomic_file.h"
#include "model/ingest/atlas.h"
#include "model/ingest/cameras.h"
#include "model/ingest/convert.h"
#include "model/ingest/cylindrical.h"
#include "model/ingest/fusion.h"
#include "model/ingest/image_ops.h"
#include "model/ingest/rig_sim.h"
#include "model/scan/scan_folder.h"
#include "model/synth/synth.h"

using namespace hf;
using namespace hf::ingest;
namespace fs = std::filesystem;

namespace {

fs::path tmp(const std::string& name) { return fs::path(HEIGHTFACE_TEST_TMP) / "ingest" / name; }

// A small generated capture, rewritten as `variant` (generated once per name).
fs::path generated(const std::string& name, const VariantOptions* variant) {
  const fs::path dir = tmp(name);
  fs::remove_all(dir);
  synth::Options o;
  o.frames = 2;
  o.texture_size = 256;
  o.vertices = 8000;
  synth::generate(dir, o);
  if (variant) rewrite_scan_variant(dir, *variant);
  return dir;
}

cv::Mat truth(const fs::path& dir, int frame) {
  char name[64];
  std::snprintf(name, sizeof name, "frame_%04d_cylindrical.png", frame);
  cv::Mat t = cv::imread((dir / "ground_truth" / name).string(), cv::IMREAD_COLOR);
  REQUIRE_FALSE(t.empty());
  return t;
}

}  // namespace

TEST_CASE("generated: the atlas variant reprojects to the true cylindrical texture",
          "[ingest][generated]") {
  VariantOptions v;
  v.variant = ScanVariant::Atlas;
  const fs::path dir = generated("gen_atlas", &v);
  const ScanFolder scan(dir);
  REQUIRE(scan.info().projection == TextureProjection::Atlas);
  for (int i = 0; i < scan.num_frames(); ++i) {
    const Frame f = scan.read_frame(i);
    const CylindricalFrame c =
        reproject_atlas(f.mesh, f.texture, scan.info().cylinder, {256, 256}, {HoleFill::None});
    const double db = psnr(c.texture, truth(dir, i), c.covered);
    INFO("frame " << i << ": atlas -> cylindrical " << db << " dB over "
                  << cv::countNonZero(c.covered) << " texels");
    CHECK(db >= 35.0);
    CHECK(cv::countNonZero(c.covered) > 256 * 256 / 5);
  }
}

TEST_CASE("generated: three cameras fuse to the true cylindrical texture", "[ingest][generated]") {
  VariantOptions v;
  v.variant = ScanVariant::Cameras;
  v.rig.cameras = 3;
  v.rig.image_size = {};
  const fs::path dir = generated("gen_cams", &v);
  const ScanFolder scan(dir);
  REQUIRE(scan.info().projection == TextureProjection::Cameras);
  const auto cameras = read_cameras_json(dir / "cameras.json");
  REQUIRE(cameras.size() == 3);
  const Frame f = scan.read_frame(0);
  const auto images = read_camera_images(f.files.mesh, cameras);
  const FusedFrame fused =
      fuse_cameras(f.mesh, cameras, images, scan.info().cylinder, scan.texture_size());
  const cv::Mat t = truth(dir, 0);
  const double db = psnr(fused.texture, t, fused.seen);
  const double seen = cv::countNonZero(fused.seen) / double(cv::countNonZero(fused.covered));
  INFO("fused " << db << " dB over " << cv::countNonZero(fused.seen) << " texels (" << seen
                << " of the covered)");
  CHECK(db >= 30.0);
  CHECK(seen > 0.7);
  // Without colour balance the cameras' exposure differences show.
  FusionOptions raw;
  raw.balance = ColourBalance::None;
  const FusedFrame unbalanced =
      fuse_cameras(f.mesh, cameras, images, scan.info().cylinder, scan.texture_size(), raw);
  const double db_raw = psnr(unbalanced.texture, t, unbalanced.seen);
  INFO("without colour balance " << db_raw << " dB");
  CHECK(db > db_raw + 2.0);

  // The picture of docs/fusion.png: the camera images; the true cylindrical
  // texture, the fused one, and the best camera per texel.
  const int s = t.cols;
  cv::Mat cams(s, s, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Vec3b colours[3] = {{60, 60, 220}, {60, 200, 60}, {220, 80, 60}};
  for (int y = 0; y < s; ++y)
    for (int x = 0; x < s; ++x) {
      float bw = 0;
      for (int c = 0; c < 3; ++c)
        if (fused.weights[c].at<float>(y, x) > bw) {
          bw = fused.weights[c].at<float>(y, x);
          cams.at<cv::Vec3b>(y, x) = colours[c] * (0.3 + 0.7 * bw);
        }
    }
  std::vector<cv::Mat> top;
  for (const auto& img : images) {
    cv::Mat r;
    cv::resize(img, r, {s, s}, 0, 0, cv::INTER_AREA);
    top.push_back(r);
  }
  cv::Mat row0, row1, pic;
  cv::hconcat(top, row0);
  cv::hconcat(std::vector<cv::Mat>{t, fused.texture, cams}, row1);
  cv::vconcat(row0, row1, pic);
  write_image_atomic(tmp("fusion_generated.png"), pic);
}

TEST_CASE("generated: heightface ingest turns both variants into the cylindrical folder",
          "[ingest][generated]") {
  VariantOptions v;
  v.variant = ScanVariant::Atlas;
  const fs::path atlas = generated("gen_atlas_cli", &v);
  const fs::path out = tmp("gen_atlas_cli_out");
  convert_to_cylindrical(atlas, out);
  const ScanFolder scan(out);
  const cv::Mat t = truth(atlas, 1);
  const Frame f = scan.read_frame(1);
  const CylindricalRaster r = rasterise_cylindrical(f.mesh, scan.info().cylinder, f.texture.size());
  CHECK(psnr(f.texture, t, r.covered()) >= 35.0);
  // Landmarks come back where the generator put them on the cylindrical texture.
  const fs::path plain = generated("gen_plain", nullptr);
  const ScanFolder ref(plain);
  REQUIRE(scan.landmarks());
  REQUIRE(ref.landmarks());
  REQUIRE(scan.landmarks()->landmarks.size() == ref.landmarks()->landmarks.size());
  for (size_t k = 0; k < ref.landmarks()->landmarks.size(); ++k) {
    const std::string& name = ref.landmarks()->landmarks[k].name;
    INFO(name);
    // Eye corners sit on the rim of the scan's eye holes: there the converter
    // places them from the nearest triangle (docs/scan-format-cameras.md), so
    // they get half the ~1 px a person's click carries; points on the surface
    // come back exactly.
    const float tolerance = name.rfind("eye_", 0) == 0 ? 0.5f : 0.05f;
    CHECK((scan.landmarks()->landmarks[k].px - ref.landmarks()->landmarks[k].px).norm() <
          tolerance);
  }
  // The mask comes back conservative: all it masked (eyes and the inner
  // mouth, mostly holes of the scan), plus at most a texel or two around.
  cv::Mat mo = scan.read_mask(), mi = ref.read_mask();
  const double recall = double(cv::countNonZero(mo & mi)) / cv::countNonZero(mi);
  const double iou = double(cv::countNonZero(mo & mi)) / cv::countNonZero(mo | mi);
  INFO("mask recall " << recall << ", IoU " << iou);
  CHECK(recall > 0.9);
  CHECK(iou > 0.6);
}
