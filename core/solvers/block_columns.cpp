// SPDX-License-Identifier: MIT
#include "core/solvers/block_columns.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/exec/parallel.hpp"

namespace ctrfe::solvers {

BlockColumns block_columns(const CsrMatrix& a, const std::vector<std::size_t>& row_offsets,
                           const char* label) {
  if (!a.isCompressed())
    throw std::invalid_argument("block_columns: the matrix must be compressed");
  const auto rows = static_cast<std::size_t>(a.rows());
  if (row_offsets.size() < 2 || row_offsets.front() != 0 || row_offsets.back() != rows ||
      !std::is_sorted(row_offsets.begin(), row_offsets.end()))
    throw std::invalid_argument("block_columns: the block offsets must rise from 0 to the " +
                                std::to_string(rows) + " rows of the matrix");
  BlockColumns b;
  b.row_offsets = row_offsets;
  b.rows = rows;
  b.cols_total = static_cast<std::size_t>(a.cols());
  b.csr_nonzeros = static_cast<std::size_t>(a.nonZeros());
  const std::size_t nb = b.num_blocks();
  std::vector<std::size_t> col_off(nb + 1, 0), val_off(nb + 1, 0);
  std::vector<int> cols, source;
  const int* ptr = a.outerIndexPtr();
  const int* idx = a.innerIndexPtr();
  std::vector<int> local;  // (column): its place in the current block, -1 if not touched
  local.assign(b.cols_total, -1);
  for (std::size_t k = 0; k < nb; ++k) {
    const std::size_t r0 = row_offsets[k], r1 = row_offsets[k + 1];
    const std::size_t first = cols.size();
    for (std::size_t i = r0; i < r1; ++i)
      for (int q = ptr[i]; q < ptr[i + 1]; ++q) cols.push_back(idx[q]);
    std::sort(cols.begin() + std::ptrdiff_t(first), cols.end());
    cols.erase(std::unique(cols.begin() + std::ptrdiff_t(first), cols.end()), cols.end());
    col_off[k + 1] = cols.size();
    const std::size_t ck = cols.size() - first, nk = r1 - r0;
    for (std::size_t c = 0; c < ck; ++c) local[std::size_t(cols[first + c])] = int(c);
    const std::size_t v0 = source.size();
    source.resize(v0 + nk * ck, -1);
    for (std::size_t i = r0; i < r1; ++i)
      for (int q = ptr[i]; q < ptr[i + 1]; ++q)
        source[v0 + std::size_t(local[std::size_t(idx[q])]) * nk + (i - r0)] = q;
    for (std::size_t c = 0; c < ck; ++c) local[std::size_t(cols[first + c])] = -1;
    val_off[k + 1] = source.size();
  }
  // The transposed gather: each column's slots in block order (the slots are block by block).
  b.gather_ptr.assign(b.cols_total + 1, 0);
  for (const int j : cols) ++b.gather_ptr[std::size_t(j) + 1];
  for (std::size_t j = 0; j < b.cols_total; ++j) b.gather_ptr[j + 1] += b.gather_ptr[j];
  b.gather_slot.resize(cols.size());
  std::vector<int> next(b.gather_ptr.begin(), b.gather_ptr.end() - 1);
  for (std::size_t s = 0; s < cols.size(); ++s)
    b.gather_slot[std::size_t(next[std::size_t(cols[s])]++)] = int(s);
  b.row_off = exec::device_copy(label, row_offsets);
  b.col_off = exec::device_copy(label, col_off);
  b.cols = exec::device_copy(label, cols);
  b.val_off = exec::device_copy(label, val_off);
  b.source = exec::device_copy(label, source);
  b.val = exec::View<double*>(label, source.size());
  const exec::View<double*> csr_values(label, b.csr_nonzeros);
  exec::copy_from_host(csr_values, a.valuePtr(), b.csr_nonzeros);
  refill_values<>(b, csr_values);  // the values by the same gather as every later refill
  return b;
}

template <class S>
void refill_values(const BlockColumns& b, const exec::View<double*>& csr_values) {
  if (csr_values.size() != b.csr_nonzeros)
    throw std::invalid_argument("refill_values: " + std::to_string(csr_values.size()) +
                                " CSR values for a blocked pattern of " +
                                std::to_string(b.csr_nonzeros));
  const exec::View<int*> source = b.source;
  const exec::View<double*> val = b.val;
  exec::parallel_for(
      "block_columns::refill", exec::RangePolicy<S>(0, val.size()),
      CTRFE_LAMBDA(source, val, csr_values)(std::size_t v) {
        const int q = source(v);
        val(v) = q >= 0 ? csr_values(std::size_t(q)) : 0.0;
      });
}

template <class S>
void restrict_by_blocks(const BlockColumns& b, const exec::View<double*>& z,
                        const exec::View<double*>& slots) {
  if (z.size() != b.rows || slots.size() != b.num_slots())
    throw std::invalid_argument("restrict_by_blocks: z of " + std::to_string(z.size()) +
                                " rows and " + std::to_string(slots.size()) + " slots for " +
                                std::to_string(b.rows) + " rows and " +
                                std::to_string(b.num_slots()) + " slots");
  const exec::View<std::size_t*> row_off = b.row_off, col_off = b.col_off, val_off = b.val_off;
  const exec::View<double*> val = b.val;
  exec::parallel_for(
      "block_columns::restrict", exec::RangePolicy<S>(0, b.num_blocks()),
      CTRFE_LAMBDA(row_off, col_off, val_off, val, z, slots)(std::size_t k) {
        block_transpose_times(val.data() + val_off(k), row_off(k + 1) - row_off(k),
                              col_off(k + 1) - col_off(k), z.data() + row_off(k),
                              slots.data() + col_off(k));
      });
}

template <class S>
void add_product_by_blocks(const BlockColumns& b, const exec::View<double*>& y,
                           const exec::View<double*>& z) {
  if (y.size() != b.cols_total || z.size() != b.rows)
    throw std::invalid_argument("add_product_by_blocks: y of " + std::to_string(y.size()) +
                                " and z of " + std::to_string(z.size()) + " values for a " +
                                std::to_string(b.rows) + " x " + std::to_string(b.cols_total) +
                                " matrix");
  const exec::View<std::size_t*> row_off = b.row_off, col_off = b.col_off, val_off = b.val_off;
  const exec::View<int*> cols = b.cols;
  const exec::View<double*> val = b.val;
  exec::parallel_for(
      "block_columns::add_product", exec::RangePolicy<S>(0, b.num_blocks()),
      CTRFE_LAMBDA(row_off, col_off, val_off, cols, val, y, z)(std::size_t k) {
        // The rows in chunks a stack buffer holds (a kernel allocates nothing).
        constexpr std::size_t kChunk = 64;
        double acc[kChunk];
        const std::size_t nk = row_off(k + 1) - row_off(k), c0 = col_off(k);
        for (std::size_t i0 = 0; i0 < nk; i0 += kChunk) {
          const std::size_t m = nk - i0 < kChunk ? nk - i0 : kChunk;
          block_times(val.data() + val_off(k), nk, col_off(k + 1) - c0, cols.data() + c0, y, i0, m,
                      acc);
          for (std::size_t i = 0; i < m; ++i) z(row_off(k) + i0 + i) += acc[i];
        }
      });
}

void sum_slots(const BlockColumns& b, const double* slots, double* out) {
  for (std::size_t j = 0; j < b.cols_total; ++j) {
    double s = 0.0;
    for (int q = b.gather_ptr[j]; q < b.gather_ptr[j + 1]; ++q)
      s += slots[b.gather_slot[std::size_t(q)]];
    out[j] = s;
  }
}

#define CTRFE_BLOCK_COLUMNS_INSTANTIATE(S)                                                \
  template void refill_values<S>(const BlockColumns&, const exec::View<double*>&);        \
  template void restrict_by_blocks<S>(const BlockColumns&, const exec::View<double*>&,    \
                                      const exec::View<double*>&);                        \
  template void add_product_by_blocks<S>(const BlockColumns&, const exec::View<double*>&, \
                                         const exec::View<double*>&);
CTRFE_BLOCK_COLUMNS_INSTANTIATE(exec::Serial)
CTRFE_BLOCK_COLUMNS_INSTANTIATE(exec::OpenMP)
CTRFE_BLOCK_COLUMNS_INSTANTIATE(exec::DefaultExecutionSpace)
#undef CTRFE_BLOCK_COLUMNS_INSTANTIATE

}  // namespace ctrfe::solvers
