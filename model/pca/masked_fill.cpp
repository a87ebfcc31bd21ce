#include "model/pca/masked_fill.h"

#include "model/geom/coarse.h"
#include "model/geom/height_process.h"
#include "model/geom/surface.h"

namespace hf::pca {

namespace {

// geom::substitute_masked's fill: each region in turn, each channel alone.
void fill_regions(cv::Mat& image, const std::vector<geom::MaskRegion>& regions) {
  std::vector<cv::Mat> ch;
  cv::split(image, ch);
  for (const auto& r : regions)
    for (auto& c : ch) geom::harmonic_fill(c, r.pixels);
  cv::merge(ch, image);
}

}  // namespace

bool same_substitute_options(const geom::SubstituteOptions& a, const geom::SubstituteOptions& b) {
  return a.mouth_depth_mm == b.mouth_depth_mm && a.mouth_ramp_px == b.mouth_ramp_px &&
         a.mouth_colour == b.mouth_colour && a.eyeball_radius_mm == b.eyeball_radius_mm &&
         a.iris_fraction == b.iris_fraction && a.pupil_fraction == b.pupil_fraction &&
         a.sclera_colour == b.sclera_colour && a.iris_colour == b.iris_colour &&
         a.pupil_colour == b.pupil_colour && a.lid_shadow_px == b.lid_shadow_px &&
         a.max_slope == b.max_slope;
}

MaskedFill prepare_masked_fill(const AppearanceModel& m, const geom::SubstituteOptions& o,
                               const Progress& progress) {
  progress.step("renderer data", 0.0);
  MaskedFill out;
  const int R = m.image_size(), K = m.num_modes();
  out.mask = m.mask.empty() ? cv::Mat::zeros(R, R, CV_8UC1) : m.mask.clone();
  out.options = o;
  out.height.resize(0, K + 1);
  out.texture.resize(0, K + 1);
  out.substitute.resize(0, 5);
  if (m.mask.empty() || cv::countNonZero(m.mask) == 0) return out;
  const geom::TexelMap tm = geom::build_texel_map(m.topology);
  // The mouth and the eyes: the mask inside the face. The model's mask also
  // covers everything beyond the face's border band, which is no region of
  // the face and is left as it is (0, no substitute).
  const cv::Mat inner = m.mask & (tm.triangle >= 0);
  const std::vector<geom::MaskRegion> regions = geom::mask_regions(inner, tm);
  if (regions.empty()) return out;
  cv::Mat any = cv::Mat::zeros(R, R, CV_8UC1);
  for (const auto& r : regions) any |= r.pixels;
  for (int y = 0; y < R; ++y) {
    const uchar* p = any.ptr<uchar>(y);
    for (int x = 0; x < R; ++x)
      if (p[x]) out.texels.push_back(y * R + x);
  }
  const int T = out.num_texels();
  out.height.resize(T, K + 1);
  out.texture.resize(3 * T, K + 1);
  // One column per image pair: the mean, then each mode (harmonic_fill runs
  // its rows in parallel).
  for (int col = 0; col <= K; ++col) {
    progress.step("renderer data", 0.9 * col / (K + 1));
    cv::Mat h = col == 0 ? mean_height_image(m) : mode_height_image(m, col - 1);
    cv::Mat t = col == 0 ? mean_texture_image(m) : mode_texture_image(m, col - 1);
    fill_regions(h, regions);
    fill_regions(t, regions);
    image_to_texels(h, 1, out.texels, out.height.col(col).data());
    image_to_texels(t, 3, out.texels, out.texture.col(col).data());
  }
  progress.step("renderer data", 0.9);
  // substitute(x) = A x + b per texel: b from x = 0, A from x = 1.
  // Per axis: the image is filled per axis (Placement::Fill), eyes stay round in mm.
  const Eigen::Vector2f mmpt = geom::mm_per_texel_xy(m.topology, m.mean_shape);
  cv::Mat h0 = cv::Mat::zeros(R, R, CV_32FC1), t0 = cv::Mat::zeros(R, R, CV_32FC3);
  cv::Mat h1 = cv::Mat::zeros(R, R, CV_32FC1), t1(R, R, CV_32FC3, cv::Scalar::all(1.0));
  geom::substitute_masked(h0, t0, regions, mmpt, o);
  geom::substitute_masked(h1, t1, regions, mmpt, o);
  out.substitute.resize(T, 5);
  for (int i = 0; i < T; ++i) {
    const int y = out.texels[i] / R, x = out.texels[i] % R;
    const cv::Vec3f c = t0.at<cv::Vec3f>(y, x), one = t1.at<cv::Vec3f>(y, x);
    const float a = ((one[0] - c[0]) + (one[1] - c[1]) + (one[2] - c[2])) / 3.0f;
    out.substitute.row(i) << c[0], c[1], c[2], a, h0.at<float>(y, x);
  }
  progress.step("renderer data", 1.0);
  return out;
}

bool masked_fill_matches(const MaskedFill& f, const AppearanceModel& m,
                         const geom::SubstituteOptions& o) {
  if (f.empty() || !same_substitute_options(f.options, o)) return false;
  const int R = m.image_size(), K = m.num_modes(), T = f.num_texels();
  if (f.height.rows() != T || f.height.cols() != K + 1 || f.texture.rows() != 3 * T ||
      f.texture.cols() != K + 1 || f.substitute.rows() != T || f.substitute.cols() != 5)
    return false;
  if (f.mask.size() != cv::Size(R, R) || f.mask.type() != CV_8UC1) return false;
  const cv::Mat mine = m.mask.empty() ? cv::Mat::zeros(R, R, CV_8UC1) : m.mask;
  if (mine.size() != f.mask.size() || mine.type() != CV_8UC1) return false;
  return cv::countNonZero((mine != 0) != (f.mask != 0)) == 0;
}

MaskedFill masked_fill_for(const AppearanceModel& m, const geom::SubstituteOptions& o) {
  if (masked_fill_matches(m.masked_fill, m, o)) return m.masked_fill;
  return prepare_masked_fill(m, o);
}

void apply_masked_fill(const MaskedFill& f, int column, cv::Mat& height, cv::Mat& texture) {
  const int T = f.num_texels();
  if (!height.empty()) {
    CV_Assert(height.type() == CV_32FC1 && height.isContinuous());
    float* h = height.ptr<float>(0);
    for (int i = 0; i < T; ++i) h[f.texels[i]] = f.height(i, column);
  }
  if (!texture.empty()) {
    CV_Assert(texture.type() == CV_32FC3 && texture.isContinuous());
    float* t = texture.ptr<float>(0);
    for (int i = 0; i < T; ++i)
      for (int c = 0; c < 3; ++c)
        t[3 * static_cast<std::size_t>(f.texels[i]) + c] = f.texture(3 * i + c, column);
  }
}

void substitute_maps(const MaskedFill& f, int R, cv::Mat& colour, cv::Mat& height_offset) {
  colour = cv::Mat(R, R, CV_32FC4, cv::Scalar(0, 0, 0, 1));
  height_offset = cv::Mat::zeros(R, R, CV_32FC1);
  for (int i = 0; i < f.num_texels(); ++i) {
    const int y = f.texels[i] / R, x = f.texels[i] % R;
    colour.at<cv::Vec4f>(y, x) = {f.substitute(i, 0), f.substitute(i, 1), f.substitute(i, 2),
                                  f.substitute(i, 3)};
    height_offset.at<float>(y, x) = f.substitute(i, 4);
  }
}

}  // namespace hf::pca
