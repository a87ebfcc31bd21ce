#include "model/gltf/glb_meshopt.h"

#include <meshoptimizer.h>

#include <cstdint>
#include <cstring>

#include "model/core/error.h"

namespace hf::gltf::detail {
namespace {

using json = nlohmann::json;
constexpr const char* kExt = "EXT_meshopt_compression";

void put_u32(std::string& s, uint32_t x) { s.append(reinterpret_cast<const char*>(&x), 4); }
uint32_t get_u32(std::string_view b, size_t at) {
  uint32_t x;
  std::memcpy(&x, b.data() + at, 4);
  return x;
}
void align4(std::vector<unsigned char>& b) {
  while (b.size() % 4) b.push_back(0);
}

// Adds `name` to extensionsUsed (and extensionsRequired) once.
void use_extension(json& j, const char* name, bool required) {
  for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
    if (std::string(key) == "extensionsRequired" && !required) continue;
    json& list = j[key];
    if (!list.is_array()) list = json::array();
    bool found = false;
    for (const auto& e : list) found = found || e == name;
    if (!found) list.push_back(name);
  }
}
void drop_extension(json& j, const char* name) {
  for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
    if (!j.contains(key) || !j[key].is_array()) continue;
    json kept = json::array();
    for (const auto& e : j[key])
      if (e != name) kept.push_back(e);
    if (kept.empty())
      j.erase(key);
    else
      j[key] = kept;
  }
}

}  // namespace

std::string assemble_glb(const json& j, const std::vector<unsigned char>& bin) {
  std::string text = j.dump();
  while (text.size() % 4) text.push_back(' ');
  const size_t bin_padded = (bin.size() + 3) / 4 * 4;
  const size_t total = 12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin_padded);
  if (total > 0xffffffffu)
    throw Error("glTF export: the file would exceed the 4 GiB a GLB can hold");
  std::string out;
  out.reserve(total);
  out += "glTF";
  put_u32(out, 2);
  put_u32(out, static_cast<uint32_t>(total));
  put_u32(out, static_cast<uint32_t>(text.size()));
  put_u32(out, 0x4E4F534Au);  // JSON
  out += text;
  if (!bin.empty()) {
    put_u32(out, static_cast<uint32_t>(bin_padded));
    put_u32(out, 0x004E4942u);  // BIN
    out.append(reinterpret_cast<const char*>(bin.data()), bin.size());
    out.append(bin_padded - bin.size(), '\0');
  }
  return out;
}

void split_glb(std::string_view b, const std::string& name, json& j,
               std::vector<unsigned char>& bin) {
  // The container was checked by the caller; check the sizes again anyway.
  if (b.size() < 20) throw Error(name + ": not a GLB file");
  const size_t json_len = get_u32(b, 12);
  if (20 + json_len > b.size())
    throw Error(name + ": the JSON chunk reaches past the end of the file");
  try {
    j = json::parse(b.substr(20, json_len));
  } catch (const json::exception& e) {
    throw Error(name + ": the JSON chunk is not valid JSON (" + e.what() + ")");
  }
  bin.clear();
  const size_t at = 20 + json_len;
  if (at + 8 <= b.size()) {
    const size_t len = get_u32(b, at);
    if (at + 8 + len > b.size())
      throw Error(name + ": the BIN chunk reaches past the end of the file");
    bin.assign(b.begin() + static_cast<std::ptrdiff_t>(at + 8),
               b.begin() + static_cast<std::ptrdiff_t>(at + 8 + len));
  }
}

void meshopt_compress(json& j, std::vector<unsigned char>& bin) {
  meshopt_encodeVertexVersion(0);  // the version EXT_meshopt_compression specifies
  meshopt_encodeIndexVersion(1);
  json& views = j["bufferViews"];
  const json& accessors = j["accessors"];
  std::vector<unsigned char> out;
  size_t fallback = 0;
  for (size_t v = 0; v < views.size(); ++v) {
    json& view = views[v];
    const size_t off = view.value("byteOffset", size_t{0}), len = view["byteLength"].get<size_t>();
    const int target = view.value("target", 0);
    // The accessor reading this view gives the element size and count.
    const json* acc = nullptr;
    for (const auto& a : accessors)
      if (a.value("bufferView", -1) == static_cast<int>(v)) acc = &a;
    std::vector<unsigned char> enc;
    std::string mode;
    size_t count = 0, stride = 0;
    if (acc && target == 34962) {  // ARRAY_BUFFER: vertex attributes
      count = (*acc)["count"].get<size_t>();
      stride = count ? len / count : 0;
      if (view.contains("byteStride")) stride = view["byteStride"].get<size_t>();
      if (count && stride % 4 == 0 && stride <= 256 && stride * count == len) {
        enc.resize(meshopt_encodeVertexBufferBound(count, stride));
        enc.resize(
            meshopt_encodeVertexBuffer(enc.data(), enc.size(), bin.data() + off, count, stride));
        mode = "ATTRIBUTES";
      }
    } else if (acc && target == 34963) {  // ELEMENT_ARRAY_BUFFER: triangle indices
      count = (*acc)["count"].get<size_t>();
      const int ct = (*acc)["componentType"].get<int>();
      stride = ct == 5123 ? 2 : ct == 5125 ? 4 : 0;
      if (stride && count % 3 == 0 && stride * count == len) {
        std::vector<unsigned int> idx(count);
        for (size_t i = 0; i < count; ++i) {
          if (stride == 2) {
            uint16_t x;
            std::memcpy(&x, bin.data() + off + 2 * i, 2);
            idx[i] = x;
          } else {
            std::memcpy(&idx[i], bin.data() + off + 4 * i, 4);
          }
        }
        enc.resize(meshopt_encodeIndexBufferBound(count, count));
        enc.resize(meshopt_encodeIndexBuffer(enc.data(), enc.size(), idx.data(), count));
        mode = "TRIANGLES";
      }
    }
    align4(out);
    if (mode.empty() || enc.empty()) {  // stays as it is, in buffer 0
      view["byteOffset"] = out.size();
      out.insert(out.end(), bin.begin() + static_cast<std::ptrdiff_t>(off),
                 bin.begin() + static_cast<std::ptrdiff_t>(off + len));
      continue;
    }
    json ext = {{"buffer", 0},          {"byteOffset", out.size()}, {"byteLength", enc.size()},
                {"byteStride", stride}, {"count", count},           {"mode", mode}};
    out.insert(out.end(), enc.begin(), enc.end());
    fallback = (fallback + 3) / 4 * 4;
    view["buffer"] = 1;
    view["byteOffset"] = fallback;
    view["extensions"][kExt] = ext;
    fallback += len;
  }
  align4(out);
  bin.swap(out);
  j["buffers"][0]["byteLength"] = bin.size();
  if (j["buffers"].size() < 2) j["buffers"].push_back(json::object());
  j["buffers"][1] = {{"byteLength", fallback}, {"extensions", {{kExt, {{"fallback", true}}}}}};
  use_extension(j, kExt, true);
}

void meshopt_decompress(json& j, std::vector<unsigned char>& bin, const std::string& name) {
  auto fail = [&](const std::string& what) -> void {
    throw Error(name + ": EXT_meshopt_compression: " + what);
  };
  if (!j.contains("bufferViews") || !j["bufferViews"].is_array()) {
    // Nothing to decode; the extension must still go (parse_gltf decodes
    // until no file uses it: a file that kept it recursed without end, a
    // stack overflow the fuzzer found).
    drop_extension(j, kExt);
    return;
  }
  json& views = j["bufferViews"];
  const json buffers = j.value("buffers", json::array());
  std::vector<unsigned char> out;
  for (size_t v = 0; v < views.size(); ++v) {
    json& view = views[v];
    if (!view.is_object()) fail("bufferView " + std::to_string(v) + " is not an object");
    align4(out);
    const bool compressed = view.contains("extensions") && view["extensions"].is_object() &&
                            view["extensions"].contains(kExt);
    try {
      if (!compressed) {
        if (view.value("buffer", -1) != 0)
          fail("only buffer 0 (the BIN chunk) may hold uncompressed views");
        const size_t off = view.value("byteOffset", size_t{0}),
                     len = view.at("byteLength").get<size_t>();
        if (off > bin.size() || len > bin.size() - off)
          fail("bufferView " + std::to_string(v) + " leaves its buffer");
        view["byteOffset"] = out.size();
        out.insert(out.end(), bin.begin() + static_cast<std::ptrdiff_t>(off),
                   bin.begin() + static_cast<std::ptrdiff_t>(off + len));
        continue;
      }
      const json& e = view["extensions"][kExt];
      if (e.value("buffer", -1) != 0) fail("compressed data must be in buffer 0");
      const size_t off = e.value("byteOffset", size_t{0}), len = e.at("byteLength").get<size_t>();
      const size_t count = e.at("count").get<size_t>(), stride = e.at("byteStride").get<size_t>();
      const std::string mode = e.at("mode").get<std::string>();
      if (e.contains("filter") && e["filter"] != "NONE")
        fail("filters are not supported by this reader");
      if (off > bin.size() || len > bin.size() - off) fail("a compressed stream leaves its buffer");
      if (stride == 0 || stride > 256 || count > (size_t{1} << 28)) fail("bad byteStride or count");
      const size_t full = view.at("byteLength").get<size_t>();
      if (full != count * stride) fail("byteLength differs from count x byteStride");
      std::vector<unsigned char> dec(count * stride);
      int rc = -1;
      if (mode == "ATTRIBUTES") {
        if (stride % 4) fail("ATTRIBUTES needs a byteStride multiple of 4");
        rc = meshopt_decodeVertexBuffer(dec.data(), count, stride, bin.data() + off, len);
      } else if (mode == "TRIANGLES" || mode == "INDICES") {
        if (stride != 2 && stride != 4) fail("index streams need a byteStride of 2 or 4");
        if (mode == "TRIANGLES" && count % 3) fail("TRIANGLES needs a count multiple of 3");
        rc = mode == "TRIANGLES"
                 ? meshopt_decodeIndexBuffer(dec.data(), count, stride, bin.data() + off, len)
                 : meshopt_decodeIndexSequence(dec.data(), count, stride, bin.data() + off, len);
      } else {
        fail("unknown mode '" + mode + "'");
      }
      if (rc != 0) fail("bufferView " + std::to_string(v) + " does not decode");
      view["buffer"] = 0;
      view["byteOffset"] = out.size();
      view["extensions"].erase(kExt);
      if (view["extensions"].empty()) view.erase("extensions");
      out.insert(out.end(), dec.begin(), dec.end());
    } catch (const json::exception& ex) {
      fail(std::string("malformed bufferView (") + ex.what() + ")");
    }
  }
  align4(out);
  bin.swap(out);
  j["buffers"] = json::array({{{"byteLength", bin.size()}}});
  drop_extension(j, kExt);
}

}  // namespace hf::gltf::detail
