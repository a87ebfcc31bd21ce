// libFuzzer target: hf::anim::parse_keys (the heightface-keys keyframe file
// the timeline writes and the export reads) on arbitrary bytes. Rejecting
// the input with hf::Error is the expected outcome; an accepted animation
// must stay within its keys' range and write and read back unchanged.
#include "tests/fuzz/targets.h"

HF_FUZZ_TARGET(keys_json)
