#include "model/pipeline/cache.h"

#include <cstring>
#include <opencv2/imgproc.hpp>

#include "model/core/atomic_file.h"
#include "model/core/error.h"

namespace hf::pipeline {
namespace fs = std::filesystem;

namespace {

constexpr char kTopoMagic[8] = {'H', 'F', 'T', 'O', 'P', 'O', '2', '\0'};
constexpr char kFrameMagic[8] = {'H', 'F', 'F', 'R', 'M', 'E', '1', '\0'};

struct Writer {
  std::string bytes;
  template <class T>
  void put(const T& v) {
    bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void put_floats(const float* p, std::size_t n) {
    bytes.append(reinterpret_cast<const char*>(p), 4 * n);
  }
};

struct Reader {
  const std::string& bytes;
  std::size_t at = 0;
  bool ok = true;
  template <class T>
  T get() {
    T v{};
    if (at + sizeof v > bytes.size()) {
      ok = false;
      return v;
    }
    std::memcpy(&v, bytes.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
  bool get_floats(float* p, std::size_t n) {
    if (!ok || at + 4 * n > bytes.size()) return ok = false;
    std::memcpy(p, bytes.data() + at, 4 * n);
    at += 4 * n;
    return true;
  }
};

std::optional<std::string> try_read(const fs::path& p) {
  std::error_code ec;
  if (!fs::exists(p, ec)) return std::nullopt;
  try {
    return read_file(p);
  } catch (const Error&) {
    return std::nullopt;
  }
}

}  // namespace

Hasher& Hasher::bytes(const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h_ ^= p[i];
    h_ *= 1099511628211ull;
  }
  return *this;
}

Hasher& Hasher::add(std::string_view s) {
  add(static_cast<std::uint64_t>(s.size()));
  return bytes(s.data(), s.size());
}

Hasher& Hasher::add(const cv::Mat& m) {
  add(m.type()).add(m.rows).add(m.cols);
  for (int y = 0; y < m.rows; ++y) bytes(m.ptr(y), m.cols * m.elemSize());
  return *this;
}

Hasher& Hasher::file_stamp(const fs::path& p) {
  add(std::string_view(p.native()));
  std::error_code ec;
  const auto size = fs::file_size(p, ec);
  add(static_cast<std::uint64_t>(ec ? 0 : size));
  const auto t = fs::last_write_time(p, ec);
  add(static_cast<std::int64_t>(ec ? 0 : t.time_since_epoch().count()));
  return *this;
}

std::uint64_t Hasher::value() const {
  std::uint64_t z = h_ + 0x9e3779b97f4a7c15ull;  // splitmix64's finaliser
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

std::string hex(std::uint64_t key) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(key));
  return buf;
}

namespace {
void add_params(Hasher& h, const track::TrackerParams& p) {
  h.add(p.template_size).add(p.search_radius).add(p.levels).add(p.update);
}
}  // namespace

std::uint64_t track_options_key(const track::TrackOptions& o) {
  Hasher h;
  // The version of the tracker's results (2: gap fill by the dense motion,
  // hand landmarks in the textures, landmarks held on the capture; 3: the
  // finest level tried first, the affine warp started from the previous
  // frame's, vector sums; 4: the hand prior from tracks with gaps too, the
  // affine patch 15 px whatever the template; 5: the capture searched for in
  // proportion to the texture; 6: a re-lock only toward the neighbours'
  // prior; 7: the NCC search in exact integers, the NCC match refined in 3
  // steps at most; 8: a refinement taken only where it settles; 9: the
  // anchor searched +-1 around the current match; 10: the inverse head-fixed
  // map by Newton's method; 11: positions converted to the trackers' pixel
  // centres, re-locks at a fit of 0.76 at least; 12: the tracks file's slip_error, the
  // slip check's weight (off by default) hashed below; 13: a hand landmark kept on
  // its dark feature where its passes part; 14: and on its corner): tracks
  // cached by an older build are not reused.
  h.add(std::string_view("track options 14"));
  h.add(o.seeding.count)
      .add(o.seeding.corner_quality)
      .add(o.seeding.corner_share)
      .add(o.seeding.seed);
  add_params(h, o.params);
  h.add(o.search.enabled).add(o.search.subset).add(o.search.quantile);
  for (int s : o.search.template_sizes) h.add(s);
  h.add(-1);
  for (auto [l, r] : o.search.levels_and_radius) h.add(l).add(r);
  h.add(-1);
  for (auto p : o.search.policies) h.add(p);
  h.add(o.measure).add(o.max_error).add(o.thinning).add(o.target_count).add(o.weak_auto_score);
  h.add(o.coverage_px)
      .add(o.slip_weight)
      .add(o.max_gap_fraction)
      .add(o.border_px)
      .add(o.hand_in_texture);
  const track::HandOptions& d = o.hand;
  h.add(d.patch_radius)
      .add(d.warp)
      .add(d.anchor_weight)
      .add(d.weak_threshold)
      .add(d.weak_disagreement);
  h.add(d.smoothness).add(d.fine_sigma).add(d.fine_weight).add(d.fine_grey_sigma);
  add_params(h, d.coarse);
  add_params(h, d.relock);
  h.add(d.relock_margin).add(d.relock_min_fit).add(d.keep_on_dark).add(d.dark_contrast);
  h.add(d.corner_ratio).add(d.corner_sigma);
  h.add(d.seam).add(d.seam_contrast).add(d.seam_length).add(d.seam_offset);
  h.add(d.simplex.max_evaluations).add(d.simplex.f_tolerance).add(d.simplex.x_tolerance);
  h.add(d.simplex.reflection).add(d.simplex.expansion).add(d.simplex.contraction);
  return h.value();
}

std::uint64_t encode_options_key(const geom::EncodeOptions& o) {
  Hasher h;
  // 2: the heights relaxed where the rebuilt surface folds (untangle); 3: and
  // the shape-free texture filled where its source is the background; 4: and
  // the landmarks in holes lifted from one piece of the scan; 5: and the
  // relaxation averaged at the step its fold is seen at.
  h.add(std::string_view("encode options 5"));
  h.add(o.lift.fit_points).add(o.lift.max_search_px).add(o.lift.max_outside_px);
  h.add(o.height.bound_mm);
  const geom::HeightProcessOptions& p = o.process;
  h.add(p.fill_outside).add(p.fill_iterations).add(p.denoise).add(p.gaussian_sigma_px);
  h.add(p.bilateral_sigma_px)
      .add(p.bilateral_sigma_mm)
      .add(p.detail)
      .add(p.detail_gain_mm)
      .add(p.detail_sigma_px);
  h.add(o.untangle.rounds).add(o.untangle.max_bend_deg).add(o.untangle.max_average_step);
  return h.value();
}

std::uint64_t topology_key(const geom::CoarseTopology& t) {
  Hasher h;
  h.add(std::string_view("topology 3")).add(t.image_size).add(t.ray_smoothing).add(t.ray_base);
  h.add_matrix(t.triangles).add_matrix(t.mean_px).add_matrix(t.mean_img);
  h.add_matrix(t.img_scale).add_matrix(t.img_offset);
  h.add(static_cast<std::int64_t>(t.used.size()));
  for (Eigen::Index i = 0; i < t.used.size(); ++i) h.add(t.used[i]);
  return h.value();
}

std::vector<int> face_texels(const geom::TexelMap& tm, int band_px) {
  cv::Mat inside = tm.triangle >= 0;
  if (band_px > 0) {
    cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * band_px + 1, 2 * band_px + 1});
    cv::dilate(inside, inside, k);
  }
  std::vector<int> out;
  for (int y = 0; y < inside.rows; ++y) {
    const uchar* p = inside.ptr<uchar>(y);
    for (int x = 0; x < inside.cols; ++x)
      if (p[x]) out.push_back(y * inside.cols + x);
  }
  return out;
}

BuildCache::BuildCache(fs::path dir) : dir_(std::move(dir)) {}

std::optional<track::Tracks> BuildCache::load_tracks(std::uint64_t key) const {
  if (!enabled()) return std::nullopt;
  const fs::path p = dir_ / ("tracks_" + hex(key) + ".json");
  std::error_code ec;
  if (!fs::exists(p, ec)) return std::nullopt;
  try {
    return track::read_tracks(p);
  } catch (const Error&) {
    return std::nullopt;
  }
}

void BuildCache::save_tracks(std::uint64_t key, const track::Tracks& tracks) const {
  if (!enabled()) return;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  const std::string name = "tracks_" + hex(key) + ".json";
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string f = it->path().filename().string();
    std::error_code rm;
    if (f.rfind("tracks_", 0) == 0 && f != name) fs::remove(it->path(), rm);
  }
  track::write_tracks(dir_ / name, tracks);
}

std::optional<geom::CoarseTopology> BuildCache::load_topology(
    const std::vector<std::string>& names) const {
  if (!enabled()) return std::nullopt;
  const auto bytes = try_read(dir_ / "topology.bin");
  if (!bytes || bytes->size() < 8 || std::memcmp(bytes->data(), kTopoMagic, 8) != 0)
    return std::nullopt;
  Reader r{*bytes, 8};
  const auto n = r.get<std::uint32_t>();
  if (!r.ok || n != names.size()) return std::nullopt;
  for (const std::string& want : names) {
    const auto len = r.get<std::uint32_t>();
    if (!r.ok || len != want.size() || r.at + len > bytes->size()) return std::nullopt;
    if (bytes->compare(r.at, len, want) != 0) return std::nullopt;
    r.at += len;
  }
  geom::CoarseTopology t;
  t.image_size = r.get<std::int32_t>();
  const auto L = r.get<std::int32_t>(), T = r.get<std::int32_t>();
  if (!r.ok || L < 3 || L > 1000000 || T < 1 || T > 1000000 || t.image_size < 1)
    return std::nullopt;
  t.triangles.resize(T, 3);
  for (int i = 0; i < T; ++i)
    for (int c = 0; c < 3; ++c) {
      t.triangles(i, c) = r.get<std::int32_t>();
      if (t.triangles(i, c) < 0 || t.triangles(i, c) >= L) return std::nullopt;
    }
  t.mean_px.resize(L, 2);
  t.mean_img.resize(L, 2);
  for (MatX2f* m : {&t.mean_px, &t.mean_img})
    for (int i = 0; i < L; ++i)
      for (int c = 0; c < 2; ++c) (*m)(i, c) = r.get<float>();
  for (int c = 0; c < 2; ++c) t.img_scale[c] = r.get<float>();
  for (int c = 0; c < 2; ++c) t.img_offset[c] = r.get<float>();
  t.used.resize(L);
  for (int i = 0; i < L; ++i) t.used[i] = r.get<std::uint8_t>() != 0;
  t.ray_smoothing = r.get<std::int32_t>();
  // A file written before the ray base was kept ends here: not read (rebuilt).
  const std::int32_t base = r.get<std::int32_t>();
  t.ray_base = base == 1 ? geom::RayBase::PnTriangles : geom::RayBase::Linear;
  if (!r.ok || (base != 0 && base != 1) || r.at != bytes->size()) return std::nullopt;
  return t;
}

void BuildCache::save_topology(const geom::CoarseTopology& t,
                               const std::vector<std::string>& names) const {
  if (!enabled()) return;
  Writer w;
  w.bytes.assign(kTopoMagic, 8);
  w.put(static_cast<std::uint32_t>(names.size()));
  for (const std::string& s : names) {
    w.put(static_cast<std::uint32_t>(s.size()));
    w.bytes += s;
  }
  const int L = t.num_landmarks(), T = t.num_triangles();
  w.put(static_cast<std::int32_t>(t.image_size));
  w.put(static_cast<std::int32_t>(L));
  w.put(static_cast<std::int32_t>(T));
  for (int i = 0; i < T; ++i)
    for (int c = 0; c < 3; ++c) w.put(static_cast<std::int32_t>(t.triangles(i, c)));
  for (const MatX2f* m : {&t.mean_px, &t.mean_img})
    for (int i = 0; i < L; ++i)
      for (int c = 0; c < 2; ++c) w.put((*m)(i, c));
  for (int c = 0; c < 2; ++c) w.put(t.img_scale[c]);
  for (int c = 0; c < 2; ++c) w.put(t.img_offset[c]);
  for (int i = 0; i < L; ++i)
    w.put(static_cast<std::uint8_t>(i < t.used.size() ? t.used[i] : true));
  w.put(static_cast<std::int32_t>(t.ray_smoothing));
  w.put(static_cast<std::int32_t>(t.ray_base == geom::RayBase::PnTriangles ? 1 : 0));
  std::error_code ec;
  fs::create_directories(dir_, ec);
  write_file_atomic(dir_ / "topology.bin", w.bytes);
}

namespace {
fs::path frame_path(const fs::path& dir, int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.bin", frame);
  return dir / "frames" / name;
}
}  // namespace

bool BuildCache::load_frame(int frame, std::uint64_t key, int L, std::size_t F, MatX3f& shape,
                            std::vector<float>& row) const {
  if (!enabled()) return false;
  const auto bytes = try_read(frame_path(dir_, frame));
  const std::size_t need = 8 + 8 + 4 + 4 + 8 + 4 * (3 * static_cast<std::size_t>(L) + 4 * F) + 8;
  if (!bytes || bytes->size() != need || std::memcmp(bytes->data(), kFrameMagic, 8) != 0)
    return false;
  Reader r{*bytes, 8};
  if (r.get<std::uint64_t>() != key || r.get<std::int32_t>() != frame ||
      r.get<std::int32_t>() != L || r.get<std::uint64_t>() != F)
    return false;
  shape.resize(L, 3);
  for (int i = 0; i < L; ++i)
    for (int c = 0; c < 3; ++c) shape(i, c) = r.get<float>();
  row.resize(4 * F);
  if (!r.get_floats(row.data(), row.size()) || !r.ok) return false;
  // The payload's checksum: a damaged file is a miss, never wrong data.
  const std::uint64_t sum = r.get<std::uint64_t>();
  return r.ok && Hasher().bytes(bytes->data(), bytes->size() - 8).value() == sum;
}

void BuildCache::save_frame(int frame, std::uint64_t key, const MatX3f& shape,
                            const std::vector<float>& row) const {
  if (!enabled()) return;
  Writer w;
  w.bytes.reserve(48 + 12 * static_cast<std::size_t>(shape.rows()) + 4 * row.size());
  w.bytes.assign(kFrameMagic, 8);
  w.put(key);
  w.put(static_cast<std::int32_t>(frame));
  w.put(static_cast<std::int32_t>(shape.rows()));
  w.put(static_cast<std::uint64_t>(row.size() / 4));
  for (Eigen::Index i = 0; i < shape.rows(); ++i)
    for (int c = 0; c < 3; ++c) w.put(shape(i, c));
  w.put_floats(row.data(), row.size());
  w.put(Hasher().bytes(w.bytes.data(), w.bytes.size()).value());
  std::error_code ec;
  fs::create_directories(dir_ / "frames", ec);
  write_file_atomic(frame_path(dir_, frame), w.bytes);
}

}  // namespace hf::pipeline
