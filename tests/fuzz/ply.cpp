// libFuzzer target: hf::parse_ply on arbitrary bytes. Rejecting the input with
// hf::Error is the expected outcome; anything else escaping (another exception,
// a crash, a sanitizer report, a hang) is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "model/core/error.h"
#include "model/scan/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const hf::Mesh m = hf::parse_ply(text, "fuzz.ply");
    // What every reader promises about a mesh it returns.
    if (m.FUV.rows() != 0 && m.FUV.rows() != m.F.rows()) __builtin_trap();
    if (m.F.size() && (m.F.minCoeff() < 0 || m.F.maxCoeff() >= m.V.rows())) __builtin_trap();
    if (m.FUV.size() && (m.FUV.minCoeff() < 0 || m.FUV.maxCoeff() >= m.UV.rows())) __builtin_trap();
    if (!m.V.allFinite() || !m.UV.allFinite()) __builtin_trap();
  } catch (const hf::Error&) {
  }
  return 0;
}
