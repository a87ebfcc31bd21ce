// libFuzzer target: the model.json reader (hf::pca::parse_model_json). Any
// input must either parse or throw hf::Error; nothing else may escape, crash
// or read out of bounds.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "model/core/error.h"
#include "model/pca/model_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    hf::pca::ModelHeader h =
        hf::pca::parse_model_json(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz/model.json");
    // What a loader does next with a parsed header must be safe too.
    (void)h.model.shape_modes.cols();
  } catch (const hf::Error&) {
  }
  return 0;
}
