// rewrite_scan_variant (model/ingest/rig_sim.h): a generated cylindrical scan
// folder rewritten as its atlas or camera-rig variant.
#include <algorithm>
#include <nlohmann/json.hpp>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/ingest/cylindrical.h"
#include "model/ingest/layout.h"
#include "model/ingest/rig_sim.h"
#include "model/scan/landmarks.h"
#include "model/scan/mesh_io.h"
#include "model/scan/scan_folder.h"

namespace hf::ingest {

VariantSummary rewrite_scan_variant(const std::filesystem::path& dir, const VariantOptions& opt,
                                    const Progress& progress) {
  namespace fs = std::filesystem;
  using nlohmann::json;
  const ScanFolder scan(dir);
  const SequenceInfo info = scan.info();
  if (info.projection != TextureProjection::Cylindrical)
    throw Error(dir.string() + ": only a cylindrical scan folder can be rewritten as a variant");
  const cv::Size tex = scan.texture_size();
  const bool atlas = opt.variant == ScanVariant::Atlas;
  VariantSummary sum;

  std::vector<SimCamera> rig;
  if (!atlas) {
    const Frame f0 = scan.read_frame(0);
    const Eigen::Vector3f lo = f0.mesh.V.colwise().minCoeff(), hi = f0.mesh.V.colwise().maxCoeff();
    RigOptions ro = opt.rig;
    if (ro.image_size.empty()) ro.image_size = cv::Size(tex.width * 5 / 4, tex.height * 5 / 4);
    ro.field_mm = 1.15f * std::max(hi.y() - lo.y(), hi.x() - lo.x());
    rig = frontal_rig(0.5f * (lo + hi), ro);
    std::vector<Camera> cams;
    for (const auto& c : rig) cams.push_back(c.camera);
    write_cameras_json(dir / "cameras.json", cams);
    sum.cameras = static_cast<int>(cams.size());
  }

  for (int i = 0; i < scan.num_frames(); ++i) {
    progress.step(atlas ? "writing atlas frames" : "rendering camera images",
                  double(i) / scan.num_frames());
    const Frame fr = scan.read_frame(i);
    const fs::path mesh_path = fr.files.mesh;
    const std::string stem = mesh_path.stem().string();
    const fs::path gt = dir / "ground_truth";
    write_image_atomic(gt / (stem + "_cylindrical.png"), fr.texture);
    if (const fs::path clean = gt / (stem + "_clean.obj"); fs::exists(clean))
      write_obj(clean, read_obj(clean).mesh, stem + "_cylindrical.png");
    if (atlas) {
      AtlasLayoutOptions lo;
      lo.size = opt.atlas_size > 0 ? opt.atlas_size : tex.width;
      lo.gutter_px = opt.gutter_px;
      const AtlasFrame a = make_atlas(fr.mesh, fr.texture, info.cylinder, lo);
      sum.min_charts = i == 0 ? a.charts : std::min(sum.min_charts, a.charts);
      sum.max_charts = std::max(sum.max_charts, a.charts);
      const fs::path png = mesh_path.parent_path() / (stem + ".png");
      if (fr.files.texture != png) fs::remove(fr.files.texture);
      write_image_atomic(png, a.texture);
      write_obj(mesh_path, a.mesh, stem + ".png");
      if (i == 0) {
        const Mesh cyl = fr.mesh;
        if (scan.landmarks()) {
          LandmarkSet lm = *scan.landmarks();
          for (Landmark& l : lm.landmarks) {
            // A landmark at the edge of a hole (eye corners) may sit just off the surface.
            const auto where =
                locate_uv(cyl, pixel_to_uv(l.px, tex.width, tex.height), 6.f / tex.width);
            if (!where)
              throw Error(dir.string() + ": landmark \"" + l.name +
                          "\" lies on no triangle of frame 0");
            l.px = uv_to_pixel(uv_at(a.mesh, *where), lo.size, lo.size);
          }
          lm.image_width = lm.image_height = lo.size;
          write_landmarks_json(dir / "landmarks.json", lm);
        }
        if (const cv::Mat mask = scan.read_mask(); !mask.empty()) {
          cv::Mat marked = mask.clone();
          mark_hole_rims(marked, rasterise_cylindrical(cyl, info.cylinder, tex).covered());
          cv::Mat m = transfer_image(cyl, marked, true, a.mesh, {lo.size, lo.size});
          write_image_atomic(dir / "mask.png", cv::Mat(m >= 128));
        }
      }
    } else {
      for (const SimCamera& c : rig)
        write_image_atomic(mesh_path.parent_path() / (stem + "_" + c.camera.name + ".png"),
                           render_camera(fr.mesh, fr.texture, c));
      Mesh bare;
      bare.V = fr.mesh.V;
      bare.F = fr.mesh.F;
      write_obj(mesh_path, bare, "");
      fs::remove(fr.files.texture);
      fs::path mtl = mesh_path;
      mtl.replace_extension(".mtl");
      fs::remove(mtl);
    }
    ++sum.frames;
  }

  json seq = json::object();
  if (fs::exists(dir / "sequence.json")) seq = json::parse(read_file(dir / "sequence.json"));
  seq["texture_projection"] = atlas ? "atlas" : "cameras";
  if (!atlas) seq["texture_size"] = {tex.width, tex.height};
  seq["cylinder"] = {{"center", {info.cylinder.cx, info.cylinder.cz}},
                     {"y_range", {info.cylinder.y0, info.cylinder.y1}}};
  write_file_atomic(dir / "sequence.json", seq.dump(2) + "\n");
  progress.step(atlas ? "writing atlas frames" : "rendering camera images", 1.0);
  return sum;
}

}  // namespace hf::ingest
