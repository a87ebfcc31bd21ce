#include "model/track/scan_input.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <exception>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <vector>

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
  // Frames are read (parsed, decoded) kBatch at a time in parallel, then
  // registered in order (each pose starts from the previous frame's); a
  // frame that fails to read reports its error in its turn.
  constexpr int kBatch = 8;
  std::vector<Frame> batch(kBatch);
  std::vector<std::exception_ptr> failed(kBatch);
  for (int i = 0; i < n; ++i) {
    progress.step(fixed ? "reading frames, removing the head's motion" : "reading textures",
                  static_cast<double>(i) / n);
    const int b = i % kBatch;
    if (b == 0)
      tbb::parallel_for(i, std::min(n, i + kBatch), [&](int k) {
        const std::size_t at = static_cast<std::size_t>(k - i);
        failed[at] = nullptr;
        try {
          if (fixed) {
            batch[at] = folder.read_frame(k);
          } else {
            batch[at] = Frame();
            batch[at].texture = folder.read_texture(k);
          }
        } catch (...) {
          failed[at] = std::current_exception();
        }
      });
    if (failed[static_cast<std::size_t>(b)])
      std::rethrow_exception(failed[static_cast<std::size_t>(b)]);
    Frame fr = std::move(batch[static_cast<std::size_t>(b)]);
    if (!fixed) {
      if (i == 0) out.input.region = geom::face_region(fr.texture);
      out.sequence.add_frame(fr.texture);
      continue;
    }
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
