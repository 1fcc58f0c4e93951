#pragma once
// The soak's memory measures and its verdict (issue 17), shared by --soak and --monkey: the
// resident set, the heap in use, and how far the resident set's floor rose over a run of samples.
#include <vector>

namespace demea::studio {

// Resident set size from /proc/self/statm, in KiB; -1 if it cannot be read.
double resident_kib();

// Bytes the program holds from malloc (every arena, and mmapped blocks), in KiB: what a leak or an
// unbounded cache grows, where the resident set also grows with the allocator's fragmentation.
double heap_in_use_kib();

// The resident set by the kind of mapping it lies in (/proc/self/smaps), in KiB: what grows when
// the heap in use does not. `anonymous` holds malloc's other arenas and its mmapped blocks, the
// tensor block cache and the renderer's own mappings; `shared` is System V, /dev/shm and memfd
// memory (the X server's images); `device` is /dev/dri; `file` the mapped files (libraries, bundles).
// Split out of the anonymous memory: `arenas`, malloc's thread arenas (read-write mappings that
// start on a 64 MiB boundary), and `executable`, machine code written at run time (llvmpipe's
// shaders).
struct ResidentByKind {
  double heap = 0, arenas = 0, executable = 0, anonymous = 0, stack = 0, shared = 0, device = 0, file = 0;
  double total() const { return heap + arenas + executable + anonymous + stack + shared + device + file; }
};
ResidentByKind resident_by_kind();

// Bytes free inside malloc's arenas (held from the system, not in use), in KiB.
double heap_free_kib();

// Least-squares slope of y over x, per 1000 of x.
double slope_per_1000(const std::vector<double>& x, const std::vector<double>& y);

// The resident set's jitter after a release, in KiB: with the heap in use flat it still moves by up
// to 0.2 MiB between samples (partly used heap pages, thread stacks, the renderer's own mappings).
// A phase's floor must rise by more than this to count as growth at all, so a short phase (100
// cycles) is not judged by a few pages.
inline constexpr double kResidentJitterKib = 256;

// How far the floor of y rose over the samples: from the lowest y of the first quarter of them to
// the lowest of the last quarter. Memory that a part holds at one sample and not at the next does
// not move it (inside Mesa's software rasterizer the heap holds about 20 MiB more or less after a
// quick frame than after a full-resolution one; the samples wait for the full-resolution frame, and
// the floor is the second guard); memory that stays (a leak, a cache that keeps growing,
// fragmentation) lifts it. `span` is the distance between the two quarters' middles.
struct FloorRise {
  double rise = 0, span = 0;
  double per_1000() const { return span > 0 ? 1000 * rise / span : 0; }
  // Growth: a rise beyond the jitter, and faster than `limit_kib` per 1000.
  bool grows(double limit_kib) const { return rise > kResidentJitterKib && per_1000() > limit_kib; }
};

FloorRise floor_rise(const std::vector<double>& x, const std::vector<double>& y);

// The floor over the first or the second half of the samples (they share the middle one).
FloorRise half_floor_rise(const std::vector<double>& x, const std::vector<double>& y, bool second);

// The verdict: growth that goes on, the floor rising faster than `limit_kib` per 1000 over all the
// samples and over each half. A leak or a cache that keeps growing lifts both halves; memory taken
// once, at a moment that depends on the machine's load, lifts one (measured: 3.8 MiB at the first
// of ten bundle cycles in a loaded full ctest run, none in the same build's run alone).
bool floor_keeps_rising(const std::vector<double>& x, const std::vector<double>& y, double limit_kib);

}  // namespace demea::studio
