// libFuzzer target: hf::ingest::parse_cameras_json (a camera rig's
// cameras.json) on arbitrary bytes. Rejecting the input with hf::Error is the
// expected outcome; anything else escaping is a bug.
#include "tests/fuzz/targets.h"

HF_FUZZ_TARGET(cameras_json)
