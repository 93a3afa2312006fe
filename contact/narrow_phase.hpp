// SPDX-License-Identifier: MIT
#pragma once
/// @file narrow_phase.hpp
/// Narrow phase of node-to-surface contact: the closest-point projection of a contactor node onto a
/// target face, the normal gap, the contact frame, and the gap's exact linearisation.
///
/// Formulation (Wriggers, Computational Contact Mechanics, 2nd ed. 2006, ch. 4: the closest-point
/// projection, the normal gap and its variation). Face point x(xi) = sum_a N_a(xi) y_a
/// (face_shape.hpp), contactor point y_s, r(xi) = y_s - x(xi). The projection xi* minimises
/// f = |r|^2 / 2, i.e. solves the tangency conditions
///   F_alpha(xi) = -r . x_{,alpha} = 0,   alpha = 1, 2,
/// by Newton with the exact Hessian
///   H_alpha beta = x_{,alpha} . x_{,beta} - r . x_{,alpha beta}
/// (quadratic convergence; when H is not positive definite, far from a concave face, the step falls
/// back to Gauss-Newton with the metric x_{,alpha} . x_{,beta}, and steps are limited to 0.5 in
/// xi). Then, with sigma the target surface's side (contact_surface.hpp),
///   n = sigma (x_{,1} x x_{,2}) / |x_{,1} x x_{,2}|   the target's contact normal, toward the side
///                                                   a contactor comes from;
///   g = n . (y_s - x(xi*))                           the normal gap, > 0 open, < 0 penetration;
///   t_1 = x_{,1} / |x_{,1}|,  t_2 = n x t_1          the tangent frame, right-handed.
/// At the converged projection r = g n, so the variation of g is exactly (Wriggers, ch. 4)
///   dg = n . (dy_s - sum_a N_a(xi*) dy_a):
/// the xi-variation drops out because n . x_{,alpha} = 0, and the variation of n because r is along
/// n and |n| = 1. With y = x + sigma (t/2) V (contact_surface.hpp), dg/dx_b = c_b n and
/// dg/dV_b = c_b (sigma_b t_b / 2) n, where c_s = 1 for the contactor node and c_a = -N_a(xi*) for
/// the face nodes: one row of the constraint gradient G of the later Newton coupling.
///
/// Failure is a result, never a silent wrong answer: a projection whose converged xi* lies outside
/// the face by more than the tolerance is `outside` (its xi*, point and gap are reported but refer
/// to the face's extrapolated surface), a face whose tangents are (nearly) parallel or zero is
/// `degenerate`, and a Newton run that does not converge is `not_converged`.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

#include "contact/candidate_pair.hpp"
#include "contact/contact_surface.hpp"
#include "contact/face_shape.hpp"

namespace ctrfe::contact {

enum class ProjectionStatus {
  inside,    ///< converged, xi* in the face (within inside_tolerance)
  boundary,  ///< project_to_boundary: the closest point is on an interior edge or corner
  outside,   ///< converged (or left the face for good) with xi* outside the face; from
             ///< project_to_boundary: the closest point is on the surface's free boundary
  /// project_along_normals: xi* outside the face across free edges only (the surface's end), by
  /// less than ProjectionOptions::free_edge_band: a contact point whose weight (Projection::taper)
  /// fades to zero across the band
  fringe,
  not_converged,  ///< Newton did not converge in max_iterations
  degenerate      ///< the face has no tangent plane (zero or parallel tangents) where evaluated
};

/// "inside", "boundary", "outside", "not_converged", "degenerate".
const char* to_string(ProjectionStatus s);

struct ProjectionOptions {
  static constexpr bool kernel_value = true;  // plain numbers: the narrow phase's kernel takes it
  double tolerance = 1e-13;                   ///< stop when max |dxi| <= tolerance (xi is O(1))
  int max_iterations = 30;
  double inside_tolerance = 1e-8;  ///< xi* within this of the boundary counts as inside
  /// |x_1 x x_2| <= degenerate_sine |x_1| |x_2| (or a zero tangent): degenerate
  double degenerate_sine = 1e-8;
  double give_up_outside = 2.0;  ///< stop iterating once xi is this far outside: `outside`
  /// How closest_faces measures the gap: true, along the faces' continuous normal field
  /// (project_along_normals: the contact force's direction varies continuously from face to
  /// face); false, by the closest point of the faceted surface (project_point, then
  /// project_to_boundary in the dead zones: the direction jumps at the faces' edges).
  bool normal_field = true;
  /// With the normal field: beyond a free edge of the target (the end of a tube), a contactor
  /// whose foot x(xi*) on the face's extension lies within this distance [mm] of the face keeps a
  /// contact point (status `fringe`) of weight taper = 3 t^2 - 2 t^3, t = 1 - distance / band, so
  /// that its force fades smoothly to zero over the lip instead of vanishing as the node crosses
  /// the edge (a jump Newton cannot converge through where the tubes press at the bore's mouth).
  /// Less than the broad phase's search radius (TubePairSystem checks), so that a node leaves the
  /// candidates only after its weight is zero. 0 (the default): no fringe. The robot assembly
  /// uses 0.05 mm (apps/drivers/robot_assembly.hpp). The taper's own variation is not in the
  /// tangent: a ring dragged out of the bore under load (test_tube_pair_dynamics.cpp's drag
  /// case) made the time steps cut without end with it on.
  double free_edge_band = 0.0;
};

/// The result of projecting one point onto one face.
struct Projection {
  ProjectionStatus status = ProjectionStatus::not_converged;
  Eigen::Vector2d xi = Eigen::Vector2d::Zero();     ///< parametric coordinates of the closest point
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< x(xi)
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();    ///< n, unit, the target's contact normal
  Eigen::Vector3d tangent1 = Eigen::Vector3d::Zero();  ///< t_1, unit, along x_{,1}
  Eigen::Vector3d tangent2 = Eigen::Vector3d::Zero();  ///< t_2 = n x t_1
  double gap = 0.0;                                    ///< g = n . (y_s - x(xi)) [mm], > 0 open
  double distance = 0.0;    ///< |y_s - x(xi)| [mm] (= |g| at a converged projection)
  double outside_by = 0.0;  ///< outside_distance(xi) (0: inside)
  int iterations = 0;
  int nodes = 0;               ///< face nodes
  std::array<double, 6> N{};   ///< N_a(xi): the weights of the face nodes in x(xi)
  bool along_normals = false;  ///< from project_along_normals (n the field's, not the face's)
  /// Along the normal field: dn/dy_s, the contact normal's rate as the contactor point moves
  /// relative to the face (n_{,alpha} dxi_alpha / dy_s from the projection's Jacobian [b_1,
  /// b_2, n]), the field's shape operator seen from the contactor: on a bore of radius R about
  /// e_z, -e_theta e_theta^T / R. Zero for the other projections.
  Eigen::Matrix3d normal_rate = Eigen::Matrix3d::Zero();
  /// The contact point's weight in (0, 1]: 1 on the face, less at the `fringe` (the law's
  /// regularisation, eps_N or k_p, is scaled by it).
  double taper = 1.0;
};

/// Projects y_s onto the face (see the file comment). Never throws for a bad geometry: the status
/// says what happened.
Projection project_point(const Eigen::Vector3d& y_s, const Face& face,
                         const ProjectionOptions& options = {});

/// The closest point of the face's boundary (its edges, corners included) to y_s, for a node that
/// projects outside every candidate face: at a convex edge or corner of the faceted target (seen
/// from the contactor) the normals of the neighbouring faces diverge and leave a "dead zone" no
/// face's interior projection covers (Wriggers, ch. 4, on non-smooth node-to-segment geometry).
/// There the closest point of the surface is on the shared edge or corner; the contact normal is
/// taken along the node-to-point direction, signed to the face's open side:
///   n = s r / |r|, g = s |r|, s = sign(n_face . r), r = y_s - x(xi_b),
/// and dg = n . (dy_s - sum N_a(xi_b) dy_a) still holds exactly (r is orthogonal to the edge at an
/// edge minimum; a corner does not move in xi), so gap_gradient applies unchanged.
/// Each edge is minimised by Newton in its parameter t in [0, 1] (with the ends compared), the
/// nearest edge wins. Status `boundary`, or `outside` when that point lies on an edge flagged
/// free_edge (the contactor is beyond the target's free boundary: the tube's end), or `degenerate`.
Projection project_to_boundary(const Eigen::Vector3d& y_s, const Face& face,
                               const ProjectionOptions& options = {});

/// The point y_s projected onto the face along the face's continuous normal field instead of by
/// its closest point: the nodal contact normals n_a (Face::n, the shell's signed directors) are
/// interpolated by the face's shape functions, nbar(xi) = sum_a N_a(xi) n_a, n(xi) = nbar / |nbar|,
/// and (xi*, g) solve the three equations
///   y_s = x(xi) + g n(xi)
/// by Newton on (xi, g) from the face's centre, the Jacobian [x_{,1} + g n_{,1}, x_{,2} + g n_{,2},
/// n] exact (n_{,alpha} = (I - n n^T) nbar_{,alpha} / |nbar|), steps limited to 0.5 in xi.
///
/// Why: the directors are nodal, shared by the faces that meet at a node, so n(xi), x(xi) and
/// hence g and n are continuous across every edge of the surface, where the faceted surface's
/// normal jumps by the kink angle between neighbouring faces (1.6 deg between the curved tri6
/// faces of an 8-around bore). A contact force along the closest point's normal then changes
/// direction whenever a node's nearest face changes, and Newton cycles between the two; along
/// n(xi) it does not. This is the smoothed ("averaged") master-surface normal of node-to-surface
/// contact (Wriggers 2006, on smooth contact discretisations), with the
/// shell's own directors as the nodal normals, so that no neighbour averaging is needed and the
/// normal stays local to the face's nodes. On a flat face whose nodal normals are its normal the
/// result is project_point's.
///
/// The force of a contact point acts along n at the contactor and -N_a n at the face's nodes, as
/// gap_gradient gives it; with g = n . (y_s - x(xi*)) this is also the first-order variation of
/// the gap for motions along n, but for a motion tangent to the face the exact variation picks up
/// the angle between n and the face's own normal (small: the sag of the face over its size), which
/// the Newton tangent leaves out (a linear rate of that order where contact is active). The
/// status, iterations and fields are project_point's (distance = |y_s - x(xi*)| = |g|).
Projection project_along_normals(const Eigen::Vector3d& y_s, const Face& face,
                                 const ProjectionOptions& options = {});

/// An `outside` projection along the normal field whose xi* lies beyond free edges of the face
/// only (by more than tol beyond any edge it counts as crossing), its foot x(xi*) within `band`
/// [mm] of those edges (the nearest point of each edge curve, by Newton): made `fringe`, with
/// taper = 3 t^2 - 2 t^3, t = 1 - distance / band (1 with zero slope at the edge, 0 at the band's
/// end). Returns whether it did; p unchanged otherwise.
bool to_fringe(Projection& p, const Face& face, double band, double tol,
               const ProjectionOptions& options = {});

/// dg/d(surface node positions), from a projection: dg = sum_b coeff[b] n . dy_b with b = 0 the
/// contactor node (coeff 1) and b = 1 .. nodes the face nodes (coeff -N_a).
struct GapGradient {
  int count = 0;                  ///< 1 + face nodes
  std::array<double, 7> coeff{};  ///< c_b
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  /// dg/dy_b (= dg/dx_b at fixed directors).
  Eigen::Vector3d d_position(int b) const { return coeff[static_cast<std::size_t>(b)] * normal; }
};
GapGradient gap_gradient(const Projection& p);

/// The projection's first variation and the gap's second, at a converged `inside` projection
/// (Wriggers 2006, ch. 4, the linearisation of the closest-point projection; Laursen,
/// Computational Contact and Impact Mechanics, 2002, ch. 5). Columns 3 b + d: component d of
/// surface point y_b, b = 0 the contactor, 1 .. nodes the face's nodes. With a_alpha = x_{,alpha},
/// the metric m = [a_alpha . a_beta], kappa_alpha beta = n . x_{,alpha beta} and, since r = g n at
/// the solution, H = m - g kappa (the projection's Hessian), the linearised tangency conditions
/// give
///   H dxi = A (dy_s - sum_a N_a dy_a) + g [sum_a N_{a,alpha} n . dy_a]_alpha,   A = [a_1, a_2]^T,
/// and from n . a_alpha = 0, |n| = 1 with the total da_alpha = sum_a N_{a,alpha} dy_a +
/// x_{,alpha beta} dxi^beta:
///   dn = -a^alpha (sum_a N_{a,alpha} n . dy_a + kappa_alpha beta dxi^beta),  a^alpha = m^{alpha
///   beta} a_beta.
/// The gap's Hessian follows from dg/dy_b = c_b n (c_0 = 1, c_a = -N_a(xi*)):
///   d2g / dy_b dy_c = n (dc_b/dy_c) + c_b dn/dy_c,   dc_a/dy_c = -N_{a,beta} dxi^beta/dy_c,
/// symmetric. For `boundary` projections (an edge or a corner of the faceted target) and for
/// project_along_normals' nothing is returned (valid false): their normal follows the node-to-point
/// direction and is left out of the tangents (docs/contact.md).
struct GapSecondVariation {
  bool valid = false;
  int count = 0;                                                                ///< 1 + face nodes
  Eigen::Matrix<double, 2, 21> dxi = Eigen::Matrix<double, 2, 21>::Zero();      ///< dxi / dy
  Eigen::Matrix<double, 3, 21> dnormal = Eigen::Matrix<double, 3, 21>::Zero();  ///< dn / dy
  Eigen::Matrix<double, 21, 21> hessian = Eigen::Matrix<double, 21, 21>::Zero();  ///< d2g / dy2
};
GapSecondVariation gap_second_variation(const Projection& p, const Face& face);

/// The contact state of one contactor node: the best of its candidate faces.
struct NodeContact {
  int node = -1;
  /// The face of `projection`: the candidate with an inside projection of least distance; if no
  /// candidate projects inside, the candidate whose boundary (project_to_boundary, on interior
  /// edges only) is nearest (status `boundary`); failing that, the least outside_by among the
  /// converged ones (status `outside`), for diagnosis only. -1 if every candidate was degenerate or
  /// not converged.
  int face = -1;
  Projection projection;
  int candidates = 0;     ///< candidate faces examined
  int degenerate = 0;     ///< of which degenerate
  int not_converged = 0;  ///< of which not converged
  /// Whether the node has a usable contact point (inside a face, on an interior edge/corner, or
  /// at the fringe beyond a free edge).
  bool found() const {
    return face >= 0 && (projection.status == ProjectionStatus::inside ||
                         projection.status == ProjectionStatus::boundary ||
                         projection.status == ProjectionStatus::fringe);
  }
};

/// The narrow phase over a broad phase's candidate list (sorted by node, as BroadPhase and
/// brute_force_candidates give it): one NodeContact per node that has candidates, in node order.
/// Nodes with candidates but no contact point are returned too (found() false): the node is off the
/// target's free boundary (or every candidate failed); the coupling leaves them inactive.
std::vector<NodeContact> closest_faces(const ContactSurface& contactor,
                                       const ContactSurface& target,
                                       const std::vector<CandidatePair>& pairs,
                                       const ProjectionOptions& options = {});

}  // namespace ctrfe::contact
