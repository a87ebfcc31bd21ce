#pragma once
// Process policy of the GUI program (also used by bench_gui_frame, which
// measures the GUI's frame): how this process uses glibc's allocator.
//
// Mesa's software rasteriser (llvmpipe) allocates and frees its per-draw
// vertex and bin storage every frame. glibc then trims the freed top of the
// heap back to the kernel, and the next frame faults every page in again: at
// ~100k triangles that was most of the frame (87 of 89 ms of the main
// thread's CPU time, measured with perf in bench_gui_frame). Keeping freed
// memory in the process (a high trim threshold and some top padding) removes
// it. Call once at start, before the first GL context.
namespace hf::gui {

void keep_freed_memory_for_gl();

// The same cost at start: llvmpipe allocates (and clears) every texture's
// storage at once, so the face renderer's mode array (R^2 (K+1) RGBA32F,
// 143 MB for the demo) faulted in 35k pages: 2.4 s of a 2.7 s upload
// (measured on this VM, where a fault costs ~70 us). glibc puts its large
// allocations on transparent huge pages (512 times fewer faults) when the
// tunable glibc.malloc.hugetlb=1 is set, which it reads only at process
// start: this re-executes the program (/proc/self/exe, same argv) with it
// added to GLIBC_TUNABLES, once. Returns only when it did not re-execute
// (already set, HEIGHTFACE_NO_HUGE_PAGES=1, or exec failed). Call first
// thing in main, before any thread or file is opened.
void reexec_with_huge_pages(char** argv);

}  // namespace hf::gui
