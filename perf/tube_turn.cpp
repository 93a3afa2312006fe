// SPDX-License-Identifier: MIT
/// @file tube_turn.cpp
/// The peer run (perf/README.md, "Whole run: the peer tube turn"): robot C's outer tube alone
/// (mid-surface radius 1.22 mm, wall 0.22, arc length 150 on a circle of radius 93, nitinol of
/// core/model/material.hpp; 16 around x 120 along, MITC4, 9,680 DOF), its base ring turned by
/// 360 deg about the tube's base tangent in 10 s, 1 deg per step, Bathe method, distal end free.
/// CalculiX 2.20 (implicit HHT) needs about 23 s per step here, 2.3 h for the turn; the target is
/// 2 minutes on 2 threads.
///
///   build/perf/tube_turn [--threads N] [--degrees D] [--mass lumped|consistent]
///                        [--solver direct|cg_block_jacobi|minres_block_jacobi|gmres_block_jacobi|
///                                  cg_two_level]
///                        [--scheme bathe|...] [--tolerance 1e-8] [--krylov-tolerance 1e-6]
///                        [--increment-tolerance 1e-6]
///                        [--rigid-start] [--series FILE] [--mesh 16x120] [--mitc6] [--no-carry]
///
/// Defaults are those of scenes/tube_turn.toml's [shell] (cg_two_level, Krylov and Newton
/// increment tolerances 1e-6, the carrying predictor); `--solver direct --krylov-tolerance 1e-10
/// --increment-tolerance 1e-12 --no-carry` is the reference path (the same trajectory,
/// perf/README.md).
///
/// --degrees D turns the base by D deg at the same rate (a part of the turn; the wall time of the
/// whole is then extrapolated, and said so). --rigid-start starts the tube with the rigid
/// rotation's velocity instead of at rest.
///
/// Reports: wall time of the turn, per step split into element kernels (mitc4::evaluate and
/// its force scatter), the linear solves (assembly of K_eff and the factorisation/solve, or the
/// Krylov iterations with their operator applies) and the rest (increment, residual vectors,
/// mass products, prescribed motion, transport); Newton iterations per step and sub-step, step
/// cuts, and the largest lag of the distal cross-section behind the base: the angle about the
/// base tangent between the distal section's turn and the base's (signed, positive = behind),
/// and the whole misalignment angle of the two rotations.

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "apps/drivers/section_frame.hpp"
#include "apps/drivers/shell_run.hpp"
#include "core/dynamics/time_integrator.hpp"
#include "core/exec/execution_space.hpp"
#include "core/exec/profiling.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "core/model/material.hpp"
#include "kernels/shell/shell_dynamics.hpp"

namespace {

using namespace ctrfe;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using std::numbers::pi;

struct Args {
  int threads = 1;
  double degrees = 360.0;
  kernels::MassKind mass = kernels::MassKind::lumped;
  dynamics::LinearSolver solver = dynamics::LinearSolver::cg_two_level;
  std::string scheme = "bathe";
  double tolerance = 1e-8;
  double krylov_tolerance = 1e-6;
  double increment_tolerance = 1e-6;
  bool rigid_start = false;
  bool carry = true;
  int n_circ = 16, n_axial = 120;
  bool mitc6 = false;
  std::string series;
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(
      stderr,
      "tube_turn: %s\nusage: tube_turn [--threads N] [--degrees D] [--mass "
      "lumped|consistent] [--solver direct|cg_block_jacobi|minres_block_jacobi|"
      "gmres_block_jacobi|cg_two_level] [--scheme NAME] [--tolerance TOL] [--krylov-tolerance TOL] "
      "[--rigid-start] [--series "
      "FILE]\n",
      why);
  std::exit(2);
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(("missing value after " + k).c_str());
      return argv[++i];
    };
    if (k == "--threads") {
      a.threads = std::stoi(value());
    } else if (k == "--degrees") {
      a.degrees = std::stod(value());
    } else if (k == "--mass") {
      const std::string v = value();
      if (v == "lumped")
        a.mass = kernels::MassKind::lumped;
      else if (v == "consistent")
        a.mass = kernels::MassKind::consistent;
      else
        usage("--mass: lumped or consistent");
    } else if (k == "--solver") {
      const std::string v = value();
      bool found = false;
      for (auto s :
           {dynamics::LinearSolver::direct, dynamics::LinearSolver::cg_jacobi,
            dynamics::LinearSolver::cg_block_jacobi, dynamics::LinearSolver::minres_jacobi,
            dynamics::LinearSolver::minres_block_jacobi, dynamics::LinearSolver::gmres_block_jacobi,
            dynamics::LinearSolver::cg_two_level})
        if (v == dynamics::to_string(s)) {
          a.solver = s;
          found = true;
        }
      if (!found) usage("--solver: unknown solver");
    } else if (k == "--scheme") {
      a.scheme = value();
    } else if (k == "--tolerance") {
      a.tolerance = std::stod(value());
    } else if (k == "--increment-tolerance") {
      a.increment_tolerance = std::stod(value());
    } else if (k == "--krylov-tolerance") {
      a.krylov_tolerance = std::stod(value());
    } else if (k == "--mesh") {
      // N_CIRCxN_AXIAL, e.g. 32x160 (25,760 DOF with MITC4)
      const std::string v = value();
      const auto x = v.find('x');
      if (x == std::string::npos) usage("--mesh: N_CIRCxN_AXIAL");
      a.n_circ = std::stoi(v.substr(0, x));
      a.n_axial = std::stoi(v.substr(x + 1));
    } else if (k == "--mitc6") {
      a.mitc6 = true;
    } else if (k == "--no-carry") {
      a.carry = false;
    } else if (k == "--rigid-start") {
      a.rigid_start = true;
    } else if (k == "--series") {
      a.series = value();
    } else {
      usage(("unknown argument " + k).c_str());
    }
  }
  if (!(a.degrees > 0.0)) usage("--degrees must be > 0");
  return a;
}

struct Lag {
  double about_axis = 0.0;  ///< signed, about the base tangent [rad], positive = behind the base
  double total = 0.0;       ///< angle of R_base^T R_distal [rad]
};

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse(argc, argv);
  exec::initialize(args.threads);
  const Material nitinol = ctrfe::nitinol();

  mesh::TubeMeshSpec spec;
  spec.mid_radius = 1.22;
  spec.thickness = 0.22;
  spec.segments = {{SegmentKind::curved, 150.0, 93.0}};
  spec.n_circ = args.n_circ;
  spec.n_axial = {args.n_axial};
  spec.type = args.mitc6 ? mesh::ElementType::tri6 : mesh::ElementType::quad4;
  const mesh::ShellMesh m = mesh::build_tube_mesh(spec);
  kernels::ShellSystem shell(
      m.x, m.director, m.thickness, m.connectivity,
      kernels::mitc4::Material{nitinol.youngs_modulus, nitinol.poisson_ratio});
  kernels::ShellDynamics sys(shell, kernels::ShellMass(m.x, m.director, m.thickness, m.connectivity,
                                                       nitinol.density, args.mass));
  // The base ring turns about the base tangent (+z through the origin, the centreline's start).
  const double turn_time = 10.0, rate = 2 * pi / turn_time;  // 360 deg in 10 s
  const Vec3 axis = Vec3::UnitZ();
  sys.prescribe(m.node_sets.at("base"), [&](double t) {
    kernels::RigidMotion r;
    r.rotation = Eigen::AngleAxisd(rate * t, axis).matrix();
    return r;
  });
  const std::vector<int>& distal = m.node_sets.at("distal");
  const int marker = m.node_sets.at("marker")[0];
  const Mat3 distal_ref = drivers::section_frame(shell, distal, marker, true);
  Vec3 centroid_ref = Vec3::Zero();
  for (int n : distal) centroid_ref += shell.reference_position(std::size_t(n));
  centroid_ref /= double(distal.size());

  dynamics::DynamicOptions opt;
  opt.dt = (pi / 180) / rate;  // 1 deg per step
  opt.linear_solver = args.solver;
  opt.newton.tolerance = args.tolerance;
  opt.newton.increment_tolerance = args.increment_tolerance;
  if (args.carry) {
    opt.predictor = dynamics::Predictor::system;
    sys.predict_by_carrying(true);
  }
  opt.krylov.relative_tolerance = args.krylov_tolerance;
  if (args.solver == dynamics::LinearSolver::cg_two_level) {
    kernels::RodCoarseOptions rod;
    rod.layout = kernels::tube_rings(m);
    sys.enable_two_level(rod);
  }
  dynamics::TimeIntegrator ti(sys, dynamics::make_scheme(args.scheme), opt);

  Lag worst;
  double worst_centroid = 0.0;
  int max_iterations = 0;
  std::vector<std::string> rows;
  ti.on_step = [&](const dynamics::StepRecord& r) {
    const Mat3 Rb = Eigen::AngleAxisd(rate * r.time, axis).matrix();
    const Mat3 Rd = drivers::section_frame(shell, distal, marker, false) * distal_ref.transpose();
    const Eigen::AngleAxisd rel(Rb.transpose() * Rd);
    Lag lag;
    lag.total = std::abs(rel.angle());
    lag.about_axis = -rel.angle() * rel.axis().dot(Rb.transpose() * axis);
    Vec3 c = Vec3::Zero();
    for (int n : distal) c += shell.position(std::size_t(n));
    c /= double(distal.size());
    const Vec3 cb = Rb * centroid_ref;  // where a rigid turn puts the centroid
    const double centroid_lag =
        std::atan2(cb.cross(c).dot(axis), cb.dot(c) - cb.dot(axis) * c.dot(axis));
    if (std::abs(lag.about_axis) > std::abs(worst.about_axis)) worst.about_axis = lag.about_axis;
    worst.total = std::max(worst.total, lag.total);
    if (std::abs(centroid_lag) > std::abs(worst_centroid)) worst_centroid = -centroid_lag;
    max_iterations = std::max(max_iterations, r.newton_iterations);
    if (!args.series.empty()) {
      char line[256];
      std::snprintf(line, sizeof line, "%ld %.6f %.6e %d %d %.6e %.6e %.6e %.6e", r.step, r.time,
                    r.dt, r.newton_iterations, r.cuts, r.kinetic_energy, r.strain_energy,
                    lag.about_axis * 180 / pi, lag.total * 180 / pi);
      rows.emplace_back(line);
    }
    if (r.step > 0 && r.step % 36 == 0)
      std::fprintf(stderr, "  t = %6.3f s, step %4ld, base at %5.1f deg, lag %.3e deg\n", r.time,
                   r.step, rate * r.time * 180 / pi, lag.about_axis * 180 / pi);
  };

  dynamics::Vector v0("v0", sys.dofs());
  if (args.rigid_start) kernels::rigid_rates(shell, rate * axis, Vec3::Zero(), Vec3::Zero(), v0);

  std::printf(
      "tube_turn: robot C outer tube, %zu x %zu %s, %zu DOF, %s mass, %s, dt = %.6f s (1 "
      "deg), %s linear solver, Newton tolerance %.0e, %d thread(s), start %s\n",
      std::size_t(spec.n_circ), std::size_t(spec.n_axial[0]), args.mitc6 ? "MITC6" : "MITC4",
      sys.dofs(), kernels::to_string(args.mass),
      dynamics::make_scheme(args.scheme)->describe().c_str(), opt.dt,
      dynamics::to_string(args.solver), args.tolerance, args.threads,
      args.rigid_start ? "with the rigid turn's velocity" : "at rest");
  exec::profiling::set_enabled(true);  // the split below reads the records
  exec::profiling::reset();
  const auto t0 = std::chrono::steady_clock::now();
  ti.initialize(0.0, v0);
  const dynamics::DynamicReport rep = ti.advance_to(args.degrees / 360.0 * turn_time);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Split: the linear solves (phase), the element kernels outside them, the rest.
  double step_time = 0.0, solve = 0.0, kernels_time = 0.0;
  for (const auto& p : exec::profiling::phase_records()) {
    if (p.name == "time_step") step_time = p.seconds;
    if (p.name == "time_step/linear_solve") solve = p.seconds;
  }
  std::vector<exec::profiling::Record> kernel_rows = exec::profiling::kernel_records();
  for (const auto& k : kernel_rows)
    if (k.name == "mitc4::evaluate" || k.name == "mitc4::scatter_force") kernels_time += k.seconds;
  const double steps = double(std::max<long>(rep.steps, 1));
  const double degrees_done = rep.time / turn_time * 360.0;
  std::printf("%s: %.1f deg in %ld steps, %ld step cuts, wall %.2f s%s\n",
              rep.completed ? "completed" : "FAILED", degrees_done, rep.steps, rep.cuts, wall,
              rep.completed ? "" : (" -- " + rep.message).c_str());
  if (args.degrees < 360.0 && rep.completed)
    std::printf("extrapolated to the full 360 deg turn: %.1f s (this run was %.1f deg of it)\n",
                wall * 360.0 / degrees_done, degrees_done);
  std::printf(
      "per step: %.4f s = element kernels %.4f + linear solves %.4f + rest %.4f "
      "(initialisation %.3f s once)\n",
      step_time / steps, kernels_time / steps, solve / steps,
      (step_time - kernels_time - solve) / steps, wall - step_time);
  std::printf(
      "Newton: %ld iterations, %.2f per step (%.2f per sub-step), at most %d in a step; "
      "Krylov iterations %ld\n",
      rep.newton_iterations, double(rep.newton_iterations) / steps,
      double(rep.newton_iterations) / (steps * ti.scheme().substeps()), max_iterations,
      rep.linear_iterations);
  std::printf(
      "largest lag of the distal section behind the base: %.4e deg about the base "
      "tangent (misalignment %.4e deg); of the distal centroid about the axis %.4e deg\n",
      worst.about_axis * 180 / pi, worst.total * 180 / pi, worst_centroid * 180 / pi);
  std::printf("kernels (top 16 by time):\n");
  for (std::size_t i = 0; i < kernel_rows.size() && i < 16; ++i)
    std::printf("  %-32s %9.3f s %9ld calls\n", kernel_rows[i].name.c_str(), kernel_rows[i].seconds,
                kernel_rows[i].calls);
  if (!args.series.empty()) {
    std::ofstream f(args.series);
    f << "# step time dt newton cuts kinetic strain lag_about_axis_deg misalignment_deg\n";
    for (const std::string& r : rows) f << r << "\n";
  }
  std::printf(
      "{\"degrees\": %.1f, \"threads\": %d, \"mass\": \"%s\", \"solver\": \"%s\", "
      "\"completed\": %s, \"wall_s\": %.3f, \"steps\": %ld, \"cuts\": %ld, "
      "\"newton\": %ld, \"per_step_s\": %.5f, \"kernels_s\": %.5f, \"solve_s\": %.5f, "
      "\"rest_s\": %.5f, \"lag_deg\": %.4e, \"misalignment_deg\": %.4e}\n",
      degrees_done, args.threads, kernels::to_string(args.mass), dynamics::to_string(args.solver),
      rep.completed ? "true" : "false", wall, rep.steps, rep.cuts, rep.newton_iterations,
      step_time / steps, kernels_time / steps, solve / steps,
      (step_time - kernels_time - solve) / steps, worst.about_axis * 180 / pi,
      worst.total * 180 / pi);
  return rep.completed ? 0 : 1;
}
