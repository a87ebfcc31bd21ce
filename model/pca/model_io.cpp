#include "model/pca/model_io.h"

#include <fcntl.h>
#include <signal.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/pca/masked_fill.h"

namespace hf::pca {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr char kFormat[] = "heightface-model";
constexpr char kGramMagic[8] = {'H', 'F', 'G', 'R', 'A', 'M', '1', '\0'};
constexpr char kFillMagic[8] = {'H', 'F', 'F', 'I', 'L', 'L', '1', '\0'};

// --- writing -----------------------------------------------------------------

json pose_json(const Pose& p) {
  json r = json::array();
  for (int i = 0; i < 3; ++i) r.push_back({p.R(i, 0), p.R(i, 1), p.R(i, 2)});
  return {{"rotation", r}, {"translation", {p.t.x(), p.t.y(), p.t.z()}}, {"scale", p.scale}};
}

template <class M>
json rows_json(const M& m) {
  json a = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json r = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) r.push_back(m(i, c));
    a.push_back(std::move(r));
  }
  return a;
}

json vec_json(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}
json vec_json(const Eigen::VectorXf& v) {
  return std::vector<float>(v.data(), v.data() + v.size());
}

json ref_json(const ImageRef& r) {
  return {{"file", r.file}, {"scale", r.scale}, {"offset", r.offset}};
}

void write_gram(const fs::path& path, const TrainingGram& g) {
  const int32_t n = g.num_frames(), blocks = 3;
  std::string bytes(kGramMagic, 8);
  bytes.append(reinterpret_cast<const char*>(&n), 4);
  bytes.append(reinterpret_cast<const char*>(&blocks), 4);
  for (const Eigen::MatrixXd* m : {&g.shape, &g.height, &g.texture}) {
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> r = *m;
    bytes.append(reinterpret_cast<const char*>(r.data()),
                 sizeof(double) * static_cast<std::size_t>(r.size()));
  }
  write_file_atomic(path, bytes);
}

json colour_json(const cv::Vec3f& c) { return {c[0], c[1], c[2]}; }

json substitute_json(const geom::SubstituteOptions& o) {
  return {{"mouth_depth_mm", o.mouth_depth_mm},
          {"mouth_ramp_px", o.mouth_ramp_px},
          {"mouth_colour", colour_json(o.mouth_colour)},
          {"eyeball_radius_mm", o.eyeball_radius_mm},
          {"iris_fraction", o.iris_fraction},
          {"pupil_fraction", o.pupil_fraction},
          {"sclera_colour", colour_json(o.sclera_colour)},
          {"iris_colour", colour_json(o.iris_colour)},
          {"pupil_colour", colour_json(o.pupil_colour)},
          {"lid_shadow_px", o.lid_shadow_px},
          {"max_slope", o.max_slope}};
}

template <class T>
void append_pod(std::string& bytes, const T* data, std::size_t n) {
  bytes.append(reinterpret_cast<const char*>(data), sizeof(T) * n);
}

// masked_fill.bin: magic, int32 R, K, T, int32 texels[T], float32 height
// (K + 1 columns of T), texture (K + 1 columns of 3T), substitute (T rows of 5).
void write_masked_fill(const fs::path& path, const MaskedFill& f, int R) {
  const int32_t head[3] = {R, static_cast<int32_t>(f.height.cols()) - 1, f.num_texels()};
  std::string bytes(kFillMagic, 8);
  append_pod(bytes, head, 3);
  append_pod(bytes, f.texels.data(), f.texels.size());
  append_pod(bytes, f.height.data(), static_cast<std::size_t>(f.height.size()));
  append_pod(bytes, f.texture.data(), static_cast<std::size_t>(f.texture.size()));
  Eigen::Matrix<float, Eigen::Dynamic, 5, Eigen::RowMajor> sub = f.substitute;
  append_pod(bytes, sub.data(), static_cast<std::size_t>(sub.size()));
  write_file_atomic(path, bytes);
}

// --- reading -----------------------------------------------------------------

struct Reader {
  fs::path name;
  [[noreturn]] void fail(const std::string& what) const { throw parse_error(name, 0, what); }

  const json& field(const json& j, const char* key, const std::string& where) const {
    if (!j.is_object()) fail(where + " must be an object");
    auto it = j.find(key);
    if (it == j.end()) {
      std::string msg = "\"";
      msg.append(key).append("\" is missing");
      if (!where.empty()) msg.append(" in ").append(where);
      fail(msg);
    }
    return *it;
  }
  double number(const json& j, const std::string& what) const {
    if (!j.is_number()) fail(what + " must be a number");
    double v = j.get<double>();
    if (!std::isfinite(v)) fail(what + " must be finite");
    return v;
  }
  int integer(const json& j, const std::string& what) const {
    if (!j.is_number_integer()) fail(what + " must be an integer");
    return static_cast<int>(std::clamp<int64_t>(j.get<int64_t>(), INT32_MIN, INT32_MAX));
  }
  std::string string(const json& j, const std::string& what) const {
    if (!j.is_string()) fail(what + " must be a string");
    return j.get<std::string>();
  }
  const json& array(const json& j, const std::string& what, std::size_t size) const {
    if (!j.is_array()) fail(what + " must be an array");
    if (size != static_cast<std::size_t>(-1) && j.size() != size)
      fail(what + " has " + std::to_string(j.size()) + " entries, expected " +
           std::to_string(size));
    return j;
  }
  // A rows x cols array of arrays of numbers into an Eigen matrix.
  template <class M>
  void matrix(const json& j, const std::string& what, std::size_t rows, int cols, M& out) const {
    array(j, what, rows);
    out.resize(static_cast<Eigen::Index>(j.size()), cols);
    for (std::size_t i = 0; i < j.size(); ++i) {
      const json& r =
          array(j[i], what + "[" + std::to_string(i) + "]", static_cast<std::size_t>(cols));
      for (int c = 0; c < cols; ++c)
        out(static_cast<Eigen::Index>(i), c) =
            static_cast<typename M::Scalar>(number(r[static_cast<std::size_t>(c)], what));
    }
  }
  Eigen::VectorXd vector(const json& j, const std::string& what, std::size_t size) const {
    array(j, what, size);
    Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
    for (std::size_t i = 0; i < j.size(); ++i) v[static_cast<Eigen::Index>(i)] = number(j[i], what);
    return v;
  }
  ImageRef ref(const json& j, const std::string& what) const {
    ImageRef r;
    r.file = string(field(j, "file", what), what + ".file");
    if (r.file.empty() || r.file.find("..") != std::string::npos || r.file[0] == '/')
      fail(what + ".file must be a relative path inside the model folder");
    r.scale = number(field(j, "scale", what), what + ".scale");
    r.offset = number(field(j, "offset", what), what + ".offset");
    return r;
  }
};

ModelHeader parse_checked(std::string_view text, const fs::path& name) {
  Reader rd{name};
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    rd.fail(std::string("not valid JSON (") + e.what() + ")");
  }
  if (!j.is_object()) rd.fail("the top level must be an object");
  if (auto it = j.find("format"); it == j.end() || !it->is_string() || *it != kFormat)
    rd.fail("this is not a Heightface model (\"format\" must be \"heightface-model\")");
  int version = rd.integer(rd.field(j, "version", ""), "\"version\"");
  if (version != kModelFormatVersion)
    rd.fail("model format version " + std::to_string(version) +
            " is not supported (this build reads version " + std::to_string(kModelFormatVersion) +
            "); rebuild the model with this version of heightface-cli");

  ModelHeader h;
  AppearanceModel& m = h.model;
  const int R = rd.integer(rd.field(j, "image_size", ""), "\"image_size\"");
  if (R < 1 || R > 16384)
    rd.fail("\"image_size\" " + std::to_string(R) + " is out of range (1..16384)");
  const int L = rd.integer(rd.field(j, "num_landmarks", ""), "\"num_landmarks\"");
  const int K = rd.integer(rd.field(j, "num_modes", ""), "\"num_modes\"");
  const int N = rd.integer(rd.field(j, "num_frames", ""), "\"num_frames\"");
  h.num_texels = rd.integer(rd.field(j, "num_texels", ""), "\"num_texels\"");
  if (L < 3) rd.fail("\"num_landmarks\" must be at least 3");
  if (K < 0 || N < 0) rd.fail("\"num_modes\" and \"num_frames\" must not be negative");
  if (h.num_texels < 1 || static_cast<int64_t>(h.num_texels) > static_cast<int64_t>(R) * R)
    rd.fail("\"num_texels\" " + std::to_string(h.num_texels) + " does not fit an image of " +
            std::to_string(R) + "^2");
  m.fps = rd.number(rd.field(j, "fps", ""), "\"fps\"");

  const json& topo = rd.field(j, "topology", "");
  m.topology.image_size = R;
  const json& tris = rd.array(rd.field(topo, "triangles", "topology"), "topology.triangles",
                              static_cast<std::size_t>(-1));
  rd.matrix(tris, "topology.triangles", tris.size(), 3, m.topology.triangles);
  if (m.topology.triangles.size() &&
      (m.topology.triangles.minCoeff() < 0 || m.topology.triangles.maxCoeff() >= L))
    rd.fail("topology.triangles index a landmark outside 0.." + std::to_string(L - 1));
  rd.matrix(rd.field(topo, "mean_px", "topology"), "topology.mean_px", static_cast<std::size_t>(L),
            2, m.topology.mean_px);
  rd.matrix(rd.field(topo, "mean_img", "topology"), "topology.mean_img",
            static_cast<std::size_t>(L), 2, m.topology.mean_img);
  if (auto names = j.find("landmark_names"); names != j.end() && !names->is_null()) {
    const json& a = rd.array(*names, "landmark_names", static_cast<std::size_t>(L));
    for (std::size_t l = 0; l < a.size(); ++l)
      m.landmark_names.push_back(rd.string(a[l], "landmark_names[" + std::to_string(l) + "]"));
  }
  if (auto rb = topo.find("ray_base"); rb != topo.end()) {  // absent: linear (written before)
    const std::string base = rd.string(*rb, "topology.ray_base");
    if (!geom::ray_base_from_string(base, &m.topology.ray_base))
      rd.fail("\"topology.ray_base\" \"" + base + "\" is neither \"linear\" nor \"pn\"");
  }
  if (auto rs = topo.find("ray_smoothing");
      rs != topo.end()) {  // absent: written before the rays were smoothed
    m.topology.ray_smoothing = rd.integer(*rs, "topology.ray_smoothing");
    if (m.topology.ray_smoothing < 0 || m.topology.ray_smoothing > 16)
      rd.fail("\"topology.ray_smoothing\" " + std::to_string(m.topology.ray_smoothing) +
              " is out of range (0..16)");
  }

  const json& al = rd.field(j, "alignment", "");
  std::string sc = rd.string(rd.field(al, "scaling", "alignment"), "alignment.scaling");
  if (sc == "rigid")
    m.scaling = Scaling::Rigid;
  else if (sc == "similarity")
    m.scaling = Scaling::Similarity;
  else
    rd.fail("alignment.scaling must be \"rigid\" or \"similarity\"");

  const json& bw = rd.field(j, "block_weights", "");
  std::string wt = rd.string(rd.field(bw, "weighting", "block_weights"), "block_weights.weighting");
  if (wt == "equal_variance")
    m.weighting = BlockWeighting::EqualVariance;
  else if (wt == "manual")
    m.weighting = BlockWeighting::Manual;
  else
    rd.fail("block_weights.weighting must be \"equal_variance\" or \"manual\"");
  m.weights.shape = rd.number(rd.field(bw, "shape", "block_weights"), "block_weights.shape");
  m.weights.height = rd.number(rd.field(bw, "height", "block_weights"), "block_weights.height");
  m.weights.texture = rd.number(rd.field(bw, "texture", "block_weights"), "block_weights.texture");
  if (m.weights.shape < 0 || m.weights.height < 0 || m.weights.texture < 0)
    rd.fail("block weights must not be negative");
  const json& bv = rd.field(j, "block_variance", "");
  m.block_variance = {
      rd.number(rd.field(bv, "shape", "block_variance"), "block_variance.shape"),
      rd.number(rd.field(bv, "height", "block_variance"), "block_variance.height"),
      rd.number(rd.field(bv, "texture", "block_variance"), "block_variance.texture")};

  rd.matrix(rd.field(j, "mean_shape", ""), "mean_shape", static_cast<std::size_t>(L), 3,
            m.mean_shape);
  const json& sm =
      rd.array(rd.field(j, "shape_modes", ""), "shape_modes", static_cast<std::size_t>(K));
  m.shape_modes.resize(3 * L, K);
  for (int k = 0; k < K; ++k) {
    MatX3f d;
    rd.matrix(sm[static_cast<std::size_t>(k)], "shape_modes[" + std::to_string(k) + "]",
              static_cast<std::size_t>(L), 3, d);
    m.shape_modes.col(k) = Eigen::Map<const Eigen::VectorXf>(d.data(), 3 * L);
  }
  m.eigenvalues =
      rd.vector(rd.field(j, "eigenvalues", ""), "eigenvalues", static_cast<std::size_t>(K));
  m.all_eigenvalues = rd.vector(rd.field(j, "all_eigenvalues", ""), "all_eigenvalues",
                                static_cast<std::size_t>(-1));
  if (m.all_eigenvalues.size() < K)
    rd.fail("all_eigenvalues has fewer entries than there are modes");
  if (m.all_eigenvalues.size() && m.all_eigenvalues.minCoeff() < 0)
    rd.fail("eigenvalues must not be negative");
  for (int k = 0; k < K; ++k)
    if (m.eigenvalues[k] != m.all_eigenvalues[k])
      rd.fail("eigenvalues must be the first num_modes of all_eigenvalues");

  h.mask_file = rd.string(rd.field(j, "mask", ""), "\"mask\"");
  const json& im = rd.field(j, "images", "");
  h.mean_texture = rd.ref(rd.field(im, "mean_texture", "images"), "images.mean_texture");
  h.mean_height = rd.ref(rd.field(im, "mean_height", "images"), "images.mean_height");
  const json& modes =
      rd.array(rd.field(im, "modes", "images"), "images.modes", static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k) {
    std::string w = "images.modes[" + std::to_string(k) + "]";
    h.mode_texture.push_back(
        rd.ref(rd.field(modes[static_cast<std::size_t>(k)], "texture", w), w + ".texture"));
    h.mode_height.push_back(
        rd.ref(rd.field(modes[static_cast<std::size_t>(k)], "height", w), w + ".height"));
  }

  const json& frames = rd.array(rd.field(j, "frames", ""), "frames", static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) {
    const json& f = frames[static_cast<std::size_t>(i)];
    std::string w = "frames[" + std::to_string(i) + "]";
    TrainingFrame t;
    t.frame = rd.integer(rd.field(f, "frame", w), w + ".frame");
    const json& p = rd.field(f, "pose", w);
    Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> Rm;
    rd.matrix(rd.field(p, "rotation", w + ".pose"), w + ".pose.rotation", 3, 3, Rm);
    t.pose.R = Rm;
    if ((t.pose.R * t.pose.R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4)
      rd.fail(w + ".pose.rotation is not a rotation matrix");
    t.pose.t = rd.vector(rd.field(p, "translation", w + ".pose"), w + ".pose.translation", 3);
    t.pose.scale = rd.number(rd.field(p, "scale", w + ".pose"), w + ".pose.scale");
    if (!(t.pose.scale > 0)) rd.fail(w + ".pose.scale must be positive");
    t.params = rd.vector(rd.field(f, "params", w), w + ".params", static_cast<std::size_t>(K))
                   .cast<float>();
    t.residual = rd.number(rd.field(f, "residual", w), w + ".residual");
    m.frames.push_back(std::move(t));
  }
  if (auto g = j.find("gram"); g != j.end() && !g->is_null())
    h.gram_file = rd.string(rd.field(*g, "file", "gram"), "gram.file");
  if (auto f = j.find("masked_fill"); f != j.end() && !f->is_null()) {
    h.masked_fill_file = rd.string(rd.field(*f, "file", "masked_fill"), "masked_fill.file");
    if (h.masked_fill_file.empty() || h.masked_fill_file.find("..") != std::string::npos ||
        h.masked_fill_file[0] == '/')
      rd.fail("masked_fill.file must be a relative path inside the model folder");
    h.masked_fill_texels = rd.integer(rd.field(*f, "texels", "masked_fill"), "masked_fill.texels");
    if (rd.integer(rd.field(*f, "version", "masked_fill"), "masked_fill.version") !=
        kMaskedFillVersion)
      h.masked_fill_file.clear();  // made another way: ignored (computed when needed)
    if (h.masked_fill_texels < 0 ||
        static_cast<int64_t>(h.masked_fill_texels) > static_cast<int64_t>(R) * R)
      rd.fail("masked_fill.texels is out of range");
    const json& so = rd.field(*f, "options", "masked_fill");
    auto num = [&](const char* key) {
      return static_cast<float>(rd.number(rd.field(so, key, "masked_fill.options"),
                                          std::string("masked_fill.options.") + key));
    };
    auto colour = [&](const char* key) {
      const std::string w = std::string("masked_fill.options.") + key;
      const json& c = rd.array(rd.field(so, key, "masked_fill.options"), w, 3);
      return cv::Vec3f(static_cast<float>(rd.number(c[0], w)),
                       static_cast<float>(rd.number(c[1], w)),
                       static_cast<float>(rd.number(c[2], w)));
    };
    geom::SubstituteOptions& o = h.masked_fill_options;
    o.mouth_depth_mm = num("mouth_depth_mm");
    o.mouth_ramp_px = num("mouth_ramp_px");
    o.mouth_colour = colour("mouth_colour");
    o.eyeball_radius_mm = num("eyeball_radius_mm");
    o.iris_fraction = num("iris_fraction");
    o.pupil_fraction = num("pupil_fraction");
    o.sclera_colour = colour("sclera_colour");
    o.iris_colour = colour("iris_colour");
    o.pupil_colour = colour("pupil_colour");
    o.lid_shadow_px = num("lid_shadow_px");
    // Prepared before the substitutes' slope was bounded: no bound.
    o.max_slope = so.contains("max_slope") ? num("max_slope") : geom::kUnboundedSlope;
  }

  // Where the model was built from (optional: older folders lack it).
  if (auto src = j.find("source"); src != j.end()) {
    if (!src->is_object()) rd.fail("\"source\" must be an object");
    for (const auto& [key, value] : src->items()) {
      std::string* to = key == "scan_dir" ? &m.source.scan_dir
                        : key == "tracks" ? &m.source.tracks
                                          : nullptr;
      if (!to) rd.fail("source." + key + " is not a known key (\"scan_dir\", \"tracks\")");
      *to = rd.string(value, "source." + key);
      if (to->empty() || to->find('\0') != std::string::npos)
        rd.fail("source." + key + " must be a non-empty path");
    }
  }
  return h;
}

// The stored 16-bit samples, checked (decoded with value = offset + scale * q by the caller).
cv::Mat read_png16_raw(const fs::path& dir, const ImageRef& ref, int channels, int R,
                       const fs::path& json_name) {
  fs::path p = dir / ref.file;
  if (!fs::exists(p))
    throw Error(p.string() + ": this image named in " + json_name.string() +
                " is missing; the model folder is incomplete, rebuild it");
  cv::Mat img = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
  if (img.empty())
    throw Error(p.string() + ": cannot decode the image; the model folder is damaged, rebuild it");
  if (img.depth() != CV_16U || img.channels() != channels || img.rows != R || img.cols != R)
    throw Error(p.string() + ": expected a " + std::to_string(R) + " x " + std::to_string(R) +
                " 16-bit image with " + std::to_string(channels) + " channel(s), found " +
                std::to_string(img.cols) + " x " + std::to_string(img.rows) + " with " +
                std::to_string(img.channels()) + " channel(s) of depth " +
                std::to_string(img.depth()) + "; the model folder is damaged, rebuild it");
  return img;
}

// Decodes the image's samples at `texels` straight into `out` (channels floats
// per texel): no float copy of the whole image.
void gather_png16(const fs::path& dir, const ImageRef& ref, int channels, int R,
                  const fs::path& json_name, const std::vector<int>& texels, float* out) {
  cv::Mat img = read_png16_raw(dir, ref, channels, R, json_name);
  if (!img.isContinuous()) img = img.clone();
  const uint16_t* base = img.ptr<uint16_t>(0);
  const double a = ref.scale, c = ref.offset;
  for (std::size_t i = 0; i < texels.size(); ++i) {
    const uint16_t* p = base + static_cast<std::size_t>(texels[i]) * channels;
    for (int k = 0; k < channels; ++k) out[i * channels + k] = static_cast<float>(c + a * p[k]);
  }
}

TrainingGram read_gram(const fs::path& p, int N) {
  std::string bytes = read_file(p);
  const std::size_t need =
      16 + 3 * sizeof(double) * static_cast<std::size_t>(N) * static_cast<std::size_t>(N);
  if (bytes.size() < 16 || std::memcmp(bytes.data(), kGramMagic, 8) != 0)
    throw Error(p.string() + ": not a Heightface Gram file (bad header); rebuild the model");
  int32_t n = 0, blocks = 0;
  std::memcpy(&n, bytes.data() + 8, 4);
  std::memcpy(&blocks, bytes.data() + 12, 4);
  if (n != N || blocks != 3 || bytes.size() != need)
    throw Error(p.string() + ": holds " + std::to_string(n) + " frames x " +
                std::to_string(blocks) + " blocks, model.json has " + std::to_string(N) +
                " frames; rebuild the model");
  TrainingGram g;
  const char* src = bytes.data() + 16;
  for (Eigen::MatrixXd* m : {&g.shape, &g.height, &g.texture}) {
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> r(N, N);
    std::memcpy(r.data(), src, sizeof(double) * static_cast<std::size_t>(N) * N);
    src += sizeof(double) * static_cast<std::size_t>(N) * N;
    *m = r;
  }
  return g;
}

// Reads masked_fill.bin for a model whose mask (CV_8UC1) is known; every size
// and texel is checked against model.json and the mask.
MaskedFill read_masked_fill(const fs::path& p, const ModelHeader& h, int R, int K,
                            const cv::Mat& mask) {
  if (!fs::exists(p))
    throw Error(p.string() + ": the masked fill named in model.json is missing; rebuild the model");
  const std::string bytes = read_file(p);
  const int T = h.masked_fill_texels;
  auto damaged = [&](const std::string& what) {
    return Error(p.string() + ": " + what + "; the model folder is damaged, rebuild the model");
  };
  if (bytes.size() < 20 || std::memcmp(bytes.data(), kFillMagic, 8) != 0)
    throw damaged("not a Heightface masked fill file (bad header)");
  int32_t head[3];
  std::memcpy(head, bytes.data() + 8, sizeof head);
  if (head[0] != R || head[1] != K || head[2] != T)
    throw damaged("holds " + std::to_string(head[2]) + " texels of a " + std::to_string(head[0]) +
                  "^2 image with " + std::to_string(head[1]) + " modes, model.json says " +
                  std::to_string(T) + " texels, " + std::to_string(R) + "^2, " + std::to_string(K) +
                  " modes");
  const std::size_t t = static_cast<std::size_t>(T), k1 = static_cast<std::size_t>(K) + 1;
  const std::size_t need = 20 + 4 * t + 4 * (t * k1 + 3 * t * k1 + 5 * t);
  if (bytes.size() != need)
    throw damaged("has " + std::to_string(bytes.size()) + " bytes, expected " +
                  std::to_string(need));
  MaskedFill f;
  f.mask = mask.clone();
  f.options = h.masked_fill_options;
  f.texels.resize(t);
  const char* src = bytes.data() + 20;
  // A model without masked texels has empty arrays: memcpy's pointers must
  // not be null even for zero bytes.
  auto copy = [](void* dst, const char* from, std::size_t n) {
    if (n > 0) std::memcpy(dst, from, n);
  };
  copy(f.texels.data(), src, 4 * t);
  src += 4 * t;
  for (std::size_t i = 0; i < t; ++i) {
    const int v = f.texels[i];
    if (v < 0 || v >= R * R || (i && v <= f.texels[i - 1]))
      throw damaged("texel " + std::to_string(i) + " is out of range or out of order");
    if (mask.at<uchar>(v / R, v % R) == 0)
      throw damaged("texel " + std::to_string(i) + " is not masked in the mask");
  }
  f.height.resize(T, K + 1);
  f.texture.resize(3 * T, K + 1);
  copy(f.height.data(), src, 4 * t * k1);
  src += 4 * t * k1;
  copy(f.texture.data(), src, 12 * t * k1);
  src += 12 * t * k1;
  Eigen::Matrix<float, Eigen::Dynamic, 5, Eigen::RowMajor> sub(T, 5);
  copy(sub.data(), src, 20 * t);
  f.substitute = sub;
  if (!f.height.allFinite() || !f.texture.allFinite() || !f.substitute.allFinite())
    throw damaged("holds values that are not finite");
  return f;
}

// fsync of a folder, so that a rename inside it survives a power cut.
void sync_folder(const fs::path& folder) {
  int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

// The writer's process id in a sibling "<name>.tmp<pid>_<n>" or
// "<name>.old<pid>_<n>" of the model folder `name`; -1 for other names.
long sibling_pid(const std::string& sibling, const std::string& name) {
  for (const char* tag : {".tmp", ".old"}) {
    std::string prefix = name + tag;
    if (sibling.size() <= prefix.size() || sibling.compare(0, prefix.size(), prefix) != 0) continue;
    std::size_t us = sibling.find('_', prefix.size());
    if (us == std::string::npos || us == prefix.size()) return -1;
    long pid = 0;
    for (std::size_t i = prefix.size(); i < us; ++i) {
      if (sibling[i] < '0' || sibling[i] > '9' || pid > 1000000000L) return -1;
      pid = pid * 10 + (sibling[i] - '0');
    }
    return pid;
  }
  return -1;
}

// Removes the temporary siblings that writers killed mid-write left beside
// `dir` (their process is gone), so repeated crashes do not fill the disk;
// an orphaned ".old" sibling is renamed back to `dir` when `dir` is missing.
void remove_stale_siblings(const fs::path& dir) {
  const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  const std::string name = dir.filename().string();
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    long pid = sibling_pid(it->path().filename().string(), name);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH)
      continue;  // its writer may still run
    std::error_code rm;
    const bool old = it->path().filename().string().compare(name.size(), 4, ".old") == 0;
    if (old && !fs::exists(dir, rm)) {
      fs::rename(it->path(), dir, rm);  // the previous model, orphaned between two renames
      continue;
    }
    fs::remove_all(it->path(), rm);
  }
}

}  // namespace

cv::Mat quantise16(const cv::Mat& image, const cv::Mat& mask, bool symmetric, ImageRef& ref) {
  const int ch = image.channels();
  double lo = 0, hi = 0;
  bool any = false;
  for (int y = 0; y < image.rows; ++y) {
    const float* p = image.ptr<float>(y);
    const uchar* mk = mask.ptr<uchar>(y);
    for (int x = 0; x < image.cols; ++x) {
      if (mk[x]) continue;
      for (int c = 0; c < ch; ++c) {
        double v = p[x * ch + c];
        if (!any) lo = hi = v, any = true;
        lo = std::min(lo, v), hi = std::max(hi, v);
      }
    }
  }
  if (symmetric) {
    double a = std::max(std::abs(lo), std::abs(hi));
    lo = -a, hi = a;
  }
  if (!(hi > lo)) hi = lo + 1.0;  // constant image: any positive scale works
  ref.offset = lo;
  ref.scale = (hi - lo) / 65535.0;
  cv::Mat q;
  image.convertTo(q, CV_16U, 1.0 / ref.scale, -lo / ref.scale);  // rounds and saturates
  // Masked texels show the value 0 (mid-grey in a mode, black-ish in a mean).
  double zero_q = std::clamp(std::round(-lo / ref.scale), 0.0, 65535.0);
  q.setTo(cv::Scalar::all(zero_q), mask);
  return q;
}

void save_model(const fs::path& dir, const AppearanceModel& m) { save_model(dir, m, {}); }

void save_model(const fs::path& dir_in, const AppearanceModel& m,
                const std::vector<ExtraFile>& extra) {
  const fs::path dir = dir_in.has_filename() ? dir_in : dir_in.parent_path();
  const int K = m.num_modes(), L = m.num_landmarks(), R = m.image_size();
  std::random_device rd;
  remove_stale_siblings(dir);
  fs::path tmp = dir;
  tmp += ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(rd());
  std::error_code ec;
  try {
    fs::create_directories(tmp / "modes");
    json j;
    j["format"] = kFormat;
    j["version"] = kModelFormatVersion;
    j["image_size"] = R;
    j["num_landmarks"] = L;
    j["num_texels"] = m.num_texels();
    j["num_modes"] = K;
    j["num_frames"] = m.num_frames();
    j["fps"] = m.fps;
    j["topology"] = {{"triangles", rows_json(m.topology.triangles)},
                     {"mean_px", rows_json(m.topology.mean_px)},
                     {"mean_img", rows_json(m.topology.mean_img)},
                     {"ray_smoothing", m.topology.ray_smoothing},
                     {"ray_base", geom::to_string(m.topology.ray_base)}};
    if (!m.landmark_names.empty()) {
      if (static_cast<int>(m.landmark_names.size()) != L)
        throw Error(dir.string() + ": the model has " + std::to_string(m.landmark_names.size()) +
                    " landmark names for " + std::to_string(L) + " landmarks");
      j["landmark_names"] = m.landmark_names;
    }
    j["alignment"] = {{"scaling", m.scaling == Scaling::Rigid ? "rigid" : "similarity"}};
    j["block_weights"] = {
        {"weighting", m.weighting == BlockWeighting::EqualVariance ? "equal_variance" : "manual"},
        {"shape", m.weights.shape},
        {"height", m.weights.height},
        {"texture", m.weights.texture}};
    j["block_variance"] = {{"shape", m.block_variance[0]},
                           {"height", m.block_variance[1]},
                           {"texture", m.block_variance[2]}};
    j["mean_shape"] = rows_json(m.mean_shape);
    json sm = json::array();
    for (int k = 0; k < K; ++k) {
      Eigen::VectorXf c = m.shape_modes.col(k);
      sm.push_back(rows_json(Eigen::Map<const MatX3f>(c.data(), L, 3)));
    }
    j["shape_modes"] = sm;
    j["eigenvalues"] = vec_json(m.eigenvalues);
    j["all_eigenvalues"] = vec_json(m.all_eigenvalues);

    write_image_atomic(tmp / "mask.png", m.mask);
    j["mask"] = "mask.png";
    auto put = [&](const cv::Mat& img, const std::string& file, bool symmetric) {
      ImageRef ref;
      cv::Mat q = quantise16(img, m.mask, symmetric, ref);
      ref.file = file;
      write_image_atomic(tmp / file, q);
      return ref_json(ref);
    };
    json images;
    images["mean_texture"] = put(mean_texture_image(m), "mean_texture.png", false);
    images["mean_height"] = put(mean_height_image(m), "mean_height.png", false);
    json modes = json::array();
    for (int k = 0; k < K; ++k) {
      char t[64], h[64];
      std::snprintf(t, sizeof t, "modes/texture_%03d.png", k);
      std::snprintf(h, sizeof h, "modes/height_%03d.png", k);
      modes.push_back({{"texture", put(mode_texture_image(m, k), t, true)},
                       {"height", put(mode_height_image(m, k), h, true)}});
    }
    images["modes"] = modes;
    j["images"] = images;

    json frames = json::array();
    for (const TrainingFrame& f : m.frames)
      frames.push_back({{"frame", f.frame},
                        {"pose", pose_json(f.pose)},
                        {"params", vec_json(f.params)},
                        {"residual", f.residual}});
    j["frames"] = frames;
    if (!m.gram.empty()) {
      write_gram(tmp / "gram.bin", m.gram);
      j["gram"] = {{"file", "gram.bin"}};
    }
    if (masked_fill_matches(m.masked_fill, m, m.masked_fill.options)) {
      write_masked_fill(tmp / "masked_fill.bin", m.masked_fill, R);
      j["masked_fill"] = {{"file", "masked_fill.bin"},
                          {"version", kMaskedFillVersion},
                          {"texels", m.masked_fill.num_texels()},
                          {"options", substitute_json(m.masked_fill.options)}};
    }
    for (const ExtraFile& e : extra) {
      if (e.file.empty() || e.file.find("..") != std::string::npos || e.file[0] == '/' ||
          e.file == "mask.png" || e.file == "model.json")
        throw Error(e.file +
                    ": an extra file of the model folder must be a new relative path inside it");
      if (!e.image.empty())
        write_image_atomic(tmp / e.file, e.image);
      else
        write_file_atomic(tmp / e.file, e.bytes);
    }
    if (!m.source.empty()) {
      json src = json::object();
      if (!m.source.scan_dir.empty()) src["scan_dir"] = m.source.scan_dir;
      if (!m.source.tracks.empty()) src["tracks"] = m.source.tracks;
      j["source"] = src;
    }
    write_file_atomic(tmp / "model.json", j.dump(1));

    // Swap the folder into place. An existing model is exchanged with the
    // new one in one atomic step (renameat2 RENAME_EXCHANGE), so `dir` holds
    // a complete model at every moment, even when the process is killed;
    // the previous model, now under the temporary name, is removed after.
    if (fs::exists(dir)) {
      if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, dir.c_str(), RENAME_EXCHANGE) == 0) {
        sync_folder(dir.has_parent_path() ? dir.parent_path() : fs::path("."));
        fs::remove_all(tmp, ec);
      } else {
        // A file system without RENAME_EXCHANGE: two renames, with a short
        // window where only the ".old" sibling holds the previous model (the
        // next save_model() puts it back first if a crash hit that window).
        fs::path old = dir;
        old += ".old" + std::to_string(::getpid()) + "_" + std::to_string(rd());
        fs::rename(dir, old);
        fs::rename(tmp, dir);
        fs::remove_all(old, ec);
      }
    } else {
      if (dir.has_parent_path()) fs::create_directories(dir.parent_path());
      fs::rename(tmp, dir);
      sync_folder(dir.has_parent_path() ? dir.parent_path() : fs::path("."));
    }
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(tmp, ec);
    throw Error(dir.string() + ": cannot write the model folder (" + e.code().message() +
                "); check that the parent folder is writable");
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

ModelHeader parse_model_json(std::string_view text, const fs::path& name) {
  try {
    return parse_checked(text, name);
  } catch (const json::exception& e) {
    throw parse_error(name, 0, std::string("malformed model description (") + e.what() + ")");
  }
}

ModelReading read_model_start(const fs::path& dir) {
  const fs::path jpath = dir / "model.json";
  if (!fs::is_directory(dir)) throw Error(dir.string() + ": no such model folder");
  if (!fs::exists(jpath))
    throw Error(jpath.string() + ": missing; " + dir.string() +
                " is not a model folder (build one with heightface-cli build)");
  ModelReading r;
  r.dir = dir;
  r.header = parse_model_json(read_file(jpath), jpath);
  const ModelHeader& h = r.header;
  AppearanceModel& m = r.model;
  m = std::move(r.header.model);
  r.header.model = {};
  const int R = m.image_size(), K = m.num_modes();

  fs::path mp = dir / h.mask_file;
  if (!fs::exists(mp))
    throw Error(mp.string() + ": the mask named in model.json is missing; rebuild the model");
  m.mask = cv::imread(mp.string(), cv::IMREAD_UNCHANGED);
  if (m.mask.type() != CV_8UC1 || m.mask.rows != R || m.mask.cols != R)
    throw Error(mp.string() + ": the mask must be an " + std::to_string(R) + " x " +
                std::to_string(R) + " 8-bit grey image; rebuild the model");
  m.texels = unmasked_texels(m.mask);
  if (m.num_texels() != h.num_texels)
    throw Error(mp.string() + ": the mask leaves " + std::to_string(m.num_texels()) +
                " texels but model.json says " + std::to_string(h.num_texels) +
                "; the folder is inconsistent, rebuild the model");
  const Eigen::Index M = m.num_texels();
  m.mean_texture.resize(3 * M);
  m.mean_height.resize(M);
  tbb::parallel_for(0, 2, [&](int i) {
    if (i == 0)
      gather_png16(dir, h.mean_texture, 3, R, jpath, m.texels, m.mean_texture.data());
    else
      gather_png16(dir, h.mean_height, 1, R, jpath, m.texels, m.mean_height.data());
  });
  if (!h.gram_file.empty()) m.gram = read_gram(dir / h.gram_file, m.num_frames());
  if (!h.masked_fill_file.empty())
    m.masked_fill = read_masked_fill(dir / h.masked_fill_file, h, R, K, m.mask);
  return r;
}

void read_model_mode(const ModelReading& r, int k, float* texture, float* height) {
  assert(k >= 0 && k < r.model.num_modes());
  const fs::path jpath = r.dir / "model.json";
  const int R = r.model.image_size();
  if (texture) gather_png16(r.dir, r.header.mode_texture[k], 3, R, jpath, r.model.texels, texture);
  if (height) gather_png16(r.dir, r.header.mode_height[k], 1, R, jpath, r.model.texels, height);
}

AppearanceModel load_model(const fs::path& dir) {
  ModelReading r = read_model_start(dir);
  AppearanceModel& m = r.model;
  const int K = m.num_modes();
  const Eigen::Index M = m.num_texels();
  m.texture_modes.resize(3 * M, K);
  m.height_modes.resize(M, K);
  // The 2K PNGs decode independently: in parallel (an error in any is
  // rethrown here).
  tbb::parallel_for(0, 2 * K, [&](int i) {
    const int k = i / 2;
    if (i % 2 == 0)
      read_model_mode(r, k, m.texture_modes.col(k).data(), nullptr);
    else
      read_model_mode(r, k, nullptr, m.height_modes.col(k).data());
  });
  return std::move(r.model);
}

}  // namespace hf::pca
