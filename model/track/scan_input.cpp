#include "model/track/scan_input.h"

#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "model/geom/mask.h"
#include "model/track/head_fixed.h"
#include "model/track/head_pose.h"

namespace hf::track {

ScanTrackingInput read_for_tracking(const ScanFolder& folder, int levels, const Progress& progress,
                                    bool head_fixed) {
  ScanTrackingInput out{Sequence(levels), {}};
  const int n = folder.num_frames();
  const bool fixed = head_fixed && folder.info().projection == TextureProjection::Cylindrical;
  std::shared_ptr<HeadFixedFrames> frames;
  std::optional<ReferenceSurface> reference;
  HeadPose pose;
  for (int i = 0; i < n; ++i) {
    progress.step(fixed ? "reading frames, removing the head's motion" : "reading textures",
                  static_cast<double>(i) / n);
    if (!fixed) {
      cv::Mat tex = folder.read_texture(i);
      if (i == 0) out.input.region = geom::face_region(tex);
      out.sequence.add_frame(tex);
      continue;
    }
    Frame fr = folder.read_frame(i);
    if (i == 0) {
      out.input.region = geom::face_region(fr.texture);
      reference.emplace(fr.mesh);
      frames =
          std::make_shared<HeadFixedFrames>(fr.texture, fr.mesh, folder.info().cylinder, levels);
    } else {
      pose = register_rigid(*reference, fr.mesh.V, pose);
      frames->add_frame(fr.texture, pose);
    }
    out.sequence.add_frame(fr.texture);
  }
  out.input.head_fixed = frames;
  out.input.mask = folder.read_mask();
  if (folder.landmarks()) out.input.hand = folder.landmarks()->landmarks;
  return out;
}

}  // namespace hf::track
