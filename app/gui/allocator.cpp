#include "app/gui/allocator.h"

#include <malloc.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

namespace hf::gui {

void keep_freed_memory_for_gl() {
#ifdef M_TRIM_THRESHOLD
  mallopt(M_TRIM_THRESHOLD, 1 << 30);  // 1 GiB: freed memory stays in the heap
  mallopt(M_TOP_PAD, 64 << 20);        // grow the heap 64 MiB at a time
#endif
}

void reexec_with_huge_pages(char** argv) {
  const char* off = std::getenv("HEIGHTFACE_NO_HUGE_PAGES");
  if (off && *off && std::string(off) != "0") return;
  const char* had = std::getenv("GLIBC_TUNABLES");
  std::string tunables = had ? had : "";
  if (tunables.find("glibc.malloc.hugetlb") != std::string::npos) return;
  tunables = tunables.empty() ? "glibc.malloc.hugetlb=1" : tunables + ":glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", tunables.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Still here: run as we are (the variable stays, so no second try).
}

}  // namespace hf::gui
