// SPDX-License-Identifier: MIT
#pragma once
/// @file shell_system.hpp
/// A mesh of MITC4 or MITC6 shell elements as a nonlinear system: nodal state (positions, director
/// frames), batched element evaluation (residual and tangent per element, kept: partial
/// assembly; what depends on the reference configuration only, computed once at construction),
/// scatter without races (element colouring), the matrix-free tangent apply y = K x (streaming
/// the element matrices in storage order, two dispatches), its nodal block diagonal, and assembly
/// into a sparse matrix for the direct solver. Dirichlet
/// conditions are masks: a fixed DOF's residual is 0, its row and column of K are the identity's.
/// The element type follows the connectivity (4 or 6 nodes); the batched loops are templated on
/// it, so there is no per-element dispatch.
///
/// DOFs: 5 per node (u_x, u_y, u_z, alpha, beta); global DOF 5 node + d.

#include <Eigen/Sparse>
#include <vector>

#include "core/exec/view.hpp"
#include "core/solvers/linear_operator.hpp"
#include "core/solvers/preconditioners.hpp"
#include "kernels/shell/mitc4.hpp"
#include "kernels/shell/shell_kinematics.hpp"

namespace ctrfe::kernels {

class ShellSystem {
 public:
  using Vector = exec::View<double*>;

  /// @param x0 (node, xyz) reference mid-surface positions [mm]
  /// @param director0 (node, xyz) reference unit directors
  /// @param thickness (node) [mm]
  /// @param connectivity (element, 4): MITC4 nodes, counter-clockwise seen along the director; or
  ///        (element, 6): MITC6 nodes in the tri6 order of mesh::build_tube_mesh (mitc6.hpp). The
  ///        element follows the second extent.
  /// @throws std::invalid_argument for another number of nodes per element
  ShellSystem(exec::View<double**> x0, exec::View<double**> director0,
              exec::View<double*> thickness, exec::View<int**> connectivity,
              mitc4::Material material);

  std::size_t nodes() const { return x0_.extent(0); }
  std::size_t elements() const { return conn_.extent(0); }
  std::size_t dofs() const { return 5 * nodes(); }
  /// 4 (MITC4) or 6 (MITC6).
  std::size_t nodes_per_element() const { return conn_.extent(1); }
  /// 5 nodes_per_element(): the extent of the element force and tangent storage.
  std::size_t dofs_per_element() const { return 5 * nodes_per_element(); }

  /// Fixes a DOF (its increments stay 0; prescribed motion is applied through move_node).
  void fix(std::size_t dof) {
    if (!fixed_host_(dof)) assembly_slots_.clear();  // assemble()'s pattern changes with the mask
    fixed_host_(dof) = 1;
    fixed_dirty_ = true;
  }
  bool is_fixed(std::size_t dof) const { return fixed_host_(dof) != 0; }

  /// Evaluates every element's force (and tangent) at the current state: kernel "mitc4::evaluate"
  /// (or "mitc6::evaluate").
  /// Returns the total strain energy.
  double evaluate(bool with_tangent);
  /// r = f_int - f_ext, fixed DOFs zeroed (after evaluate).
  void residual(const Vector& f_ext, const Vector& r) const;
  /// f_int with nothing masked (after evaluate): at fixed DOFs, the support reactions.
  void internal_force(const Vector& f) const;
  /// y = K x with the stored element tangents, masked (after evaluate(true)).
  void apply_tangent(const Vector& x, const Vector& y) const;
  /// y = K x recomputing each element's tangent on the fly (no stored matrices: the compute-bound
  /// variant beside the memory-bound one above). Same result to round-off.
  void apply_tangent_on_the_fly(const Vector& x, const Vector& y) const;
  /// (node, 5, 5) diagonal blocks of the masked K (after evaluate(true)).
  exec::View<double***> block_diagonal() const;
  /// The masked K assembled (after evaluate(true)).
  Eigen::SparseMatrix<double> assemble() const;

  /// Adds the increment du (fixed DOFs ignored): positions += du_u, frames turned by the finite
  /// rotation exp([alpha V1 + beta V2]x).
  void update(const Vector& du);
  /// Prescribes a node's motion: position and director frame rotated by R about `centre`, then
  /// translated by `shift` (relative to the reference). For supports that move.
  void move_node(std::size_t node, const Eigen::Matrix3d& R, const Eigen::Vector3d& centre,
                 const Eigen::Vector3d& shift);

  /// Replaces the stress-free reference geometry (positions x0 and directors, normalised here;
  /// (node, xyz) each) and keeps the current state: the shell's natural shape changes under it,
  /// as when a pre-curvature is grown from zero. The Views are copied, not shared.
  /// @throws std::invalid_argument if the extents are not (nodes(), 3)
  void set_reference(const exec::View<double**>& x0, const exec::View<double**>& director0);

  /// Current node position and director.
  Eigen::Vector3d position(std::size_t node) const;
  Eigen::Vector3d director(std::size_t node) const;
  Eigen::Vector3d frame_v1(std::size_t node) const;
  Eigen::Vector3d frame_v2(std::size_t node) const;
  Eigen::Vector3d reference_position(std::size_t node) const;

  /// State snapshot, for Newton's step cutting.
  struct State {
    std::vector<double> x, v, v1, v2;
  };
  State save() const;
  void restore(const State& s);

  /// Element colours: no two elements of one colour share a node.
  const std::vector<std::vector<int>>& colours() const { return colours_; }
  /// (element, nodes per element) connectivity.
  const exec::View<int**>& connectivity() const { return conn_; }
  /// The current state (node, xyz): positions x, directors V and the nodal frames V1, V2, for
  /// kernels outside the class.
  /// (Up to date with move_node: a node moved on the host is copied over first.)
  const exec::View<double**>& positions() const {
    sync_device();
    return x_;
  }
  const exec::View<double**>& directors() const {
    sync_device();
    return v_;
  }
  const exec::View<double**>& frames_v1() const {
    sync_device();
    return v1_;
  }
  const exec::View<double**>& frames_v2() const {
    sync_device();
    return v2_;
  }
  /// The fixed-DOF mask on the device (dof: 1 fixed), up to date with fix().
  const exec::View<char*>& fixed_mask() const {
    sync_fixed();
    return fixed_;
  }
  /// The stored element tangents (element, dofs per element, dofs per element), unmasked (after
  /// evaluate(true)): for Galerkin coarse spaces P^T K P built element by element.
  const exec::View<double***>& element_tangents() const { return ke_; }

 private:
  template <int N>
  void store_reference();
  void schedule_apply();
  /// The mask on the device, after fix() changed the host's copy.
  void sync_fixed() const;
  /// The state's host mirror from the device, if a kernel changed the state since the last copy
  /// (the per-node getters and move_node read the mirror).
  void sync_host() const;
  /// The state on the device from the host mirror, if move_node changed it there (every entry
  /// point whose kernels read the state calls this first).
  void sync_device() const;
  template <int N>
  double evaluate_elements(bool with_tangent);
  template <int N>
  void apply_stored(const Vector& x, const Vector& y) const;
  template <int N>
  void apply_on_the_fly(const Vector& x, const Vector& y) const;

  exec::View<double**> x0_, d0_;
  exec::View<double*> a_;
  exec::View<int**> conn_;
  mitc4::Material material_;
  // Current state (node, xyz).
  exec::View<double**> x_, v_, v1_, v2_;
  // Host mirrors of the state and the reference (the same memory unless device memory is
  // separate, as the checked device's is), and which side is behind: a two-sided View in the
  // manner of Kokkos' DualView (modify on one side, sync before reading on the other).
  struct HostState {
    exec::View<double**>::HostMirror x, v, v1, v2, x0, d0;
  };
  mutable HostState host_;
  mutable bool host_stale_ = true;     // a kernel changed the state after the last sync_host
  mutable bool device_stale_ = false;  // move_node changed the host mirror after sync_device
  // The fixed-DOF mask (1: fixed) on the device and its host mirror, which fix() writes.
  exec::View<char*> fixed_;
  exec::View<char*>::HostMirror fixed_host_;
  mutable bool fixed_dirty_ = true;
  // The elements' reference data, computed once (mitc4::Reference, mitc6::Reference): D packed
  // (element, integration point, 15), the in-plane metric w_c G_i.G_j (element, point, 3) and the
  // tied metric (element, tied value).
  exec::View<double***> ref_d_, ref_metric_;
  exec::View<double**> ref_tied_;
  // Partial assembly: (element, 5 nodes) forces and (element, 5 nodes, 5 nodes) tangents.
  exec::View<double**> fe_;
  exec::View<double***> ke_;
  std::vector<std::vector<int>> colours_;
  // The same colouring for the kernels: the element indices colour after colour, and where each
  // colour starts (host: a dispatch per colour).
  exec::View<int*> colour_elements_;
  std::vector<std::size_t> colour_offsets_;
  // The stored-matrix apply's schedule (apply_stored): blocks of apply_block_ consecutive
  // elements, even blocks in one dispatch, odd in the next; per node the first and last element
  // in that order to touch it (-1: none), and the nodes no element touches.
  std::size_t apply_block_ = 1;
  exec::View<int*> first_touch_, last_touch_, untouched_;
  // assemble()'s sparsity pattern, built at the first call after a change of the mask, and the
  // value slot of every (element, i, j) entry (-1: a fixed row or column) in element order, so
  // later calls refill the values in the order setFromTriplets summed them (bitwise the same
  // matrix) without a fresh triplet list of (elements x 20 x 20) entries each time.
  mutable Eigen::SparseMatrix<double> assembled_;
  mutable std::vector<int> assembly_slots_;
  mutable std::vector<int> fixed_diagonal_slots_;
};

/// The stored element tangents of a ShellSystem as the solvers' operator: y = K x, masked (valid
/// after evaluate(true); the system must outlive it).
class ShellTangentOperator final : public solvers::LinearOperator {
 public:
  explicit ShellTangentOperator(const ShellSystem& system) : system_(system) {}
  std::size_t size() const override { return system_.dofs(); }
  void apply(const solvers::Vector& x, const solvers::Vector& y) const override {
    system_.apply_tangent(x, y);
  }

 private:
  const ShellSystem& system_;
};

/// Jacobi from the nodal blocks of ShellSystem::block_diagonal (preconditioners.hpp).
using solvers::diagonal_of_blocks;

}  // namespace ctrfe::kernels
