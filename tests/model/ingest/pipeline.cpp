// The whole pipeline (model/pipeline) on the atlas and camera variants of one
// generated capture builds the same model as on its cylindrical original.
#include <catch2/catch.hpp>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "model/geom/coarse.h"
#include "model/ingest/image_ops.h"
#include "model/ingest/rig_sim.h"
#include "model/pca/appearance_model.h"
#include "model/pca/model_io.h"
#include "model/pipeline/build.h"
#include "model/synth/synth.h"

using namespace hf;
namespace fs = std::filesystem;

namespace {

fs::path tmp(const std::string& name) { return fs::path(HEIGHTFACE_TEST_TMP) / "ingest" / name; }

struct ModelAgreement {
  double texture_psnr = 0;   // mean textures, over texels both model 4 or more from the edge
  double edge_psnr = 0;      // mean textures, over every texel both model
  double height_rms_mm = 0;  // mean heights, likewise
  double shape_rms_mm = 0;   // mean coarse shapes
  double mode0_corr = 0;     // |correlation| of the frames' first parameters
  double var0_ratio = 0;     // first eigenvalues
};

ModelAgreement compare(const pca::AppearanceModel& a, const pca::AppearanceModel& b) {
  ModelAgreement r;
  REQUIRE(a.image_size() == b.image_size());
  REQUIRE(a.num_landmarks() == b.num_landmarks());
  const cv::Mat both = (a.mask == 0) & (b.mask == 0);
  cv::Mat ta, tb;
  pca::mean_texture_image(a).convertTo(ta, CV_32FC3);
  pca::mean_texture_image(b).convertTo(tb, CV_32FC3);
  // The outermost texels are the scan's edge (border landmarks bring the
  // coarse mesh within 3 px of it), where the atlas's texels of the grazing
  // sides resample to the cylinder differently; they are held apart.
  cv::Mat interior;
  cv::erode((geom::build_texel_map(a.topology).triangle >= 0) & both, interior,
            cv::getStructuringElement(cv::MORPH_RECT, cv::Size(9, 9)));
  r.texture_psnr = ingest::psnr(ta, tb, interior);
  r.edge_psnr = ingest::psnr(ta, tb, both);
  const cv::Mat ha = pca::mean_height_image(a), hb = pca::mean_height_image(b);
  cv::Mat d = ha - hb;
  r.height_rms_mm = std::sqrt(cv::mean(d.mul(d), both)[0]);
  r.shape_rms_mm = std::sqrt((a.mean_shape - b.mean_shape).squaredNorm() / a.num_landmarks());
  const int N = a.num_frames();
  Eigen::VectorXd pa(N), pb(N);
  for (int f = 0; f < N; ++f) {
    pa[f] = a.frames[f].params[0];
    pb[f] = b.frames[f].params[0];
  }
  pa.array() -= pa.mean();
  pb.array() -= pb.mean();
  r.mode0_corr = std::abs(pa.dot(pb)) / (pa.norm() * pb.norm());
  r.var0_ratio = b.eigenvalues[0] / a.eigenvalues[0];
  return r;
}

}  // namespace

TEST_CASE(
    "pipeline: the atlas and camera variants build the same model as the cylindrical original",
    "[ingest][pipeline]") {
  const fs::path cyl = tmp("pipe_cyl");
  fs::remove_all(cyl);
  synth::Options so;
  so.frames = 6;
  so.texture_size = 256;
  so.vertices = 8000;
  synth::generate(cyl, so);
  const fs::path atlas = tmp("pipe_atlas"), cams = tmp("pipe_cams");
  for (const auto& [dir, variant] : {std::pair{atlas, ingest::ScanVariant::Atlas},
                                     std::pair{cams, ingest::ScanVariant::Cameras}}) {
    fs::remove_all(dir);
    fs::copy(cyl, dir, fs::copy_options::recursive);
    ingest::VariantOptions v;
    v.variant = variant;
    v.rig.image_size = {};
    ingest::rewrite_scan_variant(dir, v);
  }

  // The landmarks are tracked once, on the original; every variant is built
  // from the same tracks, so what differs is only what ingest made of it.
  pipeline::BuildOptions o;
  // No Steiner vertices: they are chosen from each build's own heights, so
  // the variants' coarse meshes could differ by a vertex (model/geom/refine.h
  // has its own test); here the coarse mesh is the tracks' alone.
  o.refine.max_vertices = 0;
  o.topology.image_size = 96;
  o.save_tracks = tmp("pipe_tracks.json");
  pipeline::build_model(cyl, tmp("pipe_model_cyl"), o);
  o.save_tracks.clear();
  o.tracks_file = tmp("pipe_tracks.json");
  pipeline::build_model(atlas, tmp("pipe_model_atlas"), o);
  pipeline::build_model(cams, tmp("pipe_model_cams"), o);

  const pca::AppearanceModel m0 = pca::load_model(tmp("pipe_model_cyl"));
  for (const char* name : {"pipe_model_atlas", "pipe_model_cams"}) {
    const pca::AppearanceModel m = pca::load_model(tmp(name));
    const ModelAgreement r = compare(m0, m);
    INFO(name << ": mean texture " << r.texture_psnr << " dB (" << r.edge_psnr
              << " dB with the edge), mean height " << r.height_rms_mm << " mm rms, mean shape "
              << r.shape_rms_mm << " mm rms, mode 0 correlation " << r.mode0_corr
              << ", eigenvalue 0 ratio " << r.var0_ratio << ", modes " << m.num_modes() << " vs "
              << m0.num_modes());
    CHECK(r.texture_psnr >= 30.0);
    CHECK(r.edge_psnr >= 24.0);  // 26.4 dB with border landmarks, 25.4 before the background fill
    CHECK(r.height_rms_mm < 0.05);
    CHECK(r.shape_rms_mm < 0.05);
    CHECK(r.mode0_corr > 0.95);
    // The first eigenvalue of a 6-frame model moves with where the mouth
    // corners are tracked: since they follow the commissure into the opening
    // (issue 3), more of the mouth's triangles cover the cavity, which the
    // atlas variant has no scan of (0.886 -> 0.841 on this capture).
    CHECK(r.var0_ratio == Approx(1.0).epsilon(0.2));
  }
}
