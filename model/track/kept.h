#pragma once
// The kept landmarks of a tracks file as the geometry stage takes them: one
// pixel array per frame, checked against the scan folder they are used on.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/core/mesh.h"
#include "model/track/tracks.h"

namespace hf::track {

struct KeptLandmarks {
  std::vector<const Track*> tracks;  // the kept tracks, in file order (point into the Tracks given)
  std::vector<std::string> names;
  std::vector<MatX2f> px;  // per frame, #kept x 2 texture pixels
};

// Checks `tracks` against a scan folder of `frames` frames with `width` x
// `height` textures and gathers its kept landmarks. `source` (the tracks
// file, or the folder when tracked here) and `folder` name them in errors.
// Throws hf::Error: another frame count or texture size, a kept track
// without a position in every frame or off the texture, fewer than 3 kept.
KeptLandmarks kept_landmarks(const Tracks& tracks, int frames, int width, int height,
                             const std::string& source, const std::string& folder);

}  // namespace hf::track
