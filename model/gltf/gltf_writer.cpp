// glTF writer: builds a tinygltf::Model from the plain structs of
// morph_mesh.h, serialises it to memory with tinygltf, and writes the bytes
// atomically.
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/gltf/gltf_io.h"

namespace hf::gltf {
namespace {

namespace tg = tinygltf;

// Accumulates the single binary buffer and its views and accessors.
class Builder {
 public:
  explicit Builder(tg::Model& m) : m_(m) { m_.buffers.emplace_back(); }
  std::vector<unsigned char>& bin() { return m_.buffers[0].data; }

  // Appends `bytes` (4-byte aligned) as a new bufferView; returns its index.
  int view(const void* data, size_t bytes, int target = 0, int stride = 0) {
    auto& b = bin();
    while (b.size() % 4) b.push_back(0);
    tg::BufferView v;
    v.buffer = 0;
    v.byteOffset = b.size();
    v.byteLength = bytes;
    v.byteStride = static_cast<size_t>(stride);
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    b.insert(b.end(), p, p + bytes);
    m_.bufferViews.push_back(v);
    return static_cast<int>(m_.bufferViews.size()) - 1;
  }

  int accessor(int view, int component, int type, size_t count, bool normalized = false,
               std::vector<double> min = {}, std::vector<double> max = {}) {
    tg::Accessor a;
    a.bufferView = view;
    a.componentType = component;
    a.type = type;
    a.count = count;
    a.normalized = normalized;
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    m_.accessors.push_back(a);
    return static_cast<int>(m_.accessors.size()) - 1;
  }

 private:
  tg::Model& m_;
};

// Per-column min and max of a row-major float matrix, as glTF wants them
// (exact float32 values, so the validator's comparison with the data holds).
template <typename Mat>
void min_max(const Mat& x, std::vector<double>& lo, std::vector<double>& hi) {
  lo.assign(x.cols(), std::numeric_limits<double>::infinity());
  hi.assign(x.cols(), -std::numeric_limits<double>::infinity());
  for (Eigen::Index r = 0; r < x.rows(); ++r)
    for (Eigen::Index c = 0; c < x.cols(); ++c) {
      lo[c] = std::min(lo[c], static_cast<double>(x(r, c)));
      hi[c] = std::max(hi[c], static_cast<double>(x(r, c)));
    }
}

int float_vec(
    Builder& b,
    const Eigen::Ref<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>&
        x,
    int type, bool with_min_max, int target = TINYGLTF_TARGET_ARRAY_BUFFER) {
  const int v = b.view(x.data(), sizeof(float) * x.size(), target);
  std::vector<double> lo, hi;
  if (with_min_max) min_max(x, lo, hi);
  return b.accessor(v, TINYGLTF_COMPONENT_TYPE_FLOAT, type, x.rows(), false, lo, hi);
}

// Quantizes positions (or position deltas when `offset` is zero) onto the
// grid q = round((x - offset) / step) as SHORT x 4 (the fourth is padding).
int short_positions(Builder& b, const MatX3f& x, const Eigen::Vector3d& offset, double step) {
  std::vector<int16_t> q(4 * x.rows(), 0);
  std::vector<double> lo(3, 32767), hi(3, -32767);
  for (Eigen::Index r = 0; r < x.rows(); ++r)
    for (int c = 0; c < 3; ++c) {
      const double v = std::round((x(r, c) - offset[c]) / step);
      const auto s = static_cast<int16_t>(std::clamp(v, -32767.0, 32767.0));
      q[4 * r + c] = s;
      lo[c] = std::min(lo[c], static_cast<double>(s));
      hi[c] = std::max(hi[c], static_cast<double>(s));
    }
  const int v = b.view(q.data(), q.size() * sizeof(int16_t), TINYGLTF_TARGET_ARRAY_BUFFER, 8);
  return b.accessor(v, TINYGLTF_COMPONENT_TYPE_SHORT, TINYGLTF_TYPE_VEC3, x.rows(), false, lo, hi);
}

// Unit vectors (or their deltas, clamped to [-1, 1]) as BYTE normalized x 4.
int byte_normals(Builder& b, const MatX3f& n) {
  std::vector<int8_t> q(4 * n.rows(), 0);
  for (Eigen::Index r = 0; r < n.rows(); ++r)
    for (int c = 0; c < 3; ++c)
      q[4 * r + c] = static_cast<int8_t>(std::lround(std::clamp(n(r, c), -1.0f, 1.0f) * 127.0f));
  const int v = b.view(q.data(), q.size(), TINYGLTF_TARGET_ARRAY_BUFFER, 4);
  return b.accessor(v, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_TYPE_VEC3, n.rows(), true);
}

int ushort_uvs(Builder& b, const MatX2f& uv) {
  std::vector<uint16_t> q(2 * uv.rows());
  for (Eigen::Index r = 0; r < uv.rows(); ++r)
    for (int c = 0; c < 2; ++c)
      q[2 * r + c] =
          static_cast<uint16_t>(std::lround(std::clamp(uv(r, c), 0.0f, 1.0f) * 65535.0f));
  const int v = b.view(q.data(), q.size() * sizeof(uint16_t), TINYGLTF_TARGET_ARRAY_BUFFER);
  return b.accessor(v, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC2, uv.rows(), true);
}

int indices(Builder& b, const MatX3i& f, int num_vertices) {
  const size_t n = static_cast<size_t>(f.size());
  int v;
  int comp;
  if (num_vertices <= 65535) {
    std::vector<uint16_t> q(n);
    for (size_t i = 0; i < n; ++i) q[i] = static_cast<uint16_t>(f.data()[i]);
    v = b.view(q.data(), n * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    comp = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  } else {
    std::vector<uint32_t> q(n);
    for (size_t i = 0; i < n; ++i) q[i] = static_cast<uint32_t>(f.data()[i]);
    v = b.view(q.data(), n * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    comp = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  }
  return b.accessor(v, comp, TINYGLTF_TYPE_SCALAR, n);
}

std::vector<unsigned char> encode_png(const cv::Mat& image) {
  cv::Mat img8;
  if (image.depth() == CV_8U) {
    img8 = image;
  } else if (image.depth() == CV_32F || image.depth() == CV_64F) {
    image.convertTo(img8, CV_8U, 255.0);
  } else if (image.depth() == CV_16U) {
    image.convertTo(img8, CV_8U, 1.0 / 257.0);
  } else {
    throw Error("glTF export: the base colour texture has an unsupported pixel type");
  }
  if (img8.channels() != 1 && img8.channels() != 3 && img8.channels() != 4)
    throw Error("glTF export: the base colour texture must have 1, 3 or 4 channels");
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", img8, png))
    throw Error("glTF export: PNG encoding of the texture failed");
  return png;
}

bool all_finite(const Eigen::Ref<const Eigen::MatrixXf>& x) { return x.allFinite(); }

Container resolve(Container c, const std::filesystem::path& path) {
  if (c != Container::Auto) return c;
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return std::tolower(ch); });
  if (ext == ".glb") return Container::Glb;
  if (ext == ".gltf") return Container::GltfSeparate;
  throw Error(path.string() +
              ": the output must end in .glb (one binary file) or .gltf (JSON with "
              "separate .bin and .png files)");
}

struct Built {
  tg::Model model;
  std::vector<unsigned char> png;  // the texture, when it lives outside the buffer
};

// Builds the model. In GltfSeparate mode the texture is referenced by
// `png_uri` instead of being stored in the buffer.
Built build(const Asset& asset, const WriteOptions& opt, const std::string& png_uri) {
  check_asset(asset);
  const MorphMesh& mesh = asset.mesh;
  const int V = mesh.num_vertices();
  const bool quant = opt.encoding == Encoding::Quantized;
  Built out;
  tg::Model& m = out.model;
  m.asset.version = "2.0";
  m.asset.generator = opt.generator;
  Builder b(m);

  // The quantization grid: one uniform step for all axes (a non-uniform node
  // scale would bend the normals), large enough for every morphed position.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  double step = 1.0;
  if (quant) {
    const Eigen::Vector3f lo = mesh.positions.colwise().minCoeff();
    const Eigen::Vector3f hi = mesh.positions.colwise().maxCoeff();
    offset = (0.5 * (lo + hi)).cast<double>();
    double half = 0.5 * (hi - lo).cast<double>().maxCoeff();
    for (const auto& t : mesh.targets)
      half = std::max(half, static_cast<double>(t.d_position.cwiseAbs().maxCoeff()));
    step = std::max(half, 1e-6) / 32767.0;
  }

  tg::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  if (quant) {
    prim.attributes["POSITION"] = short_positions(b, mesh.positions, offset, step);
    prim.attributes["NORMAL"] = byte_normals(b, mesh.normals);
    if (mesh.uvs.rows()) prim.attributes["TEXCOORD_0"] = ushort_uvs(b, mesh.uvs);
  } else {
    prim.attributes["POSITION"] = float_vec(b, mesh.positions, TINYGLTF_TYPE_VEC3, true);
    prim.attributes["NORMAL"] = float_vec(b, mesh.normals, TINYGLTF_TYPE_VEC3, false);
    if (mesh.uvs.rows())
      prim.attributes["TEXCOORD_0"] = float_vec(b, mesh.uvs, TINYGLTF_TYPE_VEC2, false);
  }
  if (mesh.colors.rows())
    prim.attributes["COLOR_0"] = float_vec(b, mesh.colors, TINYGLTF_TYPE_VEC3, false);
  prim.indices = indices(b, mesh.triangles, V);

  tg::Value::Array names;
  for (const auto& t : mesh.targets) {
    std::map<std::string, int> attrs;
    if (quant) {
      attrs["POSITION"] = short_positions(b, t.d_position, Eigen::Vector3d::Zero(), step);
      if (t.d_normal.rows()) attrs["NORMAL"] = byte_normals(b, t.d_normal);
    } else {
      attrs["POSITION"] = float_vec(b, t.d_position, TINYGLTF_TYPE_VEC3, true);
      if (t.d_normal.rows()) attrs["NORMAL"] = float_vec(b, t.d_normal, TINYGLTF_TYPE_VEC3, false);
    }
    if (t.d_color.rows()) attrs["COLOR_0"] = float_vec(b, t.d_color, TINYGLTF_TYPE_VEC3, false);
    prim.targets.push_back(attrs);
    names.emplace_back(t.name);
  }

  // Material: the base colour texture, or a plain skin tone without one.
  tg::Material mat;
  mat.name = "skin";
  mat.doubleSided = true;  // an open surface: its back shows through the holes
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 0.7;
  if (!mesh.base_color.empty() && mesh.uvs.rows()) {
    tg::Image img;
    img.name = "base_color";
    if (png_uri.empty()) {
      const std::vector<unsigned char> png = encode_png(mesh.base_color);
      img.bufferView = b.view(png.data(), png.size());
      img.mimeType = "image/png";
    } else {
      out.png = encode_png(mesh.base_color);
      img.uri = png_uri;
    }
    m.images.push_back(img);
    tg::Sampler s;
    s.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    s.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    s.wrapS = s.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    m.samplers.push_back(s);
    tg::Texture tex;
    tex.sampler = 0;
    tex.source = 0;
    m.textures.push_back(tex);
    mat.pbrMetallicRoughness.baseColorTexture.index = 0;
  } else {
    mat.pbrMetallicRoughness.baseColorFactor = {0.8, 0.62, 0.53, 1.0};
  }
  m.materials.push_back(mat);
  prim.material = 0;

  tg::Mesh gm;
  gm.name = mesh.name;
  gm.primitives.push_back(prim);
  for (float w : mesh.default_weights) gm.weights.push_back(w);
  if (gm.weights.empty() && !mesh.targets.empty()) gm.weights.assign(mesh.targets.size(), 0.0);
  if (!mesh.targets.empty()) {
    tg::Value::Object extras;
    extras["targetNames"] = tg::Value(std::move(names));
    gm.extras = tg::Value(std::move(extras));
  }
  m.meshes.push_back(gm);

  // Nodes: 0 root (mm -> m), 1 head (pose), 2 face (mesh, dequantization).
  tg::Node root, head, face;
  root.name = "heightface";
  root.scale = {opt.metres_per_unit, opt.metres_per_unit, opt.metres_per_unit};
  root.children = {1};
  head.name = "head";
  head.children = {2};
  face.name = mesh.name;
  face.mesh = 0;
  if (quant) {
    face.translation = {offset[0], offset[1], offset[2]};
    face.scale = {step, step, step};
  }
  // The head rests in the first frame's pose, so a viewer without animation
  // shows the face where the performance starts.
  for (const auto& a : asset.animations) {
    if (a.translation.rows() && head.translation.empty())
      head.translation = {a.translation(0, 0), a.translation(0, 1), a.translation(0, 2)};
    if (!a.scale.empty() && head.scale.empty()) head.scale = {a.scale[0], a.scale[0], a.scale[0]};
    if (!a.rotation.empty() && head.rotation.empty()) {
      const Eigen::Quaternionf q = a.rotation[0].normalized();
      head.rotation = {q.x(), q.y(), q.z(), q.w()};
    }
  }
  m.nodes = {root, head, face};
  tg::Scene scene;
  scene.name = "Heightface";
  scene.nodes = {0};
  m.scenes.push_back(scene);
  m.defaultScene = 0;

  for (const auto& a : asset.animations) {
    tg::Animation ga;
    ga.name = a.name;
    const int N = a.num_frames();
    std::vector<double> tmin{a.times.front()}, tmax{a.times.back()};
    const int tv = b.view(a.times.data(), a.times.size() * sizeof(float));
    const int input =
        b.accessor(tv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, N, false, tmin, tmax);
    auto add_channel = [&](int output, int node, const char* path) {
      tg::AnimationSampler s;
      s.input = input;
      s.output = output;
      s.interpolation = "LINEAR";
      ga.samplers.push_back(s);
      tg::AnimationChannel c;
      c.sampler = static_cast<int>(ga.samplers.size()) - 1;
      c.target_node = node;
      c.target_path = path;
      ga.channels.push_back(c);
    };
    if (a.weights.size()) {
      // Row-major: all K weights of frame 0, then frame 1, ... (glTF's order).
      const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> w = a.weights;
      const int wv = b.view(w.data(), w.size() * sizeof(float));
      add_channel(b.accessor(wv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, w.size()), 2,
                  "weights");
    }
    if (a.translation.rows()) {
      const int v = b.view(a.translation.data(), a.translation.size() * sizeof(float));
      add_channel(b.accessor(v, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, N), 1,
                  "translation");
    }
    if (!a.rotation.empty()) {
      std::vector<float> q(4 * N);
      for (int i = 0; i < N; ++i) {
        Eigen::Quaternionf r = a.rotation[i].normalized();
        // Keep consecutive quaternions in one hemisphere: slerp takes the short way.
        if (i > 0 && (q[4 * i - 4] * r.x() + q[4 * i - 3] * r.y() + q[4 * i - 2] * r.z() +
                      q[4 * i - 1] * r.w()) < 0)
          r.coeffs() = -r.coeffs();
        q[4 * i] = r.x();
        q[4 * i + 1] = r.y();
        q[4 * i + 2] = r.z();
        q[4 * i + 3] = r.w();
      }
      const int v = b.view(q.data(), q.size() * sizeof(float));
      add_channel(b.accessor(v, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, N), 1,
                  "rotation");
    }
    if (!a.scale.empty()) {
      std::vector<float> s3;
      for (float x : a.scale) s3.insert(s3.end(), {x, x, x});
      const int v = b.view(s3.data(), s3.size() * sizeof(float));
      add_channel(b.accessor(v, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, N), 1, "scale");
    }
    if (!ga.channels.empty()) m.animations.push_back(ga);
  }
  if (quant) {
    m.extensionsUsed.push_back("KHR_mesh_quantization");
    m.extensionsRequired.push_back("KHR_mesh_quantization");
  }
  while (b.bin().size() % 4) b.bin().push_back(0);
  return out;
}

std::string serialise(const tg::Model& model, bool binary, bool pretty) {
  tg::TinyGLTF gltf;
  // Images are either in the buffer or already named by uri: tinygltf must not
  // re-encode them.
  gltf.SetImageWriter(nullptr, nullptr);
  std::ostringstream os(std::ios::binary);
  if (!gltf.WriteGltfSceneToStream(&model, os, pretty, binary))
    throw Error("glTF export: tinygltf could not serialise the model");
  return os.str();
}

}  // namespace

std::vector<std::string> target_warnings(const MorphMesh& mesh) {
  std::vector<std::string> w;
  const int K = mesh.num_targets();
  if (K == 0) return w;
  const auto& t = mesh.targets.front();
  const int attrs = 1 + (t.d_normal.rows() ? 1 : 0) + (t.d_color.rows() ? 1 : 0);
  if (K * attrs > kGuaranteedMorphedAttributes)
    w.push_back(
        std::to_string(K) + " morph targets x " + std::to_string(attrs) +
        " attributes = " + std::to_string(K * attrs) + " morphed attributes, more than the " +
        std::to_string(kGuaranteedMorphedAttributes) +
        " glTF guarantees: three.js, Babylon.js and Blender take them, some engines use only the "
        "first ones (export fewer with --modes)");
  if (K > kCommonMaxTargets)
    w.push_back(
        std::to_string(K) + " morph targets, more than the " + std::to_string(kCommonMaxTargets) +
        " most engines take (Unity's and Unreal's importers, glTFast): export fewer with --modes");
  return w;
}

void check_asset(const Asset& asset) {
  const MorphMesh& m = asset.mesh;
  const auto V = m.positions.rows();
  const std::string where = "glTF export of mesh '" + m.name + "': ";
  if (V == 0 || m.triangles.rows() == 0) throw Error(where + "the mesh is empty");
  if (m.normals.rows() != V) throw Error(where + "needs one normal per vertex");
  if (m.uvs.rows() && m.uvs.rows() != V) throw Error(where + "needs one UV per vertex or none");
  if (m.colors.rows() && m.colors.rows() != V)
    throw Error(where + "needs one colour per vertex or none");
  if (m.triangles.minCoeff() < 0 || m.triangles.maxCoeff() >= V)
    throw Error(where + "a triangle indexes a vertex that does not exist");
  if (!all_finite(m.positions) || !all_finite(m.normals) || (m.uvs.rows() && !all_finite(m.uvs)))
    throw Error(where + "positions, normals or UVs hold NaN or infinity");
  for (size_t k = 0; k < m.targets.size(); ++k) {
    const auto& t = m.targets[k];
    const auto& t0 = m.targets[0];
    const std::string tn = "morph target " + std::to_string(k) + " ('" + t.name + "') ";
    if (t.d_position.rows() != V) throw Error(where + tn + "needs one position delta per vertex");
    if ((t.d_normal.rows() != 0) != (t0.d_normal.rows() != 0) ||
        (t.d_color.rows() != 0) != (t0.d_color.rows() != 0))
      throw Error(where + tn +
                  "has other attributes than target 0; glTF needs the same set in every target");
    if (t.d_normal.rows() && t.d_normal.rows() != V)
      throw Error(where + tn + "needs one normal delta per vertex");
    if (t.d_color.rows() && t.d_color.rows() != V)
      throw Error(where + tn + "needs one colour delta per vertex");
    if (!all_finite(t.d_position) || (t.d_normal.rows() && !all_finite(t.d_normal)) ||
        (t.d_color.rows() && !all_finite(t.d_color)))
      throw Error(where + tn + "holds NaN or infinity");
  }
  if (!m.default_weights.empty() && m.default_weights.size() != m.targets.size())
    throw Error(where + "has " + std::to_string(m.default_weights.size()) +
                " default weights for " + std::to_string(m.targets.size()) + " targets");
  for (const auto& a : asset.animations) {
    const std::string an = where + "animation '" + a.name + "' ";
    const int N = a.num_frames();
    if (N == 0) throw Error(an + "has no frames");
    for (int i = 0; i < N; ++i) {
      if (!std::isfinite(a.times[i]) || a.times[i] < 0 || (i > 0 && !(a.times[i] > a.times[i - 1])))
        throw Error(an + "needs finite, non-negative, strictly increasing times (frame " +
                    std::to_string(i) + ")");
    }
    if (a.weights.size() && (a.weights.rows() != N || a.weights.cols() != m.num_targets()))
      throw Error(an + "has " + std::to_string(a.weights.rows()) + " x " +
                  std::to_string(a.weights.cols()) + " weights; it needs " + std::to_string(N) +
                  " frames x " + std::to_string(m.num_targets()) + " targets");
    if (a.weights.size() && (!a.weights.allFinite()))
      throw Error(an + "has weights that are NaN or infinite");
    if (a.translation.rows() && a.translation.rows() != N)
      throw Error(an + "needs one translation per frame");
    if (a.translation.rows() && !all_finite(a.translation))
      throw Error(an + "has a translation that is not finite");
    if (!a.rotation.empty() && static_cast<int>(a.rotation.size()) != N)
      throw Error(an + "needs one rotation per frame");
    if (!a.scale.empty() && static_cast<int>(a.scale.size()) != N)
      throw Error(an + "needs one scale per frame");
    for (float x : a.scale)
      if (!(x > 0) || !std::isfinite(x)) throw Error(an + "has a scale that is not positive");
    for (const auto& q : a.rotation)
      if (!q.coeffs().allFinite() || q.norm() < 1e-6f)
        throw Error(an + "has a rotation that is not a quaternion");
  }
}

std::string encode_glb(const Asset& asset, const WriteOptions& options,
                       std::vector<std::string>* warnings) {
  Built built = build(asset, options, "");
  if (warnings) *warnings = target_warnings(asset.mesh);
  return serialise(built.model, true, false);
}

WriteReport write_gltf(const std::filesystem::path& path, const Asset& asset,
                       const WriteOptions& options) {
  WriteReport r;
  r.warnings = target_warnings(asset.mesh);
  r.targets = asset.mesh.num_targets();
  if (r.targets) {
    const auto& t = asset.mesh.targets.front();
    r.morphed_attributes =
        r.targets * (1 + (t.d_normal.rows() ? 1 : 0) + (t.d_color.rows() ? 1 : 0));
  }
  const Container c = resolve(options.container, path);
  auto add = [&](const std::filesystem::path& p, std::string_view bytes) {
    write_file_atomic(p, bytes);
    r.files.push_back({p, bytes.size()});
    r.total_bytes += bytes.size();
  };
  if (c == Container::Glb) {
    add(path, encode_glb(asset, options));
    return r;
  }
  const std::string stem = path.stem().string();
  const std::string bin_name = stem + ".bin";
  const std::string png_name = stem + "_basecolor.png";
  Built built = build(asset, options, png_name);
  // tinygltf embeds buffers of a JSON glTF as data URIs; take the bytes out,
  // serialise, then point the buffer at the .bin file.
  std::vector<unsigned char> bin;
  bin.swap(built.model.buffers[0].data);
  nlohmann::json j = nlohmann::json::parse(serialise(built.model, false, false));
  j["buffers"][0] = {{"byteLength", bin.size()}, {"uri", bin_name}};
  const std::filesystem::path dir = path.parent_path();
  add(dir / bin_name, std::string_view(reinterpret_cast<const char*>(bin.data()), bin.size()));
  if (!built.png.empty())
    add(dir / png_name,
        std::string_view(reinterpret_cast<const char*>(built.png.data()), built.png.size()));
  // The JSON last: it is the file that names the others.
  add(path, j.dump(options.pretty_json ? 2 : -1));
  return r;
}

}  // namespace hf::gltf
