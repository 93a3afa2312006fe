// SPDX-License-Identifier: MIT
#pragma once
/// @file two_level.hpp
/// A two-level preconditioner for CG: a fine-level preconditioner (the "smoother", any SPD
/// LinearOperator: BlockJacobi, or VariableBlockJacobi below) plus an exact solve on a coarse
/// space range(P), P a sparse n x n_c prolongation, with the Galerkin coarse matrix
/// A_c = P^T A P factored by a sparse Cholesky. It is a LinearOperator, z = M r, like the other
/// preconditioners, so Cg/Minres/Gmres take it unchanged.
///
/// **Which two-level form, and why.** With Q = P A_c^{-1} P^T (the A-orthogonal projection onto
/// range(P), applied to a residual) and S the smoother:
/// - additive, M = S + Q: SPD for any SPD S, the cheapest (one coarse solve), but the coarse
///   correction and the smoother overlap, so the spectrum is only shifted, not cleared;
/// - symmetric multiplicative (a V-cycle, pre- and post-smoothing by S): the best in theory, but
///   SPD only when the smoother converges in the energy norm, ||I - S A||_A < 1, i.e.
///   lambda_max(S A) < 2, which block-Jacobi does not guarantee (a block that couples to its
///   neighbours as strongly as to itself gives more) without a damping factor tuned to it;
/// - balanced (Mandel, "Balancing domain decomposition", Comm. Numer. Meth. Eng. 9, 1993; the BNN
///   form of Tang, Nabben, Vuik & Erlangga, "Comparison of two-level preconditioners derived from
///   deflation, domain decomposition and multigrid methods", J. Sci. Comput. 39, 2009),
///     M = Q + (I - Q A) S (I - A Q):
///   SPD for any SPD S and full-rank P (x^T M x = x^T Q x + ||(I - A Q) x||_S^2 vanishes only at
///   x = 0), no damping parameter, exact on range(P) (M A P = P), and the smoother only sees the
///   A-orthogonal complement: spectrally it is deflation (Nicolaides 1987) with the robustness of
///   a symmetric preconditioner (Tang et al. 2009 compare the spectra: BNN's is deflation's, with
///   the zero eigenvalues on range(P) moved to 1).
/// Balanced is the default: on the slender-tube problem it took 5-12% fewer CG iterations than
/// additive (79 against 90 with ring blocks, 274 against 288 with nodal blocks;
/// perf/krylov_refinement.md), for one more coarse solve and two sparse products with A P per
/// application, which leaves the two level in time there; fewer iterations means fewer operator
/// applications, which weighs more as the operator gets dearer (tangents on the fly, contact).
///
/// **Cost of balanced without extra A applies.** The factors A Q and Q A need A P, which the
/// caller passes as a sparse matrix (a finite-element code forms it element by element, with the
/// sparsity of P grown by one element layer). Then one application is: P^T r and a coarse solve,
/// r1 = r - (A P) y, z = S r1, (A P)^T z and a coarse solve, z += P (y - y2): two sparse mat-vecs
/// with P, two with A P, two coarse triangular solve pairs and one smoother, no operator apply.
/// With a VariableBlockJacobi smoother P and A P are also kept cut into its blocks, dense over
/// each block's columns (block_columns.hpp), and the application is three dispatches: P^T r by
/// blocks (partial sums per block and column, "slots"), the smoother's pass that forms its
/// blocks' rows of r - (A P) y, solves, and writes its blocks' slots of (A P)^T z, and the
/// prolongation by blocks; the slots are summed on the host beside the coarse solves. Otherwise
/// transposes are stored (P^T, (A P)^T as CSR) so every product is a parallel loop over rows that
/// gathers. Either way nothing scatters: deterministic and independent of the thread count, as
/// the other preconditioners are.
///
/// **Coarse solve.** Eigen::SimplicialLLT (AMD ordering) on the host: A_c is small (6 per coarse
/// station of a tube, ~200-700 here) and banded, so its factor and solves cost far less than one
/// fine mat-vec; the symbolic analysis is reused while the sparsity pattern of A_c stays.
///
/// Failure: a coarse matrix that is not positive definite (P rank deficient, a column supported
/// only on fixed DOFs, or an indefinite A) throws PreconditionerError in the set-up. apply() is
/// const but uses the object's workspace: not reentrant (one object per thread, as the solvers).

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <cstddef>
#include <vector>

#include "core/exec/execution_space.hpp"
#include "core/exec/view.hpp"
#include "core/solvers/block_columns.hpp"
#include "core/solvers/csr_view.hpp"
#include "core/solvers/linear_operator.hpp"
#include "core/solvers/preconditioners.hpp"

namespace ctrfe::solvers {

/// The sparse matrices of the coarse space (P and A P), row-major so that products gather by row.

/// What VariableBlockJacobi keeps of each block.
enum class BlockStorage {
  factor,         ///< the Cholesky factor L, packed, double (set-up n^3 / 3)
  factor_single,  ///< the same in single precision: half the bytes to read per apply
  inverse,        ///< B^{-1}, double (set-up 7 n^3 / 3; apply by one mat-vec)
};

/// Block Jacobi over contiguous DOF ranges of any sizes, M = blockdiag(B_k)^{-1}: the fine level
/// for the two-level preconditioner when the node blocks of BlockJacobi are too small (on a tube,
/// one block per ring of nodes takes the circumferential coupling, which nodal blocks leave to CG
/// and which makes their iterations grow like 1/h around). Block k is rows and columns
/// [offsets[k], offsets[k+1]).
///
/// Set-up: each block is Cholesky-factored (n_k^3 / 3 flops; right-looking on packed upper rows
/// in panels of four, so the update is vectorised axpys) in a parallel loop over blocks; then,
/// per BlockStorage, the factor L is kept (packed lower triangle, in double or in single
/// precision) or the explicit inverse formed (2 n_k^3 more flops). Every apply costs 2 n_k^2
/// flops per block. With the sweeps taking four rows per load and their dot products split over
/// the vector lanes it is bound by arithmetic, not by the bytes it reads, on the 80 x 80 ring
/// blocks (perf/bench_smoother: the single-precision factor, half the bytes, is no faster; the
/// inverse, twice the bytes, as fast). Measured on the tube (perf/krylov_refinement.md): the
/// factor's set-up is 2-3x cheaper than the inverse's, so the factor is the default.
///
/// Single precision keeps M SPD. M = (L~ L~^T)^{-1} with L~ the rounded factor is symmetric and
/// positive definite for any L~ with a non-zero diagonal; only its closeness to B^{-1} suffers
/// (relative perturbation ~ 1e-7 cond(B), immaterial to a preconditioner: CG's iterations are
/// unchanged on the tube). Rounding the inverse instead could lose definiteness once
/// cond(B) > ~1e7. (Reduced-precision block-Jacobi: Anzt, Dongarra, Flegar, Higham &
/// Quintana-Orti, "Adaptive precision in block-Jacobi preconditioning for iterative sparse
/// linear system solvers", Concurrency Computat. Pract. Exper. 31, 2019.)
///
/// Blocks must be symmetric (checked to symmetry_tolerance * max|B|, as BlockJacobi) and SPD.
/// Apply: a parallel loop over blocks, no reduction (thread independent).
///
/// Storage: block k's n_k x n_k values, column-major, at values[value_offsets[k]]; the same packed
/// layout for the input blocks whatever is stored.
template <class ExecSpace = exec::DefaultExecutionSpace>
class VariableBlockJacobi final : public LinearOperator {
 public:
  /// @param[in] offsets     block boundaries: offsets[0] = 0 < offsets[1] < ... < offsets.back() =
  /// n
  /// @param[in] values      the blocks, packed as described above (read, not kept)
  /// @param[in] storage     what is kept of each block
  /// @param[in] parameters  symmetry_tolerance and min_rcond (screened by the factor's diagonal,
  ///                        (min L_ii / max L_ii)^2, an upper bound of 1 / cond(B_k)) are used;
  ///                        the factorisation is always Cholesky
  /// @throws std::invalid_argument if the offsets are not increasing or values has the wrong size
  /// @throws PreconditionerError naming the lowest block that is unsymmetric, not SPD or
  ///         non-finite
  VariableBlockJacobi(std::vector<std::size_t> offsets, const exec::View<double*>& values,
                      BlockStorage storage = BlockStorage::factor,
                      const BlockJacobiParameters& parameters = {});

  /// Re-factors new blocks of the same sizes (each Newton linearisation) without reallocating.
  /// On a PreconditionerError the previous factors or inverses are kept.
  void update(const exec::View<double*>& values);

  std::size_t size() const override { return offsets_.back(); }
  std::size_t num_blocks() const { return offsets_.size() - 1; }
  BlockStorage storage() const { return storage_; }
  const std::vector<std::size_t>& offsets() const { return offsets_; }
  /// Where block k starts in the packed values (num_blocks() + 1 entries; the last is the size).
  const std::vector<std::size_t>& value_offsets() const { return value_offsets_; }
  /// z = blockdiag(B_k)^{-1} r.
  void apply(const Vector& r, const Vector& z) const override;
  /// z = blockdiag(B_k)^{-1} (r - A y) in one pass: each block forms its rows of r - A y (A cut
  /// into this smoother's blocks, dense over each block's columns) where it then solves, so the
  /// deflated residual of TwoLevel's balanced form is neither a dispatch of its own nor a vector
  /// written and read again; each row of A y sums as a CSR row product does (the same bits).
  /// With `restricted` (one value per slot of A, else empty) the same pass also writes the
  /// blocks' parts of A^T z, summed by sum_slots(): the restriction after the smoother fused
  /// into it. Factor storages only (can_deflate()).
  /// @throws std::invalid_argument for the inverse storage, or A not cut into these blocks, or
  ///         y or `restricted` of the wrong size
  void apply_deflated(const Vector& r, const BlockColumns& a, const Vector& y, const Vector& z,
                      const exec::View<double*>& restricted = {}) const;
  bool can_deflate() const { return storage_ != BlockStorage::inverse; }

 private:
  std::vector<std::size_t> offsets_, value_offsets_;
  BlockStorage storage_;
  BlockJacobiParameters parameters_;
  std::vector<std::size_t> stored_offsets_;  // (block): where its L_k or B_k^{-1} starts
  // The same three offset tables on the device, and where each block's packed L_k starts in the
  // set-up's double workspace.
  exec::View<std::size_t*> off_, value_off_, stored_off_, packed_off_;
  exec::View<double*> factor_work_;
  exec::View<double*> double_, double_staged_;  // factor (packed L_k) or inverse (B_k^{-1})
  exec::View<float*> single_, single_staged_;   // factor_single (packed L_k)
  exec::View<int*> status_;                     // (block): the set-up's verdict
};

/// The packed-values size of blocks with these offsets: sum of n_k^2.
std::size_t packed_block_size(const std::vector<std::size_t>& offsets);

enum class TwoLevelForm {
  /// M = S + Q.
  additive,
  /// M = Q + (I - Q A) S (I - A Q) (default; see the file comment).
  balanced,
};

/// "additive", "balanced".
const char* to_string(TwoLevelForm form);

/// The two-level preconditioner (see the file comment). The smoother must outlive it.
template <class ExecSpace = exec::DefaultExecutionSpace>
class TwoLevel final : public LinearOperator {
 public:
  /// @param[in] smoother  the SPD fine-level preconditioner S, size n (referenced, not copied)
  /// @param[in] p         the prolongation P, n x n_c, full column rank on the free DOFs (copied)
  /// @param[in] ap        A P, n x n_c (the operator the preconditioner is for, times P; copied)
  /// @param[in] form      balanced (default) or additive
  /// @throws std::invalid_argument on sizes that do not match
  /// @throws PreconditionerError if A_c = P^T (A P) is not positive definite
  TwoLevel(const LinearOperator& smoother, const CsrMatrix& p, const CsrMatrix& ap,
           TwoLevelForm form = TwoLevelForm::balanced);

  /// New P and A P (each Newton linearisation; the smoother is updated by its owner). When both
  /// keep their sparsity patterns (a Newton loop on one mesh), only values are copied and A_c is
  /// recomputed on its pattern: no allocation, and the symbolic analysis of A_c is kept.
  void update(const CsrMatrix& p, const CsrMatrix& ap);
  /// New values of P and A P already on the device (a coarse space built there), with the
  /// patterns of the matrices last passed to the host update: the refill path above without the
  /// host-to-device copy.
  /// @throws std::invalid_argument if the sizes differ from the last host update's
  void update(const CsrView& p, const CsrView& ap);

  std::size_t size() const override { return static_cast<std::size_t>(p_.rows()); }
  std::size_t coarse_size() const { return static_cast<std::size_t>(p_.cols()); }
  TwoLevelForm form() const { return form_; }
  /// A_c = P^T A P as factored (column-major, both triangles).
  const Eigen::SparseMatrix<double>& coarse_matrix() const { return coarse_; }
  /// Symbolic analyses of A_c done so far (1 while the pattern stays the same).
  std::size_t coarse_analyses() const { return analyses_; }
  /// z = M r.
  void apply(const Vector& r, const Vector& z) const override;

 private:
  /// The transposes and A_c on the device from P's and A P's device values, A_c's values back to
  /// the host.
  void refill_coarse();
  /// The coarse Cholesky on A_c's current values; throws PreconditionerError if not SPD.
  void factorize_coarse();
  /// y_host = A_c^{-1} T fine: T fine restricted on the device, the coarse solve on the host.
  void coarse_solve(const Vector& fine, const CsrView& transposed,
                    const Vector::HostMirror& y_host) const;
  /// y_host = A_c^{-1} (the restricted vector as blocks' slots): the slots brought to the host
  /// and summed by column into rc_host_, then the coarse solve.
  void coarse_solve_from_slots(const BlockColumns& blocks, const Vector& slots,
                               const Vector::HostMirror& slots_host,
                               const Vector::HostMirror& y_host) const;
  /// y_host = A_c^{-1} rc_host_ (the restricted vector already on the host).
  void solve_restricted(const Vector::HostMirror& y_host) const;

  const LinearOperator& smoother_;
  // The smoother when it can apply itself to the deflated residual (VariableBlockJacobi with a
  // factor, balanced form), else null: then the deflation is a pass of its own into r1_.
  const VariableBlockJacobi<ExecSpace>* deflating_smoother_ = nullptr;
  // The smoother when it is a VariableBlockJacobi (any storage, any form), else null: then P
  // is also cut into its blocks (p_blocks_), for the restriction P^T r by slots and the
  // prolongation by block columns.
  const VariableBlockJacobi<ExecSpace>* block_smoother_ = nullptr;
  TwoLevelForm form_;
  CsrMatrix p_, ap_, pt_, apt_;                // host copies: the set-up and pattern checks
  CsrView p_dev_, ap_dev_, pt_dev_, apt_dev_;  // what the kernels read
  exec::View<int*> pt_map_, apt_map_;          // (value of P^T, (A P)^T): its source in P, A P
  Eigen::SparseMatrix<double> coarse_;
  CsrView coarse_dev_;  // A_c's column-major pattern (column starts, row indices) and values
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt_;
  std::size_t analyses_ = 0;
  // Workspace of apply: the restricted residual, the coarse correction and (without a deflating
  // smoother) the deflated residual on the device; the host side of the coarse solves (y2 is the
  // second one's, host only).
  Vector rc_, y_, r1_;
  Vector::HostMirror rc_host_, y_host_, y2_host_;
  // With a deflating smoother: A P cut into its blocks, and the slots of (A P)^T z its pass
  // writes (device and host side).
  BlockColumns ap_blocks_;
  Vector slots_;
  Vector::HostMirror slots_host_;
  // With a block smoother: P cut into its blocks and the slots of P^T r.
  BlockColumns p_blocks_;
  Vector p_slots_;
  Vector::HostMirror p_slots_host_;
};

CsrMatrix galerkin_product(const LinearOperator& a, const CsrMatrix& p,
                           double drop_tolerance = 0.0);

extern template class VariableBlockJacobi<exec::Serial>;
extern template class VariableBlockJacobi<exec::OpenMP>;
extern template class VariableBlockJacobi<exec::DefaultExecutionSpace>;
extern template class TwoLevel<exec::Serial>;
extern template class TwoLevel<exec::OpenMP>;
extern template class TwoLevel<exec::DefaultExecutionSpace>;

}  // namespace ctrfe::solvers
