#include "model/geom/height_process.h"

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "model/geom/coarse.h"
#include "tests/model/geom/fixtures.h"

using namespace hf;
using namespace hf::geom;

namespace {

TexelMap disc_texel_map(int R) {
  TopologyOptions opt;
  opt.image_size = R;
  MatX2f px = test::jittered_disc(100, 25, 5, 41).array() + 150.f;
  return build_texel_map(triangulate_mean_shape(px, opt));
}

cv::Mat linear_field(int R) {
  cv::Mat h(R, R, CV_32FC1);
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < R; ++j) h.at<float>(i, j) = 0.02f * j - 0.013f * i + 1.5f;
  return h;
}

}  // namespace

TEST_CASE("height processing: a hole in a linear field is filled exactly",
          "[geom][height_process]") {
  const int R = 128;
  cv::Mat truth = linear_field(R);
  cv::Mat hole(R, R, CV_8UC1, cv::Scalar(0));
  cv::circle(hole, {60, 70}, 18, cv::Scalar(255), cv::FILLED);
  cv::rectangle(hole, cv::Rect(10, 10, 30, 6), cv::Scalar(255), cv::FILLED);
  cv::Mat h = truth.clone();
  h.setTo(0, hole);
  harmonic_fill(h, hole);
  double err = cv::norm(h, truth, cv::NORM_INF, hole);
  CHECK(err < 0.01);
  CHECK(cv::norm(h, truth, cv::NORM_INF, ~hole) == 0.0);  // known texels untouched
}

TEST_CASE("height map: fills a hole by inpainting and fills the outside for sampling",
          "[geom][height_process]") {
  const int R = 128;
  TexelMap map = disc_texel_map(R);
  cv::Mat inside = map.triangle >= 0;
  cv::Mat truth = linear_field(R);
  cv::Mat raw = truth.clone();
  raw.setTo(0, ~inside);
  cv::Mat missing(R, R, CV_8UC1, cv::Scalar(0));
  cv::circle(missing, {64, 64}, 12, cv::Scalar(255), cv::FILLED);
  missing &= inside;
  raw.setTo(0, missing);
  cv::Mat out = process_height(raw, missing, map);
  CHECK(cv::norm(out, truth, cv::NORM_INF, missing) < 0.02);
  CHECK(cv::norm(out, truth, cv::NORM_INF, inside & ~missing) == 0.0);
  // Outside, the harmonic extension stays within the border's values, never 0.
  double lo, hi;
  cv::minMaxLoc(out, &lo, &hi, nullptr, nullptr, ~inside);
  double tlo, thi;
  cv::minMaxLoc(truth, &tlo, &thi, nullptr, nullptr, inside);
  CHECK(lo >= tlo - 1e-3);
  CHECK(hi <= thi + 1e-3);

  HeightProcessOptions keep_outside;
  keep_outside.fill_outside = false;
  cv::Mat zero_out = process_height(raw, missing, map, keep_outside);
  CHECK(cv::countNonZero((zero_out != 0) & ~inside) == 0);
}

TEST_CASE("height processing: Gaussian and bilateral denoising reduce noise on a flat face",
          "[geom][height_process]") {
  const int R = 128;
  TexelMap map = disc_texel_map(R);
  cv::Mat inside = map.triangle >= 0;
  cv::Mat noisy(R, R, CV_32FC1);
  cv::randn(noisy, 0.0, 0.2);
  noisy.setTo(0, ~inside);
  cv::Mat none(R, R, CV_8UC1, cv::Scalar(0));
  cv::Mat inner;
  cv::erode(inside, inner, cv::Mat(), cv::Point(-1, -1), 4);
  auto stddev = [&](const cv::Mat& h) {
    cv::Scalar m, s;
    cv::meanStdDev(h, m, s, inner);
    return s[0];
  };
  const double before = stddev(noisy);
  for (Denoise d : {Denoise::Gaussian, Denoise::Bilateral}) {
    HeightProcessOptions o;
    o.denoise = d;
    o.gaussian_sigma_px = 1.5f;
    o.bilateral_sigma_mm = 1.0f;
    CHECK(stddev(process_height(noisy, none, map, o)) < 0.5 * before);
  }
  // A 2 mm step survives the bilateral filter but not the Gaussian.
  cv::Mat step = noisy * 0.1;
  step.colRange(64, R) += 2.0f;
  step.setTo(0, ~inside);
  HeightProcessOptions bil;
  bil.denoise = Denoise::Bilateral;
  bil.bilateral_sigma_mm = 0.5f;
  cv::Mat b = process_height(step, none, map, bil);
  CHECK(b.at<float>(64, 62) < 0.3f);
  CHECK(b.at<float>(64, 65) > 1.7f);
}

TEST_CASE("height processing: detail from the texture adds its high frequencies",
          "[geom][height_process]") {
  const int R = 128;
  TexelMap map = disc_texel_map(R);
  cv::Mat flat(R, R, CV_32FC1, cv::Scalar(0));
  cv::Mat tex(R, R, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5));
  cv::circle(tex, {64, 64}, 1, cv::Scalar(0.9, 0.9, 0.9), cv::FILLED);  // a bright fleck
  HeightProcessOptions o;
  o.detail = Detail::FromTexture;
  o.detail_gain_mm = 0.5f;
  cv::Mat h = process_height(flat, cv::Mat(), map, o, tex);
  CHECK(h.at<float>(64, 64) > 0.05f);
  CHECK(std::abs(h.at<float>(64, 40)) < 1e-4f);  // flat texture: no detail
  HeightProcessOptions off;
  CHECK(cv::countNonZero(process_height(flat, cv::Mat(), map, off, tex) != 0) == 0);
}
