// libFuzzer target: the model folder reader (hf::pca::load_model) with one
// file of a small valid model replaced by the input (its first byte picks the
// file: model.json, mask.png, the mean and mode PNGs, gram.bin or
// masked_fill.bin). Any input must either load or throw hf::Error.
#include "tests/fuzz/targets.h"

HF_FUZZ_TARGET(model_folder)
