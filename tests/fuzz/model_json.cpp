// libFuzzer target: the model.json reader (hf::pca::parse_model_json). Any
// input must either parse or throw hf::Error; nothing else may escape, crash
// or read out of bounds.
#include "tests/fuzz/targets.h"

HF_FUZZ_TARGET(model_json)
