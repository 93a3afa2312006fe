// SPDX-License-Identifier: MIT
// Contact mechanics of two nested MITC4 tubes (docs/contact.md): frictionless axial sliding (no
// axial resistance, no work done by the contact) and a contact patch test (uniform multipliers
// under a uniform internal pressure, in equilibrium with the load). Small meshes of 8 around
// (apps/verification/tube_pair_setup.hpp, straight_pair_meshes).
//
// Mesh set-up common to both: a straight outer tube (12.5 mm, 10 rings of elements of 1.25 mm)
// with its rings turned by -pi/8, so that its bore's flats are centred at phi = k pi/4; a straight
// inner tube (10 mm, 8 rings of 1.25 mm) with its nodes at phi = k pi/4 (facing the flats' centres:
// no inner node on a longitudinal edge between two faces, where the face and its normal flip),
// its base shifted along the axis so that every inner node, base ring included, lies strictly
// inside the outer tube's length. The inner tube's outside is `clearance` inside the flats.
//  - Patch test: shift 1.25 mm, rings coincident: every inner node sits on a circumferential edge
//    between two coplanar faces of one sector (a harmless tie: both give the same gap, normal and
//    weights), so each node loads the outer tube alike (uniform along).
//  - Sliding: shift 1.65 mm, so that over the slide (d <= 0.5 mm) no inner node crosses a
//    circumferential edge of the bent outer tube, where the faces' tilt, and so the axial component
//    of the normal, jumps (with coincident rings at d = 0 the first sample sat on that jump:
//    R_z(0) off its trend by 2e-4 N, a 1e-3 U error in the trapezoid rule for int R_z dd).

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "apps/verification/tube_pair_setup.hpp"
#include "contact/tube_pair_static.hpp"
#include "contact/tube_pair_system.hpp"
#include "core/mesh/faceting.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "kernels/shell/shell_system.hpp"

namespace ctrfe::contact {

using namespace ctrfe::verification;  // the set-ups of apps/verification/tube_pair_*
namespace {

using kernels::ShellSystem;
using Vec3 = Eigen::Vector3d;
using Vector = TubePairSystem::Vector;
constexpr double kPi = std::numbers::pi;
const kernels::mitc4::Material kNitinol{50000.0, 0.3};

constexpr int kCirc = 8;
constexpr double kRo = 1.22, kTo = 0.22, kTi = 0.2;
constexpr double kLo = 12.5, kLi = 10.0, kDs = 1.25;

struct Pair {
  mesh::ShellMesh mo, mi;
  ShellSystem so, si;
  double ri;
  /// shift: the inner tube's base along the axis [mm] (apps/verification/tube_pair_setup.hpp,
  /// straight_pair_meshes).
  Pair(double clearance, double shift) : Pair(straight_pair_meshes(clearance, shift, kCirc)) {}
  explicit Pair(StraightPairMeshes m)
      : mo(std::move(m.outer)),
        mi(std::move(m.inner)),
        so(mo.x, mo.director, mo.thickness, mo.connectivity, kNitinol),
        si(mi.x, mi.director, mi.thickness, mi.connectivity, kNitinol),
        ri(m.inner_mid_radius) {}
  const std::vector<int>& inner_base() const { return mi.node_sets.at("base"); }
};

TubePairOptions pair_options() {
  TubePairOptions o;
  o.eps_N = 1e-5;
  o.broad.search_radius = 0.1;
  return o;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The barrier potential -eps_N sum log g_i over the found contactor nodes (the contact's stored
/// energy under the local multipliers lambda = eps_N / g).
double barrier_potential(const TubePairSystem& pair) {
  double phi = 0.0;
  for (const ContactPoint& p : pair.contacts())
    if (p.found && p.gap > 0.0) phi -= pair.options().eps_N * std::log(p.gap);
  return phi;
}

// 1. Frictionless axial sliding. Both bases clamped (all DOFs); a lateral dead load F (+x) on the
// inner tube's tip ring pushes its tip against the bore (the clearance closes at F ~ 0.45 N, the
// rest goes into contact near the tip). Then the inner tube's clamped base ring is moved along the
// axis by d = 0.5 mm in 4 solves (prescribe: move_node on the base ring), with F held. The contact
// law is frictionless (TubePairSystem has no tangential force), so:
//  - the axial base reaction R_z of the inner tube balances only the axial components of the
//    contact forces, R_z = -sum_i lambda_i n_i,z (axial equilibrium of the inner tube, to the
//    residual), and n_z comes from the tilt of the bore faces: the outer cantilever's slope under
//    the contact force, at most theta_o = N L_o^2 / (2 E I_o) (N the multipliers' sum), plus the
//    faces' warping (bilinear faces of a bent tube, of the same order). Asserted:
//    |R_z| / N <= 2 theta_o + 1e-6 (the residual's share), 0.28 % here, and the measured
//    |R_z| <= sum_i lambda_i |n_i,z| + residual;
//  - the contact does no work: the strain energy changes only by the work of the dead load F
//    (its point moves laterally as the contact point moves along the outer tube), and of the
//    barrier: Delta(U_o + U_i) + Delta Phi = F . Delta u_tip + int R_z dd (R_z ~ 0), where
//    Phi = -eps_N sum log g_i. Asserted to 1e-4 of U (the residual's work ~1e-8 F d; the
//    trapezoid rule on int R_z dd, R_z ~ 1e-3 N varying by ~5e-5 N per step of 0.125 mm: < 1e-6
//    N mm, 1e-4 U). The strain energy itself does not stay constant in this finite set-up: the
//    contact point moves away from the outer tube's clamp by d, and the outer cantilever's energy
//    grows like a^3 (3 d / a ~ 13 % for the outer at d = 0.5): Delta U / U is printed (6.6 %).
// Contact by the closest point (ProjectionOptions::normal_field false).
// The mu N friction case is tests/contact/test_tube_pair_dynamics.cpp's (friction acts on the
// relative velocity: it needs the dynamics).
TEST(TubeContactMechanics, FrictionlessAxialSlidingHasNoAxialResistance) {
  const auto t0 = std::chrono::steady_clock::now();
  constexpr double kClearance = 0.005, kForce = 2.0, kSlide = 0.5;
  constexpr int kSlides = 4;
  Pair p(kClearance, 1.65);
  for (int n : p.mo.node_sets.at("base"))
    for (std::size_t d = 0; d < 5; ++d) p.so.fix(5 * static_cast<std::size_t>(n) + d);
  for (int n : p.inner_base())
    for (std::size_t d = 0; d < 5; ++d) p.si.fix(5 * static_cast<std::size_t>(n) + d);
  // The closest-point gap: its contact force is the gradient of the barrier potential Phi, which
  // the energy balance below needs. (The normal field's force, along the interpolated directors,
  // is not a potential force: its balance misses by up to 1.6e-4 U here, against 4.9e-7 U, of the
  // order of the angle between the field and the faces' normals.)
  TubePairOptions faceted = pair_options();
  faceted.projection.normal_field = false;
  TubePairSystem pair(p.so, p.mo, p.si, p.mi, faceted);
  const std::size_t off = pair.inner_offset();
  const std::vector<int>& tip = p.mi.node_sets.at("distal");
  auto load = [&](double mu, const Vector& f) {
    for (std::size_t k = 0; k < f.size(); ++k) f(k) = 0.0;
    for (int n : tip)
      f(off + 5 * static_cast<std::size_t>(n)) = mu * kForce / static_cast<double>(tip.size());
  };
  TubePairStaticOptions opt;
  opt.load_steps = 2;
  opt.max_iterations = 80;
  opt.force_scale = kForce;
  TubePairStaticReport rep = solve_tube_pair_static(pair, load, {}, opt);
  ASSERT_TRUE(rep.converged) << rep.message;
  std::printf("  lateral load F = %.2f N: Newton %ld (steps %d, cuts %d), N = %.4f N\n", kForce,
              rep.iterations, rep.load_steps, rep.cuts, rep.contact.total_lambda);

  const double Io = kPi * kRo * kTo * (kRo * kRo + kTo * kTo / 4);
  struct Sample {
    double d, U, Phi, W, Rz, N, sum_lnz, pen, max_lambda;
  };
  std::vector<Sample> samples;
  Vector fi("fi", p.si.dofs());
  auto sample = [&](double d) {
    Sample s{};
    s.d = d;
    s.U = p.so.evaluate(false) + p.si.evaluate(false);
    p.si.internal_force(fi);
    for (int n : p.inner_base()) s.Rz += fi(5 * static_cast<std::size_t>(n) + 2);
    pair.evaluate(false);
    s.Phi = barrier_potential(pair);
    for (int n : tip)
      s.W += kForce / static_cast<double>(tip.size()) *
             (p.si.position(n) - p.si.reference_position(n)).x();
    for (const ContactPoint& c : pair.contacts())
      if (c.found) {
        s.N += c.lambda;
        s.sum_lnz += c.lambda * std::abs(c.normal.z());
      }
    const ContactSummary sum = pair.summary(0.0);
    s.pen = sum.max_penetration;
    s.max_lambda = sum.max_lambda;
    samples.push_back(s);
  };
  sample(0.0);
  opt.load_steps = 1;
  for (int k = 1; k <= kSlides; ++k) {
    const double d0 = kSlide * (k - 1) / kSlides, d1 = kSlide * k / kSlides;
    auto prescribe = [&](double mu) {
      const Vec3 shift(0.0, 0.0, d0 + mu * (d1 - d0));
      for (int n : p.inner_base())
        p.si.move_node(static_cast<std::size_t>(n), Eigen::Matrix3d::Identity(), Vec3::Zero(),
                       shift);
    };
    auto hold = [&](double, const Vector& f) { load(1.0, f); };
    rep = solve_tube_pair_static(pair, hold, prescribe, opt);
    ASSERT_TRUE(rep.converged) << "slide " << k << ": " << rep.message;
    std::printf("  slide to d = %.3f mm: Newton %ld (steps %d, cuts %d), min gap %.3e mm\n", d1,
                rep.iterations, rep.load_steps, rep.cuts, rep.contact.min_gap);
    sample(d1);
  }
  const double theta_o = samples.back().N * kLo * kLo / (2 * kNitinol.youngs_modulus * Io);
  const double ratio_tol = 2.0 * theta_o + 1e-6;
  const Sample& s0 = samples.front();
  double W_R = 0.0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const Sample& s = samples[k];
    if (k > 0) W_R += 0.5 * (s.Rz + samples[k - 1].Rz) * (s.d - samples[k - 1].d);
    const double balance = (s.U - s0.U) + (s.Phi - s0.Phi) - (s.W - s0.W) - W_R;
    std::printf(
        "  d = %.3f: U = %.6e N mm, Phi = %.4e, F.u_tip = %.6e, R_z = %+.3e N, N = %.4f N, "
        "R_z/N = %+.2e (tol %.2e), sum lambda|n_z| = %.3e, max lambda %.4f, penetration %.1e, "
        "energy balance %+.2e (rel. U %+.2e), Delta U / U %+.3e\n",
        s.d, s.U, s.Phi, s.W, s.Rz, s.N, s.Rz / s.N, ratio_tol, s.sum_lnz, s.max_lambda, s.pen,
        balance, balance / s0.U, (s.U - s0.U) / s0.U);
    EXPECT_LE(std::abs(s.Rz) / s.N, ratio_tol) << "d = " << s.d;
    EXPECT_LE(std::abs(s.Rz), s.sum_lnz + 1e-6 * kForce) << "d = " << s.d;
    EXPECT_LE(std::abs(balance), 1e-4 * s0.U) << "d = " << s.d;
    EXPECT_LE(s.pen, 1e-3 * kTi) << "d = " << s.d;
    EXPECT_GT(s.N, 0.25 * kForce);
  }
  std::printf("  %.2f s\n", seconds_since(t0));
}

// 2. Contact patch test. The inner tube is pressed outward by a uniform internal pressure p, as
// dead nodal radial forces p * (chord 2 r_i sin(pi/8)) * (axial length per node, half at the end
// rings) along each node's reference director. The outer base is clamped; the inner base ring
// has u_z fixed and, against the twist (frictionless contact on the flats' centres resists it only
// to second order), u_y at its node on phi = 0 and u_x at phi = pi/2 (no reaction: the load has
// no twist); its rotations and radial translations are free. By symmetry the multipliers are
// uniform around each ring; along the tube they are uniform away from the ends (both tubes'
// shell bending boundary layers, decay length sqrt(r t) / (3 (1 - nu^2))^(1/4) ~ 0.4 mm, which
// these 1.25 mm elements smear over about one element): the coefficient of variation over the rings
// at s in [2.5, 7.5] mm of the inner tube (2.5 mm and more from its ends, 3.75 mm from the outer
// tube's) is asserted < 1 % (measured 9.8e-4).
// Equilibrium of the inner tube, radially at every node (n the bore's normal, inward):
// (f_int - f_ext)_i . e_r = lambda_i n_i . e_r, summed: sum_i lambda_i (-n_i . e_r) + sum_i
// f_int,i . e_r = P (the applied total), to the Newton residual (||r|| <= 1e-8 P: asserted to
// 1e-6 P for the sum over 72 nodes; measured 2e-12 P). The contact takes a third of P (the inner
// tube's hoop stiffness the rest), so the multipliers' sum is not P itself.
TEST(TubeContactMechanics, PatchTestUniformPressureGivesUniformMultipliers) {
  const auto t0 = std::chrono::steady_clock::now();
  constexpr double kClearance = 0.001;
  Pair p(kClearance, 1.25);
  // Pressure to close the clearance (thin ring: u = p r^2 / (E t)), then three times that.
  const double p_close = kNitinol.youngs_modulus * kTi * kClearance / (p.ri * p.ri);
  const double pressure = 3.0 * p_close;
  for (int n : p.mo.node_sets.at("base"))
    for (std::size_t d = 0; d < 5; ++d) p.so.fix(5 * static_cast<std::size_t>(n) + d);
  for (int n : p.inner_base()) {
    const auto b = 5 * static_cast<std::size_t>(n);
    p.si.fix(b + 2);
    const double phi = p.mi.angle(n);
    if (std::abs(phi) < 1e-9) p.si.fix(b + 1);
    if (std::abs(phi - kPi / 2) < 1e-9) p.si.fix(b + 0);
  }
  TubePairSystem pair(p.so, p.mo, p.si, p.mi, pair_options());
  const std::size_t off = pair.inner_offset();
  const double chord = 2.0 * p.ri * std::sin(kPi / kCirc);
  const int rings = static_cast<int>(std::lround(kLi / kDs)) + 1;
  Vector f1("f1", pair.dofs());
  double P = 0.0;
  for (std::size_t n = 0; n < p.si.nodes(); ++n) {
    const int ring = static_cast<int>(n) / kCirc;
    const double dz = (ring == 0 || ring == rings - 1) ? kDs / 2 : kDs;
    const double f = pressure * chord * dz;
    for (std::size_t k = 0; k < 3; ++k) f1(off + 5 * n + k) = f * p.mi.director(n, k);
    P += f;
  }
  auto load = [&](double mu, const Vector& f) {
    for (std::size_t k = 0; k < f.size(); ++k) f(k) = mu * f1(k);
  };
  TubePairStaticOptions opt;
  opt.load_steps = 2;
  opt.max_iterations = 80;
  const TubePairStaticReport rep = solve_tube_pair_static(pair, load, {}, opt);
  ASSERT_TRUE(rep.converged) << rep.message;
  std::printf(
      "  p = %.3f MPa (closing %.3f), P = %.4f N: Newton %ld (steps %d, cuts %d), found %d, min "
      "gap %.3e mm, penetration %.1e\n",
      pressure, p_close, P, rep.iterations, rep.load_steps, rep.cuts, rep.contact.found,
      rep.contact.min_gap, rep.contact.max_penetration);

  pair.evaluate(false);
  Vector fi("fi", p.si.dofs());
  p.si.internal_force(fi);
  double contact_radial = 0.0, internal_radial = 0.0, sum_lambda = 0.0;
  double mean = 0.0, sq = 0.0, lo = INFINITY, hi = 0.0;
  int count = 0;
  for (std::size_t n = 0; n < p.si.nodes(); ++n) {
    Vec3 er(p.mi.director(n, 0), p.mi.director(n, 1), 0.0);
    er.normalize();
    const ContactPoint& c = pair.contacts()[n];
    // The inner base ring's u_z and two tangential DOFs are fixed: their reactions are not
    // radial; the radial balance holds at every node.
    internal_radial += er.dot(Vec3(fi(5 * n), fi(5 * n + 1), fi(5 * n + 2)));
    if (c.found) {
      // Contact force on the contactor node: lambda n (r = f_int - f_ext - lambda G^T, G's
      // contactor block n), n pointing from the bore to the inner tube (inward).
      contact_radial -= c.lambda * c.normal.dot(er);
      sum_lambda += c.lambda;
    }
    const double s = p.mi.arc_length(n);
    if (s >= 2.5 - 1e-9 && s <= 7.5 + 1e-9) {
      EXPECT_TRUE(c.found) << "node " << n;
      mean += c.lambda;
      sq += c.lambda * c.lambda;
      lo = std::min(lo, c.lambda);
      hi = std::max(hi, c.lambda);
      ++count;
    }
  }
  mean /= count;
  // Around each middle ring: the 8-fold symmetry of load, meshes and supports (the base ring's
  // two tangential fixes carry no reaction) makes the ring's multipliers equal up to the Newton
  // residual's effect (dlambda = k dg, k = lambda / g ~ 1e7 N/mm: 1e-8 of the load scale in r
  // maps to ~1e-5 relative; measured 7e-10); asserted: spread (max - min) / mean < 1e-4 per ring.
  double ring_spread = 0.0;
  for (int k = 0; k < rings; ++k) {
    const double s = p.mi.arc_length(static_cast<std::size_t>(k * kCirc));
    if (s < 2.5 - 1e-9 || s > 7.5 + 1e-9) continue;
    double rlo = INFINITY, rhi = 0.0;
    for (int j = 0; j < kCirc; ++j) {
      const double l = pair.contacts()[static_cast<std::size_t>(k * kCirc + j)].lambda;
      rlo = std::min(rlo, l);
      rhi = std::max(rhi, l);
    }
    ring_spread = std::max(ring_spread, (rhi - rlo) / mean);
  }
  std::printf("  largest spread around a middle ring (max - min) / mean = %.2e\n", ring_spread);
  EXPECT_LT(ring_spread, 1e-4);
  const double cv = std::sqrt(std::max(0.0, sq / count - mean * mean)) / mean;
  const double balance = internal_radial + contact_radial - P;
  std::printf(
      "  middle rings (s in [2.5, 7.5]): %d nodes, mean lambda %.5f N, min %.5f, max %.5f, CV "
      "%.2e; sum lambda %.4f N, radial: contact %.4f N + inner hoop %.4f N vs P %.4f N, "
      "imbalance %+.2e N (rel %+.2e); contact share %.3f; %.2f s\n",
      count, mean, lo, hi, cv, sum_lambda, contact_radial, internal_radial, P, balance, balance / P,
      contact_radial / P, seconds_since(t0));
  EXPECT_LT(cv, 1e-2);
  EXPECT_LE(std::abs(balance), 1e-6 * P);
  EXPECT_LE(rep.contact.max_penetration, 1e-3 * kTi);
  EXPECT_GT(contact_radial, 0.1 * P);
}

// 3. A failed solve names the contact state: the sliding test's lateral load with two Newton
// iterations and no cuts allowed cannot converge; the report's message gives the iterate's
// largest |w| and least gap node by node (TubePairSystem's describe: tube, node, face, gap,
// lambda, status), beside the residual history.
TEST(TubeContactMechanics, FailedStaticSolveNamesTheContactState) {
  Pair p(0.005, 1.65);
  clamp_base(p.so, p.mo);
  clamp_base(p.si, p.mi);
  TubePairSystem pair(p.so, p.mo, p.si, p.mi, pair_options());
  const std::size_t off = pair.inner_offset();
  const std::vector<int>& tip = p.mi.node_sets.at("distal");
  auto load = [&](double mu, const Vector& f) {
    for (std::size_t k = 0; k < f.size(); ++k) f(k) = 0.0;
    for (int n : tip) f(off + 5 * static_cast<std::size_t>(n)) = mu * 2.0 / double(tip.size());
  };
  TubePairStaticOptions opt;
  opt.load_steps = 1;
  opt.max_iterations = 2;
  opt.max_cuts = 0;
  opt.force_scale = 2.0;
  const TubePairStaticReport rep = solve_tube_pair_static(pair, load, {}, opt);
  std::printf("  %s\n", rep.message.c_str());
  EXPECT_FALSE(rep.converged);
  EXPECT_NE(rep.message.find("least gap at inner node "), std::string::npos);
  EXPECT_NE(rep.message.find("largest |w| at inner node "), std::string::npos);
  EXPECT_NE(rep.message.find(" mm, lambda "), std::string::npos);
}

// 3. Turning through a sector pitch. Two straight MITC6 tubes, 8 around, that resolve a 0.015 mm
// clearance (bore R = 1.11, inner outside r = 1.095; MITC6 faces within 0.0008 mm of their
// circles): the inner tube, pressed against the bore by a lateral force F = 2 N on its distal
// ring, has its base turned about the axis by 0 .. 45 deg, one full pitch of the bore's mesh, in
// steps of 2.5 deg: its nodes pass the bore's nodes, its faces' interiors, mid-side nodes and
// edges. Every step must converge (the closest point's normal jumps at the edges, the normal
// field's does not: with ProjectionOptions::normal_field false the lateral load itself fails to
// converge here). Frictionless and round to within the faceting, the pair must not care how
// its meshes lie: the inner tip's lateral deflection stays within twice the two faceting
// deviations (bore inward + inner outward) of its value at 0 deg. (The sum of the nodal normal
// forces is printed, not asserted: it counts the load's share at each node by magnitude, and how
// many nodes share it depends on the angle; it varies by up to 9 %.)
TEST(TubeContactMechanics, TurningThroughASectorPitchConvergesAtEveryAngle) {
  const auto t0 = std::chrono::steady_clock::now();
  constexpr int n = 8;
  constexpr double R = 1.11, r = 1.095, wall_i = 0.2, force = 2.0;
  const auto tube = [&](double mid, double wall, double length, int along) {
    mesh::TubeMeshSpec spec;
    spec.mid_radius = mid;
    spec.thickness = wall;
    spec.segments = {{SegmentKind::straight, length, 0.0}};
    spec.n_axial = {along};
    spec.n_circ = n;
    spec.type = mesh::ElementType::tri6;
    return mesh::build_tube_mesh(spec);
  };
  mesh::ShellMesh mo = tube(R + 0.11, 0.22, 12.5, 5);
  mesh::ShellMesh mi = tube(r - 0.5 * wall_i, wall_i, 10.0, 4);
  for (std::size_t k = 0; k < mi.nodes(); ++k) mi.x(k, 2) += 1.25;  // inside the bore, rings apart
  ShellSystem so(mo.x, mo.director, mo.thickness, mo.connectivity, kNitinol);
  ShellSystem si(mi.x, mi.director, mi.thickness, mi.connectivity, kNitinol);
  for (ShellSystem* s : {&so, &si})
    for (int k : (s == &so ? mo : mi).node_sets.at("base"))
      for (std::size_t d = 0; d < 5; ++d) s->fix(5 * static_cast<std::size_t>(k) + d);
  TubePairSystem pair(so, mo, si, mi, pair_options());
  const std::size_t off = pair.inner_offset();
  const std::vector<int>& tip = mi.node_sets.at("distal");
  auto load = [&](double mu, const Vector& f) {
    for (std::size_t k = 0; k < f.size(); ++k) f(k) = 0.0;
    for (int k : tip)
      f(off + 5 * static_cast<std::size_t>(k)) = mu * force / static_cast<double>(tip.size());
  };
  TubePairStaticOptions opt;
  opt.force_scale = force;
  TubePairStaticReport rep = solve_tube_pair_static(pair, load, {}, opt);
  ASSERT_TRUE(rep.converged) << rep.message;
  const auto tip_x = [&] {
    double x = 0.0;
    for (int k : tip) x += si.position(static_cast<std::size_t>(k)).x();
    return x / static_cast<double>(tip.size());
  };
  const double x0 = tip_x(), N0 = rep.contact.total_lambda;
  const mesh::FacetingDeviation bore = mesh::faceting_deviation(mesh::ElementType::tri6, n, R);
  const mesh::FacetingDeviation outside = mesh::faceting_deviation(mesh::ElementType::tri6, n, r);
  const double bound = 2.0 * (bore.inward + outside.outward);
  std::printf("  loaded: tip x %.6f mm, N %.4f N, Newton %ld; deflection bound %.2e mm\n", x0, N0,
              rep.iterations, bound);
  opt.load_steps = 1;
  auto hold = [&](double, const Vector& f) { load(1.0, f); };
  double worst_x = 0.0, worst_N = 0.0;
  for (int step = 1; step <= 18; ++step) {
    const double a0 = (step - 1) * 2.5 * kPi / 180.0, a1 = step * 2.5 * kPi / 180.0;
    auto turn = [&](double mu) {
      const Eigen::Matrix3d Rz =
          Eigen::AngleAxisd(a0 + mu * (a1 - a0), Vec3::UnitZ()).toRotationMatrix();
      for (int k : mi.node_sets.at("base"))
        si.move_node(static_cast<std::size_t>(k), Rz, Vec3::Zero(), Vec3::Zero());
    };
    rep = solve_tube_pair_static(pair, hold, turn, opt);
    ASSERT_TRUE(rep.converged) << "at " << step * 2.5 << " deg: " << rep.message;
    const double dx = tip_x() - x0, dN = rep.contact.total_lambda / N0 - 1.0;
    worst_x = std::max(worst_x, std::abs(dx));
    worst_N = std::max(worst_N, std::abs(dN));
    std::printf("  %4.1f deg: Newton %ld (cuts %d), tip x %+.2e mm, N %+.2e, min gap %.2e mm\n",
                step * 2.5, rep.iterations, rep.cuts, dx, dN, rep.contact.min_gap);
  }
  EXPECT_LE(worst_x, bound);
  std::printf("  largest change: tip x %.2e mm (bound %.2e), sum of normal forces %.1f %%\n",
              worst_x, bound, 100 * worst_N);
  std::printf("  %.2f s\n", seconds_since(t0));
}

}  // namespace
}  // namespace ctrfe::contact
