// libFuzzer target: hf::parse_sequence_json on arbitrary bytes. Rejecting the input with
// hf::Error is the expected outcome; anything else escaping (another exception,
// a crash, a sanitizer report, a hang) is a bug.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "model/core/error.h"
#include "model/scan/scan_folder.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    hf::parse_sequence_json(text, "sequence.json");
  } catch (const hf::Error&) {
  }
  return 0;
}
