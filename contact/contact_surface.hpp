// SPDX-License-Identifier: MIT
#pragma once
/// @file contact_surface.hpp
/// The contact surfaces of a shell mesh: the mid-surface offset by half the wall along the
/// director, to the side that touches the other tube.
///
/// Geometry. For a shell node a with current mid-surface position x_a, unit director V_a and
/// thickness t_a, the surface node is
///   y_a = x_a + sigma (t_a / 2) V_a,      sigma = +1 (outer surface) or -1 (inner surface).
/// A face of the surface is the element's own interpolation of its y_a (bilinear for the 4-node
/// quad of MITC4, quadratic for the 6-node triangle of MITC6): the same geometry the shell kernels
/// see at the shell's faces, to first order in the thickness.
///
/// Normal convention. The director is the outward normal of the tube (tube_mesh.hpp), and the mesh
/// orders each element's nodes counter-clockwise seen from outside. A surface's *contact normal*
/// points away from the wall, toward where a contactor can come from:
///   n = sigma * (geometric face normal along the director).
/// So the outer tube's inner surface (sigma = -1) has its normal toward the tube axis, and the
/// inner tube's outer surface (sigma = +1) away from it. The normal gap of narrow_phase.hpp is
/// measured along n: positive = open.
///
/// Roles. A tube-tube interface has a contactor surface (its nodes are checked) and a target
/// surface (its faces are checked against): by default the inner tube's outer surface is the
/// contactor and the outer tube's inner surface the target. The symmetric option adds the swapped
/// pair (both surfaces play both roles), so neither mesh's faces can pass through the other's
/// nodes.
///
/// The surface keeps no reference to the mesh: it shares (Views are shallow) the mesh's
/// connectivity and thickness, which do not change, and update() recomputes y from the caller's
/// current x and V (Views (node, xyz), the layout of kernels/shell/shell_system.hpp's state and of
/// mesh::ShellMesh), so the contact library does not depend on kernels/.
///
/// Memory: y, the connectivity and the free-edge table are DeviceSpace Views (the narrow phase's
/// kernel reads them); update() is a kernel and then copies y to a host mirror, which the host
/// side (the FCL broad phase, point(), face()) reads. The connectivity's and thickness's mirrors
/// are taken once. With device memory as host memory the mirrors are the same memory.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "contact/face_shape.hpp"
#include "core/exec/view.hpp"
#include "core/mesh/tube_mesh.hpp"

namespace ctrfe::contact {

/// Which face of the shell wall: the sign sigma of the offset and of the contact normal.
enum class SurfaceSide : int {
  inner = -1,  ///< y = x - (t/2) V: the bore of a tube; contact normal toward the axis
  outer = +1   ///< y = x + (t/2) V: the outside of a tube; contact normal away from the axis
};

/// One offset surface of a shell mesh (see the file comment).
class ContactSurface {
 public:
  /// Takes the element type, connectivity and nodal thickness of `mesh` and places the surface at
  /// the mesh's reference geometry (mesh.x, mesh.director).
  /// @throws std::invalid_argument for an empty mesh or a non-positive thickness
  ContactSurface(const mesh::ShellMesh& mesh, SurfaceSide side);

  /// Recomputes the surface nodes y_a = x_a + sigma (t_a / 2) V_a and their contact normals
  /// sigma V_a from the current state.
  /// @param[in] x  (node, xyz) current mid-surface positions [mm]
  /// @param[in] V  (node, xyz) current unit directors
  /// @throws std::invalid_argument if the extents are not (nodes(), 3)
  void update(const exec::View<const double**>& x, const exec::View<const double**>& V);

  std::size_t nodes() const { return y_.extent(0); }
  std::size_t faces() const { return conn_.extent(0); }
  /// 4 (quad4) or 6 (tri6).
  int nodes_per_face() const { return type_ == mesh::ElementType::quad4 ? 4 : 6; }
  mesh::ElementType type() const { return type_; }
  SurfaceSide side() const { return side_; }
  /// sigma = +1 / -1 (SurfaceSide as a number).
  double sign() const { return static_cast<double>(static_cast<int>(side_)); }

  /// (node, xyz) current surface positions y [mm].
  const exec::View<double**>& points() const { return y_; }
  /// The same on the host (valid after the constructor and each update()).
  const exec::View<double**>::HostMirror& host_points() const { return y_host_; }
  Eigen::Vector3d point(std::size_t node) const {
    return {y_host_(node, 0), y_host_(node, 1), y_host_(node, 2)};
  }
  /// (node, xyz) the nodes' contact normals sigma V_a (unit), current.
  const exec::View<double**>& normals() const { return normal_; }
  Eigen::Vector3d normal(std::size_t node) const {
    return {normal_host_(node, 0), normal_host_(node, 1), normal_host_(node, 2)};
  }
  /// The offset length sigma t_a / 2 [mm] of node a: dy_a/dV_a = offset(a) I.
  double offset(std::size_t node) const { return sign() * 0.5 * thickness_host_(node); }
  /// Mesh node of local node `a` of face `f`.
  int face_node(std::size_t f, int a) const { return conn_host_(f, static_cast<std::size_t>(a)); }
  /// Face f's current nodes and normal sign (on the host).
  Face face(std::size_t f) const {
    return make_face(y_host_, normal_host_, conn_host_, free_edge_host_, f, type_, sign());
  }
  /// Node a's share of the surface area in the reference configuration [mm^2] (the sum over the
  /// nodes is the surface's area): quad4, the consistent integral of its bilinear shape function
  /// over its faces (2 x 2 Gauss points); tri6, a third of the area of each of the four flat
  /// 3-node triangles that split a face at its mid-side nodes and that have a as a corner (the
  /// consistent integrals of the quadratic shape functions vanish at the corners, which would
  /// leave corner nodes out of anything distributed by area). What a force per unit contact area
  /// (contact damping) gives each contactor node.
  double tributary_area(std::size_t node) const { return area_[node]; }
  /// The surface's area in the reference configuration [mm^2].
  double area() const { return total_area_; }
  /// (face, local node) connectivity, the mesh's.
  const exec::View<int**>& connectivity() const { return conn_; }
  /// (4 face + edge): 1 if the edge is used by this face only (the surface's free boundary).
  const exec::View<char*>& free_edges() const { return free_edge_; }

 private:
  void compute_tributary_areas();

  mesh::ElementType type_;
  SurfaceSide side_;
  exec::View<int**> conn_;         // (face, local node) -> node
  exec::View<double*> thickness_;  // (node) wall [mm]
  exec::View<double**> y_;         // (node, xyz) surface positions [mm]
  exec::View<double**> normal_;    // (node, xyz) contact normals sigma V
  exec::View<char*> free_edge_;    // (4 face + edge): the edge is used by this face only
  exec::View<int**>::HostMirror conn_host_;
  exec::View<double*>::HostMirror thickness_host_;
  exec::View<double**>::HostMirror y_host_;
  exec::View<double**>::HostMirror normal_host_;
  exec::View<char*>::HostMirror free_edge_host_;
  std::vector<double> area_;  // (node) tributary area at the reference geometry [mm^2]
  double total_area_ = 0.0;
};

/// A (contactor, target) role assignment: the contactor's nodes against the target's faces.
struct ContactRole {
  const ContactSurface* contactor = nullptr;
  const ContactSurface* target = nullptr;
};

/// The two contact surfaces of a nested tube pair, and their roles.
struct TubePairSurfaces {
  /// @param[in] outer_tube  mesh of the outer tube (its inner surface is built)
  /// @param[in] inner_tube  mesh of the inner tube (its outer surface is built)
  /// @param[in] symmetric   false: one role (inner tube's nodes -> outer tube's faces);
  ///                        true: also the swapped role (outer tube's nodes -> inner tube's faces)
  TubePairSurfaces(const mesh::ShellMesh& outer_tube, const mesh::ShellMesh& inner_tube,
                   bool symmetric);

  ContactSurface outer_bore;     ///< outer tube's inner surface (SurfaceSide::inner)
  ContactSurface inner_outside;  ///< inner tube's outer surface (SurfaceSide::outer)
  bool symmetric;

  /// {(inner_outside, outer_bore)} and, if symmetric, (outer_bore, inner_outside) after it. The
  /// pointers refer to this object's members: do not copy or move it while roles are in use.
  std::vector<ContactRole> roles() const;
};

}  // namespace ctrfe::contact
