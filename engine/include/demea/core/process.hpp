#pragma once
// Process-wide memory settings of DEMEA's executables.

namespace demea {

// Keeps freed large blocks in the heap: tensors and decoded meshes are freed and reallocated every
// step or frame, and glibc would otherwise trim and re-fault them each time (page faults took 11%
// of a training step on this machine type). Call first thing in main.
void keep_large_allocations();

// Makes every thread allocate from the main heap (glibc's M_ARENA_MAX 1), for an interactive
// program that releases free memory when idle: malloc_trim hands back the free pages inside every
// arena but shrinks only the main heap's top, so each worker thread's arena kept its high-water
// mark (Studio, --monkey 10000 seed 2: thread arenas 6 -> 257 MiB resident while the heap in use
// stayed flat; with one heap the resident set fell 479 -> 419 MiB). Slider moves took 21.7 ms
// either way; a decode alone 0.95 -> 1.05 ms. Call first thing in main, before any thread starts.
void share_one_heap();

// Hands the pages of the heap's free blocks back to the system (glibc's malloc_trim(0), every
// arena), so that a burst of work does not stay resident once it is over; the blocks themselves
// stay the heap's. Takes a few milliseconds (2.5-9.6 ms in Studio on the body model): call it when
// the program goes idle, not between frames, whose next allocations would fault the pages in again.
void release_free_memory();

}  // namespace demea
