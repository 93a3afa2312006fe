// SPDX-License-Identifier: MIT
#pragma once
/// @file csr_view.hpp
/// A compressed-sparse-row matrix in DeviceSpace Views, what a kernel reads of an Eigen row-major
/// sparse matrix (which lives on the host): row pointers, column indices and values, 32-bit
/// indices as Eigen's. Built once per pattern; refill_values() moves new values only.

#include <Eigen/SparseCore>
#include <cstddef>
#include <cstring>

#include "core/exec/view.hpp"

namespace ctrfe::solvers {

using CsrMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;

struct CsrView {
  exec::View<int*> row_ptr;  // rows + 1
  exec::View<int*> col;      // nonzeros
  exec::View<double*> val;   // nonzeros
  std::size_t rows = 0, cols = 0;
};

namespace detail {
/// Copies `n` host values into a DeviceSpace View through its mirror.
template <class T>
void upload(const exec::View<T*>& device, const T* host, std::size_t n) {
  const auto mirror = exec::create_mirror_view(device);
  if (n > 0) std::memcpy(mirror.data(), host, n * sizeof(T));
  exec::deep_copy(device, mirror);
}
}  // namespace detail

/// The device copy of a (compressed) row-major matrix.
inline CsrView to_device(const CsrMatrix& a, const char* label) {
  const auto rows = static_cast<std::size_t>(a.rows());
  const auto nnz = static_cast<std::size_t>(a.nonZeros());
  CsrView v{exec::View<int*>(label, rows + 1), exec::View<int*>(label, nnz),
            exec::View<double*>(label, nnz), rows, static_cast<std::size_t>(a.cols())};
  detail::upload(v.row_ptr, a.outerIndexPtr(), rows + 1);
  detail::upload(v.col, a.innerIndexPtr(), nnz);
  detail::upload(v.val, a.valuePtr(), nnz);
  return v;
}

/// New values of a matrix with v's pattern.
inline void refill_values(const CsrView& v, const CsrMatrix& a) {
  detail::upload(v.val, a.valuePtr(), v.val.size());
}

}  // namespace ctrfe::solvers
