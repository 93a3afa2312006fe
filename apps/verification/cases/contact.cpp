// SPDX-License-Identifier: MIT
/// @file contact.cpp
/// Tube-tube contact (contact/, docs/contact.md) against beam theory and against a second
/// method: two nested tubes, one pre-curved, clamped at a common base, settling to the stiffness-
/// weighted curvature without penetration (the problem of apps/verification/tube_pair_setup.hpp,
/// which the tests in tests/contact/test_tube_pair.cpp solve too); and the FCL broad phase's
/// candidate pairs against the brute-force search on robot C's meshes; contact in the dynamics (eq.
/// (14) damping and Coulomb friction at a prescribed velocity, a free collision, a dragged tube).

#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/verification/cases/contact_cases.hpp"
#include "apps/verification/mesh_label.hpp"
#include "apps/verification/tube_pair_dynamic_cases.hpp"
#include "apps/verification/tube_pair_setup.hpp"
#include "contact/broad_phase.hpp"
#include "contact/contact_surface.hpp"

namespace ctrfe::verification {

namespace {

std::string thousands(std::size_t n) {
  const std::string label = dof_label(n);  // "4,880 DOF"
  return label.substr(0, label.size() - 4);
}

}  // namespace

/// A straight tube and a pre-curved one (radius bend_radius, default 150 mm), nested, both clamped
/// at the base (verification::solve_bent_pair: outer mid radius 1.22, wall 0.22; inner wall 0.2,
/// its outside `clearance` (default 0.005 mm) below the faceted bore's flats; inner length 40 mm,
/// outer 42.5; MITC4, E 50,000, nu 0.3; frictionless contact by the constraint function method with
/// the local multipliers, eps_N (default 1e-5 N mm); the curved tube released from the straight
/// state in load_steps (default 2) steps). curved = "outer" or "inner" picks the pre-curved tube;
/// symmetric = 1 adds the swapped pass (the bore's nodes against the inner tube's faces).
/// meshes: cells around (16: the set-up's clearance and ring placement are made for it). Rows:
/// - the inner tube's curvature over its middle half (Kasa circle through the ring centroids)
///   against beam theory's (EI_o k_o + EI_i k_i) / (EI_o + EI_i), I of the annulus; the tolerance
///   per mesh; the source states the Newton iterations per load step;
/// - the smallest gap over the contact nodes, |min g| / inner wall <= penetration_tolerance
///   (default 1e-3): no penetration (g < 0) and the contact closed (g lambda = eps_N, so
///   min g ~ eps_N / max lambda);
/// - the inner nodes off the clamped base ring without a contact point: none.
std::vector<Row> tube_pair_curvature(const CaseInput& in) {
  const std::string curved = in.string("curved", "outer");
  if (curved != "outer" && curved != "inner")
    throw std::invalid_argument("curved must be \"outer\" or \"inner\" (got \"" + curved + "\")");
  verification::BentPairSpec spec;
  spec.outer_curved = curved == "outer";
  spec.length = in.number("length", spec.length);
  spec.bend_radius = in.number("bend_radius", spec.bend_radius);
  spec.clearance = in.number("clearance", spec.clearance);
  spec.eps_N = in.number("eps_N", spec.eps_N);
  spec.load_steps = int(in.number("load_steps", spec.load_steps));
  spec.symmetric = in.number("symmetric", 0.0) != 0.0;
  const double penetration_tolerance = in.number("penetration_tolerance", 1e-3);
  std::vector<Row> rows;
  for (std::size_t i = 0; i < in.meshes.size(); ++i) {
    spec.n_circ = in.meshes[i];
    const verification::BentPairResult r = verification::solve_bent_pair(spec);
    const contact::TubePairStaticReport& rep = r.report;
    if (!rep.converged)
      throw std::runtime_error("tube_pair_curvature " + std::to_string(spec.n_circ) +
                               " around: Newton did not converge: " + rep.message);
    const std::string mesh =
        with_dofs(std::to_string(spec.n_circ) + " around x " + std::to_string(r.outer_along) +
                      " / " + std::to_string(r.inner_along) + " along (outer / inner)",
                  r.dofs);
    std::string per_step;
    for (int it : rep.iterations_per_step)
      per_step += (per_step.empty() ? "" : ", ") + std::to_string(it);
    const std::string newton = "Newton " + std::to_string(rep.iterations) + " iterations (" +
                               per_step + "), " + std::to_string(rep.cuts) + " cuts";
    rows.push_back(compare(in.label, in.element, mesh,
                           "curvature of the inner tube's middle half [1/mm]", r.kappa_measured,
                           r.kappa_beam, in.tolerances[i],
                           "beam theory, stiffness-weighted curvature (EI_o k_o + EI_i k_i) / "
                           "(EI_o + EI_i); DESIGN.md 7 / issue 5; " +
                               newton));
    char bound[160];
    std::snprintf(bound, sizeof bound,
                  "no penetration, contact closed: g lambda = eps_N = %g, max lambda %.3g N "
                  "(Bathe & Bouzinov 1997)",
                  spec.eps_N, rep.contact.max_lambda);
    rows.push_back(compare_to_zero(
        in.label, in.element, mesh, "smallest gap min g [mm] (< 0: penetration), / inner wall",
        rep.contact.min_gap, r.inner_wall, penetration_tolerance, bound));
    rows.push_back(compare_to_zero(in.label, in.element, mesh,
                                   "inner nodes off the base ring without a contact point",
                                   double(r.lost_off_base), 1.0, 0.0,
                                   "every overlap node inside the bore has a face (outer tube "
                                   "2.5 mm longer)"));
  }
  return rows;
}

namespace {

/// The inner tube's surface points moved rigidly by (dx, dy, 0) from the mesh's placement.
void place_inner(contact::ContactSurface& surface, const mesh::ShellMesh& inner, double dx,
                 double dy) {
  exec::View<double**> x("x", inner.nodes(), 3), v("v", inner.nodes(), 3);
  for (std::size_t n = 0; n < inner.nodes(); ++n)
    for (std::size_t c = 0; c < 3; ++c) {
      x(n, c) = inner.x(n, c) + (c == 0 ? dx : c == 1 ? dy : 0.0);
      v(n, c) = inner.director(n, c);
    }
  surface.update(x, v);
}

/// Pairs in one sorted list and not in the other, both ways.
std::size_t symmetric_difference(const std::vector<contact::CandidatePair>& a,
                                 const std::vector<contact::CandidatePair>& b) {
  std::vector<contact::CandidatePair> d;
  std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(d));
  return d.size();
}

}  // namespace

/// The broad phase (contact::BroadPhase: FCL 0.7 dynamic AABB trees, one sphere per contactor node,
/// one box per target face, the exact candidate predicate on FCL's overlaps) against the brute-
/// force test of every (node, face) pair with the same predicate, on robot C's nested tubes
/// (verification::robot_c_meshes: outer 1.22 / 0.22 on a 150 mm arc of radius 93, inner 0.875 /
/// 0.44 with 18 mm straight before the same arc, radial clearance 0.015 mm), inner outside against
/// the outer bore, search radius 0.1 mm and face margin 0.01 mm (TubePairSystem's defaults).
/// meshes: cells around, along_per_around (default 7.5 for mitc4: 16 x 120, the paper-sized pair; 5
/// for mitc6) gives the arc's cells. Rows per mesh: at the meshes' placement (the trees built), and
/// after moving the inner tube by (shift, shift / 2, 0) (default shift 0.01 mm; update(): objects
/// moved, trees refitted), the pairs in one list and not in the other, over the brute-force count.
/// Both searches apply one predicate to the same doubles, so the lists must be equal: a tolerance
/// below 1 / pairs means none may differ.
std::vector<Row> contact_broad_phase(const CaseInput& in) {
  const mesh::ElementType type =
      in.element == "mitc6" ? mesh::ElementType::tri6 : mesh::ElementType::quad4;
  const double per_around = in.number("along_per_around", in.element == "mitc6" ? 5.0 : 7.5);
  const double shift = in.number("shift", 0.01);
  const contact::BroadPhaseOptions options{.search_radius = in.number("search_radius", 0.1),
                                           .face_margin = in.number("face_margin", 0.01)};
  const std::string source =
      "brute force: every (node, face) pair, the same predicate (docs/contact.md)";
  std::vector<Row> rows;
  for (std::size_t i = 0; i < in.meshes.size(); ++i) {
    const int around = in.meshes[i], along = std::max(1, int(per_around * around + 0.5));
    const verification::RobotPairMeshes m = verification::robot_c_meshes(type, around, along);
    contact::TubePairSurfaces surfaces(m.outer, m.inner, false);
    contact::BroadPhase fcl(surfaces.inner_outside, surfaces.outer_bore, options);
    const std::string mesh_base = std::to_string(around) + " around x " + std::to_string(along) +
                                  " along the arc (outer " +
                                  thousands(surfaces.outer_bore.faces()) + " faces, inner " +
                                  thousands(surfaces.inner_outside.nodes()) + " nodes)";
    for (int moved = 0; moved < 2; ++moved) {
      if (moved) {
        place_inner(surfaces.inner_outside, m.inner, shift, shift / 2);
        fcl.update();
      }
      const std::vector<contact::CandidatePair> brute =
          contact::brute_force_candidates(surfaces.inner_outside, surfaces.outer_bore, options);
      const std::size_t differ = symmetric_difference(fcl.candidate_pairs(), brute);
      rows.push_back(compare_to_zero(
          in.label, in.element,
          mesh_base + ", " + thousands(brute.size()) + " pairs" +
              (moved ? ", inner moved (refit)" : ", built"),
          "FCL broad phase pairs == brute-force pairs: pairs in one list only / brute-force pairs",
          double(differ), double(std::max<std::size_t>(brute.size(), 1)), in.tolerances[i],
          source));
    }
  }
  return rows;
}

/// Contact in the dynamics (apps/verification/tube_pair_dynamic_cases.hpp,
/// contact::TubePairDynamics) on the straight pair of 8 around (meshes: cells around). check =
/// "dissipation", "collision" or "friction"; one tolerance per mesh, applied to every row of the
/// check:
/// - dissipation: the dissipative forces on the inner and on the outer tube at a prescribed
///   relative velocity V against eq. (14) + Coulomb's law summed over the contact points (relative
///   difference), and the damping tangent against central differences of the force;
/// - collision: a free-free collision, undamped and damped (c_N = c_T = damping per unit area,
/// default 1e-4 N s/mm^3):
///   the total linear momentum's largest drift / |P0| (conserved: the contact forces are
///   internal), the smallest gap's penetration / clearance (none), the damped run's relative
///   velocity afterwards / v0 (inelastic) and its energy lost against the damping's work;
/// - friction: an inner tube dragged against friction mu: the base pull R_z against mu N at the
///   worst sliding step.
std::vector<Row> contact_dynamics(const CaseInput& in) {
  const std::string check = in.string("check", "dissipation");
  if (check != "dissipation" && check != "collision" && check != "friction")
    throw std::invalid_argument(
        "check must be \"dissipation\", \"collision\" or \"friction\" (got \"" + check + "\")");
  std::vector<Row> rows;
  for (std::size_t i = 0; i < in.meshes.size(); ++i) {
    const int around = in.meshes[i];
    const double tol = in.tolerances[i];
    const std::string mesh = std::to_string(around) + " around, straight pair";
    if (check == "dissipation") {
      verification::DissipationSpec spec;
      spec.n_circ = around;
      const verification::DissipationResult r = verification::check_dissipation(spec);
      const std::string source =
          std::to_string(r.found) + " contact points (" + std::to_string(r.damped) +
          " damped): eq. (14) F = A (c_N v_N + c_T v_T) + mu lambda v_T / |v_T|_eps";
      rows.push_back(
          compare_to_zero(in.label, in.element, mesh,
                          "dissipative force on the inner tube - eq. (14) + Coulomb, / |F|",
                          (r.on_inner - r.expected).norm(), r.expected.norm(), tol, source));
      rows.push_back(
          compare_to_zero(in.label, in.element, mesh,
                          "dissipative force on the outer tube + eq. (14) + Coulomb, / |F|",
                          (r.on_outer + r.expected).norm(), r.expected.norm(), tol,
                          "the target faces get -F (weights sum to -1)"));
      rows.push_back(compare_to_zero(
          in.label, in.element, mesh, "damping tangent C x - central difference of d(v), / |C x|",
          r.tangent_error, 1.0, tol, "finite differences, h = 1e-6 |V|"));
    } else if (check == "collision") {
      verification::CollisionSpec spec;
      spec.n_circ = around;
      const verification::CollisionResult elastic = verification::free_collision(spec);
      spec.damping = in.number("damping", 1e-4);
      const verification::CollisionResult damped = verification::free_collision(spec);
      for (const verification::CollisionResult* c : {&elastic, &damped}) {
        if (!c->report.completed)
          throw std::runtime_error("contact_dynamics collision: " + c->report.message);
        const std::string run = c == &elastic ? "undamped" : "damped";
        rows.push_back(compare_to_zero(
            in.label, in.element, mesh, "linear momentum drift |P - P0| / |P0|, " + run,
            c->max_momentum_error, 1.0, tol, "conservation of momentum (internal contact forces)"));
        rows.push_back(compare_to_zero(in.label, in.element, mesh,
                                       "penetration max(0, -min g) / clearance, " + run,
                                       std::max(0.0, -c->min_gap), spec.clearance, tol,
                                       "the constraint function admits only g > 0"));
      }
      rows.push_back(compare_to_zero(
          in.label, in.element, mesh, "relative velocity after the damped collision / v0",
          damped.relative_velocity_end, spec.v0, in.number("inelastic_tolerance", 0.05),
          "inelastic: the tubes move together (undamped: " +
              std::to_string(elastic.relative_velocity_end / spec.v0) + " v0)"));
      rows.push_back(compare(in.label, in.element, mesh,
                             "energy lost in the damped collision [N mm]",
                             damped.energy0 - damped.energy_end, damped.damping_work,
                             in.number("energy_tolerance", 1e-2),
                             "the damping's work (energy balance KE + U + barrier)"));
    } else {
      verification::DragSpec spec;
      spec.n_circ = around;
      spec.friction = in.number("friction", spec.friction);
      const verification::DragResult r = verification::drag_against_friction(spec);
      if (!r.report.completed || r.sliding.empty())
        throw std::runtime_error("contact_dynamics friction: " + r.report.message);
      const verification::DragSample* worst = &r.sliding.front();
      for (const verification::DragSample& s : r.sliding)
        if (std::abs(s.base_pull / s.normal_force - spec.friction) >
            std::abs(worst->base_pull / worst->normal_force - spec.friction))
          worst = &s;
      char source[160];
      std::snprintf(source, sizeof source,
                    "Coulomb sliding resistance mu N (mu %.2f, N %.4f N at t = %.2f s, worst of "
                    "%zu steps)",
                    spec.friction, worst->normal_force, worst->time, r.sliding.size());
      rows.push_back(compare(in.label, in.element, mesh, "base pull R_z while sliding [N]",
                             worst->base_pull, spec.friction * worst->normal_force, tol, source));
    }
  }
  return rows;
}

}  // namespace ctrfe::verification
