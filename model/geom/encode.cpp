#include "model/geom/encode.h"

#include <chrono>
#include <string>

#include "model/core/error.h"
#include "model/geom/height_process.h"
#include "model/geom/mask.h"
#include "model/geom/warp.h"

namespace hf::geom {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The shape-free texture where its source is the frame texture's background
// (no surface projects there: past the scan's edge, in its holes) is no
// colour of the face; those texels, and any that a bilinear tap mixed with the
// background, are filled from the face around them (a membrane per channel),
// as the heights are, so the model's edge is skin, not a dark smear that
// depends on how the scan's edge fell in each frame.
void fill_background(cv::Mat& shape_free, const cv::Mat& texture, const TexelMap& texel_map,
                     const CoarseTopology& topology, const MatX2f& px, int iterations) {
  const cv::Mat bg = ~face_region(texture);
  if (cv::countNonZero(bg) == 0) return;
  const cv::Mat touched = warp_to_mean(bg, texel_map, topology, px) > 1e-3f;
  const cv::Mat inside = texel_map.triangle >= 0;
  if (cv::countNonZero(touched & inside) == 0) return;
  std::vector<cv::Mat> ch;
  cv::split(shape_free, ch);
  for (cv::Mat& c : ch) {
    harmonic_fill(c, touched | ~inside, iterations);
    c.setTo(0, ~inside);
  }
  cv::merge(ch, shape_free);
}

}  // namespace

EncodedFrame encode_frame(const Mesh& scan, const cv::Mat& texture, const MatX2f& px,
                          const CoarseTopology& topology, const TexelMap& texel_map,
                          const EncodeOptions& options, const ValidMask& valid,
                          EncodeTimings* timings, const Progress& progress,
                          const Unturn3d& unturn) {
  using clock = std::chrono::steady_clock;
  const auto t_start = clock::now();
  if (px.rows() != topology.num_landmarks())
    throw Error("encode: the frame has " + std::to_string(px.rows()) +
                " landmarks, the coarse topology " + std::to_string(topology.num_landmarks()) +
                "; track the same landmark list in every frame.");
  if (valid.size() != 0 && valid.size() != px.rows())
    throw Error("encode: the validity mask has " + std::to_string(valid.size()) + " entries for " +
                std::to_string(px.rows()) + " landmarks.");
  if (texture.empty()) throw Error("encode: the frame has no texture.");
  if (texel_map.size != topology.image_size)
    throw Error("encode: the texel map is " + std::to_string(texel_map.size) +
                " texels, the topology " + std::to_string(topology.image_size) +
                "; rebuild the texel map.");
  EncodeTimings t;
  EncodedFrame enc;
  progress.step("encode", 0.0);

  auto t0 = clock::now();
  enc.px = complete_landmarks(px, valid, topology.mean_px);
  LiftResult lift = lift_landmarks(scan, texture.cols, texture.rows, enc.px, options.lift);
  enc.shape3d = lift.xyz;
  enc.status = lift.status;
  for (Eigen::Index i = 0; i < valid.size(); ++i)
    if (!valid(i)) enc.status[static_cast<size_t>(i)] = LiftStatus::NotTracked;
  if (!unturn.movable.empty()) {
    const MatX3f lifted = enc.shape3d;
    unturn_in_3d(enc.shape3d, topology, unturn.movable, unturn.reference);
    for (Eigen::Index i = 0; i < lifted.rows(); ++i)
      if (enc.shape3d.row(i) != lifted.row(i))
        enc.status[static_cast<size_t>(i)] = LiftStatus::OffScan;
  }
  t.lift_ms = ms_since(t0);
  progress.step("encode", 0.1);

  t0 = clock::now();
  enc.texture = warp_to_mean(texture, texel_map, topology, enc.px);
  t.warp_ms = ms_since(t0);
  progress.step("encode", 0.2);

  t0 = clock::now();
  ScanRayCaster caster(scan);
  t.scene_ms = ms_since(t0);
  t0 = clock::now();
  HeightImage raw = bake_heights(caster, topology, texel_map, enc.shape3d, options.height,
                                 progress.sub(0.3, 0.9));
  t.bake_ms = ms_since(t0);

  t0 = clock::now();
  fill_background(enc.texture, texture, texel_map, topology, enc.px,
                  options.process.fill_iterations);
  enc.missing = raw.missing;
  enc.height = process_height(raw.height, raw.missing, texel_map, options.process, enc.texture);
  relax_folds(enc.height, topology, texel_map, enc.shape3d, options.untangle);
  t.process_ms = ms_since(t0);
  enc.mask = options.mask;
  t.total_ms = ms_since(t_start);
  if (timings) *timings = t;
  progress.step("encode", 1.0);
  return enc;
}

}  // namespace hf::geom
