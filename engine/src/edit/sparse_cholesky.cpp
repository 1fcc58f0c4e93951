#include "edit/sparse_cholesky.hpp"

#include <omp.h>

#include <Eigen/CholmodSupport>

namespace demea::edit {

namespace {

// CHOLMOD's supernodes go to OpenBLAS, which (Debian's OpenMP build) spreads every call over
// omp_get_max_threads() threads. Free ED's supernodes are a few dozen columns wide, so waking
// threads costs more than they do (measured on 2 cores: libgomp's spinning and futexes took a
// third of a Gauss-Newton iteration). One thread for the calls of this scope, on this thread only.
class SingleBlasThread {
 public:
  SingleBlasThread() : before_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~SingleBlasThread() { omp_set_num_threads(before_); }
  SingleBlasThread(const SingleBlasThread&) = delete;
  SingleBlasThread& operator=(const SingleBlasThread&) = delete;

 private:
  int before_;
};

}  // namespace

struct SparseCholesky::Impl {
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
};

SparseCholesky::SparseCholesky() : impl_(std::make_unique<Impl>()) {
  impl_->llt.cholmod().print = 0;  // report through info(), not on stdout
}
SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

void SparseCholesky::analyze(const Eigen::SparseMatrix<double>& lower) {
  const SingleBlasThread single;
  impl_->llt.analyzePattern(lower);
}

bool SparseCholesky::factorize(const Eigen::SparseMatrix<double>& lower) {
  const SingleBlasThread single;
  impl_->llt.factorize(lower);
  return impl_->llt.info() == Eigen::Success;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) const {
  const SingleBlasThread single;
  return impl_->llt.solve(b);
}

}  // namespace demea::edit
