#include "minimizers/hessian_factor.hpp"

#include <omp.h>

#include <Eigen/CholmodSupport>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <limits>
#include <vector>

namespace erythro::minimizers {

struct HessianFactor::Cholmod {
  Cholmod() { llt.cholmod().print = 0; }  // a failed factorization is handled, not printed
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Upper> llt;
  Eigen::Index rows = -1, nnz = -1;
  std::vector<int> outer;  // the analysed pattern (column pointers), to detect a change
  bool analysed(const Eigen::SparseMatrix<double>& S) const {
    return S.rows() == rows && S.nonZeros() == nnz &&
           std::equal(outer.begin(), outer.end(), S.outerIndexPtr());
  }
};

HessianFactor::HessianFactor() : llt_(new Cholmod) {}
HessianFactor::~HessianFactor() = default;

Eigen::Index HessianFactor::rows() const {
  return llt_->rows;
}

namespace {

// CHOLMOD's supernodal numeric factorization asks OpenMP for CHOLMOD_OMP_NUM_THREADS threads, a
// constant of its build (4 in Debian's, cholmod_core.h), whatever the machine has. On 2 cores
// that is two threads per core, which hand work over through the kernel (a 2,562-vertex
// calibration ran 1.18x slower, docs/performance.md). With dynamic adjustment on, libgomp caps
// the team at the cores not already busy and at OMP_NUM_THREADS: on for the factorization only,
// so that the energy's own threads (core/energy.hpp) stay as the caller set them.
class CoresOnly {
 public:
  CoresOnly() : was_(omp_get_dynamic()) { omp_set_dynamic(1); }
  ~CoresOnly() { omp_set_dynamic(was_); }
  CoresOnly(const CoresOnly&) = delete;
  CoresOnly& operator=(const CoresOnly&) = delete;

 private:
  int was_;
};

// The positive eigenvalues of a small symmetric matrix, and its inverse; -1 if it is singular
// to rounding.
int inertia_and_inverse(const Eigen::MatrixXd& A, Eigen::MatrixXd& inverse) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (A + A.transpose()));
  const Eigen::VectorXd& e = es.eigenvalues();
  if (!e.allFinite() || e.cwiseAbs().minCoeff() <= 1e-13 * e.cwiseAbs().maxCoeff()) return -1;
  inverse = es.eigenvectors() * e.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  return static_cast<int>((e.array() > 0).count());
}

}  // namespace

double sparse_curvature_bound(const core::Hessian& H, const Eigen::MatrixXd& Q) {
  const Eigen::Index k = H.U.cols() + Q.cols();
  if (k == 0) return std::numeric_limits<double>::infinity();
  // Rayleigh-Ritz on span(U, Q): an orthonormal basis V, then the lowest eigenvalue of V^T S V.
  Eigen::MatrixXd W(H.sparse.rows(), k);
  W << H.U, Q;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(W);
  const Eigen::MatrixXd V = qr.householderQ() * Eigen::MatrixXd::Identity(W.rows(), qr.rank());
  const Eigen::MatrixXd SV = H.sparse.selfadjointView<Eigen::Upper>() * V;
  const Eigen::MatrixXd T = V.transpose() * SV;
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (T + T.transpose()))
      .eigenvalues()
      .minCoeff();
}

bool HessianFactor::factorize(const core::Hessian& H, double shift, const Eigen::MatrixXd& Q,
                              bool positive_part_only) {
  valid_ = false;
  Cholmod& c = *llt_;
  if (!c.analysed(H.sparse)) {
    c.llt.analyzePattern(H.sparse);
    c.rows = H.sparse.rows();
    c.nnz = H.sparse.nonZeros();
    c.outer.assign(H.sparse.outerIndexPtr(), H.sparse.outerIndexPtr() + H.sparse.outerSize() + 1);
    ++analyses_;
  }
  c.llt.setShift(shift);
  {
    const CoresOnly cores;
    c.llt.factorize(H.sparse);
  }
  ++factorizations_;
  if (c.llt.info() != Eigen::Success) return false;
  shift_ = shift;
  positive_part_only_ = positive_part_only;
  negative_ = 0;
  // U C U^T = Ut diag(s) Ut^T: C diagonalized, its null part dropped.
  Ut_.resize(H.sparse.rows(), 0);
  s_.resize(0);
  if (H.U.cols() > 0) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (H.C + H.C.transpose()));
    const Eigen::VectorXd& e = es.eigenvalues();
    const double big = e.cwiseAbs().maxCoeff();
    std::vector<int> keep;
    for (int i = 0; i < e.size(); ++i)
      if (std::abs(e[i]) > 1e-14 * big && (e[i] > 0 || !positive_part_only)) keep.push_back(i);
    const int k = static_cast<int>(keep.size());
    Ut_.resize(H.U.rows(), k);
    s_.resize(k);
    for (int j = 0; j < k; ++j) {
      const double ev = e[keep[j]];
      Ut_.col(j) = std::sqrt(std::abs(ev)) * (H.U * es.eigenvectors().col(keep[j]));
      s_[j] = ev > 0 ? 1.0 : -1.0;
    }
  }
  if (Ut_.cols() > 0) {
    W_ = c.llt.solve(Ut_);
    const int pos =
        inertia_and_inverse(Eigen::MatrixXd(s_.asDiagonal()) + Ut_.transpose() * W_, Minv_);
    if (pos < 0) return false;
    negative_ += pos - static_cast<int>((s_.array() > 0).count());
  }
  Q_ = Q;
  if (Q_.cols() > 0) {
    valid_ = true;  // solve() is usable from here on
    Y_ = solve(Q_);
    const int pos = inertia_and_inverse(Q_.transpose() * Y_, Ginv_);
    if (pos < 0) return valid_ = false;
    negative_ += pos - static_cast<int>(Q_.cols());
  }
  valid_ = true;
  return true;
}

Eigen::MatrixXd HessianFactor::solve(const Eigen::MatrixXd& r) const {
  Eigen::MatrixXd y = llt_->llt.solve(r);
  if (Ut_.cols() > 0) y -= W_ * (Minv_ * (W_.transpose() * r));
  return y;
}

Eigen::VectorXd HessianFactor::solve_projected(const Eigen::VectorXd& in) const {
  Eigen::VectorXd b = in;
  if (Q_.cols() > 0) b -= Q_ * (Q_.transpose() * b);
  Eigen::VectorXd y = solve(b);
  if (Q_.cols() > 0) {
    y -= Y_ * (Ginv_ * (Q_.transpose() * y));
    y -= Q_ * (Q_.transpose() * y);  // exact arithmetic leaves y in range(P) already
  }
  return y;
}

}  // namespace erythro::minimizers
