// glTF reader: tinygltf parses, this file checks every index and byte range
// itself (the input may be hostile: tests/fuzz/gltf_import.cpp) and decodes
// accessors of any component type into float.
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/gltf/glb_meshopt.h"
#include "model/gltf/gltf_io.h"

namespace hf::gltf {
namespace {

namespace tg = tinygltf;
using RowMatXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Keeps the encoded image bytes; decoding is ours (OpenCV). tinygltf 2.7
// hands over an image's bufferView bytes without checking that the view lies
// inside its buffer: accept them only when they do (user data: the model
// being loaded).
bool keep_image_bytes(tg::Image* image, const int, std::string* err, std::string*, int, int,
                      const unsigned char* bytes, int size, void* user) {
  if (size <= 0 || bytes == nullptr) {
    if (err) *err += "an image is empty\n";
    return false;
  }
  if (image->bufferView >= 0) {
    const auto* model = static_cast<const tg::Model*>(user);
    const auto p = reinterpret_cast<std::uintptr_t>(bytes);
    bool inside = false;
    for (const auto& b : model->buffers) {
      const auto lo = reinterpret_cast<std::uintptr_t>(b.data.data());
      if (p >= lo && p - lo <= b.data.size() &&
          static_cast<size_t>(size) <= b.data.size() - (p - lo))
        inside = true;
    }
    if (!inside) {
      if (err) *err += "an image's bufferView reaches past the end of its buffer\n";
      return false;
    }
  }
  image->as_is = true;
  image->image.assign(bytes, bytes + size);
  return true;
}

// The GLB container (header, JSON chunk, optional BIN chunk) checked before
// tinygltf sees it. Returns an empty string when it is sound, else the problem.
std::string check_glb(std::string_view b) {
  auto u32 = [&](size_t at) {
    uint32_t x;
    std::memcpy(&x, b.data() + at, 4);
    return x;
  };
  if (b.size() < 20) return "shorter than a GLB header";
  if (u32(4) != 2) return "GLB version " + std::to_string(u32(4)) + ", expected 2";
  if (u32(8) != b.size()) return "the GLB header's length differs from the file's";
  const uint64_t json_len = u32(12);
  if (u32(16) != 0x4E4F534Au) return "the first GLB chunk is not JSON";
  if (json_len == 0 || 20 + json_len > b.size())
    return "the JSON chunk reaches past the end of the file";
  size_t at = 20 + json_len;
  if (at == b.size()) return "";
  if (at % 4) return "the JSON chunk's length is not a multiple of 4";
  if (at + 8 > b.size()) return "a truncated chunk header after the JSON chunk";
  const uint64_t bin_len = u32(at);
  if (u32(at + 4) != 0x004E4942u) return "the second GLB chunk is not BIN";
  if (at + 8 + bin_len > b.size()) return "the BIN chunk reaches past the end of the file";
  return "";
}

// File access for tinygltf: no shell expansion (tinygltf's default runs
// wordexp on URIs), and only files inside the asset's folder.
struct FsContext {
  std::filesystem::path base;  // empty: no external files at all
};
bool fs_exists(const std::string& abs, void* ctx) {
  const auto* c = static_cast<FsContext*>(ctx);
  if (c->base.empty()) return false;
  std::error_code ec;
  return std::filesystem::is_regular_file(abs, ec);
}
std::string fs_expand(const std::string& p, void*) { return p; }
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& abs, void* ctx) {
  const auto* c = static_cast<FsContext*>(ctx);
  if (c->base.empty()) {
    if (err) *err += "external file '" + abs + "' not allowed here\n";
    return false;
  }
  std::error_code ec;
  const auto canon = std::filesystem::weakly_canonical(abs, ec);
  const auto base = std::filesystem::weakly_canonical(c->base, ec);
  const auto rel = canon.lexically_relative(base);
  if (ec || rel.empty() || rel.native().rfind("..", 0) == 0) {
    if (err) *err += "external file '" + abs + "' lies outside the asset's folder\n";
    return false;
  }
  try {
    const std::string s = read_file(canon);
    out->assign(s.begin(), s.end());
    return true;
  } catch (const std::exception& e) {
    if (err) *err += e.what();
    return false;
  }
}
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "the glTF reader writes no files\n";
  return false;
}

class Decoder {
 public:
  Decoder(const tg::Model& m, std::string where) : m_(m), where_(std::move(where)) {}

  [[noreturn]] void fail(const std::string& what) const { throw Error(where_ + ": " + what); }

  const tg::Accessor& accessor(int index) const {
    if (index < 0 || index >= static_cast<int>(m_.accessors.size()))
      fail("accessor " + std::to_string(index) + " does not exist");
    return m_.accessors[index];
  }

  // The accessor as #count x #components floats (normalized integers mapped
  // to [-1, 1] / [0, 1], other integers as their value).
  RowMatXf floats(int index, int want_components = 0) const {
    const tg::Accessor& a = accessor(index);
    const int nc = tg::GetNumComponentsInType(static_cast<uint32_t>(a.type));
    const int cs = tg::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
    if (nc <= 0 || nc > 16 || cs <= 0)
      fail("accessor " + std::to_string(index) + " has an unknown type");
    if (want_components && nc != want_components)
      fail("accessor " + std::to_string(index) + " has " + std::to_string(nc) +
           " components, expected " + std::to_string(want_components));
    if (a.sparse.isSparse)
      fail("accessor " + std::to_string(index) + " is sparse, which this reader does not support");
    if (a.count > (size_t{1} << 28)) fail("accessor " + std::to_string(index) + " is too large");
    RowMatXf out = RowMatXf::Zero(static_cast<Eigen::Index>(a.count), nc);
    if (a.bufferView < 0) return out;  // all zeros, per the spec
    if (a.bufferView >= static_cast<int>(m_.bufferViews.size()))
      fail("accessor " + std::to_string(index) + " names a missing bufferView");
    const tg::BufferView& v = m_.bufferViews[a.bufferView];
    if (v.buffer < 0 || v.buffer >= static_cast<int>(m_.buffers.size()))
      fail("bufferView " + std::to_string(a.bufferView) + " names a missing buffer");
    const auto& data = m_.buffers[v.buffer].data;
    const size_t elem = static_cast<size_t>(nc) * cs;
    const size_t stride = v.byteStride ? v.byteStride : elem;
    if (stride < elem || stride > 252)
      fail("bufferView " + std::to_string(a.bufferView) + " has a bad byteStride");
    if (a.count > 0) {
      const size_t need = a.byteOffset + stride * (a.count - 1) + elem;
      if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset ||
          need > v.byteLength || a.byteOffset > v.byteLength)
        fail("accessor " + std::to_string(index) + " reaches past the end of its buffer");
    }
    const unsigned char* base = data.data() + v.byteOffset + a.byteOffset;
    for (size_t i = 0; i < a.count; ++i)
      for (int c = 0; c < nc; ++c)
        out(static_cast<Eigen::Index>(i), c) = component(base + i * stride + c * cs, a);
    return out;
  }

  std::vector<int> ints(int index, int num_vertices) const {
    const tg::Accessor& a = accessor(index);
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail("the index accessor is not of an unsigned integer type");
    const RowMatXf f = floats(index, 1);
    std::vector<int> out(f.rows());
    for (Eigen::Index i = 0; i < f.rows(); ++i) {
      const double x = f(i, 0);
      if (!(x >= 0 && x < num_vertices))
        fail("index " + std::to_string(i) + " names a vertex that does not exist");
      out[i] = static_cast<int>(x);
    }
    return out;
  }

 private:
  static float component(const unsigned char* p, const tg::Accessor& a) {
    auto get = [p](auto zero) {
      decltype(zero) x;
      std::memcpy(&x, p, sizeof x);
      return x;
    };
    const bool n = a.normalized;
    switch (a.componentType) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT:
        return get(0.0f);
      case TINYGLTF_COMPONENT_TYPE_DOUBLE:
        return static_cast<float>(get(0.0));
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const float x = get(int8_t{});
        return n ? std::max(x / 127.0f, -1.0f) : x;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return n ? get(uint8_t{}) / 255.0f : get(uint8_t{});
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        const float x = get(int16_t{});
        return n ? std::max(x / 32767.0f, -1.0f) : x;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        return n ? get(uint16_t{}) / 65535.0f : get(uint16_t{});
      case TINYGLTF_COMPONENT_TYPE_INT:
        return static_cast<float>(get(int32_t{}));
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        return static_cast<float>(get(uint32_t{}));
      default:
        return 0.0f;
    }
  }

  const tg::Model& m_;
  std::string where_;
};

// The node's local transform as a 4 x 4 matrix (TRS or matrix).
Eigen::Matrix4d local_matrix(const tg::Node& n) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) {
    for (int i = 0; i < 16; ++i) M(i % 4, i / 4) = n.matrix[i];  // column-major
    return M;
  }
  Eigen::Affine3d a = Eigen::Affine3d::Identity();
  if (n.translation.size() == 3)
    a.translate(Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4) {
    Eigen::Quaterniond q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
    if (q.norm() > 1e-12) a.rotate(q.normalized());
  }
  if (n.scale.size() == 3) a.scale(Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]));
  return a.matrix();
}

MatX3f to_mat3(const RowMatXf& x) {
  MatX3f out(x.rows(), 3);
  for (Eigen::Index r = 0; r < x.rows(); ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = x(r, c);
  return out;
}

void transform(MatX3f& x, const Eigen::Matrix3d& L, const Eigen::Vector3d& t) {
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    const Eigen::Vector3d p = L * x.row(r).transpose().cast<double>() + t;
    x.row(r) = p.transpose().cast<float>();
  }
}

Asset decode(const tg::Model& m, const std::string& where) {
  Decoder d(m, where);
  if (m.meshes.empty() || m.meshes[0].primitives.empty()) d.fail("the file has no mesh");
  const tg::Mesh& gm = m.meshes[0];
  const tg::Primitive& p = gm.primitives[0];
  if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != -1)
    d.fail("the first primitive is not made of triangles");
  auto attr = [&](const std::map<std::string, int>& a, const char* name) {
    auto it = a.find(name);
    return it == a.end() ? -1 : it->second;
  };
  const int pos = attr(p.attributes, "POSITION");
  if (pos < 0) d.fail("the first primitive has no POSITION");

  Asset out;
  MorphMesh& mesh = out.mesh;
  mesh.name = gm.name;
  mesh.positions = to_mat3(d.floats(pos, 3));
  const int V = mesh.num_vertices();
  auto per_vertex = [&](int acc, int comps, const char* what) {
    RowMatXf x = d.floats(acc, comps);
    if (x.rows() != V)
      d.fail(std::string(what) + " has " + std::to_string(x.rows()) + " entries for " +
             std::to_string(V) + " vertices");
    return x;
  };
  if (int n = attr(p.attributes, "NORMAL"); n >= 0)
    mesh.normals = to_mat3(per_vertex(n, 3, "NORMAL"));
  if (int t = attr(p.attributes, "TEXCOORD_0"); t >= 0) mesh.uvs = per_vertex(t, 2, "TEXCOORD_0");
  if (int c = attr(p.attributes, "COLOR_0"); c >= 0) {
    RowMatXf col = per_vertex(c, 0, "COLOR_0");
    if (col.cols() < 3) d.fail("COLOR_0 must have 3 or 4 components");
    mesh.colors = to_mat3(col.leftCols(3));
  }
  std::vector<int> idx;
  if (p.indices >= 0) {
    idx = d.ints(p.indices, V);
  } else {
    idx.resize(V);
    for (int i = 0; i < V; ++i) idx[i] = i;
  }
  if (idx.size() % 3) d.fail("the index count is not a multiple of 3");
  mesh.triangles.resize(static_cast<Eigen::Index>(idx.size() / 3), 3);
  std::copy(idx.begin(), idx.end(), mesh.triangles.data());

  tg::Value::Array names;
  if (gm.extras.IsObject() && gm.extras.Has("targetNames") &&
      gm.extras.Get("targetNames").IsArray())
    names = gm.extras.Get("targetNames").Get<tg::Value::Array>();
  for (size_t k = 0; k < p.targets.size(); ++k) {
    MorphTarget t;
    if (k < names.size() && names[k].IsString()) t.name = names[k].Get<std::string>();
    const auto& a = p.targets[k];
    const int tp = attr(a, "POSITION");
    t.d_position = tp >= 0 ? to_mat3(per_vertex(tp, 3, "a target's POSITION")) : MatX3f::Zero(V, 3);
    if (int n = attr(a, "NORMAL"); n >= 0)
      t.d_normal = to_mat3(per_vertex(n, 3, "a target's NORMAL"));
    if (int c = attr(a, "COLOR_0"); c >= 0) {
      RowMatXf col = per_vertex(c, 0, "a target's COLOR_0");
      if (col.cols() < 3) d.fail("a target's COLOR_0 must have 3 or 4 components");
      t.d_color = to_mat3(col.leftCols(3));
    }
    mesh.targets.push_back(std::move(t));
  }
  for (double w : gm.weights) mesh.default_weights.push_back(static_cast<float>(w));
  if (!mesh.default_weights.empty() && mesh.default_weights.size() != mesh.targets.size())
    d.fail("mesh.weights has " + std::to_string(mesh.default_weights.size()) + " entries for " +
           std::to_string(mesh.targets.size()) + " targets");

  // The mesh node, its transform (the dequantization, for our files), its parent.
  int mesh_node = -1, parent = -1;
  for (size_t i = 0; i < m.nodes.size(); ++i)
    if (m.nodes[i].mesh == 0) {
      mesh_node = static_cast<int>(i);
      break;
    }
  if (mesh_node >= 0) {
    for (size_t i = 0; i < m.nodes.size() && parent < 0; ++i)
      for (int c : m.nodes[i].children)
        if (c == mesh_node) parent = static_cast<int>(i);
    const Eigen::Matrix4d M = local_matrix(m.nodes[mesh_node]);
    const Eigen::Matrix3d L = M.topLeftCorner<3, 3>();
    if (!L.allFinite() || std::abs(L.determinant()) < 1e-30)
      d.fail("the mesh node's transform is singular");
    const Eigen::Vector3d t = M.topRightCorner<3, 1>();
    if (!L.isIdentity(0) || !t.isZero(0)) {
      const Eigen::Matrix3d N = L.inverse().transpose();
      transform(mesh.positions, L, t);
      if (mesh.normals.rows()) transform(mesh.normals, N, Eigen::Vector3d::Zero());
      for (auto& tr : mesh.targets) {
        transform(tr.d_position, L, Eigen::Vector3d::Zero());
        if (tr.d_normal.rows()) transform(tr.d_normal, N, Eigen::Vector3d::Zero());
      }
      if (mesh.normals.rows()) {
        // Normal deltas were rescaled with the base normals: renormalise both.
        for (Eigen::Index r = 0; r < V; ++r) {
          const float len = mesh.normals.row(r).norm();
          if (len > 0) {
            mesh.normals.row(r) /= len;
            for (auto& tr : mesh.targets)
              if (tr.d_normal.rows()) tr.d_normal.row(r) /= len;
          }
        }
      }
    }
  }

  // Base colour texture.
  if (p.material >= 0 && p.material < static_cast<int>(m.materials.size())) {
    const int ti = m.materials[p.material].pbrMetallicRoughness.baseColorTexture.index;
    if (ti >= 0 && ti < static_cast<int>(m.textures.size())) {
      const int si = m.textures[ti].source;
      if (si >= 0 && si < static_cast<int>(m.images.size())) {
        const auto& bytes = m.images[si].image;
        if (!bytes.empty() && bytes.size() < (size_t{1} << 30)) {
          cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1,
                      const_cast<unsigned char*>(bytes.data()));
          mesh.base_color = cv::imdecode(raw, cv::IMREAD_COLOR);
        }
        if (mesh.base_color.empty()) d.fail("the base colour image cannot be decoded");
      }
    }
  }

  // Animations: weights of the mesh node, translation and rotation of its parent.
  for (const auto& ga : m.animations) {
    Animation a;
    a.name = ga.name;
    int input = -1;
    for (const auto& c : ga.channels) {
      if (c.sampler < 0 || c.sampler >= static_cast<int>(ga.samplers.size()))
        d.fail("an animation channel names a missing sampler");
      const auto& s = ga.samplers[c.sampler];
      const bool ours = (c.target_node == mesh_node && c.target_path == "weights") ||
                        (c.target_node == parent && parent >= 0 &&
                         (c.target_path == "translation" || c.target_path == "rotation" ||
                          c.target_path == "scale"));
      if (!ours) continue;
      if (input < 0) {
        input = s.input;
        const RowMatXf t = d.floats(input, 1);
        a.times.assign(t.data(), t.data() + t.size());
      } else if (d.accessor(s.input).count != a.times.size()) {
        d.fail("animation '" + ga.name +
               "' samples its channels at different times, which this reader does not support");
      }
      const int N = a.num_frames();
      const RowMatXf out_v = d.floats(s.output);
      if (c.target_path == "weights") {
        const int K = mesh.num_targets();
        if (K == 0 || out_v.size() != static_cast<Eigen::Index>(N) * K)
          d.fail("animation '" + ga.name + "' has " + std::to_string(out_v.size()) +
                 " weights for " + std::to_string(N) + " times x " + std::to_string(K) +
                 " targets");
        a.weights = Eigen::Map<const RowMatXf>(out_v.data(), N, K);
      } else if (c.target_path == "translation") {
        if (out_v.rows() != N || out_v.cols() != 3)
          d.fail("a translation channel needs one VEC3 per time");
        a.translation = to_mat3(out_v);
      } else if (c.target_path == "scale") {
        if (out_v.rows() != N || out_v.cols() != 3)
          d.fail("a scale channel needs one VEC3 per time");
        for (int i = 0; i < N; ++i) a.scale.push_back(out_v(i, 0));
      } else {
        if (out_v.rows() != N || out_v.cols() != 4)
          d.fail("a rotation channel needs one VEC4 per time");
        for (int i = 0; i < N; ++i)
          a.rotation.emplace_back(out_v(i, 3), out_v(i, 0), out_v(i, 1), out_v(i, 2));
      }
    }
    if (input >= 0) out.animations.push_back(std::move(a));
  }
  return out;
}

}  // namespace

Asset parse_gltf(std::string_view bytes, const std::filesystem::path& name,
                 const std::filesystem::path& base_dir) {
  tg::Model model;
  tg::TinyGLTF loader;
  loader.SetImageLoader(&keep_image_bytes, &model);
  FsContext ctx{base_dir};
  tg::FsCallbacks fs{&fs_exists, &fs_expand, &fs_read, &fs_write, &ctx};
  loader.SetFsCallbacks(fs);
  std::string err, warn;
  const bool glb = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
  const std::string dir = base_dir.empty() ? std::string() : base_dir.string();
  bool ok;
  if (glb) {
    if (bytes.size() > 0xffffffffu) throw Error(name.string() + ": the file is too large");
    if (const std::string bad = check_glb(bytes); !bad.empty())
      throw Error(name.string() + ": not a readable GLB file (" + bad + ")");
    if (bytes.find("EXT_meshopt_compression") != std::string_view::npos) {
      nlohmann::json j;
      std::vector<unsigned char> bin;
      detail::split_glb(bytes, name.string(), j, bin);
      bool used = false;
      if (j.contains("extensionsUsed") && j["extensionsUsed"].is_array())
        for (const auto& e : j["extensionsUsed"]) used = used || e == "EXT_meshopt_compression";
      if (used) {
        detail::meshopt_decompress(j, bin, name.string());
        // Decoded: the file parsed next no longer uses the extension, so this
        // recurses once (checked, not assumed: a file that kept it recursed
        // without end).
        if (j.contains("extensionsUsed") && j["extensionsUsed"].is_array())
          for (const auto& e : j["extensionsUsed"])
            if (e == "EXT_meshopt_compression")
              throw Error(name.string() +
                          ": EXT_meshopt_compression: the file still uses it after decoding");
        return parse_gltf(detail::assemble_glb(j, bin), name, base_dir);
      }
    }
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn,
                                     reinterpret_cast<const unsigned char*>(bytes.data()),
                                     static_cast<unsigned int>(bytes.size()), dir);
  } else {
    ok = loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                    static_cast<unsigned int>(bytes.size()), dir);
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    throw Error(name.string() + ": not a readable glTF file (" +
                (err.empty() ? "tinygltf gave no reason" : err) + ")");
  }
  return decode(model, name.string());
}

Asset read_gltf(const std::filesystem::path& path) {
  const std::string bytes = read_file(path);
  const auto dir = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  return parse_gltf(bytes, path, dir);
}

}  // namespace hf::gltf
