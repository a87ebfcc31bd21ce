#pragma once
// glTF 2.0 writer and reader for the plain structs of morph_mesh.h.
//
// The file's node tree (the same for every file written here):
//   "heightface"  scale metres_per_unit (mm -> glTF's metres), static
//     "head"      the rigid head pose: translation/rotation animation channels
//       "face"    the mesh; weights animation channel; with quantization, also
//                 the dequantization transform (uniform scale + offset)
// Buffers hold millimetres; a reader gets millimetres back by applying only the
// "face" node's transform.
//
// Layout: one buffer, one bufferView per accessor, every vertex attribute
// aligned to 4 bytes. Float encoding: FLOAT everywhere, indices UNSIGNED_SHORT
// below 65536 vertices, else UNSIGNED_INT. Quantized encoding
// (KHR_mesh_quantization, as gltfpack does it): positions and position deltas
// SHORT on a uniform grid (stride 8), normals and normal deltas BYTE normalized
// (stride 4), UVs UNSIGNED_SHORT normalized, colours FLOAT.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "model/gltf/morph_mesh.h"

namespace hf::gltf {

// .glb (one binary file) or .gltf (JSON) with the buffer and the texture as
// separate files beside it (NAME.bin, NAME_basecolor.png). Auto: by extension.
enum class Container { Auto, Glb, GltfSeparate };
enum class Encoding { Float, Quantized };
// EXT_meshopt_compression of the vertex and index data (libmeshoptimizer,
// in every build). Khronos' validator does not know the
// extension; three.js (with its MeshoptDecoder), Babylon.js and gltfpack do.
enum class Compression { None, Meshopt };

struct WriteOptions {
  Container container = Container::Auto;
  Encoding encoding = Encoding::Float;
  Compression compression = Compression::None;
  double metres_per_unit = 0.001;  // the data are mm
  std::string generator = "Heightface";
  bool pretty_json = false;  // indent the JSON (.gltf only)
};

struct WrittenFile {
  std::filesystem::path path;
  std::uintmax_t bytes = 0;
};

struct WriteReport {
  std::vector<WrittenFile> files;
  std::uintmax_t total_bytes = 0;
  int targets = 0;
  int morphed_attributes = 0;         // targets x attributes per target
  std::vector<std::string> warnings;  // engine limits exceeded; never fatal
};

// Limits of common engines, for the warnings.
inline constexpr int kGuaranteedMorphedAttributes = 8;  // glTF 2.0's implementation note
inline constexpr int kCommonMaxTargets = 256;

// Warnings about the target count (empty when none applies).
std::vector<std::string> target_warnings(const MorphMesh& mesh);

// Checks the asset (shapes, target attribute sets, animation times and sizes,
// finiteness). Throws hf::Error naming what is wrong.
void check_asset(const Asset& asset);

// Writes `asset` to `path` (.glb, or .gltf plus its .bin and .png) atomically,
// every file through hf::write_file_atomic. Throws hf::Error.
WriteReport write_gltf(const std::filesystem::path& path, const Asset& asset,
                       const WriteOptions& options = {});

// The .glb bytes of `asset` (what write_gltf writes for a .glb).
std::string encode_glb(const Asset& asset, const WriteOptions& options = {},
                       std::vector<std::string>* warnings = nullptr);

// Reads a glTF written by this exporter, or any glTF with one triangle
// primitive: the first mesh's first primitive (positions, normals, UVs,
// COLOR_0, indices, morph targets dequantized to float; target names from
// mesh.extras.targetNames), the texture of its base colour (decoded, BGR),
// and every animation's weights and the pose channels of the mesh node's
// parent. Positions come back in the mesh node's parent frame (the "face"
// node's transform applied), i.e. millimetres for our files.
// Throws hf::Error naming the file for anything malformed or unsupported.
Asset read_gltf(const std::filesystem::path& path);
// The same from bytes already in memory: .glb, or .gltf JSON whose buffers are
// data URIs (external files are resolved against `base_dir`). A .glb with
// EXT_meshopt_compression is decompressed first (meshopt builds only).
Asset parse_gltf(std::string_view bytes, const std::filesystem::path& name,
                 const std::filesystem::path& base_dir = {});

}  // namespace hf::gltf
