// SPDX-License-Identifier: MIT
// SparseDirect: Eigen's sparse factorisations and CHOLMOD behind one interface. CHOLMOD's headers
// are included here only (core/CMakeLists.txt makes them private to ctrfe_core).
#include "core/solvers/sparse_direct.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>

namespace ctrfe::solvers {

namespace {

using Matrix = SparseDirect::Matrix;

/// CHOLMOD's supernodal L L^T, with the failing column exposed (CholmodBase keeps the factor
/// protected; on failure its `minor` is the column where the factorisation stopped).
class Cholmod : public Eigen::CholmodSupernodalLLT<Matrix, Eigen::Lower> {
 public:
  Cholmod() {
    // Failures are reported by FactorizationError; CHOLMOD would also print them to stdout.
    cholmod().print = 0;
  }
  long failed_column() const {
    return m_cholmodFactor ? static_cast<long>(m_cholmodFactor->minor) : -1;
  }
};

const char* info_text(Eigen::ComputationInfo info) {
  switch (info) {
    case Eigen::Success:
      return "Success";
    case Eigen::NumericalIssue:
      return "NumericalIssue";
    case Eigen::NoConvergence:
      return "NoConvergence";
    case Eigen::InvalidInput:
      return "InvalidInput";
  }
  return "unknown";
}

const char* cholmod_status_text(int status) {
  switch (status) {
    case CHOLMOD_OK:
      return "CHOLMOD_OK";
    case CHOLMOD_NOT_POSDEF:
      return "CHOLMOD_NOT_POSDEF (matrix not positive definite)";
    case CHOLMOD_DSMALL:
      return "CHOLMOD_DSMALL (diagonal entry tiny)";
    case CHOLMOD_OUT_OF_MEMORY:
      return "CHOLMOD_OUT_OF_MEMORY";
    case CHOLMOD_TOO_LARGE:
      return "CHOLMOD_TOO_LARGE (integer overflow)";
    case CHOLMOD_INVALID:
      return "CHOLMOD_INVALID (invalid input)";
    default:
      return "CHOLMOD status unknown";
  }
}

/// max |A - A^T| <= 1e-12 max |A|: the symmetric methods read one triangle only.
void require_symmetric(const Matrix& a, SparseDirectMethod method) {
  if (a.nonZeros() == 0) return;
  const double a_max = a.coeffs().cwiseAbs().maxCoeff();
  const Matrix d = a - Matrix(a.transpose());
  const double d_max = d.nonZeros() == 0 ? 0.0 : d.coeffs().cwiseAbs().maxCoeff();
  if (d_max > 1e-12 * a_max)
    throw std::invalid_argument(
        std::string("SparseDirect(") + to_string(method) +
        "): the matrix is not symmetric (max |a_ij - a_ji| = " + std::to_string(d_max) +
        " vs max |a_ij| = " + std::to_string(a_max) + "); use SparseDirectMethod::lu");
}

}  // namespace

const char* to_string(SparseDirectMethod method) {
  switch (method) {
    case SparseDirectMethod::cholmod:
      return "cholmod";
    case SparseDirectMethod::ldlt:
      return "ldlt";
    case SparseDirectMethod::lu:
      return "lu";
  }
  return "unknown";
}

struct SparseDirect::Impl {
  SparseDirectMethod method;
  std::size_t n = 0;
  std::vector<int> outer, inner;  // the factorised pattern, for refactor()
  std::unique_ptr<Cholmod> cholmod;
  std::unique_ptr<Eigen::SimplicialLDLT<Matrix, Eigen::Lower>> ldlt;
  std::unique_ptr<Eigen::SparseLU<Matrix, Eigen::COLAMDOrdering<int>>> lu;
  bool factored = false;

  /// Ordering and symbolic factorisation (pattern only).
  void analyze(const Matrix& a) {
    switch (method) {
      case SparseDirectMethod::cholmod:
        cholmod = std::make_unique<Cholmod>();
        cholmod->analyzePattern(a);
        break;
      case SparseDirectMethod::ldlt:
        ldlt = std::make_unique<Eigen::SimplicialLDLT<Matrix, Eigen::Lower>>();
        ldlt->analyzePattern(a);
        break;
      case SparseDirectMethod::lu:
        lu = std::make_unique<Eigen::SparseLU<Matrix, Eigen::COLAMDOrdering<int>>>();
        lu->analyzePattern(a);
        break;
    }
    outer.assign(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1);
    inner.assign(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros());
  }

  /// Numerical factorisation; throws FactorizationError with the backend's diagnosis.
  void factorize(const Matrix& a) {
    factored = false;
    const std::string who = std::string("SparseDirect(") + to_string(method) + "): ";
    switch (method) {
      case SparseDirectMethod::cholmod:
        cholmod->factorize(a);
        if (cholmod->info() != Eigen::Success) {
          const int status = cholmod->cholmod().status;
          throw FactorizationError(
              method, who + "factorisation failed (" + info_text(cholmod->info()) + ", " +
                          cholmod_status_text(status) + ")" +
                          (status == CHOLMOD_NOT_POSDEF
                               ? ": not positive definite (CHOLMOD stopped at column " +
                                     std::to_string(cholmod->failed_column()) +
                                     ", 0-based, of the fill-reducing permutation P A P^T)"
                               : std::string()));
        }
        break;
      case SparseDirectMethod::ldlt:
        ldlt->factorize(a);
        if (ldlt->info() != Eigen::Success)
          throw FactorizationError(method, who + "factorisation failed (" +
                                               info_text(ldlt->info()) +
                                               "): a zero pivot in L D L^T (singular, or an "
                                               "indefinite matrix that needs pivoting: use lu)");
        break;
      case SparseDirectMethod::lu:
        lu->factorize(a);
        if (lu->info() != Eigen::Success)
          throw FactorizationError(method, who + "factorisation failed (" + info_text(lu->info()) +
                                               "): " + lu->lastErrorMessage() +
                                               " (matrix singular?)");
        break;
    }
    factored = true;
  }
};

SparseDirect::SparseDirect(const Matrix& a, SparseDirectMethod method)
    : impl_(std::make_unique<Impl>()) {
  if (a.rows() != a.cols())
    throw std::invalid_argument("SparseDirect: matrix is " + std::to_string(a.rows()) + " x " +
                                std::to_string(a.cols()) + ", not square");
  Matrix ac = a;
  ac.makeCompressed();
  if (method != SparseDirectMethod::lu) require_symmetric(ac, method);
  impl_->method = method;
  impl_->n = static_cast<std::size_t>(a.rows());
  impl_->analyze(ac);
  impl_->factorize(ac);
}

namespace {
Matrix assemble(std::size_t n, const std::vector<Eigen::Triplet<double>>& triplets) {
  const auto nn = static_cast<Eigen::Index>(n);
  for (const auto& t : triplets)
    if (t.row() < 0 || t.row() >= nn || t.col() < 0 || t.col() >= nn)
      throw std::invalid_argument("SparseDirect: triplet (" + std::to_string(t.row()) + ", " +
                                  std::to_string(t.col()) + ") outside a " + std::to_string(n) +
                                  " x " + std::to_string(n) + " matrix");
  Matrix a(nn, nn);
  a.setFromTriplets(triplets.begin(), triplets.end());  // duplicates summed
  return a;
}
}  // namespace

SparseDirect::SparseDirect(std::size_t n, const std::vector<Triplet>& triplets,
                           SparseDirectMethod method)
    : SparseDirect(assemble(n, triplets), method) {}

SparseDirect::~SparseDirect() = default;
SparseDirect::SparseDirect(SparseDirect&&) noexcept = default;
SparseDirect& SparseDirect::operator=(SparseDirect&&) noexcept = default;

void SparseDirect::refactor(const Matrix& a) {
  Matrix ac = a;
  ac.makeCompressed();
  const bool same = static_cast<std::size_t>(ac.rows()) == impl_->n && ac.cols() == ac.rows() &&
                    std::equal(impl_->outer.begin(), impl_->outer.end(), ac.outerIndexPtr()) &&
                    static_cast<std::size_t>(ac.nonZeros()) == impl_->inner.size() &&
                    std::equal(impl_->inner.begin(), impl_->inner.end(), ac.innerIndexPtr());
  if (!same)
    throw std::invalid_argument(
        "SparseDirect::refactor: the sparsity pattern differs from the analysed one");
  if (impl_->method != SparseDirectMethod::lu) require_symmetric(ac, impl_->method);
  impl_->factorize(ac);
}

std::size_t SparseDirect::size() const { return impl_->n; }
SparseDirectMethod SparseDirect::method() const { return impl_->method; }
std::size_t SparseDirect::nonzeros() const { return impl_->inner.size(); }

namespace {
template <class Solver, class Rhs, class Out>
void run_solve(const Solver& solver, const Rhs& b, Out& x) {
  x = solver.solve(b);
}
}  // namespace

void SparseDirect::solve(const Vector& b, const Vector& x) const {
  check_conformant(*this, b, x, "SparseDirect::solve");
  if (!impl_->factored) throw std::logic_error("SparseDirect::solve: no valid factorisation");
  const auto n = static_cast<Eigen::Index>(impl_->n);
  const Eigen::Map<const Eigen::VectorXd> bm(b.data(), n);
  Eigen::Map<Eigen::VectorXd> xm(x.data(), n);
  switch (impl_->method) {
    case SparseDirectMethod::cholmod:
      run_solve(*impl_->cholmod, bm, xm);
      break;
    case SparseDirectMethod::ldlt:
      run_solve(*impl_->ldlt, bm, xm);
      break;
    case SparseDirectMethod::lu:
      run_solve(*impl_->lu, bm, xm);
      break;
  }
}

void SparseDirect::solve(const exec::View<double**, exec::LayoutLeft>& b,
                         const exec::View<double**, exec::LayoutLeft>& x) const {
  if (b.extent(0) != impl_->n || x.extent(0) != impl_->n || b.extent(1) != x.extent(1))
    throw std::invalid_argument("SparseDirect::solve: B is " + std::to_string(b.extent(0)) + " x " +
                                std::to_string(b.extent(1)) + ", X is " +
                                std::to_string(x.extent(0)) + " x " + std::to_string(x.extent(1)) +
                                ", A is " + std::to_string(impl_->n) + " x " +
                                std::to_string(impl_->n));
  if (b.size() > 0 && b.data() == x.data())
    throw std::invalid_argument("SparseDirect::solve: B and X alias");
  if (!impl_->factored) throw std::logic_error("SparseDirect::solve: no valid factorisation");
  const auto n = static_cast<Eigen::Index>(impl_->n);
  const auto k = static_cast<Eigen::Index>(b.extent(1));
  const Eigen::Map<const Eigen::MatrixXd> bm(b.data(), n, k);
  Eigen::Map<Eigen::MatrixXd> xm(x.data(), n, k);
  switch (impl_->method) {
    case SparseDirectMethod::cholmod:
      run_solve(*impl_->cholmod, bm, xm);
      break;
    case SparseDirectMethod::ldlt:
      run_solve(*impl_->ldlt, bm, xm);
      break;
    case SparseDirectMethod::lu:
      run_solve(*impl_->lu, bm, xm);
      break;
  }
}

bool solve_cholmod_or_lu(const SparseDirect::Matrix& a, const Vector& b, const Vector& x,
                         std::string& why) {
  why.clear();
  for (auto method : {SparseDirectMethod::cholmod, SparseDirectMethod::lu}) {
    try {
      const SparseDirect direct(a, method);
      direct.solve(b, x);
      bool finite = true;
      for (std::size_t i = 0; i < x.size(); ++i) finite = finite && std::isfinite(x(i));
      if (finite) return true;
      why += std::string(why.empty() ? "" : "; ") + "non-finite solution from " + to_string(method);
    } catch (const FactorizationError& e) {
      why += std::string(why.empty() ? "" : "; ") + e.what();
    } catch (const std::invalid_argument& e) {  // not symmetric: LU next
      why += std::string(why.empty() ? "" : "; ") + e.what();
    }
  }
  return false;
}

}  // namespace ctrfe::solvers
