// libFuzzer target: the glTF reader (hf::gltf::parse_gltf) on arbitrary bytes,
// .glb or .gltf JSON. Any input must either decode or throw hf::Error; external
// files are never opened (no base folder).
#include "tests/fuzz/targets.h"

HF_FUZZ_TARGET(gltf_import)
