#pragma once
// Atomic writes: every file Heightface writes goes through here. The bytes go
// to a temporary file beside the target, are flushed and fsync'ed, then
// renamed over the target, so a crash leaves either the old file or the new
// one, never a torn one.
#include <filesystem>
#include <opencv2/core.hpp>
#include <string_view>

namespace hf {

// Writes `bytes` to `path` atomically; creates parent folders. Throws hf::Error.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

// Encodes `image` by the extension of `path` (png, jpg, bmp, exr) and writes
// it atomically. Throws hf::Error when encoding fails.
void write_image_atomic(const std::filesystem::path& path, const cv::Mat& image);

// Reads a whole file. Throws hf::Error naming the file when it cannot.
std::string read_file(const std::filesystem::path& path);

}  // namespace hf
