// SPDX-License-Identifier: MIT
#pragma once
/// @file preconditioners.hpp
/// Point and block Jacobi preconditioners, z = D^{-1} r, for the Krylov solvers. Both are
/// LinearOperators (apply(r, z) computes z = M r with M = D^{-1} ~ A^{-1}), built from what a
/// matrix-free operator can cheaply assemble: its diagonal (MFEM `AssembleDiagonalPA`) or its
/// node-block diagonal (libCEED `CeedOperatorLinearAssemblePointBlockDiagonal`).
///
/// **Why block Jacobi for shells.** A shell node carries 5 or 6 DOFs (3 displacements, 2 or 3
/// rotations) whose stiffnesses differ by the square of the thickness-to-length ratio and couple
/// strongly within the node (membrane-bending coupling in curved tubes, the rotation frame). Point
/// Jacobi only rescales rows, so the intra-node coupling stays in the preconditioned operator;
/// inverting each node's b x b block removes it, leaving the (weaker, mesh-size dependent)
/// coupling between nodes for the Krylov method. The price is b^2 stored values per node instead
/// of 1 and a b x b mat-vec per node per application.
///
/// **Failure.** Numerical trouble in the set-up (a zero or negative diagonal entry, a singular or
/// non-SPD block) throws PreconditionerError naming the row or block, so that the caller can fall
/// back (e.g. to the sparse direct solver) or fix its operator. apply() itself never fails.

#include <cstddef>
#include <stdexcept>
#include <string>

#include "core/exec/execution_space.hpp"
#include "core/exec/parallel.hpp"
#include "core/exec/view.hpp"
#include "core/solvers/linear_operator.hpp"

namespace ctrfe::solvers {

/// A preconditioner set-up found a diagonal entry or block it cannot invert (or, for the SPD
/// variants, one that is not positive definite). index() is the row (Jacobi) or block
/// (BlockJacobi).
class PreconditionerError : public std::runtime_error {
 public:
  PreconditionerError(const std::string& what, std::size_t index)
      : std::runtime_error(what), index_(index) {}
  std::size_t index() const { return index_; }

 private:
  std::size_t index_;
};

/// What Jacobi demands of the diagonal.
enum class DiagonalRequirement {
  /// d_i > 0 and finite: M is then SPD, as Cg and Minres require (default; the diagonal of an SPD
  /// matrix is positive, so a d_i <= 0 means the operator is not SPD or was assembled wrongly).
  positive,
  /// d_i != 0 and finite: enough for Gmres on non-symmetric or indefinite systems.
  nonzero,
};

/// Point Jacobi, M = diag(A)^{-1}: z_i = r_i / a_ii.
///
/// Maths: the preconditioned operator M A has unit diagonal; for a diagonally scaled SPD A
/// (rows of very different magnitude, e.g. translational and rotational DOFs, or a graded mesh)
/// this removes the scaling from the condition number (van der Sluis 1969: within a factor n of
/// the best diagonal scaling). It does nothing for coupling between DOFs.
///
/// Cost: n stored reciprocals; apply reads 2n and writes n values, no reduction (16 + 8 bytes per
/// row). The reciprocals are computed once in the set-up, so apply multiplies instead of divides.
///
/// Thread safety: apply is const and reentrant; update() is not.
template <class ExecSpace = exec::DefaultExecutionSpace>
class Jacobi final : public LinearOperator {
 public:
  /// @param[in] diagonal     a_ii, i = 0 .. n-1 (copied: the View may be reused by the caller)
  /// @param[in] requirement  positive (SPD use, default) or nonzero (Gmres)
  /// @throws PreconditionerError naming the lowest offending row if an entry violates the
  ///         requirement (zero, negative, NaN or Inf)
  explicit Jacobi(const Vector& diagonal,
                  DiagonalRequirement requirement = DiagonalRequirement::positive);

  /// Replaces the diagonal (e.g. at each Newton linearisation) without reallocating; same size.
  /// On a PreconditionerError the previous inverse is kept.
  void update(const Vector& diagonal);

  std::size_t size() const override { return inv_diag_.size(); }
  /// z = D^{-1} r.
  void apply(const Vector& r, const Vector& z) const override;
  /// 1 / a_ii.
  const Vector& inverse_diagonal() const { return inv_diag_; }

 private:
  Vector inv_diag_;  // (row)
  DiagonalRequirement requirement_;
};

/// How BlockJacobi inverts its blocks.
enum class BlockFactorization {
  /// Cholesky B = L L^T (Eigen::LLT): for SPD blocks, as Cg and Minres require of the
  /// preconditioner. Blocks must be symmetric (checked, see symmetry_tolerance); a block whose
  /// Cholesky factorisation fails is reported as not positive definite.
  cholesky,
  /// LU with partial pivoting (Eigen::PartialPivLU): any non-singular block (Gmres).
  lu,
};

/// Parameters of BlockJacobi's set-up.
struct BlockJacobiParameters {
  static constexpr bool kernel_value = true;  // plain values: a kernel may capture it
  BlockFactorization factorization = BlockFactorization::cholesky;
  /// A block whose reciprocal 1-norm condition number 1 / (||B||_1 ||B^{-1}||_1) falls below this
  /// is reported as singular: its inverse would have lost all but -log10(rcond * 1e16) digits.
  /// 1e-14 leaves about two; raise it to reject badly conditioned blocks earlier.
  double min_rcond = 1e-14;
  /// cholesky only: |B_ij - B_ji| <= symmetry_tolerance * max|B| is required for every block
  /// (Cholesky reads one triangle only, so an unsymmetric block would be silently symmetrised).
  double symmetry_tolerance = 1e-12;
};

/// Block Jacobi, M = blockdiag(B_0, ..., B_{N-1})^{-1}, with B_k the b x b diagonal block of
/// node k: z_k = B_k^{-1} r_k, where r_k = (r_{kb}, ..., r_{kb+b-1}) (DOF index = node * b +
/// local DOF, node-major interleaved).
///
/// Maths: with A = D_B + C (D_B the block diagonal, C the coupling between nodes), M A = I +
/// D_B^{-1} C: the condition number of M A depends only on the inter-node coupling relative to
/// the node blocks. For SPD A and SPD blocks M is SPD (its inverse blocks are), so it serves Cg and
/// Minres. Point Jacobi is the case b = 1.
///
/// Set-up: each block is factored once (Cholesky or LU, in fixed-size Eigen types: the block size
/// is a compile-time constant in the kernels, dispatched from b = 1 .. 8) and its explicit inverse
/// stored, in a parallel loop over blocks: O(N b^3) flops. Storing the inverse rather than the
/// factors makes apply a plain mat-vec (no triangular solves, no pivoting), which vectorises and
/// would map onto a batched GPU kernel unchanged.
///
/// Apply: a parallel loop over blocks, one b x b mat-vec each: 2 b^2 flops and b^2 + 2b values
/// moved per node (b = 6: 36 + 12 doubles = 384 bytes per node, i.e. about 3x the traffic of point
/// Jacobi). No reduction, so the result does not depend on threads.
///
/// Limits: 1 <= b <= max_block_size = 8 (the shell's 5 or 6 DOF per node, with room for a
/// multiplier or two); larger blocks would want a different storage layout and a blocked LU. All
/// blocks have the same size. Blocks are given and stored as (block, row, column) LayoutRight
/// Views, so one block is contiguous.
///
/// Thread safety: apply is const and reentrant; update() is not.
template <class ExecSpace = exec::DefaultExecutionSpace>
class BlockJacobi final : public LinearOperator {
 public:
  static constexpr std::size_t max_block_size = 8;

  /// @param[in] blocks      (block, b, b): the diagonal blocks of A; read, not kept
  /// @param[in] parameters  factorisation and singularity thresholds
  /// @throws std::invalid_argument if b is 0 or > 8 or the blocks are not square
  /// @throws PreconditionerError naming the lowest failing block (not SPD, not symmetric,
  ///         singular or non-finite)
  explicit BlockJacobi(const exec::View<double***>& blocks,
                       const BlockJacobiParameters& parameters = {});

  /// Re-inverts new blocks of the same shape (each Newton linearisation) without reallocating.
  /// On a PreconditionerError the previous inverse is kept.
  void update(const exec::View<double***>& blocks);

  std::size_t size() const override { return num_blocks() * block_size(); }
  std::size_t num_blocks() const { return inv_.extent(0); }
  std::size_t block_size() const { return inv_.extent(1); }
  /// z = blockdiag(B_k)^{-1} r.
  void apply(const Vector& r, const Vector& z) const override;
  /// The stored inverses B_k^{-1}, (block, row, column).
  const exec::View<double***>& inverse_blocks() const { return inv_; }
  const BlockJacobiParameters& parameters() const { return parameters_; }

 private:
  BlockJacobiParameters parameters_;
  exec::View<double***> inv_;     // (block, row, column): B_k^{-1}
  exec::View<double***> staged_;  // (block, row, column): update() writes here, swaps on success
  exec::View<int*> status_;       // (block): 0 = ok, else the failure code of the set-up
  exec::View<double*> rcond_;     // (block): rcond estimate of the last set-up
};

/// The diagonal entries of (block, b, b) blocks as one vector (entry block * b + a): point Jacobi
/// from the blocks block Jacobi would use. One kernel.
inline Vector diagonal_of_blocks(const exec::View<double***>& blocks) {
  const std::size_t b = blocks.extent(1);
  Vector d("diagonal_of_blocks", blocks.extent(0) * b);
  exec::parallel_for(
      "diagonal_of_blocks", d.size(),
      CTRFE_LAMBDA(blocks, b, d)(std::size_t i) { d(i) = blocks(i / b, i % b, i % b); });
  return d;
}

extern template class Jacobi<exec::Serial>;
extern template class Jacobi<exec::OpenMP>;
extern template class Jacobi<exec::DefaultExecutionSpace>;
extern template class BlockJacobi<exec::Serial>;
extern template class BlockJacobi<exec::OpenMP>;
extern template class BlockJacobi<exec::DefaultExecutionSpace>;

}  // namespace ctrfe::solvers
