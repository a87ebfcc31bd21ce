// Scan folders end to end: a cylindrical folder rewritten as its atlas and
// camera variants (model/ingest/rig_sim.h), read back by ScanFolder and
// converted to cylindrical again (model/ingest/convert.h).
#include <catch2/catch.hpp>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/ingest/cameras.h"
#include "model/ingest/convert.h"
#include "model/ingest/cylindrical.h"
#include "model/ingest/image_ops.h"
#include "model/ingest/layout.h"
#include "model/ingest/rig_sim.h"
#include "model/scan/mesh_io.h"
#include "model/scan/scan_folder.h"
#include "tests/model/ingest/fixture.h"

using namespace hf;
using namespace hf::ingest;
namespace fs = std::filesystem;

namespace {

fs::path tmp(const std::string& name) { return fs::path(HEIGHTFACE_TEST_TMP) / "ingest" / name; }

// Compares a converted folder with the truth: texture PSNR over the covered
// texels of every frame (minimum), landmarks (max px error), mask agreement.
struct Agreement {
  double min_psnr = 1e9;
  float landmark_px = 0;
  double mask_iou = 0;
};

Agreement compare(const fs::path& converted, const fs::path& original) {
  Agreement a;
  const ScanFolder out(converted), in(original);
  REQUIRE(out.info().projection == TextureProjection::Cylindrical);
  REQUIRE(out.num_frames() == in.num_frames());
  for (int i = 0; i < out.num_frames(); ++i) {
    const Frame f = out.read_frame(i);
    const Frame t = in.read_frame(i);
    const CylindricalRaster r =
        rasterise_cylindrical(f.mesh, out.info().cylinder, f.texture.size());
    a.min_psnr = std::min(a.min_psnr, psnr(f.texture, t.texture, r.covered()));
  }
  REQUIRE(out.landmarks());
  for (size_t k = 0; k < in.landmarks()->landmarks.size(); ++k)
    a.landmark_px = std::max(
        a.landmark_px, (out.landmarks()->landmarks[k].px - in.landmarks()->landmarks[k].px).norm());
  const cv::Mat mo = out.read_mask(), mi = in.read_mask();
  a.mask_iou = double(cv::countNonZero(mo & mi)) / cv::countNonZero(mo | mi);
  return a;
}

void copy_folder(const fs::path& from, const fs::path& to) {
  fs::remove_all(to);
  fs::copy(from, to, fs::copy_options::recursive);
}

}  // namespace

TEST_CASE("folders: the atlas variant converts back to the cylindrical folder",
          "[ingest][folders]") {
  const fs::path orig = tmp("folder_cyl"), var = tmp("folder_atlas"),
                 back = tmp("folder_atlas_back");
  test_ingest::write_test_folder(orig, 2, 256);
  copy_folder(orig, var);
  VariantOptions vo;
  vo.variant = ScanVariant::Atlas;
  vo.atlas_size = 512;
  const VariantSummary vs = rewrite_scan_variant(var, vo);
  CHECK(vs.frames == 2);
  CHECK(vs.min_charts >= 3);
  {
    const ScanFolder scan(var);
    CHECK(scan.info().projection == TextureProjection::Atlas);
    CHECK(scan.texture_size() == cv::Size(512, 512));
    CHECK(fs::exists(var / "ground_truth" / "frame_0001_cylindrical.png"));
    const cv::Mat gt = cv::imread((var / "ground_truth" / "frame_0000_cylindrical.png").string());
    CHECK(psnr(gt, ScanFolder(orig).read_texture(0)) == std::numeric_limits<double>::infinity());
    CHECK(scan.landmarks()->image_width == 512);
  }
  const IngestSummary is = convert_to_cylindrical(var, back);
  CHECK(is.frames == 2);
  CHECK(is.texture_size == cv::Size(512, 512));
  IngestOptions o;
  o.texture_size = cv::Size(256, 256);
  convert_to_cylindrical(var, back, o);
  const Agreement a = compare(back, orig);
  INFO("atlas folder: PSNR " << a.min_psnr << " dB, landmarks " << a.landmark_px << " px, mask IoU "
                             << a.mask_iou);
  CHECK(a.min_psnr >= 35.0);
  CHECK(a.landmark_px < 0.05f);
  CHECK(a.mask_iou > 0.9);
  CHECK_THROWS_WITH(convert_to_cylindrical(orig, back), Catch::Contains("already cylindrical"));
}

TEST_CASE("folders: the camera variant fuses back to the cylindrical folder", "[ingest][folders]") {
  const fs::path orig = tmp("folder_cyl3"), var = tmp("folder_cams"),
                 back = tmp("folder_cams_back");
  test_ingest::write_test_folder(orig, 2, 256);
  copy_folder(orig, var);
  VariantOptions vo;
  vo.variant = ScanVariant::Cameras;
  vo.rig.cameras = 3;
  vo.rig.image_size = {400, 400};
  const VariantSummary vs = rewrite_scan_variant(var, vo);
  CHECK(vs.cameras == 3);
  {
    const ScanFolder scan(var);
    CHECK(scan.info().projection == TextureProjection::Cameras);
    CHECK(scan.texture_size() == cv::Size(256, 256));
    CHECK(read_cameras_json(var / "cameras.json").size() == 3);
    CHECK(fs::exists(var / "frame_0001_cam2.png"));
    CHECK_FALSE(fs::exists(var / "frame_0000.png"));
    const Frame f = scan.read_frame(0);
    CHECK(f.texture.empty());
    CHECK_THROWS_WITH(scan.read_texture(0), Catch::Contains("heightface-cli ingest"));
  }
  const IngestSummary is = convert_to_cylindrical(var, back);
  CHECK(is.mean_seen > 0.9);
  const Agreement a = compare(back, orig);
  INFO("camera folder: PSNR " << a.min_psnr << " dB, landmarks " << a.landmark_px
                              << " px, mask IoU " << a.mask_iou);
  CHECK(a.min_psnr >= 30.0);
  CHECK(a.landmark_px == 0.f);
  CHECK(a.mask_iou == 1.0);

  // A missing camera image names the file.
  fs::remove(var / "frame_0001_cam1.png");
  CHECK_THROWS_WITH(convert_to_cylindrical(var, back), Catch::Contains("frame_0001_cam1.png"));
}

TEST_CASE("folders: PLY frames with per-face texcoords flow through the atlas path",
          "[ingest][folders][ply]") {
  const fs::path orig = tmp("folder_cyl_ply"), var = tmp("folder_atlas_ply"),
                 back = tmp("folder_atlas_ply_back");
  test_ingest::write_test_folder(orig, 1, 256);
  copy_folder(orig, var);
  VariantOptions vo;
  vo.atlas_size = 512;
  rewrite_scan_variant(var, vo);
  // The scanner wrote PLY (MeshLab's per-face texcoord lists) instead of OBJ.
  const Mesh m = read_obj(var / "frame_0000.obj").mesh;
  fs::remove(var / "frame_0000.obj");
  fs::remove(var / "frame_0000.mtl");
  write_ply(var / "frame_0000.ply", m, PlyFormat::BinaryLittleEndian);
  IngestOptions o;
  o.texture_size = cv::Size(256, 256);
  convert_to_cylindrical(var, back, o);
  const Agreement a = compare(back, orig);
  INFO("PLY atlas folder: PSNR " << a.min_psnr << " dB");
  CHECK(a.min_psnr >= 35.0);
}

TEST_CASE("folders: PLY frames with per-vertex u v flow through the atlas path",
          "[ingest][folders][ply]") {
  const fs::path dir = tmp("folder_ply_vertex_uv");
  fs::remove_all(dir);
  // One chart: the frontal orthographic projection as per-vertex u v.
  const auto head = test_ingest::make_test_head(256, 50, 80, 2.4f, false);
  Mesh atlas = head.mesh;
  atlas.UV.resize(atlas.V.rows(), 2);
  for (int i = 0; i < atlas.V.rows(); ++i)
    atlas.UV.row(i) << 0.05f + 0.9f * (atlas.V(i, 0) + 100.f) / 200.f,
        0.05f + 0.9f * (atlas.V(i, 1) + 110.f) / 220.f;
  atlas.FUV = atlas.F;
  const cv::Mat atlas_tex = transfer_image(head.mesh, head.texture, true, atlas, {512, 512});
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex " + std::to_string(atlas.V.rows()) +
      "\nproperty float x\nproperty float y\nproperty float z\nproperty float u\nproperty float v\n"
      "element face " +
      std::to_string(atlas.F.rows()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < atlas.V.rows(); ++i)
    ply += std::to_string(atlas.V(i, 0)) + " " + std::to_string(atlas.V(i, 1)) + " " +
           std::to_string(atlas.V(i, 2)) + " " + std::to_string(atlas.UV(i, 0)) + " " +
           std::to_string(atlas.UV(i, 1)) + "\n";
  for (int f = 0; f < atlas.F.rows(); ++f)
    ply += "3 " + std::to_string(atlas.F(f, 0)) + " " + std::to_string(atlas.F(f, 1)) + " " +
           std::to_string(atlas.F(f, 2)) + "\n";
  write_file_atomic(dir / "frame_0000.ply", ply);
  write_image_atomic(dir / "frame_0000.png", atlas_tex);
  write_file_atomic(dir / "sequence.json",
                    R"({"texture_projection": "atlas", "cylinder": {"y_range": [-110, 110]}})");
  const ScanFolder scan(dir);
  Frame f = scan.read_frame(0);
  REQUIRE(f.mesh.has_uv());
  to_cylindrical(f, scan.info(), {256, 256});
  // Where the frontal projection is not too foreshortened (within +-50 deg).
  cv::Mat mask = rasterise_cylindrical(f.mesh, scan.info().cylinder, {256, 256}).covered();
  mask.colRange(0, 128 - 36).setTo(0);
  mask.colRange(128 + 36, 256).setTo(0);
  const double db = psnr(f.texture, head.texture, mask);
  INFO("PLY per-vertex uv: PSNR " << db << " dB over " << cv::countNonZero(mask) << " texels");
  CHECK(db >= 35.0);
}
