#pragma once
// Process-wide settings that every DEMEA executable makes first thing in main.

namespace demea {

// Keeps freed large blocks in the heap: tensors and decoded meshes are freed and reallocated every
// step or frame, and glibc would otherwise trim and re-fault them each time (page faults took 11%
// of a training step on this machine type).
void keep_large_allocations();

}  // namespace demea
