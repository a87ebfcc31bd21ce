// libFuzzer target: hf::track::parse_tracks_json on arbitrary bytes. Rejecting
// the input with hf::Error is the expected outcome; anything else escaping
// (another exception, a crash, a sanitizer report, a hang) is a bug. An
// accepted file must serialise and parse back to the same landmarks.
#include "tests/fuzz/targets.h"

HF_FUZZ_TARGET(tracks_json)
