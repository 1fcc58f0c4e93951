#include "edit/sparse_cholesky.hpp"

#include <Eigen/CholmodSupport>

namespace demea::edit {

struct SparseCholesky::Impl {
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
};

SparseCholesky::SparseCholesky() : impl_(std::make_unique<Impl>()) {
  impl_->llt.cholmod().print = 0;  // report through info(), not on stdout
}
SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

void SparseCholesky::analyze(const Eigen::SparseMatrix<double>& lower) { impl_->llt.analyzePattern(lower); }

bool SparseCholesky::factorize(const Eigen::SparseMatrix<double>& lower) {
  impl_->llt.factorize(lower);
  return impl_->llt.info() == Eigen::Success;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) const { return impl_->llt.solve(b); }

}  // namespace demea::edit
