// Settings that the C library and the OpenMP runtime read only when a process starts, so the
// programs call reexec_with_process_settings first thing in main(): a process without them in
// its environment re-executes itself once with them set (same pid, same arguments). A setting
// whose variable is already in the environment, even empty, is left alone: that is the way to
// opt out of each.
//
// Huge pages: large meshes make large fresh buffers, and on virtual machines every 4 KiB page
// fault is expensive: reading a 3.7M-triangle .glb spent most of its 1.15 s faulting pages in,
// 0.18 s with 2 MiB pages (bench/io, this machine). Linux's transparent huge pages are often set
// to "madvise" (used only for memory that asks for them); glibc asks, for its large allocations,
// when the tunable glibc.malloc.hugetlb=1 is set.
//
// One malloc arena: a thread other than the first (a server's worker) gets an arena of its own,
// whose large blocks glibc maps fresh for each allocation and unmaps when freed, so every job
// faulted in its input, mesh and result buffers anew; the first thread's arena keeps freed
// memory for the next. With glibc.malloc.arena_max=1 a 1M-triangle job spent 0.23-0.25 s
// outside the method instead of 0.46-0.51 s (bench/end_to_end.sh, alternating runs). The
// threads that share the arena allocate little in their loops (flat arrays made once).
//
// Passive waiting: libgomp's threads spin for about 3 ms (300,000 rounds) at the end of every
// loop before they sleep. On a machine with other work (a second job, a build), the spinning
// thread takes the core that the thread it waits for needs: beside one busy process, two
// threads ran the FanDisk 2.9x slower than one, and passive waiting took that to 1.1x
// (bench/speed --contended). Sleeping at once costs a wake-up per loop instead: microseconds
// against the milliseconds of a large mesh's loop. GOMP_SPINCOUNT, if set, also opts out.
#pragma once

#include <cstdlib>

#include <unistd.h>

namespace md {

struct ProcessSetting {
  const char* name;
  const char* value;
  const char* opt_out;  // another variable that, set, leaves this one alone
};
inline constexpr ProcessSetting kProcessSettings[] = {
    {"GLIBC_TUNABLES", "glibc.malloc.hugetlb=1:glibc.malloc.arena_max=1", nullptr},
    {"OMP_WAIT_POLICY", "passive", "GOMP_SPINCOUNT"}};

inline void reexec_with_process_settings(char** argv) {
  bool changed = false;
  for (const ProcessSetting& s : kProcessSettings) {
    if (std::getenv(s.name) != nullptr || (s.opt_out && std::getenv(s.opt_out) != nullptr)) continue;
    changed = ::setenv(s.name, s.value, 1) == 0 || changed;
  }
  if (changed) ::execv("/proc/self/exe", argv);
  // Nothing to set, or exec failed (no /proc?): go on as started.
}

}  // namespace md
