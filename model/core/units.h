#pragma once
// Quantities as people read them in messages.
#include <cstddef>
#include <cstdio>
#include <string>

namespace hf {

// Bytes as "1.25 GiB" (two decimals), for memory estimates and limits.
inline std::string gib(std::size_t bytes) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f GiB",
                static_cast<double>(bytes) / (1024.0 * 1024.0 * 1024.0));
  return buf;
}

}  // namespace hf
