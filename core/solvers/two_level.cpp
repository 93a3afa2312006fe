// SPDX-License-Identifier: MIT
// Variable-block Jacobi and the two-level preconditioner. As in preconditioners.cpp, the set-up
// kernels cannot throw (an exception leaving an OpenMP region terminates): they write a status
// per block and the host reports the lowest failing block afterwards.
#include "core/solvers/two_level.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/exec/parallel.hpp"

namespace ctrfe::solvers {

namespace {

enum BlockStatus : int { kOk = 0, kNonFinite, kUnsymmetric, kNotSpd, kSingular };

}  // namespace

std::size_t packed_block_size(const std::vector<std::size_t>& offsets) {
  std::size_t total = 0;
  for (std::size_t k = 0; k + 1 < offsets.size(); ++k) {
    const std::size_t nk = offsets[k + 1] - offsets[k];
    total += nk * nk;
  }
  return total;
}

const char* to_string(TwoLevelForm form) {
  return form == TwoLevelForm::additive ? "additive" : "balanced";
}

// ---------------------------------------------------------------------------------------------
// VariableBlockJacobi

namespace {

/// Row i of a packed lower-triangular block starts at i (i + 1) / 2.
constexpr std::size_t packed_row(std::size_t i) { return i * (i + 1) / 2; }

/// z = L^{-T} L^{-1} z for a packed row-major lower factor L whose diagonal slots hold 1 / L_ii
/// (values of type T, arithmetic in double): the sweeps multiply, as a division's latency would
/// sit on their critical path. Both sweeps take four rows of L at a time, so that each load of z
/// serves four rows: forward, y_i = (z_i - sum_{j<i} L_ij y_j) / L_ii as four dot products over
/// the rows (split over the vector lanes), then the 4 x 4 triangle; backward, the 4 x 4 triangle
/// first, x_i = y_i / L_ii, then y_j -= sum of the four rows' L_ij x_i for j below them, an axpy
/// that vectorises. Rows left over (n not a multiple of four) go one at a time.
template <class T>
void packed_cholesky_solve(const T* l, std::size_t n, double* z) {
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const T* a0 = l + packed_row(i);
    const T* a1 = l + packed_row(i + 1);
    const T* a2 = l + packed_row(i + 2);
    const T* a3 = l + packed_row(i + 3);
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    CTRFE_SIMD_SUM(s0, s1, s2, s3)
    for (std::size_t j = 0; j < i; ++j) {
      const double zj = z[j];
      s0 += double(a0[j]) * zj;
      s1 += double(a1[j]) * zj;
      s2 += double(a2[j]) * zj;
      s3 += double(a3[j]) * zj;
    }
    const double y0 = (z[i] - s0) * double(a0[i]);
    const double y1 = (z[i + 1] - s1 - double(a1[i]) * y0) * double(a1[i + 1]);
    const double y2 =
        (z[i + 2] - s2 - double(a2[i]) * y0 - double(a2[i + 1]) * y1) * double(a2[i + 2]);
    const double y3 =
        (z[i + 3] - s3 - double(a3[i]) * y0 - double(a3[i + 1]) * y1 - double(a3[i + 2]) * y2) *
        double(a3[i + 3]);
    z[i] = y0;
    z[i + 1] = y1;
    z[i + 2] = y2;
    z[i + 3] = y3;
  }
  for (; i < n; ++i) {
    const T* row = l + packed_row(i);
    double s = 0.0;
    for (std::size_t j = 0; j < i; ++j) s += double(row[j]) * z[j];
    z[i] = (z[i] - s) * double(row[i]);
  }
  // Backward: the rows left over by the forward grouping are the top ones; take the four-row
  // groups from the bottom, so the leftovers (the smallest indices) come last.
  const std::size_t lead = n % 4;
  for (std::size_t top = n; top >= lead + 4; top -= 4) {
    const std::size_t r = top - 4;  // rows r .. r + 3
    const T* a0 = l + packed_row(r);
    const T* a1 = l + packed_row(r + 1);
    const T* a2 = l + packed_row(r + 2);
    const T* a3 = l + packed_row(r + 3);
    const double x3 = z[r + 3] * double(a3[r + 3]);
    const double x2 = (z[r + 2] - double(a3[r + 2]) * x3) * double(a2[r + 2]);
    const double x1 =
        (z[r + 1] - double(a3[r + 1]) * x3 - double(a2[r + 1]) * x2) * double(a1[r + 1]);
    const double x0 =
        (z[r] - double(a3[r]) * x3 - double(a2[r]) * x2 - double(a1[r]) * x1) * double(a0[r]);
    z[r] = x0;
    z[r + 1] = x1;
    z[r + 2] = x2;
    z[r + 3] = x3;
    for (std::size_t j = 0; j < r; ++j)
      z[j] -= (double(a0[j]) * x0 + double(a1[j]) * x1) + (double(a2[j]) * x2 + double(a3[j]) * x3);
  }
  for (std::size_t q = lead; q-- > 0;) {
    const T* row = l + packed_row(q);
    const double xq = z[q] * double(row[q]);
    z[q] = xq;
    for (std::size_t j = 0; j < q; ++j) z[j] -= double(row[j]) * xq;
  }
}

/// Row i of a packed upper-triangular n x n block (row i holds columns i .. n-1) starts here.
constexpr std::size_t upper_row(std::size_t i, std::size_t n) { return i * n - i * (i - 1) / 2; }

/// z = U^{-1} U^{-T} z for a packed row-major upper factor U: forward U^T y = z by axpys over
/// U's rows, backward U x = y by dot products over them.
inline void packed_upper_solve(const double* u, std::size_t n, double* z) {
  for (std::size_t j = 0; j < n; ++j) {
    const double* row = u + upper_row(j, n);
    const double yj = z[j] / row[0];
    z[j] = yj;
    for (std::size_t m = 1; m < n - j; ++m) z[j + m] -= row[m] * yj;
  }
  for (std::size_t i = n; i-- > 0;) {
    const double* row = u + upper_row(i, n);
    double s = z[i];
    for (std::size_t m = 1; m < n - i; ++m) s -= row[m] * z[i + m];
    z[i] = s / row[0];
  }
}

/// Where each block's packed lower triangle starts, for the blocks between `offsets`.
std::vector<std::size_t> packed_offsets(const std::vector<std::size_t>& offsets) {
  std::vector<std::size_t> out(offsets.size(), 0);
  for (std::size_t k = 0; k + 1 < offsets.size(); ++k)
    out[k + 1] = out[k] + packed_row(offsets[k + 1] - offsets[k]);
  return out;
}

}  // namespace

template <class S>
VariableBlockJacobi<S>::VariableBlockJacobi(std::vector<std::size_t> offsets,
                                            const exec::View<double*>& values, BlockStorage storage,
                                            const BlockJacobiParameters& parameters)
    : offsets_(std::move(offsets)), storage_(storage), parameters_(parameters) {
  if (offsets_.size() < 2 || offsets_.front() != 0)
    throw std::invalid_argument(
        "VariableBlockJacobi: offsets must start at 0 and hold >= 2 values");
  value_offsets_.assign(offsets_.size(), 0);
  stored_offsets_.assign(offsets_.size(), 0);
  for (std::size_t k = 0; k + 1 < offsets_.size(); ++k) {
    if (offsets_[k + 1] <= offsets_[k])
      throw std::invalid_argument("VariableBlockJacobi: offsets must increase (block " +
                                  std::to_string(k) + " is empty or reversed)");
    const std::size_t nk = offsets_[k + 1] - offsets_[k];
    value_offsets_[k + 1] = value_offsets_[k] + nk * nk;
    stored_offsets_[k + 1] =
        stored_offsets_[k] + (storage_ == BlockStorage::inverse ? nk * nk : packed_row(nk));
  }
  const std::size_t total = stored_offsets_.back();
  off_ = exec::device_copy("variable_block_jacobi::offsets", offsets_);
  value_off_ = exec::device_copy("variable_block_jacobi::value_offsets", value_offsets_);
  stored_off_ = exec::device_copy("variable_block_jacobi::stored_offsets", stored_offsets_);
  // The factor in double, where the set-up kernel computes it (each block its own stretch).
  const std::vector<std::size_t> packed = packed_offsets(offsets_);
  factor_work_ = exec::View<double*>("variable_block_jacobi::work", packed.back());
  packed_off_ = exec::device_copy("variable_block_jacobi::packed_offsets", packed);
  status_ = exec::View<int*>("variable_block_jacobi::status", num_blocks());
  if (storage_ == BlockStorage::factor_single) {
    single_ = exec::View<float*>("variable_block_jacobi::factor", total);
    single_staged_ = exec::View<float*>("variable_block_jacobi::staged", total);
  } else {
    double_ = exec::View<double*>("variable_block_jacobi::stored", total);
    double_staged_ = exec::View<double*>("variable_block_jacobi::staged", total);
  }
  update(values);
}

template <class S>
void VariableBlockJacobi<S>::update(const exec::View<double*>& values) {
  if (values.size() != value_offsets_.back())
    throw std::invalid_argument("VariableBlockJacobi::update: " + std::to_string(values.size()) +
                                " packed values, expected " +
                                std::to_string(value_offsets_.back()));
  const exec::View<double*> out_d = double_staged_;
  const exec::View<float*> out_f = single_staged_;
  const exec::View<double*> work = factor_work_;
  const exec::View<std::size_t*> off = off_, voff = value_off_, soff = stored_off_,
                                 poff = packed_off_;
  const exec::View<int*> status = status_;
  const double sym_tol = parameters_.symmetry_tolerance, min_rcond = parameters_.min_rcond;
  const BlockStorage storage = storage_;
  exec::parallel_for(
      "vbj::factor", exec::RangePolicy<S>(0, num_blocks()),
      CTRFE_LAMBDA(values, out_d, out_f, work, off, voff, soff, poff, status, sym_tol, min_rcond,
                   storage)(std::size_t k) {
        const std::size_t n = off(k + 1) - off(k);
        const double* a = values.data() + voff(k);  // n x n, symmetric if all is well
        double a_max = 0.0;
        bool finite = true;
        for (std::size_t q = 0; q < n * n; ++q) {
          finite = finite && std::isfinite(a[q]);
          a_max = std::max(a_max, std::abs(a[q]));
        }
        if (!finite) {
          status(k) = kNonFinite;
          return;
        }
        for (std::size_t i = 0; i < n; ++i)
          for (std::size_t j = 0; j < i; ++j)
            if (std::abs(a[i * n + j] - a[j * n + i]) > sym_tol * a_max) {
              status(k) = kUnsymmetric;
              return;
            }
        // Cholesky B = U^T U, right-looking on the packed upper rows (row j of U holds U_jm,
        // m >= j): once row j is scaled, it updates every later row by an axpy over contiguous
        // memory, which vectorises (the dot-product form's reductions do not, without
        // reassociation). The lower triangle of B is read, as Eigen's LLT does.
        double* u = work.data() + poff(k);
        for (std::size_t i = 0; i < n; ++i)
          for (std::size_t m = i; m < n; ++m) u[upper_row(i, n) + (m - i)] = a[m * n + i];
        // Panels of four pivot rows: the panel is factored on its own rows, then every later row
        // takes the four rows' update in one pass (five loads and a store per eight flops,
        // instead of two loads and a store per two: the update is load-bound otherwise).
        double d_min = 0.0, d_max = 0.0;
        for (std::size_t j0 = 0; j0 < n; j0 += 4) {
          const std::size_t j1 = std::min(j0 + 4, n);
          for (std::size_t j = j0; j < j1; ++j) {
            double* uj = u + upper_row(j, n);
            if (!(uj[0] > 0.0)) {
              status(k) = kNotSpd;
              return;
            }
            const double d = std::sqrt(uj[0]), inv_d = 1.0 / d;
            uj[0] = d;
            d_min = j == 0 ? d : std::min(d_min, d);
            d_max = std::max(d_max, d);
            for (std::size_t m = 1; m < n - j; ++m) uj[m] *= inv_d;
            for (std::size_t i = j + 1; i < j1; ++i) {
              const double f = uj[i - j];
              double* ui = u + upper_row(i, n);
              const double* from = uj + (i - j);
              for (std::size_t m = 0; m < n - i; ++m) ui[m] -= f * from[m];
            }
          }
          if (j1 - j0 == 4) {
            const double* r0 = u + upper_row(j0, n);
            const double* r1 = u + upper_row(j0 + 1, n);
            const double* r2 = u + upper_row(j0 + 2, n);
            const double* r3 = u + upper_row(j0 + 3, n);
            for (std::size_t i = j1; i < n; ++i) {
              const double* p0 = r0 + (i - j0);
              const double* p1 = r1 + (i - j0 - 1);
              const double* p2 = r2 + (i - j0 - 2);
              const double* p3 = r3 + (i - j0 - 3);
              const double f0 = p0[0], f1 = p1[0], f2 = p2[0], f3 = p3[0];
              double* ui = u + upper_row(i, n);
              for (std::size_t m = 0; m < n - i; ++m)
                ui[m] -= (f0 * p0[m] + f1 * p1[m]) + (f2 * p2[m] + f3 * p3[m]);
            }
          } else {
            for (std::size_t i = j1; i < n; ++i) {
              double* ui = u + upper_row(i, n);
              for (std::size_t j = j0; j < j1; ++j) {
                const double* from = u + upper_row(j, n) + (i - j);
                const double f = from[0];
                for (std::size_t m = 0; m < n - i; ++m) ui[m] -= f * from[m];
              }
            }
          }
        }
        // (min U_ii / max U_ii)^2 bounds 1 / cond(B) from above: a cheap singularity screen.
        const double ratio = d_min / d_max;
        if (!(ratio * ratio >= min_rcond)) {
          status(k) = kSingular;
          return;
        }
        if (storage == BlockStorage::inverse) {
          // B^{-1} column by column: column j = U^{-1} U^{-T} e_j (row j, B^{-1} is symmetric).
          double* inv = out_d.data() + soff(k);
          bool ok = true;
          for (std::size_t j = 0; j < n; ++j) {
            double* col = inv + j * n;
            for (std::size_t i = 0; i < n; ++i) col[i] = i == j ? 1.0 : 0.0;
            packed_upper_solve(u, n, col);
            for (std::size_t i = 0; i < n; ++i) ok = ok && std::isfinite(col[i]);
          }
          status(k) = ok ? kOk : kSingular;
          return;
        }
        // Stored as the packed row-major lower L = U^T, the layout the solves stream row by row,
        // with 1 / L_ii on the diagonal (packed_cholesky_solve).
        for (std::size_t i = 0; i < n; ++i) {
          for (std::size_t j = 0; j <= i; ++j) {
            const double l_ij = u[upper_row(j, n) + (i - j)];
            const double v = j == i ? 1.0 / l_ij : l_ij;
            if (storage == BlockStorage::factor_single) {
              out_f(soff(k) + packed_row(i) + j) = static_cast<float>(v);
            } else {
              out_d(soff(k) + packed_row(i) + j) = v;
            }
          }
        }
        status(k) = kOk;
      });
  const auto host_status = exec::create_mirror_view(status);
  exec::deep_copy(host_status, status);
  for (std::size_t k = 0; k < num_blocks(); ++k) {
    if (host_status(k) == kOk) continue;
    const std::string where = "VariableBlockJacobi: block " + std::to_string(k) + " (rows " +
                              std::to_string(offsets_[k]) + " .. " +
                              std::to_string(offsets_[k + 1] - 1) + ") ";
    switch (host_status(k)) {
      case kNonFinite:
        throw PreconditionerError(where + "has a NaN or Inf entry", k);
      case kUnsymmetric:
        throw PreconditionerError(where + "is not symmetric", k);
      case kNotSpd:
        throw PreconditionerError(where + "is not positive definite (Cholesky failed)", k);
      default:
        throw PreconditionerError(where + "is singular to working precision", k);
    }
  }
  std::swap(double_, double_staged_);
  std::swap(single_, single_staged_);
}

template <class S>
void VariableBlockJacobi<S>::apply(const Vector& r, const Vector& z) const {
  check_conformant(*this, r, z, "VariableBlockJacobi::apply");
  const exec::View<double*> stored_d = double_;
  const exec::View<float*> stored_f = single_;
  const exec::View<std::size_t*> off = off_, soff = stored_off_;
  const BlockStorage storage = storage_;
  exec::parallel_for(
      "vbj::apply", exec::RangePolicy<S>(0, num_blocks()),
      CTRFE_LAMBDA(stored_d, stored_f, off, soff, storage, r, z)(std::size_t k) {
        const std::size_t n = off(k + 1) - off(k);
        double* zk = z.data() + off(k);
        const double* rk = r.data() + off(k);
        switch (storage) {
          case BlockStorage::inverse: {  // z_k = B_k^{-1} r_k
            const double* inv = stored_d.data() + soff(k);
            for (std::size_t i = 0; i < n; ++i) {
              double s = 0.0;
              CTRFE_SIMD_SUM(s)
              for (std::size_t j = 0; j < n; ++j) s += inv[i * n + j] * rk[j];
              zk[i] = s;
            }
            break;
          }
          case BlockStorage::factor:  // z_k = L^{-T} L^{-1} r_k
            for (std::size_t i = 0; i < n; ++i) zk[i] = rk[i];
            packed_cholesky_solve(stored_d.data() + soff(k), n, zk);
            break;
          case BlockStorage::factor_single:
            for (std::size_t i = 0; i < n; ++i) zk[i] = rk[i];
            packed_cholesky_solve(stored_f.data() + soff(k), n, zk);
            break;
        }
      });
}

template <class S>
void VariableBlockJacobi<S>::apply_deflated(const Vector& r, const BlockColumns& a, const Vector& y,
                                            const Vector& z,
                                            const exec::View<double*>& restricted) const {
  check_conformant(*this, r, z, "VariableBlockJacobi::apply_deflated");
  if (!can_deflate() || a.row_offsets != offsets_ || a.cols_total != y.size() ||
      (restricted.size() != 0 && restricted.size() != a.num_slots()))
    throw std::invalid_argument(
        "VariableBlockJacobi::apply_deflated: needs a factor storage, A cut into these blocks, y "
        "of A's columns and one restricted value per slot of A (or none)");
  const exec::View<double*> stored_d = double_;
  const exec::View<float*> stored_f = single_;
  const exec::View<std::size_t*> off = off_, soff = stored_off_, a_coff = a.col_off,
                                 a_voff = a.val_off;
  const exec::View<int*> a_cols = a.cols;
  const exec::View<double*> a_val = a.val;
  const bool single = storage_ == BlockStorage::factor_single;
  const bool restrict_too = restricted.size() != 0;
  exec::parallel_for(
      "vbj::apply_deflated", exec::RangePolicy<S>(0, num_blocks()),
      CTRFE_LAMBDA(stored_d, stored_f, off, soff, single, a_coff, a_voff, a_cols, a_val, y, r, z,
                   restricted, restrict_too)(std::size_t k) {
        const std::size_t n = off(k + 1) - off(k);
        double* zk = z.data() + off(k);
        const double* ak = a_val.data() + a_voff(k);
        const std::size_t c0 = a_coff(k), ck = a_coff(k + 1) - c0;
        // The block's rows of A y (summed as a CSR row product: the same bits), then r - A y.
        block_times(ak, n, ck, a_cols.data() + c0, y, 0, n, zk);
        for (std::size_t i = 0; i < n; ++i) zk[i] = r(off(k) + i) - zk[i];
        if (single)
          packed_cholesky_solve(stored_f.data() + soff(k), n, zk);
        else
          packed_cholesky_solve(stored_d.data() + soff(k), n, zk);
        if (!restrict_too) return;
        block_transpose_times(ak, n, ck, zk, restricted.data() + c0);  // its part of A^T z
      });
}

// ---------------------------------------------------------------------------------------------
// TwoLevel

namespace {

bool same_pattern(const CsrMatrix& a, const CsrMatrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && a.nonZeros() == b.nonZeros() &&
         std::equal(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1, b.outerIndexPtr()) &&
         std::equal(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros(), b.innerIndexPtr());
}

/// t = a^T with a's pattern, and where each of t's values comes from in a's value array: the
/// transpose's values are then refreshed by a gather, without a new allocation.
void transpose_with_map(const CsrMatrix& a, CsrMatrix& t, std::vector<int>& from) {
  CsrMatrix index = a;
  for (Eigen::Index q = 0; q < index.nonZeros(); ++q) index.valuePtr()[q] = double(q);
  t = index.transpose();
  t.makeCompressed();
  from.resize(std::size_t(t.nonZeros()));
  for (Eigen::Index q = 0; q < t.nonZeros(); ++q) {
    from[std::size_t(q)] = int(t.valuePtr()[q]);
    t.valuePtr()[q] = a.valuePtr()[from[std::size_t(q)]];
  }
}

}  // namespace

template <class S>
TwoLevel<S>::TwoLevel(const LinearOperator& smoother, const CsrMatrix& p, const CsrMatrix& ap,
                      TwoLevelForm form)
    : smoother_(smoother), form_(form) {
  // A block-Jacobi smoother with a factor takes the balanced form's deflation into its own pass.
  block_smoother_ = dynamic_cast<const VariableBlockJacobi<S>*>(&smoother_);
  if (form_ == TwoLevelForm::balanced && block_smoother_ && block_smoother_->can_deflate())
    deflating_smoother_ = block_smoother_;
  update(p, ap);
}

template <class S>
void TwoLevel<S>::update(const CsrMatrix& p, const CsrMatrix& ap) {
  const std::size_t n = smoother_.size();
  if (static_cast<std::size_t>(p.rows()) != n || ap.rows() != p.rows() || ap.cols() != p.cols())
    throw std::invalid_argument("TwoLevel: P is " + std::to_string(p.rows()) + " x " +
                                std::to_string(p.cols()) + " and A P is " +
                                std::to_string(ap.rows()) + " x " + std::to_string(ap.cols()) +
                                " for a smoother of size " + std::to_string(n));
  if (!p.isCompressed() || !ap.isCompressed()) {  // the pattern checks compare flat arrays
    CsrMatrix pc = p, apc = ap;
    pc.makeCompressed();
    apc.makeCompressed();
    update(pc, apc);
    return;
  }
  const Eigen::Index nc = p.cols();
  // A_c is stored column-major for the Cholesky; its column j is row j of (A P)^T P, which is how
  // both paths below form it (the Cholesky reads one triangle, so the round-off asymmetry of the
  // product does not matter, and M stays exactly symmetric: Q uses the one factor both ways).
  const bool refill = analyses_ > 0 && same_pattern(p, p_) && same_pattern(ap, ap_);
  if (refill) {
    // Newton's path: the same patterns, new values. Move the values, gather the transposes and
    // recompute A_c on its pattern on the device; no allocation, the symbolic analysis stays.
    std::copy(p.valuePtr(), p.valuePtr() + p.nonZeros(), p_.valuePtr());
    std::copy(ap.valuePtr(), ap.valuePtr() + ap.nonZeros(), ap_.valuePtr());
    refill_values(p_dev_, p_);
    refill_values(ap_dev_, ap_);
    if (block_smoother_) refill_values<S>(p_blocks_, p_dev_.val);
    if (deflating_smoother_) refill_values<S>(ap_blocks_, ap_dev_.val);
    refill_coarse();
  } else {
    p_ = p;
    ap_ = ap;
    std::vector<int> pt_map, apt_map;
    transpose_with_map(p_, pt_, pt_map);
    transpose_with_map(ap_, apt_, apt_map);
    p_dev_ = to_device(p_, "two_level::p");
    ap_dev_ = to_device(ap_, "two_level::ap");
    pt_dev_ = to_device(pt_, "two_level::pt");
    apt_dev_ = to_device(apt_, "two_level::apt");
    pt_map_ = exec::device_copy("two_level::pt_map", pt_map);
    apt_map_ = exec::device_copy("two_level::apt_map", apt_map);
    rc_ = Vector("two_level::rc", std::size_t(nc));
    y_ = Vector("two_level::y", std::size_t(nc));
    rc_host_ = exec::create_mirror_view(rc_);
    y_host_ = exec::create_mirror_view(y_);
    y2_host_ = Vector::HostMirror("two_level::y2", std::size_t(nc));
    if (!deflating_smoother_ && r1_.size() != n) r1_ = Vector("two_level::r1", n);
    if (block_smoother_) {
      p_blocks_ = block_columns(p_, block_smoother_->offsets(), "two_level::p_blocks");
      p_slots_ = Vector("two_level::p_slots", p_blocks_.num_slots());
      p_slots_host_ = exec::create_mirror_view(p_slots_);
    }
    if (deflating_smoother_) {
      ap_blocks_ = block_columns(ap_, deflating_smoother_->offsets(), "two_level::ap_blocks");
      slots_ = Vector("two_level::slots", ap_blocks_.num_slots());
      slots_host_ = exec::create_mirror_view(slots_);
    }
    if (nc == 0) return;
    const CsrMatrix coarse_transposed = apt_ * p_;  // = A_c^T, row-major: A_c column-major
    coarse_ = coarse_transposed.transpose();
    coarse_.makeCompressed();
    // The column-major pattern read as CSR: row_ptr = column starts, col = row indices.
    coarse_dev_ = CsrView{exec::View<int*>("two_level::coarse", std::size_t(nc) + 1),
                          exec::View<int*>("two_level::coarse", std::size_t(coarse_.nonZeros())),
                          exec::View<double*>("two_level::coarse", std::size_t(coarse_.nonZeros())),
                          std::size_t(nc), std::size_t(nc)};
    exec::copy_from_host(coarse_dev_.row_ptr, coarse_.outerIndexPtr(), std::size_t(nc) + 1);
    exec::copy_from_host(coarse_dev_.col, coarse_.innerIndexPtr(), std::size_t(coarse_.nonZeros()));
    llt_.analyzePattern(coarse_);
    ++analyses_;
  }
  if (nc == 0) return;
  factorize_coarse();
}

template <class S>
void TwoLevel<S>::refill_coarse() {
  const auto nc = static_cast<Eigen::Index>(coarse_size());
  const auto gather = [](const exec::View<double*>& from, const exec::View<int*>& map,
                         const exec::View<double*>& to) {
    exec::parallel_for(
        "two_level::transpose", exec::RangePolicy<S>(0, map.size()),
        CTRFE_LAMBDA(from, map, to)(std::size_t q) { to(q) = from(std::size_t(map(q))); });
  };
  gather(p_dev_.val, pt_map_, pt_dev_.val);
  gather(ap_dev_.val, apt_map_, apt_dev_.val);
  // (A_c)_ij = sum_k (A P)_kj P_ki: row j of (A P)^T against row i of P^T, both sorted by k,
  // merged. A_c is column-major: its column j lists the rows i.
  const exec::View<int*> t_ptr = apt_dev_.row_ptr, t_col = apt_dev_.col;
  const exec::View<double*> t_val = apt_dev_.val;
  const exec::View<int*> q_ptr = pt_dev_.row_ptr, q_col = pt_dev_.col;
  const exec::View<double*> q_val = pt_dev_.val;
  const exec::View<int*> c_ptr = coarse_dev_.row_ptr, c_row = coarse_dev_.col;
  const exec::View<double*> c_val = coarse_dev_.val;
  exec::parallel_for(
      "two_level::coarse", exec::RangePolicy<S>(0, std::size_t(nc)),
      CTRFE_LAMBDA(t_ptr, t_col, t_val, q_ptr, q_col, q_val, c_ptr, c_row, c_val)(std::size_t j) {
        for (auto q = std::size_t(c_ptr(j)); q < std::size_t(c_ptr(j + 1)); ++q) {
          const auto i = std::size_t(c_row(q));
          auto a = std::size_t(t_ptr(j)), b = std::size_t(q_ptr(i));
          const auto a_end = std::size_t(t_ptr(j + 1)), b_end = std::size_t(q_ptr(i + 1));
          double s = 0.0;
          while (a < a_end && b < b_end) {
            if (t_col(a) < q_col(b)) {
              ++a;
            } else if (q_col(b) < t_col(a)) {
              ++b;
            } else {
              s += t_val(a++) * q_val(b++);
            }
          }
          c_val(q) = s;
        }
      });
  const auto host = exec::create_mirror_view(c_val);
  exec::deep_copy(host, c_val);
  std::copy(host.data(), host.data() + host.size(), coarse_.valuePtr());
}

template <class S>
void TwoLevel<S>::update(const CsrView& p, const CsrView& ap) {
  if (analyses_ == 0 || p.rows != p_dev_.rows || p.cols != p_dev_.cols ||
      p.val.size() != p_dev_.val.size() || ap.rows != ap_dev_.rows || ap.cols != ap_dev_.cols ||
      ap.val.size() != ap_dev_.val.size())
    throw std::invalid_argument(
        "TwoLevel::update: P and A P on the device must have the sizes and patterns of the "
        "matrices last given on the host");
  exec::deep_copy(p_dev_.val, p.val);
  exec::deep_copy(ap_dev_.val, ap.val);
  if (block_smoother_) refill_values<S>(p_blocks_, p_dev_.val);
  if (deflating_smoother_) refill_values<S>(ap_blocks_, ap_dev_.val);
  if (coarse_size() == 0) return;
  refill_coarse();
  factorize_coarse();
}

template <class S>
void TwoLevel<S>::factorize_coarse() {
  const auto nc = static_cast<Eigen::Index>(coarse_size());
  llt_.factorize(coarse_);
  if (llt_.info() != Eigen::Success)
    throw PreconditionerError(
        "TwoLevel: the coarse matrix P^T A P (" + std::to_string(nc) + " x " + std::to_string(nc) +
            ") is not positive definite: P is rank deficient, a column of P lives on fixed DOFs "
            "only, or A is not SPD",
        0);
}

template <class S>
void TwoLevel<S>::coarse_solve(const Vector& fine, const CsrView& transposed,
                               const Vector::HostMirror& y_host) const {
  // rc = T fine (T = P^T or (A P)^T, one coarse row per iteration) on the device; y = A_c^{-1} rc
  // on the host, where the coarse Cholesky lives (n_c values each way; none while device memory
  // is host memory).
  const exec::View<int*> row_ptr = transposed.row_ptr, col = transposed.col;
  const exec::View<double*> val = transposed.val;
  const Vector rc = rc_;
  exec::parallel_for(
      "two_level::restrict", exec::RangePolicy<S>(0, coarse_size()),
      CTRFE_LAMBDA(row_ptr, col, val, fine, rc)(std::size_t i) {
        rc(i) = row_times(row_ptr, col, val, fine, i);
      });
  exec::deep_copy(rc_host_, rc_);
  solve_restricted(y_host);
}

template <class S>
void TwoLevel<S>::coarse_solve_from_slots(const BlockColumns& blocks, const Vector& slots,
                                          const Vector::HostMirror& slots_host,
                                          const Vector::HostMirror& y_host) const {
  exec::deep_copy(slots_host, slots);  // none while device memory is host memory
  sum_slots(blocks, slots_host.data(), rc_host_.data());
  solve_restricted(y_host);
}

template <class S>
void TwoLevel<S>::solve_restricted(const Vector::HostMirror& y_host) const {
  const auto nc = static_cast<Eigen::Index>(coarse_size());
  Eigen::Map<Eigen::VectorXd>(y_host.data(), nc) =
      llt_.solve(Eigen::Map<const Eigen::VectorXd>(rc_host_.data(), nc));
}

template <class S>
void TwoLevel<S>::apply(const Vector& r, const Vector& z) const {
  check_conformant(*this, r, z, "TwoLevel::apply");
  const std::size_t n = size();
  if (coarse_size() == 0) {
    smoother_.apply(r, z);
    return;
  }
  const exec::View<int*> p_ptr = p_dev_.row_ptr, p_col = p_dev_.col;
  const exec::View<double*> p_val = p_dev_.val;
  const Vector y = y_;
  const bool by_blocks = block_smoother_ != nullptr;  // P cut into the smoother's blocks
  const auto prolong = [&] {
    if (by_blocks) {
      add_product_by_blocks<S>(p_blocks_, y, z);
      return;
    }
    exec::parallel_for(
        "two_level::prolong", exec::RangePolicy<S>(0, n),
        CTRFE_LAMBDA(p_ptr, p_col, p_val, y, z)(std::size_t i) {
          z(i) += row_times(p_ptr, p_col, p_val, y, i);
        });
  };
  if (by_blocks) {  // y = A_c^{-1} P^T r, P^T r by blocks and slots
    restrict_by_blocks<S>(p_blocks_, r, p_slots_);
    coarse_solve_from_slots(p_blocks_, p_slots_, p_slots_host_, y_host_);
  } else {
    coarse_solve(r, pt_dev_, y_host_);
  }
  exec::deep_copy(y, y_host_);
  if (form_ == TwoLevelForm::additive) {
    smoother_.apply(r, z);
    prolong();  // z = S r + P y
    return;
  }
  // Balanced: M r = Q r + (I - Q A) S (I - A Q) r, Q = P A_c^{-1} P^T.
  if (deflating_smoother_) {
    // z = S (r - A P y) and the slots of (A P)^T z in one pass; the slots summed on the host
    // (a few per coarse DOF), where the coarse solve y2 = A_c^{-1} (A P)^T z runs.
    deflating_smoother_->apply_deflated(r, ap_blocks_, y, z, slots_);
    coarse_solve_from_slots(ap_blocks_, slots_, slots_host_, y2_host_);
  } else {
    const exec::View<int*> a_ptr = ap_dev_.row_ptr, a_col = ap_dev_.col;
    const exec::View<double*> a_val = ap_dev_.val;
    const Vector r1 = r1_;
    exec::parallel_for(
        "two_level::deflate", exec::RangePolicy<S>(0, n),
        CTRFE_LAMBDA(a_ptr, a_col, a_val, y, r, r1)(std::size_t i) {
          r1(i) = r(i) - row_times(a_ptr, a_col, a_val, y, i);  // r1 = (I - A Q) r
        });
    smoother_.apply(r1_, z);              // z = S r1
    coarse_solve(z, apt_dev_, y2_host_);  // y2 = A_c^{-1} (A P)^T z
  }
  // y - y2 on the host (n_c values), so that the prolongation reads one coarse vector.
  for (std::size_t i = 0; i < coarse_size(); ++i) y_host_(i) -= y2_host_(i);
  exec::deep_copy(y, y_host_);
  prolong();  // z = z - Q A z + Q r
}

CsrMatrix galerkin_product(const LinearOperator& a, const CsrMatrix& p, double drop_tolerance) {
  const std::size_t n = a.size();
  if (static_cast<std::size_t>(p.rows()) != n)
    throw std::invalid_argument("galerkin_product: P has " + std::to_string(p.rows()) +
                                " rows, the operator " + std::to_string(n));
  const Eigen::SparseMatrix<double> pc = p;  // column access
  Vector x("galerkin::x", n), y("galerkin::y", n);
  const auto xh = exec::create_mirror_view(x);
  const auto yh = exec::create_mirror_view(y);
  std::vector<Eigen::Triplet<double>> entries;
  double largest = 0.0;
  for (Eigen::Index j = 0; j < pc.outerSize(); ++j) {
    std::fill(xh.data(), xh.data() + n, 0.0);
    for (Eigen::SparseMatrix<double>::InnerIterator it(pc, j); it; ++it)
      xh(static_cast<std::size_t>(it.row())) = it.value();
    exec::deep_copy(x, xh);
    a.apply(x, y);
    exec::deep_copy(yh, y);
    for (std::size_t i = 0; i < n; ++i)
      if (yh(i) != 0.0) {
        entries.emplace_back(static_cast<int>(i), static_cast<int>(j), yh(i));
        largest = std::max(largest, std::abs(yh(i)));
      }
  }
  std::erase_if(entries, [&](const Eigen::Triplet<double>& t) {
    return std::abs(t.value()) <= drop_tolerance * largest;
  });
  CsrMatrix ap(p.rows(), p.cols());
  ap.setFromTriplets(entries.begin(), entries.end());
  return ap;
}

template class VariableBlockJacobi<exec::Serial>;
template class VariableBlockJacobi<exec::OpenMP>;
template class VariableBlockJacobi<exec::DefaultExecutionSpace>;
template class TwoLevel<exec::Serial>;
template class TwoLevel<exec::OpenMP>;
template class TwoLevel<exec::DefaultExecutionSpace>;

}  // namespace ctrfe::solvers
