#pragma once
// Process-wide memory settings of DEMEA's executables.

namespace demea {

// Keeps freed large blocks in the heap: tensors and decoded meshes are freed and reallocated every
// step or frame, and glibc would otherwise trim and re-fault them each time (page faults took 11%
// of a training step on this machine type). Call first thing in main.
void keep_large_allocations();

// Hands the pages of the heap's free blocks back to the system (glibc's malloc_trim(0), every
// arena), so that a burst of work does not stay resident once it is over; the blocks themselves
// stay the heap's. Takes a few milliseconds (2.5-9.6 ms in Studio on the body model): call it when
// the program goes idle, not between frames, whose next allocations would fault the pages in again.
void release_free_memory();

}  // namespace demea
