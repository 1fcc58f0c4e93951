#pragma once
// Graph Laplacians for Chebyshev spectral convolutions (supplement S.9.2).
#include "demea/hierarchy.hpp"

namespace demea {

// Normalised Laplacian L = I - D^{-1/2} A D^{-1/2} of the mesh's edge graph (binary adjacency).
// Isolated vertices get a zero row.
SparseMatrix normalized_laplacian(const Faces& F, int num_vertices);

// L~ = 2 L / lambda_max - I with lambda_max = 2 as in the paper, i.e. L~ = -D^{-1/2} A D^{-1/2}.
SparseMatrix scaled_laplacian(const Faces& F, int num_vertices);

}  // namespace demea
