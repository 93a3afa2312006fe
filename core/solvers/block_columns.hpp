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

/// out[j] = sum of column j's slots (host memory, out of b.cols_total values).
void sum_slots(const BlockColumns& b, const double* slots, double* out);

}  // namespace ctrfe::solvers
