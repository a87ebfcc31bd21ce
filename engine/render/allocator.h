#pragma once
// Mesa's software rasteriser (llvmpipe) allocates and frees its per-draw
// vertex and bin storage every frame. glibc then trims the freed top of the
// heap back to the kernel, and the next frame faults every page in again: at
// ~100k triangles that was most of the frame (87 of 89 ms of the main
// thread's CPU time, measured with perf in bench_gui_frame). Keeping freed
// memory in the process (a high trim threshold and some top padding) removes
// it. Call once at start, before the first GL context.
namespace hf::engine {

void keep_freed_memory_for_gl();

}  // namespace hf::engine
