#pragma once
// Internals of the glTF writer and reader (not for other stages): the GLB
// container, and EXT_meshopt_compression of vertex and index bufferViews with
// Debian's libmeshoptimizer (required by the build).
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace hf::gltf::detail {

// A GLB file from its JSON and its BIN chunk (omitted when `bin` is empty).
std::string assemble_glb(const nlohmann::json& json, const std::vector<unsigned char>& bin);
// The JSON and BIN chunks of a GLB whose container is sound (see check_glb in
// the reader); throws hf::Error naming `name` otherwise.
void split_glb(std::string_view glb, const std::string& name, nlohmann::json& json,
               std::vector<unsigned char>& bin);

// Compresses every vertex attribute and index bufferView of buffer 0
// (ATTRIBUTES and TRIANGLES modes, codec version 0 / 1, no filters): the
// compressed streams stay in buffer 0, the views move to a fallback buffer 1
// with no data, and the extension is marked used and required. Other views
// (images, animation) stay uncompressed in buffer 0.
void meshopt_compress(nlohmann::json& json, std::vector<unsigned char>& bin);

// The inverse, for files from any writer: decodes every compressed view into
// a new uncompressed buffer 0, removes the extension and the fallback
// buffers. Throws hf::Error naming `name` for malformed streams, or when the
// build has no meshoptimizer.
void meshopt_decompress(nlohmann::json& json, std::vector<unsigned char>& bin,
                        const std::string& name);

}  // namespace hf::gltf::detail
