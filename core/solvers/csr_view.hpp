// SPDX-License-Identifier: MIT
#pragma once
/// @file csr_view.hpp
/// A compressed-sparse-row matrix in DeviceSpace Views, what a kernel reads of an Eigen row-major
/// sparse matrix (which lives on the host): row pointers, column indices and values, 32-bit
/// indices as Eigen's. Built once per pattern; refill_values() moves new values only.

#include <Eigen/SparseCore>
#include <cstddef>

#include "core/exec/kernel.hpp"
#include "core/exec/view.hpp"

namespace ctrfe::solvers {

using CsrMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;

struct CsrView {
  exec::View<int*> row_ptr;  // rows + 1
  exec::View<int*> col;      // nonzeros
  exec::View<double*> val;   // nonzeros
  std::size_t rows = 0, cols = 0;
};

/// Row i of a CSR matrix (row pointers, column indices, values) times x, summed in storage
/// order (so independent of threads): the body of every CSR kernel.
template <class X>
CTRFE_DEVICE_FUNCTION inline double row_times(const exec::View<int*>& row_ptr,
                                              const exec::View<int*>& col,
                                              const exec::View<double*>& val, const X& x,
                                              std::size_t i) {
  double s = 0.0;
  for (auto k = std::size_t(row_ptr(i)); k < std::size_t(row_ptr(i + 1)); ++k)
    s += val(k) * x(std::size_t(col(k)));
  return s;
}

/// The device copy of a (compressed) row-major matrix.
inline CsrView to_device(const CsrMatrix& a, const char* label) {
  const auto rows = static_cast<std::size_t>(a.rows());
  const auto nnz = static_cast<std::size_t>(a.nonZeros());
  CsrView v{exec::View<int*>(label, rows + 1), exec::View<int*>(label, nnz),
            exec::View<double*>(label, nnz), rows, static_cast<std::size_t>(a.cols())};
  exec::copy_from_host(v.row_ptr, a.outerIndexPtr(), rows + 1);
  exec::copy_from_host(v.col, a.innerIndexPtr(), nnz);
  exec::copy_from_host(v.val, a.valuePtr(), nnz);
  return v;
}

/// New values of a matrix with v's pattern.
inline void refill_values(const CsrView& v, const CsrMatrix& a) {
  exec::copy_from_host(v.val, a.valuePtr(), v.val.size());
}

}  // namespace ctrfe::solvers
