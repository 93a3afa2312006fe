// SPDX-License-Identifier: MIT
#pragma once
/// @file rod_coarse_space.hpp
/// The rod (beam) coarse space of a tube's shell mesh and the two-level preconditioner built on
/// it (solvers::TwoLevel), for CG on the Newton tangent of a slender tube.
///
/// **Why.** A slender tube's softest modes are those of a rod: its cross-sections translate and
/// turn almost rigidly (bending, torsion, stretching), with energies far below those of any
/// deformation of a section. Block-Jacobi cannot see them (each is a global, smooth field), so CG
/// spends thousands of iterations on them. Solving exactly on the rod modes and leaving the rest
/// to the smoother removes them from the spectrum.
///
/// **Coarse space.** Coarse stations are every k-th ring of the mesh (station_stride) and the last
/// ring. At station i with centre c_i (the centroid of its ring's current nodes) the six rigid
/// cross-section modes are the translations e_a and the rotations theta = e_a about c_i. On a
/// 5-DOF node at x with director frame (V1, V2, V) a rotation theta moves the node by
/// u = theta x (x - c_i) and turns the director by theta x V; the node's rotation DOFs carry the
/// part of theta normal to V, alpha = theta . V1, beta = theta . V2 (ShellSystem::update turns
/// the frame by exp([alpha V1 + beta V2]x), so d V = (alpha V1 + beta V2) x V = theta x V; the
/// drilling part theta . V moves nothing). Between stations each mode is weighted by the hat
/// function of the station in the arc length along the ring centroids, so the weights sum to 1:
/// a rigid motion of the whole tube lies in the space exactly, whatever the stride or the
/// curvature (rotations about each station's own centre, not the ring's, are what makes this
/// hold: sum_i w_i theta x (x - c_i) + sum_i w_i theta x c_i = theta x x). With one station
/// (station_stride = 0) the space is the six rigid motions of the tube.
///
/// Fixed DOFs are left out of P's rows (K's masked rows and columns are the identity's), and a
/// coarse column that then has no free entry (a station on a clamped ring) is dropped.
///
/// Measured on robot C's outer tube (perf/krylov_refinement.md, 16 x 120 mesh): a station on every
/// ring, every 2nd, 4th or 8th gives 76, 79, 79, 89 CG iterations with ring blocks (a rod is
/// smooth over a few rings; 4 is the default: a quarter of the coarse DOF of stride 1 for no loss).
/// Adding the ovalisation and warping modes of each station (n = 2 and 3 waves around, 8 more per
/// station; tried in a prototype) gained at most 5% (161 -> 154 iterations at 32 x 240, nothing
/// at 16 x 120): at t R / r^2 = 13.7 a section barely ovalises (von Karman's flexibility factor
/// 1.004). They are not included.
///
/// **Galerkin products.** K P is formed from the stored element tangents
/// (ShellSystem::element_tangents) node by node: row block of node n = sum over the elements
/// around n of their rows of n times P on the element's nodes. Gathering by node instead of
/// scattering by element needs no colouring and gives thread-independent sums. A_c = P^T (K P)
/// follows in solvers::TwoLevel. Sparsity: a row of P holds the 6 modes of the one or two
/// stations whose hats cover the node's ring, a row of K P the stations of the neighbouring rings;
/// both patterns are fixed at construction, update() refills the values.
///
/// **Fine level.** Nodal blocks (BlockJacobi, 5 x 5) leave the coupling around a ring to CG, and
/// its iterations still grow like 1/h around once the rod modes are gone (166-266, 274-301,
/// 530-540 at 8, 16, 32 around). Ring blocks (all 5 n_circ DOFs of a ring, VariableBlockJacobi)
/// take that coupling exactly: 80 to 120 iterations from 8 x 30 to 32 x 120. They grow with
/// refinement along the tube instead (161 at 32 x 240): the coupling between rings is then what is
/// left to CG. Two rings per block cut the iterations by 15% (69 against 79) for twice the factor
/// and apply work; rings_per_block allows it. (Overlapping two-ring blocks, an additive Schwarz
/// smoother that is not implemented here, gave 32 and 70 iterations at 16 x 120 and 32 x 240 in a
/// prototype, for four times the smoother's work.)
///
/// Mesh numbering assumed (mesh::build_tube_mesh): node = ring * nodes_per_ring + j, rings
/// (stations along s) in order from the base; quad4 has n_circ nodes on each of K + 1 rings,
/// tri6 2 n_circ on each of 2K + 1 stations (its mid-stations count as rings here).

#include <Eigen/SparseCore>
#include <cstddef>
#include <memory>
#include <vector>

#include "core/exec/view.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "core/solvers/csr_view.hpp"
#include "core/solvers/linear_operator.hpp"
#include "core/solvers/preconditioners.hpp"
#include "core/solvers/two_level.hpp"
#include "kernels/shell/shell_system.hpp"

namespace ctrfe::kernels {

/// The ring structure of a tube mesh: node = ring * nodes_per_ring + j.
struct TubeRings {
  std::size_t rings = 0;
  std::size_t nodes_per_ring = 0;
};

/// The ring structure of a mesh from mesh::build_tube_mesh (its "base" node set is ring 0).
TubeRings tube_rings(const mesh::ShellMesh& mesh);

/// The fine level of the rod two-level preconditioner.
enum class RodSmoother {
  nodal_blocks,  ///< BlockJacobi on the 5 x 5 node blocks
  ring_blocks,   ///< VariableBlockJacobi on all DOFs of rings_per_block consecutive rings
};

struct RodCoarseOptions {
  /// The mesh's rings (required: tube_rings(mesh)).
  TubeRings layout;
  /// A station every station_stride-th ring, plus the last ring; 0: one station (the six rigid
  /// motions of the whole tube).
  std::size_t station_stride = 4;
  RodSmoother smoother = RodSmoother::ring_blocks;
  /// ring_blocks only: consecutive rings per block (the last block may hold fewer).
  std::size_t rings_per_block = 1;
  /// ring_blocks only: keep each ring block's Cholesky factor or its inverse.
  solvers::BlockStorage block_storage = solvers::BlockStorage::factor;
  solvers::TwoLevelForm form = solvers::TwoLevelForm::balanced;
};

/// The operator a RodCoarseSpace works on: A = stiffness K + shift, K the ShellSystem's masked
/// tangent and shift an optional symmetric, unmasked sparse matrix (a time step's c_M M + c_C C:
/// the effective tangent of core/dynamics/effective_operator.hpp divided by nothing). The shift's
/// entries must couple only nodes that share an element (a lumped or consistent shell mass);
/// its rows and columns at fixed DOFs are ignored (A is masked like K).
struct ShiftedTangent {
  double stiffness = 1.0;
  const Eigen::SparseMatrix<double>* shift = nullptr;
};

/// P (rod modes) and A P of a ShellSystem (A = K, or a ShiftedTangent), patterns fixed at
/// construction (on the host), values refilled by update() on the device: kernels over rings
/// (centroids), nodes (P, K P), DOFs (S P) and ring blocks, reading the system's Views. The
/// system must outlive the object and keep its mesh and fixed DOFs.
class RodCoarseSpace {
 public:
  /// @throws std::invalid_argument if the layout does not match the system's nodes, or a stride
  ///         or block size is out of range
  RodCoarseSpace(const ShellSystem& system, const RodCoarseOptions& options);

  /// Recomputes P from the current geometry and A P from the stored element tangents (call
  /// after ShellSystem::evaluate(true)).
  /// @throws std::invalid_argument if the shift couples nodes that share no element
  void update(const ShiftedTangent& a = {});

  /// P, dofs x coarse_size(), row-major: a host copy of the device values, refreshed on each
  /// call (set-up and tests; the preconditioner reads prolongation_view()).
  const solvers::CsrMatrix& prolongation() const;
  /// K P with the masked K (valid after update()); a host copy as prolongation().
  const solvers::CsrMatrix& tangent_times_prolongation() const;
  /// The same two on the device (the patterns of the host copies).
  const solvers::CsrView& prolongation_view() const { return p_dev_; }
  const solvers::CsrView& tangent_times_prolongation_view() const { return kp_dev_; }
  std::size_t coarse_size() const { return static_cast<std::size_t>(p_.cols()); }
  /// The ring index of each station.
  const std::vector<std::size_t>& stations() const { return stations_; }
  /// Uncompacted mode index (6 station + mode, mode 0-2 translations x, y, z, 3-5 rotations) of
  /// each column of P.
  const std::vector<std::size_t>& column_modes() const { return kept_; }

  /// Block boundaries of the ring blocks (rings_per_block rings each) in DOF numbering.
  const std::vector<std::size_t>& ring_block_offsets() const { return block_offsets_; }
  /// The masked A's ring blocks, packed for solvers::VariableBlockJacobi (valid after
  /// ShellSystem::evaluate(true); computed on each call).
  void ring_blocks(const exec::View<double*>& values, const ShiftedTangent& a = {}) const;
  /// The shift of `a` on the device (uploaded on each call: its values change with the time
  /// step's coefficients); an empty CsrView when a has none.
  /// @throws std::invalid_argument if the shift is not dofs x dofs
  const solvers::CsrView& shift_view(const ShiftedTangent& a) const;

 private:
  void build_prolongation_pattern();
  void fill_prolongation();
  void fill_tangent_times_prolongation(const ShiftedTangent& a);
  void add_shift_times_prolongation(const ShiftedTangent& a);

  const ShellSystem& system_;
  RodCoarseOptions options_;
  std::vector<std::size_t> stations_;
  std::vector<std::size_t> ring_first_station_, ring_stations_;  // (ring): stations covering it
  std::vector<std::size_t> kept_;                                // (column): uncompacted mode
  std::vector<long> compact_;  // (uncompacted mode): column, or -1 if dropped
  std::vector<std::size_t> block_offsets_;
  // The kernels' tables: the same as above, and the elements around each node (as e * npe + a)
  // and around each ring block, in CSR form.
  exec::View<std::size_t*> stations_dev_, ring_first_station_dev_, kept_dev_;
  exec::View<int*> node_element_ptr_, node_element_;
  exec::View<std::size_t*> block_offsets_dev_, block_value_offsets_;
  exec::View<int*> block_element_ptr_, block_element_;
  exec::View<double**> centre_;        // (ring, xyz): centroid of the current geometry
  exec::View<double*> ring_xi_;        // (ring): arc length along the centroids
  mutable solvers::CsrMatrix p_, kp_;  // patterns, and the host copies of the values
  solvers::CsrView p_dev_, kp_dev_;
  // The last shift uploaded: its pattern on the host (to see whether a new one is the same) and
  // on the device (S symmetric: its column-major arrays read as CSR).
  mutable std::vector<int> shift_outer_, shift_inner_;
  mutable solvers::CsrView shift_dev_;
};

/// The rod two-level preconditioner for CG on a ShellSystem's tangent: smoother (nodal or ring
/// blocks) + rod coarse space, rebuilt by update() after each ShellSystem::evaluate(true).
class RodTwoLevelPreconditioner final : public solvers::LinearOperator {
 public:
  /// Builds the coarse space and the preconditioner of A (the tangent K, or K shifted: a time
  /// step's effective tangent) at the current tangent (after evaluate(true)). Throws as
  /// RodCoarseSpace, and solvers::PreconditionerError when a block or the coarse matrix is not
  /// SPD.
  RodTwoLevelPreconditioner(const ShellSystem& system, const RodCoarseOptions& options,
                            const ShiftedTangent& a = {});
  ~RodTwoLevelPreconditioner() override;

  /// Re-linearises at the current tangent (after evaluate(true)).
  void update(const ShiftedTangent& a = {});

  std::size_t size() const override { return system_.dofs(); }
  void apply(const solvers::Vector& r, const solvers::Vector& z) const override {
    two_level_->apply(r, z);
  }
  const RodCoarseSpace& coarse_space() const { return coarse_; }
  const solvers::TwoLevel<>& two_level() const { return *two_level_; }

 private:
  /// The system's nodal blocks of A (masked), for the nodal_blocks smoother (a kernel over
  /// nodes).
  exec::View<double***> nodal_blocks(const ShiftedTangent& a) const;

  const ShellSystem& system_;
  RodCoarseOptions options_;
  RodCoarseSpace coarse_;
  exec::View<double*> ring_values_;
  std::unique_ptr<solvers::BlockJacobi<>> nodal_;
  std::unique_ptr<solvers::VariableBlockJacobi<>> rings_;
  std::unique_ptr<solvers::TwoLevel<>> two_level_;
};

}  // namespace ctrfe::kernels
