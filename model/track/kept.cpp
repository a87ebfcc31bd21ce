#include "model/track/kept.h"

#include "model/core/error.h"

namespace hf::track {

KeptLandmarks kept_landmarks(const Tracks& tracks, int frames, int width, int height,
                             const std::string& source, const std::string& folder) {
  if (tracks.num_frames != frames)
    throw Error(source + ": the tracks cover " + std::to_string(tracks.num_frames) +
                " frames but " + folder + " has " + std::to_string(frames) +
                "; track this folder again or pass the matching tracks file");
  if (tracks.image_width != width || tracks.image_height != height)
    throw Error(source + ": the tracks are on " + std::to_string(tracks.image_width) + " x " +
                std::to_string(tracks.image_height) + " textures but " + folder + "'s are " +
                std::to_string(width) + " x " + std::to_string(height) +
                "; track this folder again or pass the matching tracks file");
  KeptLandmarks k;
  for (const Track& t : tracks.tracks) {
    if (t.status != TrackStatus::Kept) continue;
    if (static_cast<int>(t.px.size()) != frames)
      throw Error(source + ": landmark \"" + t.name + "\" has " + std::to_string(t.px.size()) +
                  " positions for " + std::to_string(frames) + " frames; track the folder again");
    // A position off the texture would sample outside the scan: refuse it
    // rather than build a model from it.
    for (int f = 0; f < frames; ++f) {
      const Eigen::Vector2f& p = t.px[static_cast<std::size_t>(f)];
      if (!(p.x() >= 0 && p.y() >= 0 && p.x() <= width && p.y() <= height))
        throw Error(source + ": landmark \"" + t.name + "\" is at (" + std::to_string(p.x()) +
                    ", " + std::to_string(p.y()) + ") in frame " + std::to_string(f) +
                    ", off the " + std::to_string(width) + " x " + std::to_string(height) +
                    " texture; correct it or mark the track rejected");
    }
    k.tracks.push_back(&t);
    k.names.push_back(t.name);
  }
  const int L = static_cast<int>(k.tracks.size());
  if (L < 3)
    throw Error(folder + ": only " + std::to_string(L) +
                " landmarks survived tracking; at least 3 are needed (place a few by hand in "
                "landmarks.json)");
  k.px.assign(static_cast<std::size_t>(frames), MatX2f(L, 2));
  for (int f = 0; f < frames; ++f)
    for (int l = 0; l < L; ++l)
      k.px[static_cast<std::size_t>(f)].row(l) =
          k.tracks[l]->px[static_cast<std::size_t>(f)].transpose();
  return k;
}

}  // namespace hf::track
