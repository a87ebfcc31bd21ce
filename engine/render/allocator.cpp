#include "engine/render/allocator.h"

#include <malloc.h>

namespace hf::engine {

void keep_freed_memory_for_gl() {
#ifdef M_TRIM_THRESHOLD
  mallopt(M_TRIM_THRESHOLD, 1 << 30);  // 1 GiB: freed memory stays in the heap
  mallopt(M_TOP_PAD, 64 << 20);        // grow the heap 64 MiB at a time
#endif
}

}  // namespace hf::engine
