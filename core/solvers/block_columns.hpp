// SPDX-License-Identifier: MIT
#pragma once
/// @file block_columns.hpp
/// A sparse n x m matrix cut into row blocks (a block smoother's), each block stored dense over
/// the columns its rows touch, column-major: what a kernel over blocks reads to form its rows of
/// A y, or its part of A^T z, in the same pass as the block's own work.
///
/// Why dense columns and not the rows of a CSR matrix: a CSR row product is one chain of
/// dependent additions (its time is their latency, ~4 cycles a non-zero), while a column of a
/// block updates all the block's rows at once (independent additions that vectorise). Row i of
/// the block product A_k y still sums its terms in ascending column order from zero, as a CSR row
/// product over sorted columns does, so the two give the same bits (the extra terms are exact
/// zeros). The coupling of a tube's ring blocks to a rod coarse space (A P: a ring's rows touch
/// the coarse DOFs of its own and the neighbouring stations) is dense in this sense: ~20 columns
/// a block, most of them non-zero in every row.
///
/// A^T z by blocks writes one partial sum per (block, column), a "slot"; column j's value is the
/// sum of its slots in block order (gather_ptr / gather_slot), which the caller adds where it
/// needs the result (TwoLevel: on the host, beside the coarse solve). No atomics, so the result
/// does not depend on the thread count.

#include <cstddef>
#include <vector>

#include "core/exec/execution_space.hpp"
#include "core/exec/kernel.hpp"
#include "core/exec/view.hpp"
#include "core/solvers/csr_view.hpp"

namespace ctrfe::solvers {

struct BlockColumns {
  std::vector<std::size_t> row_offsets;  // (blocks + 1): block k is rows [row_offsets[k], ..[k+1])
  exec::View<std::size_t*> row_off;      // the same on the device
  exec::View<std::size_t*> col_off;      // (blocks + 1): block k's columns / slots start here
  exec::View<int*> cols;                 // (slots): the columns, ascending within a block
  exec::View<std::size_t*> val_off;      // (blocks + 1): block k's n_k x c_k values start here
  exec::View<double*> val;               // the blocks, column-major
  exec::View<int*> source;               // (values): its index in the CSR values, -1: a zero
  // Column j's slots: gather_slot[gather_ptr[j] .. gather_ptr[j + 1]), in block order (host).
  std::vector<int> gather_ptr, gather_slot;
  std::size_t rows = 0, cols_total = 0, csr_nonzeros = 0;

  std::size_t num_blocks() const { return row_offsets.size() - 1; }
  std::size_t num_slots() const { return gather_slot.size(); }
};

/// acc[i] = row i0 + i of one block times y, for i < m: the block's n_k x c_k values `a`
/// (column-major), its columns `cols`. Four columns per pass over the rows (one load and store
/// of acc for four terms); the parentheses keep each row's sum in ascending column order from
/// zero, as a CSR row product's.
template <class Y>
CTRFE_DEVICE_FUNCTION inline void block_times(const double* a, std::size_t nk, std::size_t ck,
                                              const int* cols, const Y& y, std::size_t i0,
                                              std::size_t m, double* acc) {
  for (std::size_t i = 0; i < m; ++i) acc[i] = 0.0;
  std::size_t c = 0;
  for (; c + 4 <= ck; c += 4) {
    const double y0 = y(std::size_t(cols[c])), y1 = y(std::size_t(cols[c + 1])),
                 y2 = y(std::size_t(cols[c + 2])), y3 = y(std::size_t(cols[c + 3]));
    const double* a0 = a + c * nk + i0;
    const double* a1 = a0 + nk;
    const double* a2 = a1 + nk;
    const double* a3 = a2 + nk;
    for (std::size_t i = 0; i < m; ++i)
      acc[i] = (((acc[i] + a0[i] * y0) + a1[i] * y1) + a2[i] * y2) + a3[i] * y3;
  }
  for (; c < ck; ++c) {
    const double yc = y(std::size_t(cols[c]));
    const double* col = a + c * nk + i0;
    for (std::size_t i = 0; i < m; ++i) acc[i] += col[i] * yc;
  }
}

/// out[c] = column c of one block (n_k x c_k, column-major) dotted with z (the block's rows):
/// the block's slots of A^T z. Four columns at a time (one load of z for four), each sum split
/// over the vector lanes.
CTRFE_DEVICE_FUNCTION inline void block_transpose_times(const double* a, std::size_t nk,
                                                        std::size_t ck, const double* z,
                                                        double* out) {
  std::size_t c = 0;
  for (; c + 4 <= ck; c += 4) {
    const double* a0 = a + c * nk;
    const double* a1 = a0 + nk;
    const double* a2 = a1 + nk;
    const double* a3 = a2 + nk;
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    CTRFE_SIMD_SUM(s0, s1, s2, s3)
    for (std::size_t i = 0; i < nk; ++i) {
      s0 += a0[i] * z[i];
      s1 += a1[i] * z[i];
      s2 += a2[i] * z[i];
      s3 += a3[i] * z[i];
    }
    out[c] = s0;
    out[c + 1] = s1;
    out[c + 2] = s2;
    out[c + 3] = s3;
  }
  for (; c < ck; ++c) {
    const double* col = a + c * nk;
    double s = 0.0;
    CTRFE_SIMD_SUM(s)
    for (std::size_t i = 0; i < nk; ++i) s += col[i] * z[i];
    out[c] = s;
  }
}

/// The blocked copy of the compressed row-major `a`, cut at `row_offsets` (0 = first < ... <
/// last = a.rows()), with a's values.
/// @throws std::invalid_argument if the offsets do not cut a's rows
BlockColumns block_columns(const CsrMatrix& a, const std::vector<std::size_t>& row_offsets,
                           const char* label);

/// New values from a CSR matrix of the pattern `b` was built from (the values on the device):
/// a gather kernel, no allocation.
/// @throws std::invalid_argument if `csr_values` is not of that pattern's size
template <class ExecSpace = exec::DefaultExecutionSpace>
void refill_values(const BlockColumns& b, const exec::View<double*>& csr_values);

/// slots = the blocks' parts of A^T z (z of A's rows), one kernel over blocks; sum_slots() gives
/// A^T z. @throws std::invalid_argument on sizes that do not match
template <class ExecSpace = exec::DefaultExecutionSpace>
void restrict_by_blocks(const BlockColumns& b, const exec::View<double*>& z,
                        const exec::View<double*>& slots);

/// z += A y, one kernel over blocks (each row's A y summed as block_times does, then added).
/// @throws std::invalid_argument on sizes that do not match
template <class ExecSpace = exec::DefaultExecutionSpace>
void add_product_by_blocks(const BlockColumns& b, const exec::View<double*>& y,
                           const exec::View<double*>& z);

/// out[j] = sum of column j's slots (host memory, out of b.cols_total values).
void sum_slots(const BlockColumns& b, const double* slots, double* out);

}  // namespace ctrfe::solvers
