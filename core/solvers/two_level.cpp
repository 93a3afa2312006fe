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

/// z = L^{-T} L^{-1} z for a packed row-major lower factor L (values of type T, arithmetic in
/// double). Forward: y_i = (z_i - sum_{j<i} L_ij y_j) / L_ii, a dot product over row i; backward:
/// x_i = y_i / L_ii, then y_j -= L_ij x_i for j < i, an axpy over row i. Both stream L once, row
/// by row; four partial sums keep the dot product off one dependency chain.
template <class T>
void packed_cholesky_solve(const T* l, std::size_t n, double* z) {
  for (std::size_t i = 0; i < n; ++i) {
    const T* row = l + packed_row(i);
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    std::size_t j = 0;
    for (; j + 4 <= i; j += 4) {
      s0 += double(row[j]) * z[j];
      s1 += double(row[j + 1]) * z[j + 1];
      s2 += double(row[j + 2]) * z[j + 2];
      s3 += double(row[j + 3]) * z[j + 3];
    }
    for (; j < i; ++j) s0 += double(row[j]) * z[j];
    z[i] = (z[i] - ((s0 + s1) + (s2 + s3))) / double(row[i]);
  }
  for (std::size_t i = n; i-- > 0;) {
    const T* row = l + packed_row(i);
    const double xi = z[i] / double(row[i]);
    z[i] = xi;
    for (std::size_t j = 0; j < i; ++j) z[j] -= double(row[j]) * xi;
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
        // Cholesky, packed row-major lower L: L_ij = (a_ij - sum_{m<j} L_im L_jm) / L_jj.
        double* l = work.data() + poff(k);
        double d_min = 0.0, d_max = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
          double* li = l + packed_row(i);
          for (std::size_t j = 0; j <= i; ++j) {
            const double* lj = l + packed_row(j);
            // The dot product of rows i and j over m < j, in four partial sums (off one
            // dependency chain: the factor's time is this loop's latency otherwise).
            double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
            std::size_t m = 0;
            for (; m + 4 <= j; m += 4) {
              s0 += li[m] * lj[m];
              s1 += li[m + 1] * lj[m + 1];
              s2 += li[m + 2] * lj[m + 2];
              s3 += li[m + 3] * lj[m + 3];
            }
            for (; m < j; ++m) s0 += li[m] * lj[m];
            const double s = a[i * n + j] - ((s0 + s1) + (s2 + s3));
            if (j < i) {
              li[j] = s * lj[j];  // the diagonal slots hold 1 / L_jj while factoring
            } else if (!(s > 0.0)) {
              status(k) = kNotSpd;
              return;
            } else {
              const double d = std::sqrt(s);
              li[i] = 1.0 / d;  // a multiply per entry instead of a division (its latency)
              d_min = i == 0 ? d : std::min(d_min, d);
              d_max = std::max(d_max, d);
            }
          }
        }
        for (std::size_t i = 0; i < n; ++i) l[packed_row(i) + i] = 1.0 / l[packed_row(i) + i];
        // (min L_ii / max L_ii)^2 bounds 1 / cond(B) from above: a cheap singularity screen.
        const double ratio = d_min / d_max;
        if (!(ratio * ratio >= min_rcond)) {
          status(k) = kSingular;
          return;
        }
        if (storage == BlockStorage::inverse) {
          // B^{-1} column by column: column j = L^{-T} L^{-1} e_j (row j, B^{-1} is symmetric).
          double* inv = out_d.data() + soff(k);
          bool ok = true;
          for (std::size_t j = 0; j < n; ++j) {
            double* col = inv + j * n;
            for (std::size_t i = 0; i < n; ++i) col[i] = i == j ? 1.0 : 0.0;
            packed_cholesky_solve(l, n, col);
            for (std::size_t i = 0; i < n; ++i) ok = ok && std::isfinite(col[i]);
          }
          status(k) = ok ? kOk : kSingular;
          return;
        }
        for (std::size_t q = 0; q < packed_row(n); ++q) {
          if (storage == BlockStorage::factor_single) {
            out_f(soff(k) + q) = static_cast<float>(l[q]);
          } else {
            out_d(soff(k) + q) = l[q];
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
void VariableBlockJacobi<S>::apply_deflated(const Vector& r, const CsrView& a, const Vector& y,
                                            const Vector& z) const {
  check_conformant(*this, r, z, "VariableBlockJacobi::apply_deflated");
  if (!can_deflate() || a.rows != size() || a.cols != y.size())
    throw std::invalid_argument(
        "VariableBlockJacobi::apply_deflated: needs a factor storage and A of the blocks' rows");
  const exec::View<double*> stored_d = double_;
  const exec::View<float*> stored_f = single_;
  const exec::View<std::size_t*> off = off_, soff = stored_off_;
  const exec::View<int*> a_ptr = a.row_ptr, a_col = a.col;
  const exec::View<double*> a_val = a.val;
  const bool single = storage_ == BlockStorage::factor_single;
  exec::parallel_for(
      "vbj::apply_deflated", exec::RangePolicy<S>(0, num_blocks()),
      CTRFE_LAMBDA(stored_d, stored_f, off, soff, single, a_ptr, a_col, a_val, y, r,
                   z)(std::size_t k) {
        const std::size_t n = off(k + 1) - off(k);
        double* zk = z.data() + off(k);
        for (std::size_t i = 0; i < n; ++i)  // the block's rows of r - A y
          zk[i] = r(off(k) + i) - row_times(a_ptr, a_col, a_val, y, off(k) + i);
        if (single)
          packed_cholesky_solve(stored_f.data() + soff(k), n, zk);
        else
          packed_cholesky_solve(stored_d.data() + soff(k), n, zk);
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
  const auto* blocks = dynamic_cast<const VariableBlockJacobi<S>*>(&smoother_);
  if (form_ == TwoLevelForm::balanced && blocks && blocks->can_deflate())
    deflating_smoother_ = blocks;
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
  const auto prolong = [&] {
    exec::parallel_for(
        "two_level::prolong", exec::RangePolicy<S>(0, n),
        CTRFE_LAMBDA(p_ptr, p_col, p_val, y, z)(std::size_t i) {
          z(i) += row_times(p_ptr, p_col, p_val, y, i);
        });
  };
  coarse_solve(r, pt_dev_, y_host_);  // y = A_c^{-1} P^T r
  exec::deep_copy(y, y_host_);
  if (form_ == TwoLevelForm::additive) {
    smoother_.apply(r, z);
    prolong();  // z = S r + P y
    return;
  }
  // Balanced: M r = Q r + (I - Q A) S (I - A Q) r, Q = P A_c^{-1} P^T.
  if (deflating_smoother_) {
    deflating_smoother_->apply_deflated(r, ap_dev_, y, z);  // z = S (r - A P y), one pass
  } else {
    const exec::View<int*> a_ptr = ap_dev_.row_ptr, a_col = ap_dev_.col;
    const exec::View<double*> a_val = ap_dev_.val;
    const Vector r1 = r1_;
    exec::parallel_for(
        "two_level::deflate", exec::RangePolicy<S>(0, n),
        CTRFE_LAMBDA(a_ptr, a_col, a_val, y, r, r1)(std::size_t i) {
          r1(i) = r(i) - row_times(a_ptr, a_col, a_val, y, i);  // r1 = (I - A Q) r
        });
    smoother_.apply(r1_, z);  // z = S r1
  }
  coarse_solve(z, apt_dev_, y2_host_);  // y2 = A_c^{-1} (A P)^T z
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
