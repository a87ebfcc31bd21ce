// libFuzzer target: hf::gltf::parse_param_track (the heightface-params file
// that drives an animated export) on arbitrary bytes. Rejecting the input
// with hf::Error is the expected outcome; an accepted track must write and
// read back to the same sizes.
#include "tests/fuzz/targets.h"

HF_FUZZ_TARGET(param_track)
