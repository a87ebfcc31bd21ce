// Multi-camera texture fusion (model/ingest/fusion.h) from the simulated
// frontal rig (model/ingest/rig_sim.h), on the analytic head of fixture.h.
#include "model/ingest/fusion.h"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/ingest/image_ops.h"
#include "model/ingest/rig_sim.h"
#include "tests/model/ingest/fixture.h"

using namespace hf;
using namespace hf::ingest;

namespace {

struct RigScene {
  test_ingest::TestHead head;
  std::vector<SimCamera> rig;
  std::vector<Camera> cameras;
  std::vector<cv::Mat> images;
};

RigScene make_scene(int cameras) {
  RigScene s;
  s.head = test_ingest::make_test_head(256, 80, 130, 3.4f, true);
  RigOptions ro;
  ro.cameras = cameras;
  ro.image_size = {480, 480};
  s.rig = frontal_rig(Eigen::Vector3f(0, 0, 40), ro);
  for (const auto& c : s.rig) {
    s.cameras.push_back(c.camera);
    s.images.push_back(render_camera(s.head.mesh, s.head.texture, c));
  }
  return s;
}

Mesh untextured(const Mesh& m) {
  Mesh u;
  u.V = m.V;
  u.F = m.F;
  return u;
}

// How much more (grey levels, 0..255) the error (fused - truth, signed, per
// channel) steps between neighbouring texels whose best camera differs than
// between other neighbours: about 0 when the transitions between cameras do
// not show; a seam one can see is a step of a few grey levels.
double seam_step(const FusedFrame& f, const cv::Mat& truth) {
  const int W = f.texture.cols, H = f.texture.rows;
  cv::Mat best(H, W, CV_32SC1, cv::Scalar(-1));
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      float bw = 0;
      for (size_t c = 0; c < f.weights.size(); ++c)
        if (f.weights[c].at<float>(y, x) > bw) {
          bw = f.weights[c].at<float>(y, x);
          best.at<int>(y, x) = static_cast<int>(c);
        }
    }
  cv::Mat e;
  cv::subtract(f.texture, truth, e, cv::noArray(), CV_32FC3);
  double ss = 0, so = 0;
  long ns = 0, no = 0;
  for (int y = 0; y < H - 1; ++y)
    for (int x = 0; x < W - 1; ++x) {
      const int b = best.at<int>(y, x);
      if (b < 0) continue;
      for (int k = 0; k < 2; ++k) {
        const int yy = y + k, xx = x + 1 - k;
        const int o = best.at<int>(yy, xx);
        if (o < 0) continue;
        const cv::Vec3f d = e.at<cv::Vec3f>(y, x) - e.at<cv::Vec3f>(yy, xx);
        const double step = (std::abs(d[0]) + std::abs(d[1]) + std::abs(d[2])) / 3.0;
        if (o != b) {
          ss += step;
          ++ns;
        } else {
          so += step;
          ++no;
        }
      }
    }
  REQUIRE(ns > 50);
  return ss / ns - so / no;
}

}  // namespace

TEST_CASE("fusion: three cameras give the true cylindrical texture where they see the skin",
          "[ingest][fusion]") {
  const RigScene s = make_scene(3);
  const FusedFrame f =
      fuse_cameras(untextured(s.head.mesh), s.cameras, s.images, s.head.cylinder, {256, 256});
  // The rig sees most of the front: the mesh spans +-97 deg, the cameras +-40 deg.
  const double seen = cv::countNonZero(f.seen) / double(cv::countNonZero(f.covered));
  INFO("seen " << seen << " of the covered texels");
  CHECK(seen > 0.75);
  CHECK(cv::countNonZero(f.seen & ~f.covered) == 0);
  const double db = psnr(f.texture, s.head.texture, f.seen);
  INFO("fused PSNR " << db << " dB");
  CHECK(db >= 30.0);
  // Gains undo the simulated exposure differences, relative to the reference camera.
  REQUIRE(f.reference == 1);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k) {
      INFO("camera " << c << " channel " << k);
      CHECK(f.gains[c][k] * s.rig[c].gain[k] == Approx(1.0).epsilon(0.02));
    }
  // No visible seam: the error along best-camera transitions is like elsewhere.
  const double step = seam_step(f, s.head.texture);
  INFO("seam step " << step << " grey levels");
  CHECK(step < 0.75);

  // The picture for docs/fusion.png: truth | fused | best camera per texel.
  cv::Mat cams(256, 256, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Vec3b colours[3] = {{60, 60, 220}, {60, 200, 60}, {220, 80, 60}};
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) {
      float bw = 0;
      for (int c = 0; c < 3; ++c)
        if (f.weights[c].at<float>(y, x) > bw) {
          bw = f.weights[c].at<float>(y, x);
          cams.at<cv::Vec3b>(y, x) = colours[c] * (0.4 + 0.6 * bw);
        }
    }
  cv::Mat strip, inputs;
  cv::hconcat(std::vector<cv::Mat>{s.head.texture, f.texture, cams}, strip);
  std::vector<cv::Mat> small;
  for (const auto& img : s.images) {
    cv::Mat r;
    cv::resize(img, r, {256, 256}, 0, 0, cv::INTER_AREA);
    small.push_back(r);
  }
  cv::hconcat(small, inputs);
  cv::Mat pic;
  cv::vconcat(inputs, strip, pic);
  write_image_atomic(std::filesystem::path(HEIGHTFACE_TEST_TMP) / "ingest" / "fusion.png", pic);
}

TEST_CASE("fusion: colour balance and multi-band blending are what hide the seams",
          "[ingest][fusion]") {
  const RigScene s = make_scene(3);
  const Mesh m = untextured(s.head.mesh);
  const FusedFrame good = fuse_cameras(m, s.cameras, s.images, s.head.cylinder, {256, 256});
  FusionOptions naive;
  naive.balance = ColourBalance::None;
  naive.blend = Blend::BestCamera;
  const FusedFrame raw = fuse_cameras(m, s.cameras, s.images, s.head.cylinder, {256, 256}, naive);
  const double db_good = psnr(good.texture, s.head.texture, good.seen);
  const double db_raw = psnr(raw.texture, s.head.texture, raw.seen);
  const double seam_good = seam_step(good, s.head.texture),
               seam_raw = seam_step(raw, s.head.texture);
  INFO("balanced + multi-band " << db_good << " dB, seam step " << seam_good
                                << "; unbalanced best camera " << db_raw << " dB, seam step "
                                << seam_raw);
  CHECK(db_good > db_raw + 3.0);
  // Without balance the transitions between cameras show as a step.
  CHECK(seam_raw > 3.0);
  CHECK(seam_good < 0.75);
  // Balance alone, with a hard switch, still leaves a little step; averaging
  // blurs nothing here (exact calibration) and shows no step either.
  naive.balance = ColourBalance::GainPerChannel;
  const FusedFrame hard = fuse_cameras(m, s.cameras, s.images, s.head.cylinder, {256, 256}, naive);
  CHECK(seam_step(hard, s.head.texture) < seam_raw);
  naive.blend = Blend::WeightedAverage;
  const FusedFrame avg = fuse_cameras(m, s.cameras, s.images, s.head.cylinder, {256, 256}, naive);
  CHECK(psnr(avg.texture, s.head.texture, avg.seen) >= 30.0);
}

TEST_CASE("fusion: an occluded camera does not paint the surface behind the occluder",
          "[ingest][fusion]") {
  // A small plate (z = 60) hangs in front of a large one (z = 20); a camera on
  // the axis sees the far plate only around the near one.
  Mesh m;
  m.V.resize(8, 3);
  m.V << -60, -60, 20, 60, -60, 20, 60, 60, 20, -60, 60, 20,  //
      -15, -15, 60, 15, -15, 60, 15, 15, 60, -15, 15, 60;
  m.F.resize(4, 3);
  m.F << 0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7;
  // A camera off to the side: the near plate's shadow falls on a part of the
  // far plate that the cylindrical map does show (x in about [-30, -13] mm).
  SimCamera cam;
  cam.camera.name = "side";
  cam.camera.image_size = {200, 200};
  cam.camera.K << 300, 0, 99.5, 0, 300, 99.5, 0, 0, 1;
  const Eigen::Vector3d C(150, 0, 500), target(0, 0, 20), down(0, -1, 0);
  const Eigen::Vector3d zc = (target - C).normalized();
  const Eigen::Vector3d yc = (down - down.dot(zc) * zc).normalized();
  cam.camera.R.row(0) = yc.cross(zc).transpose();
  cam.camera.R.row(1) = yc.transpose();
  cam.camera.R.row(2) = zc.transpose();
  cam.camera.t = -cam.camera.R * C;
  // Near plate red, far plate green in the image.
  const CameraRaster r = rasterise_camera(m, cam.camera);
  cv::Mat img(200, 200, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x) {
      const int f = r.face.at<int>(y, x);
      if (f >= 2)
        img.at<cv::Vec3b>(y, x) = {0, 0, 255};
      else if (f >= 0)
        img.at<cv::Vec3b>(y, x) = {0, 255, 0};
    }
  Cylinder cyl;
  cyl.cz = -200;  // axis well behind, so both plates map to the front of the cylinder
  cyl.y0 = -80;
  cyl.y1 = 80;
  FusionOptions o;
  o.fill = HoleFill::None;
  o.border_px = 1;
  o.silhouette_px = 1;
  const FusedFrame f = fuse_cameras(m, {cam.camera}, {img}, cyl, {256, 128}, o);
  // No texel may take the near plate's red while lying on the far plate, and
  // the near plate's texels are red.
  int wrong = 0, near_red = 0, shadow = 0, shadow_seen = 0, far_green = 0;
  const CylindricalRaster cr = rasterise_cylindrical(m, cyl, {256, 128});
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 256; ++x) {
      const int face = cr.face.at<int>(y, x);
      if (face < 0 || !f.seen.at<uchar>(y, x)) continue;
      const cv::Vec3b c = f.texture.at<cv::Vec3b>(y, x);
      if (face < 2 && c[2] > 128) ++wrong;
      if (face >= 2 && c[2] > 200) ++near_red;
      if (face < 2 && c[1] > 200) ++far_green;
    }
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 256; ++x) {
      const int face = cr.face.at<int>(y, x);
      if (face < 0 || face >= 2) continue;
      const Eigen::Vector3f p = surface_point(m, cr, x, y);
      if (p.x() > -27 && p.x() < -16 && std::abs(p.y()) < 12) {
        ++shadow;
        shadow_seen += f.seen.at<uchar>(y, x) != 0;
      }
    }
  CHECK(shadow > 10);
  CHECK(shadow_seen == 0);
  CHECK(wrong == 0);
  CHECK(near_red > 40);
  CHECK(far_green > 1000);
}

TEST_CASE("fusion: rejects images that do not match their calibration", "[ingest][fusion]") {
  Camera c;
  c.name = "left";
  c.image_size = {64, 48};
  Mesh m;
  CHECK_THROWS_WITH(fuse_cameras(m, {c}, {cv::Mat(10, 10, CV_8UC3)}, Cylinder{}, {32, 32}),
                    Catch::Contains("left") && Catch::Contains("64x48"));
  CHECK_THROWS_AS(fuse_cameras(m, {c}, {}, Cylinder{}, {32, 32}), hf::Error);
}
