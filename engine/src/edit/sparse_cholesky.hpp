#pragma once
// A sparse Cholesky factorisation of a symmetric positive definite matrix given by its lower
// triangle, for a pattern that stays fixed while the values change (free ED's Schur complement).
// CHOLMOD's supernodal LL^T (SuiteSparse) behind a plain interface, so that no public header
// includes cholmod.h. Measured reason for CHOLMOD over Eigen's SimplicialLDLT: the 900 x 900 Schur
// complement of a 300-node graph has dense 3 x 3 blocks that fill in over the graph's 2-ring;
// the simplicial factorisation was half of a 7.4 ms Gauss-Newton iteration, and the supernodal
// one (BLAS on dense supernodes) brought the iteration to about 4 ms (tests/bench/bench_edit).
#include <Eigen/SparseCore>
#include <memory>

namespace demea::edit {

class SparseCholesky {
 public:
  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(SparseCholesky&&) noexcept;
  SparseCholesky& operator=(SparseCholesky&&) noexcept;

  // The symbolic analysis (fill-reducing ordering, supernodes) of the lower triangle's pattern.
  void analyze(const Eigen::SparseMatrix<double>& lower);
  // The numeric factorisation of a matrix with the analysed pattern; false if it is not positive
  // definite.
  bool factorize(const Eigen::SparseMatrix<double>& lower);
  // x with A x = b for the last factorised A.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace demea::edit
