#pragma once
// The build cache (docs/model-format.md, "Rebuilds"): per-stage results of
// pipeline::build_model kept beside the model folder (MODEL_DIR.cache/) and
// keyed by a hash of their inputs, so a rebuild redoes only what changed:
//   tracks_<key>.json  the tracked landmarks; key: every frame's texture
//                      (size + mtime), sequence.json, landmarks.json/.pts,
//                      mask.png, the track options
//   topology.bin       the coarse topology (mean 2D shape, triangles, image
//                      placement) and the landmark names it was built on
//   frames/NNNNNN.bin  one encoded frame: its coarse 3D shape and its height
//                      and texture at the face's texels (the texel map's
//                      triangles plus the border band, mask or not); key: the
//                      frame's mesh and texture (size + mtime), sequence.json,
//                      its landmark pixels, the topology, the encode options
// Every file is written atomically; a damaged or stale file is a cache miss
// (frame files end with a checksum of their bytes).
// Inputs are identified by size and modification time (nanoseconds), not by
// content: a file rewritten with the same size within the same nanosecond
// would be missed.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "model/geom/coarse.h"
#include "model/geom/encode.h"
#include "model/track/track.h"
#include "model/track/tracks.h"

namespace hf::pipeline {

// FNV-1a (64 bit) over everything added, with a final avalanche mix.
class Hasher {
 public:
  Hasher& bytes(const void* data, std::size_t n);
  template <class T>
  Hasher& add(const T& v) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>);
    return bytes(&v, sizeof v);
  }
  Hasher& add(std::string_view s);
  Hasher& add(const cv::Mat& m);  // type, size and pixels
  template <class Derived>
  Hasher& add_matrix(const Eigen::DenseBase<Derived>& m) {
    add(static_cast<std::int64_t>(m.rows())).add(static_cast<std::int64_t>(m.cols()));
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j) add(m(i, j));
    return *this;
  }
  // A file's identity: its path, size and modification time (0s when absent).
  Hasher& file_stamp(const std::filesystem::path& p);
  std::uint64_t value() const;

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};

std::string hex(std::uint64_t key);

std::uint64_t track_options_key(const track::TrackOptions& o);
std::uint64_t encode_options_key(
    const geom::EncodeOptions& o);  // all but the mask (which encode only copies)
std::uint64_t topology_key(const geom::CoarseTopology& t);

// The face's texels of a texel map: covered by a triangle, or within band_px
// of one (pipeline::model_mask's complement without a carried mask).
std::vector<int> face_texels(const geom::TexelMap& texel_map, int band_px);

class BuildCache {
 public:
  // `dir` empty: a disabled cache (every lookup misses, nothing is written).
  explicit BuildCache(std::filesystem::path dir);
  bool enabled() const { return !dir_.empty(); }
  const std::filesystem::path& dir() const { return dir_; }

  std::optional<track::Tracks> load_tracks(std::uint64_t key) const;
  void save_tracks(std::uint64_t key, const track::Tracks& tracks) const;

  // The cached topology when it was built on these landmark names.
  std::optional<geom::CoarseTopology> load_topology(const std::vector<std::string>& names) const;
  void save_topology(const geom::CoarseTopology& t, const std::vector<std::string>& names) const;

  // One encoded frame's shape (L x 3) and values at `texels` texels:
  // row = [h (F), t (3F)] with F = texels; false when absent or stale.
  bool load_frame(int frame, std::uint64_t key, int L, std::size_t F, MatX3f& shape,
                  std::vector<float>& row) const;
  void save_frame(int frame, std::uint64_t key, const MatX3f& shape,
                  const std::vector<float>& row) const;

 private:
  std::filesystem::path dir_;
};

}  // namespace hf::pipeline
