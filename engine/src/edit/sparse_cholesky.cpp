#include "edit/sparse_cholesky.hpp"

#include <omp.h>

#include <Eigen/CholmodSupport>

#include "core/openmp_threads.hpp"

namespace demea::edit {

namespace {

// CHOLMOD's supernodes go to OpenBLAS, which (Debian's OpenMP build) spreads every call over
// omp_get_max_threads() threads, and CHOLMOD 3.0's supernodal numeric step opens OpenMP regions
// of a fixed 4 threads of its own. Free ED's supernodes are a few dozen columns wide, so waking
// threads costs more than they do (measured on 2 cores: a 300-node Gauss-Newton iteration spent
// 2.7 ms of its 7.2 ms waiting in futexes). For the calls of this scope every OpenMP region runs
// on one thread: the thread count is this thread's, the active-levels limit is process-wide in
// libgomp, so a torch region that another thread opens meanwhile runs single-threaded too (for
// the few milliseconds of a factorisation).
class SingleBlasThread {
 public:
  SingleBlasThread() : levels_(omp_get_max_active_levels()) { omp_set_max_active_levels(0); }
  ~SingleBlasThread() { omp_set_max_active_levels(levels_); }
  SingleBlasThread(const SingleBlasThread&) = delete;
  SingleBlasThread& operator=(const SingleBlasThread&) = delete;

 private:
  OpenMpThreads one_thread_{1};  // set first, restored last
  int levels_;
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
