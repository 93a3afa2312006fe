// SPDX-License-Identifier: MIT
// BlockColumns: a sparse matrix cut into row blocks, dense over each block's columns. What is
// checked against the CSR matrix it came from (an independent layout of the same numbers): every
// value in its place and every other entry zero, each column's slots in block order, a refill
// equal to a fresh build, and bad cuts refused.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "core/solvers/block_columns.hpp"
#include "tests/core/backend_fixture.hpp"

namespace {

namespace exec = ctrfe::exec;
using ctrfe::solvers::block_columns;
using ctrfe::solvers::BlockColumns;
using ctrfe::solvers::CsrMatrix;
using Index = Eigen::Index;

class BlockColumnsTest : public exec::test::ExecStateTest {};

/// An n x m matrix with a random band per row (columns near i m / n), so that blocks touch
/// overlapping column sets, and a few empty rows.
CsrMatrix banded(Index n, Index m, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> width(0, 3);
  std::vector<Eigen::Triplet<double>> t;
  for (Index i = 0; i < n; ++i) {
    if (i % 7 == 3) continue;
    const Index centre = i * m / n;
    for (Index j = std::max<Index>(0, centre - width(rng)); j <= std::min(m - 1, centre + 2); ++j)
      t.emplace_back(int(i), int(j), u(rng));
  }
  CsrMatrix a(n, m);
  a.setFromTriplets(t.begin(), t.end());
  a.makeCompressed();
  return a;
}

/// The dense matrix the blocks hold, read back from the device.
Eigen::MatrixXd dense_of(const BlockColumns& b) {
  const auto col_off = exec::create_mirror_view(b.col_off);
  const auto cols = exec::create_mirror_view(b.cols);
  const auto val_off = exec::create_mirror_view(b.val_off);
  const auto val = exec::create_mirror_view(b.val);
  exec::deep_copy(col_off, b.col_off);
  exec::deep_copy(cols, b.cols);
  exec::deep_copy(val_off, b.val_off);
  exec::deep_copy(val, b.val);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(Index(b.rows), Index(b.cols_total));
  for (std::size_t k = 0; k < b.num_blocks(); ++k) {
    const std::size_t nk = b.row_offsets[k + 1] - b.row_offsets[k];
    for (std::size_t c = col_off(k); c < col_off(k + 1); ++c) {
      if (c > col_off(k)) {
        EXPECT_LT(cols(c - 1), cols(c)) << "block " << k << " columns ascend";
      }
      for (std::size_t i = 0; i < nk; ++i) {
        const double v = val(val_off(k) + (c - col_off(k)) * nk + i);
        const auto row = Index(b.row_offsets[k] + i), col = Index(cols(c));
        EXPECT_EQ(d(row, col), 0.0) << "one place per entry";
        d(row, col) = v;
      }
    }
  }
  return d;
}

TEST_F(BlockColumnsTest, HoldsEveryValueInItsPlaceAndGathersEachColumnsSlotsInBlockOrder) {
  const CsrMatrix a = banded(50, 12, 3);
  const std::vector<std::size_t> offsets = {0, 9, 10, 27, 50};
  const BlockColumns b = block_columns(a, offsets, "b");
  ASSERT_EQ(b.num_blocks(), 4u);
  EXPECT_EQ(dense_of(b), Eigen::MatrixXd(a));  // exact: values are copied, zeros are zeros
  // A block's columns are exactly those its rows touch, so the slots are fewer than blocks x m.
  const auto col_off = exec::create_mirror_view(b.col_off);
  const auto cols = exec::create_mirror_view(b.cols);
  exec::deep_copy(col_off, b.col_off);
  exec::deep_copy(cols, b.cols);
  for (std::size_t k = 0; k < b.num_blocks(); ++k) {
    const Eigen::MatrixXd rows =
        Eigen::MatrixXd(a).middleRows(Index(offsets[k]), Index(offsets[k + 1] - offsets[k]));
    std::size_t touched = 0;
    for (Index j = 0; j < rows.cols(); ++j) touched += rows.col(j).cwiseAbs().sum() > 0.0;
    EXPECT_EQ(col_off(k + 1) - col_off(k), touched) << "block " << k;
  }
  // sum_slots over slot values that name their slot: column j gets the sum of its slots' indices,
  // and those slots are the ones listing column j, in increasing (block) order.
  std::vector<double> slots(b.num_slots());
  for (std::size_t s = 0; s < slots.size(); ++s) slots[s] = double(s + 1);
  std::vector<double> summed(b.cols_total);
  ctrfe::solvers::sum_slots(b, slots.data(), summed.data());
  for (std::size_t j = 0; j < b.cols_total; ++j) {
    double expected = 0.0;
    for (std::size_t s = 0; s < b.num_slots(); ++s)
      if (std::size_t(cols(s)) == j) expected += double(s + 1);
    EXPECT_EQ(summed[j], expected) << "column " << j;
    for (int q = b.gather_ptr[j] + 1; q < b.gather_ptr[j + 1]; ++q)
      EXPECT_LT(b.gather_slot[std::size_t(q) - 1], b.gather_slot[std::size_t(q)]);
  }
}

TEST_F(BlockColumnsTest, RefillEqualsAFreshBuildAndBadInputIsRefused) {
  CsrMatrix a = banded(40, 9, 5);
  const std::vector<std::size_t> offsets = {0, 13, 26, 40};
  const BlockColumns b = block_columns(a, offsets, "b");
  for (Index q = 0; q < a.nonZeros(); ++q) a.valuePtr()[q] = std::sin(double(q) + 0.5);
  const auto csr = exec::View<double*>("csr", std::size_t(a.nonZeros()));
  exec::copy_from_host(csr, a.valuePtr(), std::size_t(a.nonZeros()));
  ctrfe::solvers::refill_values(b, csr);
  EXPECT_EQ(dense_of(b), dense_of(block_columns(a, offsets, "fresh")));
  EXPECT_EQ(dense_of(b), Eigen::MatrixXd(a));
  EXPECT_THROW(ctrfe::solvers::refill_values(b, exec::View<double*>("short", 3)),
               std::invalid_argument);
  EXPECT_THROW(block_columns(a, {0, 13, 39}, "b"), std::invalid_argument);  // not all rows
  EXPECT_THROW(block_columns(a, {0, 26, 13, 40}, "b"), std::invalid_argument);
  EXPECT_THROW(block_columns(a, {5, 40}, "b"), std::invalid_argument);
}

TEST_F(BlockColumnsTest, ProductsByBlocksAreTheCsrProducts) {
  const CsrMatrix a = banded(100, 15, 9);
  // A block of one row, and one of 70 (more than add_product_by_blocks' chunk of 64 rows).
  const std::vector<std::size_t> offsets = {0, 5, 75, 76, 100};
  const BlockColumns b = block_columns(a, offsets, "b");
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd y(a.cols()), z0(a.rows()), w(a.rows());
  for (auto* v : {&y, &z0, &w})
    for (auto& x : *v) x = u(rng);
  const auto y_dev = exec::View<double*>("y", std::size_t(y.size()));
  const auto z_dev = exec::View<double*>("z", std::size_t(z0.size()));
  const auto w_dev = exec::View<double*>("w", std::size_t(w.size()));
  exec::copy_from_host(y_dev, y.data(), std::size_t(y.size()));
  exec::copy_from_host(z_dev, z0.data(), std::size_t(z0.size()));
  exec::copy_from_host(w_dev, w.data(), std::size_t(w.size()));
  // z += A y: each row summed in column order from zero, as Eigen's row-major product: equal.
  ctrfe::solvers::add_product_by_blocks(b, y_dev, z_dev);
  const Eigen::VectorXd expected = z0 + Eigen::VectorXd(a * y);
  const auto z = exec::create_mirror_view(z_dev);
  exec::deep_copy(z, z_dev);
  for (Index i = 0; i < a.rows(); ++i) ASSERT_EQ(z(std::size_t(i)), expected(i)) << "row " << i;
  // A^T w by slots: another summation order, so within the a-priori bound of a dot product of
  // length n, |error| <= gamma_n |A|^T |w| (gamma_n = n u / (1 - n u)), twice for two orders.
  const auto slots = exec::View<double*>("slots", b.num_slots());
  ctrfe::solvers::restrict_by_blocks(b, w_dev, slots);
  const auto slots_host = exec::create_mirror_view(slots);
  exec::deep_copy(slots_host, slots);
  Eigen::VectorXd restricted(a.cols());
  ctrfe::solvers::sum_slots(b, slots_host.data(), restricted.data());
  const Eigen::VectorXd exact = a.transpose() * w;
  const Eigen::VectorXd bound = Eigen::MatrixXd(a).cwiseAbs().transpose() * w.cwiseAbs();
  const double unit = std::numeric_limits<double>::epsilon() / 2;
  const double gamma = double(a.rows()) * unit / (1 - double(a.rows()) * unit);
  for (Index j = 0; j < a.cols(); ++j)
    EXPECT_LE(std::abs(restricted(j) - exact(j)), 2 * gamma * bound(j)) << "column " << j;
  EXPECT_THROW(ctrfe::solvers::restrict_by_blocks(b, y_dev, slots), std::invalid_argument);
  EXPECT_THROW(ctrfe::solvers::add_product_by_blocks(b, z_dev, z_dev), std::invalid_argument);
}

}  // namespace
