// libFuzzer target: hf::parse_obj on arbitrary bytes. Rejecting the input with
// hf::Error is the expected outcome; anything else escaping (another exception,
// a crash, a sanitizer report, a hang) is a bug.
#include "tests/fuzz/targets.h"

HF_FUZZ_TARGET(obj)
