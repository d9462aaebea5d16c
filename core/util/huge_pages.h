// Large meshes make large fresh buffers, and on virtual machines every 4 KiB page fault is
// expensive: reading a 3.7M-triangle .glb spent most of its 1.15 s faulting pages in, 0.18 s
// with 2 MiB pages (bench/io, this machine). Linux's transparent huge pages are often set to
// "madvise" (used only for memory that asks for them); glibc asks, for its large allocations,
// when the tunable glibc.malloc.hugetlb=1 is set, and tunables are read only at process start.
// So the programs call this first thing in main(): without GLIBC_TUNABLES in the environment,
// the process re-executes itself once with the tunable set (same pid, same arguments). A
// GLIBC_TUNABLES that is already set, even to nothing, is left alone: that is the way to opt out.
#pragma once

#include <cstdlib>

#include <unistd.h>

namespace md {

inline void reexec_with_huge_pages(char** argv) {
  if (std::getenv("GLIBC_TUNABLES") != nullptr) return;
  if (::setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", 1) != 0) return;
  ::execv("/proc/self/exe", argv);
  ::unsetenv("GLIBC_TUNABLES");  // exec failed (no /proc?): go on with ordinary pages
}

}  // namespace md
