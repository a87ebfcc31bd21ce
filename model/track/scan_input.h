#pragma once
// Reading what the tracking stage needs from a scan folder: every frame's
// texture as a grey pyramid (streamed: one frame in memory at a time), the
// head-fixed textures, frame 0's face region, mask.png and landmarks.json.
#include <opencv2/core.hpp>
#include <optional>

#include "model/core/progress.h"
#include "model/scan/scan_folder.h"
#include "model/track/ncc.h"
#include "model/track/seed.h"
#include "model/track/track.h"

namespace hf::track {

struct ScanTrackingInput {
  Sequence sequence;
  TrackInput input;  // region from frame 0, mask.png, landmarks.json as hand landmarks
};

// Reads the folder's frames (progress "reading textures"). `levels` pyramid
// levels are built (5 covers every search setting). Throws hf::Error from the
// readers (a missing or unreadable texture names the file).
// With `head_fixed` (and a cylindrical folder) each frame's scan is read as
// well, its head pose found (head_pose.h) and its texture resampled
// head-fixed (head_fixed.h) into input.head_fixed, which track_sequence then
// tracks in; `sequence` keeps the textures as they are (the landmark editor
// re-tracks there).
ScanTrackingInput read_for_tracking(const ScanFolder& folder, int levels = 5,
                                    const Progress& progress = no_progress(),
                                    bool head_fixed = true);

}  // namespace hf::track
