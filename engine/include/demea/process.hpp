#pragma once
// Process-wide settings that every DEMEA executable makes first thing in main.

namespace demea {

// Keeps freed large blocks in the heap: tensors and decoded meshes are freed and reallocated every
// step or frame, and glibc would otherwise trim and re-fault them each time (page faults took 11%
// of a training step on this machine type).
void keep_large_allocations();

// One malloc arena for every thread instead of glibc's one per thread (up to 8 per core). With
// large blocks kept (above), each worker thread's arena keeps its own high-water mark: over 200
// handle drags of Studio's soak on the body the resident set grew 23-45 KiB per drag with the heap
// in use flat, and 2.3 KiB with one arena (6.4 KiB over the full soak's 1000 drags). For programs
// whose threads allocate little next to their compute; the trainer keeps glibc's default.
void share_one_heap_arena();

}  // namespace demea
