#include "model/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <vector>

#include "model/core/error.h"

namespace hf {
namespace fs = std::filesystem;

void write_file_atomic(const fs::path& path, std::string_view bytes) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  // A unique temporary name in the same folder, so rename() stays atomic.
  std::random_device rd;
  fs::path tmp = path;
  tmp += ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(rd());
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw Error(path.string() + ": cannot create a file there (" + std::strerror(errno) +
                "); check that the folder exists and is writable");
  size_t done = 0;
  while (done < bytes.size()) {
    ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw Error(path.string() + ": write failed (" + std::strerror(e) + "); is the disk full?");
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    int e = errno;
    ::unlink(tmp.c_str());
    throw Error(path.string() + ": flushing failed (" + std::strerror(e) + ")");
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    int e = errno;
    ::unlink(tmp.c_str());
    throw Error(path.string() + ": cannot replace the file (" + std::strerror(e) + ")");
  }
  // Make the rename itself durable.
  fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void write_image_atomic(const fs::path& path, const cv::Mat& image) {
  std::vector<uchar> buf;
  std::string ext = path.extension().string();
  bool ok = false;
  try {
    ok = cv::imencode(ext, image, buf);
  } catch (const cv::Exception& e) {
    throw Error(path.string() + ": cannot encode the image as " + ext + " (" + e.what() + ")");
  }
  if (!ok) throw Error(path.string() + ": cannot encode the image as " + ext);
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

std::string read_file(const fs::path& path) {
  // One read of the whole size (faster than streams for big meshes), then
  // whatever a pipe, or a file that grew meanwhile, still gives.
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f)
    throw Error(path.string() + ": cannot open the file; check that it exists and is readable");
  std::string data;
  if (std::fseek(f, 0, SEEK_END) == 0) {
    const long size = std::ftell(f);
    if (size > 0) {
      std::rewind(f);
      data.resize(static_cast<size_t>(size));
      data.resize(std::fread(data.data(), 1, data.size(), f));
    }
  }
  char chunk[65536];
  size_t n;
  while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) data.append(chunk, n);
  const bool failed = std::ferror(f);
  std::fclose(f);
  if (failed) throw Error(path.string() + ": reading the file failed; check the disk");
  return data;
}

}  // namespace hf
