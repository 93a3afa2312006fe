// SPDX-License-Identifier: MIT
#include "kernels/shell/shell_dynamics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/exec/parallel.hpp"

namespace ctrfe::kernels {

namespace {

class ShellSnapshot final : public dynamics::SecondOrderSystem::Snapshot {
 public:
  explicit ShellSnapshot(ShellSystem::State s) : state(std::move(s)) {}
  ShellSystem::State state;
};

/// c1 = (1 - cos phi) / phi^2, c2 = (phi - sin phi) / phi^3 and e2 = c2'(phi) / phi from
/// phi^2; Taylor series below phi = 1e-2, where the closed forms lose digits to cancellation
/// (e2's two terms are each ~ 1 / (2 phi^2)).
void tangent_coefficients(double phi2, double& c1, double& c2, double& e2) {
  if (phi2 < 1e-4) {
    c1 = 0.5 - phi2 / 24.0 + phi2 * phi2 / 720.0;
    c2 = 1.0 / 6.0 - phi2 / 120.0 + phi2 * phi2 / 5040.0;
    e2 = -1.0 / 60.0 + phi2 / 1260.0;
    return;
  }
  const double phi = std::sqrt(phi2), s = std::sin(phi), c = std::cos(phi);
  c1 = (1.0 - c) / phi2;
  c2 = (phi - s) / (phi2 * phi);
  e2 = (1.0 - c) / (phi2 * phi2) - 3.0 * (phi - s) / (phi2 * phi2 * phi);
}

}  // namespace

const char* to_string(RotationTransport t) {
  return t == RotationTransport::tangent_map ? "tangent_map" : "frame";
}

void transport_rotation_rates(const double theta[2], double v[2], double a[2]) {
  const double t0 = theta[0], t1 = theta[1];
  const double phi2 = t0 * t0 + t1 * t1;
  if (phi2 == 0.0) return;
  double c1 = 0, c2 = 0, e2 = 0;
  tangent_coefficients(phi2, c1, c2, e2);
  const double tv = t0 * v[0] + t1 * v[1], ta = t0 * a[0] + t1 * a[1];
  const double vv = v[0] * v[0] + v[1] * v[1];
  // [theta]x^2 y = theta (theta.y) - phi^2 y (in-plane for in-plane theta, y).
  const double sq_v[2] = {t0 * tv - phi2 * v[0], t1 * tv - phi2 * v[1]};
  const double sq_a[2] = {t0 * ta - phi2 * a[0], t1 * ta - phi2 * a[1]};
  const double vp[2] = {v[0] + c2 * sq_v[0], v[1] + c2 * sq_v[1]};
  const double drill = -c1 * (t0 * v[1] - t1 * v[0]);
  for (int i = 0; i < 2; ++i)
    a[i] += c2 * sq_a[i] + e2 * tv * sq_v[i] + c2 * (theta[i] * vv - v[i] * tv);
  a[0] += -drill * vp[1];
  a[1] += drill * vp[0];
  v[0] = vp[0];
  v[1] = vp[1];
}

ShellDynamics::ShellDynamics(ShellSystem& shell, ShellMass mass, RotationTransport transport)
    : shell_(shell), mass_(std::move(mass)), transport_(transport) {
  if (mass_.nodes() != shell_.nodes())
    throw std::invalid_argument("ShellDynamics: the mass has " + std::to_string(mass_.nodes()) +
                                " nodes, the shell " + std::to_string(shell_.nodes()));
}

void ShellDynamics::prescribe(std::vector<int> nodes, Motion motion) {
  for (int n : nodes) {
    if (n < 0 || std::size_t(n) >= shell_.nodes())
      throw std::invalid_argument("ShellDynamics::prescribe: node " + std::to_string(n) +
                                  " out of range");
    for (std::size_t d = 0; d < 5; ++d) shell_.fix(5 * std::size_t(n) + d);
  }
  prescribed_.push_back({std::move(nodes), std::move(motion)});
}

std::unique_ptr<dynamics::SecondOrderSystem::Snapshot> ShellDynamics::save() const {
  return std::make_unique<ShellSnapshot>(shell_.save());
}

void ShellDynamics::restore(const Snapshot& s) {
  shell_.restore(dynamic_cast<const ShellSnapshot&>(s).state);
}

void ShellDynamics::set_time(double t) {
  t_ = t;
  for (const Prescribed& p : prescribed_) {
    const RigidMotion m = p.motion(t);
    for (int n : p.nodes) shell_.move_node(std::size_t(n), m.rotation, m.centre, m.shift);
  }
}

bool ShellDynamics::predict(const Snapshot& start, double t_previous, const Vector& du_previous,
                            double t, const Vector& du) {
  if (!carry_ || prescribed_.empty()) return false;
  // The support's rigid increment: x(t) = Q (x(t_previous) - c - s_p) + c + s_t, Q = R_t R_p^T.
  const RigidMotion mp = prescribed_.front().motion(t_previous);
  const RigidMotion mt = prescribed_.front().motion(t);
  const Eigen::Matrix3d q = mt.rotation * mp.rotation.transpose();
  const std::size_t nn = shell_.nodes();
  if (start_x_.extent(0) != nn) {
    start_x_ = exec::View<double**>("shell_dynamics::start_x", nn, 3);
    start_v_ = exec::View<double**>("shell_dynamics::start_v", nn, 3);
    start_v1_ = exec::View<double**>("shell_dynamics::start_v1", nn, 3);
    start_v2_ = exec::View<double**>("shell_dynamics::start_v2", nn, 3);
  }
  restore(start);
  exec::deep_copy(start_x_, shell_.positions());
  exec::deep_copy(start_v_, shell_.directors());
  exec::deep_copy(start_v1_, shell_.frames_v1());
  exec::deep_copy(start_v2_, shell_.frames_v2());
  restore(start);
  shell_.update(du_previous);
  const exec::View<double**> x0 = start_x_, v0 = start_v_, v1 = start_v1_, v2 = start_v2_;
  const exec::View<double**> xs = shell_.positions(), vs = shell_.directors();
  const exec::View<char*> fixed = shell_.fixed_mask();
  const Eigen::Vector3d pc = mp.centre, ps = mp.shift, tc = mt.centre, ts = mt.shift;
  exec::parallel_for(
      "shell_dynamics::predict", nn,
      CTRFE_LAMBDA(x0, v0, v1, v2, xs, vs, fixed, q, pc, ps, tc, ts, du)(std::size_t n) {
        const auto at = [](const exec::View<double**>& w, std::size_t i) {
          return Eigen::Vector3d(w(i, 0), w(i, 1), w(i, 2));
        };
        const Eigen::Vector3d x = q * (at(xs, n) - pc - ps) + tc + ts;
        const Eigen::Vector3d target = q * at(vs, n);
        // The in-plane rotation vector psi with exp([psi]x) V_start = target: about V_start x
        // target.
        const Eigen::Vector3d start_v = at(v0, n), start_x = at(x0, n);
        const Eigen::Vector3d axis = start_v.cross(target);
        const double sin_angle = axis.norm(), cos_angle = start_v.dot(target);
        const Eigen::Vector3d psi =
            sin_angle > 0.0 ? (std::atan2(sin_angle, cos_angle) / sin_angle) * axis : axis;
        const double rates[5] = {x.x() - start_x.x(), x.y() - start_x.y(), x.z() - start_x.z(),
                                 psi.dot(at(v1, n)), psi.dot(at(v2, n))};
        for (std::size_t d = 0; d < 5; ++d)
          if (!fixed(5 * n + d)) du(5 * n + d) = rates[d];
      });
  return true;
}

void ShellDynamics::transport(const Vector& du, const Vector& v, const Vector& a) {
  if (transport_ == RotationTransport::frame) return;
  const exec::View<char*> fixed = shell_.fixed_mask();
  exec::parallel_for(
      "shell_dynamics::transport", shell_.nodes(), CTRFE_LAMBDA(fixed, du, v, a)(std::size_t n) {
        const std::size_t i = 5 * n + 3;
        if (fixed(i) && fixed(i + 1)) return;
        const double theta[2] = {du(i), du(i + 1)};
        double vn[2] = {v(i), v(i + 1)}, an[2] = {a(i), a(i + 1)};
        transport_rotation_rates(theta, vn, an);
        v(i) = vn[0];
        v(i + 1) = vn[1];
        a(i) = an[0];
        a(i + 1) = an[1];
      });
}

bool ShellDynamics::evaluate(bool with_tangent) {
  energy_ = shell_.evaluate(with_tangent);
  return std::isfinite(energy_);
}

void ShellDynamics::external_force(double t, const Vector& r) const {
  exec::deep_copy(r, 0.0);
  if (load_) load_(t, shell_, r);
}

void ShellDynamics::apply(dynamics::Operator op, const Vector& x, const Vector& y) const {
  switch (op) {
    case dynamics::Operator::mass:
      mass_.apply(shell_, x, y);
      return;
    case dynamics::Operator::stiffness:
      shell_.apply_tangent(x, y);
      return;
    case dynamics::Operator::damping:
      break;
  }
  throw std::logic_error("ShellDynamics: no damping operator of its own");
}

dynamics::SparseMatrix ShellDynamics::assemble(dynamics::Operator op) const {
  switch (op) {
    case dynamics::Operator::mass:
      return mass_.assemble(shell_);
    case dynamics::Operator::stiffness:
      return shell_.assemble();
    case dynamics::Operator::damping:
      break;
  }
  throw std::logic_error("ShellDynamics: no damping operator of its own");
}

exec::View<double***> ShellDynamics::block_diagonal(dynamics::Operator op) const {
  switch (op) {
    case dynamics::Operator::mass:
      return mass_.block_diagonal(shell_);
    case dynamics::Operator::stiffness:
      return shell_.block_diagonal();
    case dynamics::Operator::damping:
      break;
  }
  throw std::logic_error("ShellDynamics: no damping operator of its own");
}

void ShellDynamics::enable_two_level(const RodCoarseOptions& options) {
  two_level_ = true;
  two_level_options_ = options;
  rod_.reset();
}

const solvers::LinearOperator* ShellDynamics::effective_preconditioner(double c_mass,
                                                                       double /*c_damping*/,
                                                                       double c_stiffness) {
  // c_damping: the shell has no damping operator of its own (has_damping() is false).
  if (!two_level_) return nullptr;
  if (mass_.constant()) {
    if (mass_matrix_.rows() == 0) mass_matrix_ = mass_.assemble(shell_);
    shift_ = c_mass * mass_matrix_;
  } else {
    shift_ = c_mass * mass_.assemble(shell_);
  }
  const ShiftedTangent a{c_stiffness, &shift_};
  if (!rod_)
    rod_ = std::make_unique<RodTwoLevelPreconditioner>(shell_, two_level_options_, a);
  else
    rod_->update(a);
  return rod_.get();
}

void rigid_rates(const ShellSystem& shell, const Eigen::Vector3d& omega,
                 const Eigen::Vector3d& centre, const Eigen::Vector3d& velocity,
                 const ShellSystem::Vector& v) {
  for (std::size_t n = 0; n < shell.nodes(); ++n) {
    const Eigen::Vector3d u = velocity + omega.cross(shell.position(n) - centre);
    for (std::size_t d = 0; d < 3; ++d) v(5 * n + d) = u(long(d));
    v(5 * n + 3) = omega.dot(shell.frame_v1(n));
    v(5 * n + 4) = omega.dot(shell.frame_v2(n));
  }
}

}  // namespace ctrfe::kernels
