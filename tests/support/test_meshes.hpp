#pragma once
// Generated meshes for tests and benchmarks: exact, deterministic, no files needed.
#include <string>
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea::testing {

// Planar grid of (nx+1) x (ny+1) vertices in z = 0, spacing 1/n, two triangles per cell (CCW seen
// from +z). Has a boundary.
TriMesh grid(int nx, int ny);

// Closed UV-free icosphere with 10 * 4^subdivisions + 2 vertices, radius 1.
TriMesh icosphere(int subdivisions);

// Closed torus-free "lumpy" sphere: icosphere with a deterministic low-frequency radial bump,
// so the quadrics are not all equal (more like a real shape).
TriMesh lumpy_sphere(int subdivisions);

// Two disjoint components: an icosphere and a grid translated apart.
TriMesh two_components();

// A body-like closed mesh with exactly `target_vertices` vertices: a lumpy capsule-ish surface
// obtained from a UV sphere with rings x segments + 2 vertices; adjusts to hit the count exactly
// by choosing rings and segments, then splitting faces if needed.
TriMesh body_like(int target_vertices);

// The meshes side by side as one mesh (vertices and faces appended in order).
TriMesh concatenate(const std::vector<TriMesh>& meshes);

// A character-like mesh of `parts` disjoint parts and about `total_vertices` vertices: a body of
// 60% of them, the rest split among closed spheres (eyes, teeth) and open sheets (clothing, hair
// cards) placed around it.
TriMesh multi_part_character(int parts, int total_vertices);

// Path to assimp-testmodels' HUMAN.blend mannequin (Debian package assimp-testmodels).
std::string human_blend_path();

}  // namespace demea::testing
