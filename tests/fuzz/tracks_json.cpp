// libFuzzer target: hf::track::parse_tracks_json on arbitrary bytes. Rejecting
// the input with hf::Error is the expected outcome; anything else escaping
// (another exception, a crash, a sanitizer report, a hang) is a bug. An
// accepted file must serialise and parse back to the same landmarks.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "model/core/error.h"
#include "model/track/tracks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    hf::track::Tracks t = hf::track::parse_tracks_json(text, "tracks.json");
    hf::track::Tracks back = hf::track::parse_tracks_json(hf::track::tracks_to_json(t), "again.json");
    if (back.tracks.size() != t.tracks.size() || back.num_frames != t.num_frames) std::abort();
    for (size_t i = 0; i < t.tracks.size(); ++i)
      if (back.tracks[i].name != t.tracks[i].name || back.tracks[i].locks != t.tracks[i].locks)
        std::abort();
  } catch (const hf::Error&) {
  }
  return 0;
}
