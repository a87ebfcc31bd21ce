// libFuzzer target: the glTF reader (hf::gltf::parse_gltf) on arbitrary bytes,
// .glb or .gltf JSON. Any input must either decode or throw hf::Error; external
// files are never opened (no base folder).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "model/core/error.h"
#include "model/gltf/gltf_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const hf::gltf::Asset a = hf::gltf::parse_gltf(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.glb");
    // Touch what was decoded, so a bad size shows up under ASan.
    volatile float sink = 0;
    if (a.mesh.num_vertices() > 0) sink = sink + a.mesh.positions(a.mesh.num_vertices() - 1, 2);
    for (const auto& t : a.mesh.targets)
      if (t.d_position.rows() > 0) sink = sink + t.d_position(t.d_position.rows() - 1, 0);
    (void)sink;
  } catch (const hf::Error&) {
  }
  return 0;
}
