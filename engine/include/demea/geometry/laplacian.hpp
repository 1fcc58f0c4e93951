#pragma once
// Graph Laplacians for Chebyshev spectral convolutions (supplement S.9.2).
#include "demea/template/hierarchy.hpp"

namespace demea {

// Normalised Laplacian L = I - D^{-1/2} A D^{-1/2} of the mesh's edge graph (binary adjacency,
// the undirected edges of F, degenerate edges ignored). Symmetric, spectrum in [0, 2], diagonal 1
// on vertices with an edge. Isolated vertices get a zero row. No explicit zeros are stored.
// Throws demea::Error when a face index is outside [0, num_vertices).
SparseMatrix normalized_laplacian(const Faces& F, int num_vertices);

// L~ = 2 L / lambda_max - I with lambda_max = 2 as in the paper, i.e. L~ = L - I, which is
// -D^{-1/2} A D^{-1/2} on vertices with an edge (zero diagonal, not stored); an isolated vertex
// gets -1 on its diagonal, as the formula gives. Spectrum in [-1, 1].
SparseMatrix scaled_laplacian(const Faces& F, int num_vertices);

}  // namespace demea
