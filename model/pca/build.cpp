#include "model/pca/build.h"

#include <fcntl.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string>

#include "model/core/error.h"
#include "model/core/units.h"

namespace hf::pca {
namespace fs = std::filesystem;
namespace {

// The per-frame rows [h (M), t (3M)] of the training set, float32.
class TexelStore {
 public:
  explicit TexelStore(std::size_t row_length) : row_(row_length) {}
  ~TexelStore() {
    if (fd_ >= 0) ::close(fd_);
  }
  TexelStore(const TexelStore&) = delete;
  TexelStore& operator=(const TexelStore&) = delete;

  int rows() const { return rows_; }
  bool on_disk() const { return fd_ >= 0; }

  // Moves the store into an (already unlinked) scratch file in `dir`.
  void to_disk(const fs::path& dir, std::size_t expected_rows) {
    if (on_disk()) return;
    fs::path folder = dir.empty() ? fs::temp_directory_path() : dir;
    std::error_code ec;
    fs::create_directories(folder, ec);
    std::size_t need = expected_rows * row_ * sizeof(float);
    fs::space_info sp = fs::space(folder, ec);
    if (!ec && sp.available < need)
      throw Error(folder.string() + ": the scratch file for the model's training data needs " +
                  gib(need) + " but only " + gib(sp.available) +
                  " are free there; free some space or choose another scratch folder");
    std::string tmpl = (folder / "heightface-pca-XXXXXX").string();
    std::vector<char> name(tmpl.begin(), tmpl.end());
    name.push_back('\0');
    fd_ = ::mkstemp(name.data());
    if (fd_ < 0)
      throw Error(folder.string() +
                  ": cannot create the scratch file for the model's training data (" +
                  std::strerror(errno) + "); choose a writable scratch folder");
    ::unlink(name.data());  // removed by the system when closed, even after a crash
    for (int r = 0; r < rows_; ++r) write_row(r, mem_[r].data());
    mem_.clear();
    mem_.shrink_to_fit();
  }

  void append(const float* row) {
    if (on_disk()) {
      write_row(rows_, row);
    } else {
      mem_.emplace_back(row, row + row_);
    }
    ++rows_;
  }

  // out: rows() x n row-major, columns [col0, col0 + n).
  void read_columns(std::size_t col0, std::size_t n, float* out) const {
    for (int r = 0; r < rows_; ++r) {
      float* dst = out + static_cast<std::size_t>(r) * n;
      if (!on_disk()) {
        std::memcpy(dst, mem_[r].data() + col0, n * sizeof(float));
        continue;
      }
      std::size_t bytes = n * sizeof(float);
      off_t off = static_cast<off_t>((static_cast<std::size_t>(r) * row_ + col0) * sizeof(float));
      char* p = reinterpret_cast<char*>(dst);
      while (bytes > 0) {
        ssize_t got = ::pread(fd_, p, bytes, off);
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0)
          throw Error(std::string("reading the model's scratch file failed (") +
                      std::strerror(errno) + ")");
        bytes -= static_cast<std::size_t>(got);
        p += got;
        off += got;
      }
    }
  }

 private:
  void write_row(int r, const float* row) {
    std::size_t bytes = row_ * sizeof(float);
    off_t off = static_cast<off_t>(static_cast<std::size_t>(r) * bytes);
    const char* p = reinterpret_cast<const char*>(row);
    while (bytes > 0) {
      ssize_t put = ::pwrite(fd_, p, bytes, off);
      if (put < 0 && errno == EINTR) continue;
      if (put <= 0)
        throw Error(std::string("writing the model's scratch file failed (") +
                    std::strerror(errno) + "); is the disk full?");
      bytes -= static_cast<std::size_t>(put);
      p += put;
      off += put;
    }
  }

  std::size_t row_;
  int rows_ = 0;
  std::vector<std::vector<float>> mem_;
  int fd_ = -1;
};

// Column chunks [begin, end) of the store, none straddling the height/texture boundary.
struct Chunk {
  std::size_t begin, end;
  int block;  // 1 height, 2 texture
};

std::vector<Chunk> make_chunks(std::size_t M, int N) {
  // About 16 MiB of doubles per chunk buffer.
  std::size_t width =
      std::max<std::size_t>(256, (std::size_t{16} << 20) / (sizeof(double) * std::max(1, N)));
  std::vector<Chunk> chunks;
  auto add = [&](std::size_t b, std::size_t e, int block) {
    for (std::size_t c = b; c < e; c += width) chunks.push_back({c, std::min(e, c + width), block});
  };
  add(0, M, 1);
  add(M, 4 * M, 2);
  return chunks;
}

}  // namespace

std::size_t store_bytes(int num_frames, int num_texels) {
  return static_cast<std::size_t>(std::max(0, num_frames)) * 4u *
         static_cast<std::size_t>(std::max(0, num_texels)) * sizeof(float);
}

std::size_t default_memory_limit() {
  long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return std::size_t{4} << 30;
  return static_cast<std::size_t>(pages) * static_cast<std::size_t>(page) / 2;
}

int select_modes(const Eigen::VectorXd& eigenvalues, int modes, double variance_fraction) {
  const int r = static_cast<int>(eigenvalues.size());
  if (r == 0) return 0;
  if (modes > 0) return std::min(modes, r);
  double total = eigenvalues.sum(), acc = 0.0;
  if (!(total > 0)) return 0;
  double target = std::clamp(variance_fraction, 0.0, 1.0) * total;
  for (int k = 0; k < r; ++k) {
    acc += eigenvalues[k];
    // A relative slack so that asking for 100 % keeps the whole rank despite rounding.
    if (acc >= target * (1.0 - 1e-12)) return k + 1;
  }
  return r;
}

struct ModelBuilder::Impl {
  geom::CoarseTopology topology;
  cv::Mat mask;
  std::vector<int> texels;
  BuildOptions options;
  std::size_t limit = 0;
  int L = -1;
  std::vector<MatX3f> shapes;
  std::vector<int> frame_numbers;
  std::unique_ptr<TexelStore> store;
  Eigen::VectorXd sum;  // running sum of the store rows (double)
  std::vector<float> row;
};

ModelBuilder::ModelBuilder(const geom::CoarseTopology& topology, const cv::Mat& mask,
                           const BuildOptions& options, int expected_frames)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.topology = topology;
  m.options = options;
  const int R = topology.image_size;
  if (R <= 0)
    throw Error("model build: the coarse topology's image size is " + std::to_string(R) +
                "; it must be positive");
  if (mask.empty()) {
    m.mask = cv::Mat::zeros(R, R, CV_8UC1);
  } else {
    if (mask.type() != CV_8UC1 || mask.rows != R || mask.cols != R)
      throw Error("model build: the mask must be an " + std::to_string(R) + " x " +
                  std::to_string(R) +
                  " 8-bit single-channel image in mean-shape image space (got " +
                  std::to_string(mask.cols) + " x " + std::to_string(mask.rows) + ", " +
                  std::to_string(mask.channels()) + " channel(s))");
    m.mask = mask.clone();
  }
  m.texels = unmasked_texels(m.mask);
  if (m.texels.empty())
    throw Error("model build: the mask leaves no texel to model; check the mask image");
  if (topology.mean_px.rows() > 0) m.L = static_cast<int>(topology.mean_px.rows());
  m.limit = options.memory_limit_bytes ? options.memory_limit_bytes : default_memory_limit();
  const std::size_t rowlen = 4 * m.texels.size();
  m.store = std::make_unique<TexelStore>(rowlen);
  m.sum = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(rowlen));
  m.row.resize(rowlen);
  if (expected_frames > 0) {
    std::size_t need = store_bytes(expected_frames, static_cast<int>(m.texels.size()));
    if (options.storage == Storage::Memory && need > m.limit)
      throw Error("model build: " + std::to_string(expected_frames) + " frames of " +
                  std::to_string(m.texels.size()) + " texels x 4 floats need " + gib(need) +
                  " in memory, over the limit of " + gib(m.limit) +
                  "; use disk storage, a lower resolution or fewer frames");
    if (options.storage == Storage::Disk || (options.storage == Storage::Auto && need > m.limit))
      m.store->to_disk(options.scratch_dir, static_cast<std::size_t>(expected_frames));
  } else if (options.storage == Storage::Disk) {
    m.store->to_disk(options.scratch_dir, 0);
  }
}

ModelBuilder::~ModelBuilder() = default;

int ModelBuilder::num_frames() const { return impl_->store->rows(); }
bool ModelBuilder::on_disk() const { return impl_->store->on_disk(); }

void ModelBuilder::add(const geom::EncodedFrame& f) {
  Impl& m = *impl_;
  const int R = m.topology.image_size;
  const std::string who = "model build: encoded frame " + std::to_string(f.frame);
  if (m.L < 0) m.L = static_cast<int>(f.shape3d.rows());
  if (f.shape3d.rows() != m.L || m.L < 3)
    throw Error(who + " has " + std::to_string(f.shape3d.rows()) + " landmarks; the topology has " +
                std::to_string(m.L) + " (at least 3 are needed)");
  if (f.texture.type() != CV_32FC3 || f.texture.rows != R || f.texture.cols != R)
    throw Error(who + ": its texture must be " + std::to_string(R) + " x " + std::to_string(R) +
                " CV_32FC3 (got " + std::to_string(f.texture.cols) + " x " +
                std::to_string(f.texture.rows) + ", type " + std::to_string(f.texture.type()) +
                ")");
  if (f.height.type() != CV_32FC1 || f.height.rows != R || f.height.cols != R)
    throw Error(who + ": its height image must be " + std::to_string(R) + " x " +
                std::to_string(R) + " CV_32FC1 (got " + std::to_string(f.height.cols) + " x " +
                std::to_string(f.height.rows) + ", type " + std::to_string(f.height.type()) + ")");
  if (!f.shape3d.allFinite()) throw Error(who + " has a non-finite landmark position");
  const std::size_t M = m.texels.size();
  image_to_texels(f.height, 1, m.texels, m.row.data());
  image_to_texels(f.texture, 3, m.texels, m.row.data() + M);
  for (float v : m.row)
    if (!std::isfinite(v))
      throw Error(who + " has a non-finite height or texture value inside the mask");
  if (m.options.storage == Storage::Auto && !m.store->on_disk() &&
      store_bytes(m.store->rows() + 1, static_cast<int>(M)) > m.limit)
    m.store->to_disk(m.options.scratch_dir, static_cast<std::size_t>(m.store->rows()) * 2 + 1);
  if (m.options.storage == Storage::Memory &&
      store_bytes(m.store->rows() + 1, static_cast<int>(M)) > m.limit)
    throw Error(who + ": the training data would exceed the memory limit of " + gib(m.limit) +
                "; use disk storage, a lower resolution or fewer frames");
  m.store->append(m.row.data());
  m.sum += Eigen::Map<const Eigen::VectorXf>(m.row.data(), static_cast<Eigen::Index>(m.row.size()))
               .cast<double>();
  m.shapes.push_back(f.shape3d);
  m.frame_numbers.push_back(f.frame);
}

AppearanceModel ModelBuilder::build(const Progress& progress) {
  Impl& m = *impl_;
  const int N = m.store->rows();
  if (N < 2) throw Error("model build: a model needs at least 2 frames, got " + std::to_string(N));
  const Eigen::Index M = static_cast<Eigen::Index>(m.texels.size());
  const int L = m.L;

  AppearanceModel model;
  model.topology = m.topology;
  model.mask = m.mask;
  model.texels = m.texels;
  model.fps = m.options.fps;
  model.scaling = m.options.align.scaling;
  model.weighting = m.options.weighting;

  // 1. Rigid pose apart from expression.
  progress.step("aligning", 0.0);
  Alignment al = align_shapes(m.shapes, m.options.align);
  Eigen::MatrixXd Ys(N, 3 * L);
  for (int i = 0; i < N; ++i)
    Ys.row(i) = Eigen::Map<const Eigen::RowVectorXf>(al.aligned[i].data(), 3 * L).cast<double>();
  Eigen::RowVectorXd mean_s = Ys.colwise().mean();
  Ys.rowwise() -= mean_s;
  model.mean_shape = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
                         mean_s.data(), L, 3)
                         .cast<float>();
  Eigen::VectorXf mean_img = (m.sum / static_cast<double>(N)).cast<float>();
  model.mean_height = mean_img.head(M);
  model.mean_texture = mean_img.tail(3 * M);
  progress.step("aligning", 1.0);

  // 2. Gram matrices per block, accumulated over column chunks in double.
  model.gram.shape = Ys * Ys.transpose();
  std::vector<Chunk> chunks = make_chunks(static_cast<std::size_t>(M), N);
  struct Acc {
    Eigen::MatrixXd h, t;
  };
  tbb::combinable<Acc> acc([N] {
    return Acc{Eigen::MatrixXd::Zero(N, N), Eigen::MatrixXd::Zero(N, N)};
  });
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  auto load_chunk = [&](const Chunk& c, std::vector<float>& buf, Eigen::MatrixXd& X) {
    const std::size_t w = c.end - c.begin;
    buf.resize(static_cast<std::size_t>(N) * w);
    m.store->read_columns(c.begin, w, buf.data());
    Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> F(
        buf.data(), N, static_cast<Eigen::Index>(w));
    X = F.cast<double>();
    X.rowwise() -=
        mean_img.segment(static_cast<Eigen::Index>(c.begin), static_cast<Eigen::Index>(w))
            .cast<double>()
            .transpose();
  };
  auto tick = [&](const char* stage) {
    std::size_t d = ++done;
    std::lock_guard<std::mutex> lock(progress_mutex);
    progress.step(stage, static_cast<double>(d) / static_cast<double>(chunks.size()));
  };
  tbb::parallel_for(std::size_t{0}, chunks.size(), [&](std::size_t ci) {
    thread_local std::vector<float> buf;
    Eigen::MatrixXd X;
    load_chunk(chunks[ci], buf, X);
    Acc& a = acc.local();
    (chunks[ci].block == 1 ? a.h : a.t).selfadjointView<Eigen::Lower>().rankUpdate(X);
    tick("Gram matrix");
  });
  model.gram.height = Eigen::MatrixXd::Zero(N, N);
  model.gram.texture = Eigen::MatrixXd::Zero(N, N);
  acc.combine_each([&](const Acc& a) {
    model.gram.height += a.h;
    model.gram.texture += a.t;
  });
  model.gram.height = model.gram.height.selfadjointView<Eigen::Lower>();
  model.gram.texture = model.gram.texture.selfadjointView<Eigen::Lower>();

  // 3. Block weights.
  const double dof = static_cast<double>(N - 1);
  model.block_variance = {model.gram.shape.trace() / dof, model.gram.height.trace() / dof,
                          model.gram.texture.trace() / dof};
  // A block whose variance is at the level of float rounding of its values
  // (identical frames: Procrustes leaves ~1e-6 mm of noise in the shapes) is
  // constant; scaling it to unit variance would model that noise.
  const double power[3] = {mean_s.squaredNorm(), mean_img.head(M).cast<double>().squaredNorm(),
                           mean_img.tail(3 * M).cast<double>().squaredNorm()};
  bool constant[3];
  for (int b = 0; b < 3; ++b)
    constant[b] = !(model.block_variance[b] > std::max(1e-30, 1e-10 * power[b]));
  if (constant[0] && constant[1] && constant[2])
    throw Error("model build: the " + std::to_string(N) +
                " training frames are all identical (no variance beyond rounding); there is "
                "nothing to model, "
                "use a sequence in which the face moves");
  if (m.options.weighting == BlockWeighting::EqualVariance) {
    auto w = [&](int b) { return constant[b] ? 0.0 : 1.0 / std::sqrt(model.block_variance[b]); };
    model.weights = {w(0), w(1), w(2)};
  } else {
    model.weights = m.options.weights;
    if (!(model.weights.shape >= 0 && model.weights.height >= 0 && model.weights.texture >= 0))
      throw Error("model build: block weights must not be negative");
  }
  const BlockWeights& w = model.weights;
  Eigen::MatrixXd G = w.shape * w.shape * model.gram.shape +
                      w.height * w.height * model.gram.height +
                      w.texture * w.texture * model.gram.texture;

  // 4. PCA of the N x N Gram (snapshot method): G = V diag(lambda) V^T.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G);
  if (es.info() != Eigen::Success)
    throw Error("model build: the eigen-decomposition of the Gram matrix failed");
  Eigen::VectorXd lam = es.eigenvalues().reverse();
  Eigen::MatrixXd V = es.eigenvectors().rowwise().reverse();
  const double lmax = std::max(lam.size() ? lam[0] : 0.0, 0.0);
  int rank = 0;
  while (rank < std::min<int>(N - 1, static_cast<int>(lam.size())) && lam[rank] > lmax * 1e-12 &&
         lam[rank] > 1e-300)
    ++rank;
  if (rank == 0)
    throw Error(
        "model build: the training frames are all identical (zero variance); there is nothing to "
        "model, "
        "use a sequence in which the face moves");
  model.all_eigenvalues = lam.head(rank) / dof;
  const int K = select_modes(model.all_eigenvalues, m.options.modes, m.options.variance_fraction);
  model.eigenvalues = model.all_eigenvalues.head(K);

  std::size_t mode_bytes =
      static_cast<std::size_t>(K) * static_cast<std::size_t>(3 * L + 4 * M) * sizeof(float);
  std::size_t resident =
      mode_bytes + (m.store->on_disk() ? 0 : store_bytes(N, static_cast<int>(M)));
  if (resident > m.limit)
    throw Error("model build: " + std::to_string(K) + " modes of " + std::to_string(M) +
                " texels need " + gib(mode_bytes) + " (" + gib(resident) +
                " with the training data), over the memory limit of " + gib(m.limit) +
                "; keep fewer modes (--modes or --variance) or lower the resolution");

  // 5. Modes: Phi_b = Y_b^T A with A = V_K diag(lambda_K)^(-1/2).
  Eigen::MatrixXd A = V.leftCols(K) * lam.head(K).cwiseSqrt().cwiseInverse().asDiagonal();
  model.shape_modes = (Ys.transpose() * A).cast<float>();
  model.height_modes.resize(M, K);
  model.texture_modes.resize(3 * M, K);
  done = 0;
  tbb::parallel_for(std::size_t{0}, chunks.size(), [&](std::size_t ci) {
    thread_local std::vector<float> buf;
    Eigen::MatrixXd X;
    const Chunk& c = chunks[ci];
    load_chunk(c, buf, X);
    Eigen::MatrixXf P = (X.transpose() * A).cast<float>();
    const Eigen::Index w0 = static_cast<Eigen::Index>(c.end - c.begin);
    if (c.block == 1)
      model.height_modes.middleRows(static_cast<Eigen::Index>(c.begin), w0) = P;
    else
      model.texture_modes.middleRows(static_cast<Eigen::Index>(c.begin) - M, w0) = P;
    tick("modes");
  });

  // 6. Training frames: pose, parameters b_j = sqrt(lambda) V_j, residual.
  model.frames.resize(N);
  for (int j = 0; j < N; ++j) {
    TrainingFrame& t = model.frames[j];
    t.frame = m.frame_numbers[j];
    t.pose = al.poses[j];
    Eigen::VectorXd b =
        (V.row(j).head(K).transpose().array() * lam.head(K).cwiseSqrt().array()).matrix();
    t.params = b.cast<float>();
    t.residual = std::max(0.0, G(j, j) - b.squaredNorm());
  }
  if (!m.options.keep_gram) model.gram = {};
  return model;
}

AppearanceModel build_model(const geom::CoarseTopology& topology, const cv::Mat& mask,
                            const std::vector<geom::EncodedFrame>& frames,
                            const BuildOptions& options, const Progress& progress) {
  ModelBuilder b(topology, mask, options, static_cast<int>(frames.size()));
  for (const auto& f : frames) b.add(f);
  return b.build(progress);
}

}  // namespace hf::pca
