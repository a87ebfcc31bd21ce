#include "model/track/scan_input.h"

#include <opencv2/imgproc.hpp>

namespace hf::track {

ScanTrackingInput read_for_tracking(const ScanFolder& folder, int levels, const Progress& progress) {
  ScanTrackingInput out{Sequence(levels), {}};
  const int n = folder.num_frames();
  for (int i = 0; i < n; ++i) {
    progress.step("reading textures", static_cast<double>(i) / n);
    cv::Mat tex = folder.read_texture(i);
    if (i == 0) out.input.region = face_region(tex);
    out.sequence.add_frame(tex);
  }
  out.input.mask = folder.read_mask();
  if (folder.landmarks()) out.input.hand = folder.landmarks()->landmarks;
  return out;
}

}  // namespace hf::track
