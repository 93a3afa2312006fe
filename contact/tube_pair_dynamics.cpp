// SPDX-License-Identifier: MIT
#include "contact/tube_pair_dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "contact/contact_laws.hpp"
#include "contact/pair_vectors.hpp"
#include "core/solvers/krylov.hpp"

namespace ctrfe::contact {

namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

class PairSnapshot final : public dynamics::SecondOrderSystem::Snapshot {
 public:
  std::unique_ptr<Snapshot> outer, inner;  // the tubes' own, for their predictors
  TubePairSystem::State state;
  std::vector<double> multiplier;  // the primal-dual iteration's
  std::vector<char> has_multiplier;
};

int node_blocks(const ContactPoint& p) { return p.count / 5; }

/// B as a 3 x count matrix (columns in the order of p.dof).
Eigen::Matrix<double, 3, Eigen::Dynamic> motion_matrix(const ContactPoint& p) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> B =
      Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, p.count);
  for (int b = 0; b < node_blocks(p); ++b) {
    const auto bb = static_cast<std::size_t>(b);
    for (int d = 0; d < 3; ++d) B(d, 5 * b + d) = p.weight[bb];
    B.col(5 * b + 3) = p.arm_alpha[bb];
    B.col(5 * b + 4) = p.arm_beta[bb];
  }
  return B;
}

/// B^T T B of contact point p (B its motion_matrix) as triplets over its row's DOFs, the
/// entries at DOFs `keep` admits.
template <class Keep>
void push_motion_triplets(const ContactPoint& p, const Eigen::Matrix<double, 3, Eigen::Dynamic>& B,
                          const Mat3& T, Keep keep, std::vector<Eigen::Triplet<double>>& t) {
  const Eigen::MatrixXd c = B.transpose() * T * B;
  for (int i = 0; i < p.count; ++i)
    for (int j = 0; j < p.count; ++j) {
      const std::size_t di = p.dof[static_cast<std::size_t>(i)],
                        dj = p.dof[static_cast<std::size_t>(j)];
      if (c(i, j) != 0.0 && keep(di) && keep(dj))
        t.emplace_back(static_cast<int>(di), static_cast<int>(dj), c(i, j));
    }
}

Eigen::SparseMatrix<double> block_diagonal_matrix(const Eigen::SparseMatrix<double>& a,
                                                  const Eigen::SparseMatrix<double>& b) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(a.nonZeros() + b.nonZeros()));
  for (int c = 0; c < a.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, c); it; ++it)
      t.emplace_back(it.row(), it.col(), it.value());
  for (int c = 0; c < b.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(b, c); it; ++it)
      t.emplace_back(a.rows() + it.row(), a.cols() + it.col(), it.value());
  Eigen::SparseMatrix<double> m(a.rows() + b.rows(), a.cols() + b.cols());
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

exec::View<double***> stacked(const exec::View<double***>& a, const exec::View<double***>& b) {
  const std::size_t na = a.extent(0);
  exec::View<double***> out("pair_dynamics::blocks", na + b.extent(0), 5, 5);
  exec::parallel_for(
      "pair_dynamics::stack_blocks", out.extent(0), CTRFE_LAMBDA(a, b, na, out)(std::size_t n) {
        for (std::size_t i = 0; i < 5; ++i)
          for (std::size_t j = 0; j < 5; ++j) out(n, i, j) = n < na ? a(n, i, j) : b(n - na, i, j);
      });
  return out;
}

void check_option(bool ok, const char* key, const std::string& range, double value) {
  if (ok) return;
  std::ostringstream s;
  s << "TubePairDynamics: " << key << " = " << value << " is out of range (" << range << ")";
  throw std::invalid_argument(s.str());
}

}  // namespace

TubePairDynamics::TubePairDynamics(TubePairSystem& pair, kernels::ShellDynamics& outer,
                                   kernels::ShellDynamics& inner, ContactDissipationOptions options)
    : pair_(pair),
      outer_(outer),
      inner_(inner),
      options_(options),
      v_last_("pair_dynamics::v", pair.dofs()),
      xo_("pair_dynamics::xo", pair.outer().dofs()),
      xi_("pair_dynamics::xi", pair.inner().dofs()),
      yo_("pair_dynamics::yo", pair.outer().dofs()),
      yi_("pair_dynamics::yi", pair.inner().dofs()) {
  if (&outer.shell() != &pair.outer() || &inner.shell() != &pair.inner())
    throw std::invalid_argument(
        "TubePairDynamics: the tubes' dynamics must be those of the pair's outer and inner shells");
  if (pair.options().multipliers != MultiplierUpdate::local)
    throw std::invalid_argument(
        "TubePairDynamics: the pair's multipliers must be local (MultiplierUpdate::local): the "
        "contact force is then a function of the configuration");
  const ContactDissipationOptions& o = options_;
  check_option(o.damping_normal >= 0.0, "damping_normal", ">= 0", o.damping_normal);
  check_option(o.damping_tangential >= 0.0, "damping_tangential", ">= 0", o.damping_tangential);
  check_option(o.damping_distance > 0.0, "damping_distance", "> 0", o.damping_distance);
  check_option(o.friction >= 0.0, "friction", ">= 0", o.friction);
  check_option(o.friction_velocity > 0.0, "friction_velocity", "> 0", o.friction_velocity);
  check_option(o.keep_fraction >= 0.0 && o.keep_fraction < 1.0, "keep_fraction", "[0, 1)",
               o.keep_fraction);
  check_option(o.dual_band >= 1.0, "dual_band", ">= 1", o.dual_band);
}

double TubePairDynamics::damping_share(double gap) const {
  return contact::damping_share(gap, options_.damping_distance);
}

DissipationLaw TubePairDynamics::law() const {
  const ContactDissipationOptions& o = options_;
  return {o.damping_normal, o.damping_tangential, o.damping_distance, o.friction,
          o.friction_velocity};
}

double TubePairDynamics::contact_energy() const {
  double e = 0.0;
  const TubePairOptions& o = pair_.options();
  for (const ContactPoint& p : pair_.contacts()) {
    if (!p.found) continue;
    if (o.law == ContactLaw::constraint_function) {
      if (p.gap > 0.0) e -= p.taper * o.eps_N * std::log(p.gap / o.broad.search_radius);
    } else if (p.gap < 0.0) {
      e += 0.5 * p.taper * o.penalty_stiffness * p.gap * p.gap;
    }
  }
  return e;
}

void TubePairDynamics::split(const Vector& x, const Vector& xo, const Vector& xi) const {
  take_part(x, 0, xo);
  take_part(x, pair_.inner_offset(), xi);
}

void TubePairDynamics::join(const Vector& xo, const Vector& xi, const Vector& x) const {
  put_part(xo, 0, x);
  put_part(xi, pair_.inner_offset(), x);
}

std::unique_ptr<dynamics::SecondOrderSystem::Snapshot> TubePairDynamics::save() const {
  auto s = std::make_unique<PairSnapshot>();
  s->outer = outer_.save();
  s->inner = inner_.save();
  s->state = pair_.save();
  s->multiplier = multiplier_;
  s->has_multiplier = has_multiplier_;
  return s;
}

void TubePairDynamics::restore(const Snapshot& s) {
  const auto& p = dynamic_cast<const PairSnapshot&>(s);
  pair_.restore(p.state);
  multiplier_ = p.multiplier;
  has_multiplier_ = p.has_multiplier;
  base_current_ = true;  // the restored contact points are those evaluated there
}

void TubePairDynamics::set_contact_state(const ContactState& s) {
  pair_.set_contact_history(s.pair);
  if (s.multiplier.size() != s.has_multiplier.size() ||
      (!s.multiplier.empty() && s.multiplier.size() != s.pair.lambda.size()))
    throw std::invalid_argument(
        "TubePairDynamics::set_contact_state: " + std::to_string(s.multiplier.size()) +
        " iteration multipliers for " + std::to_string(s.pair.lambda.size()) + " contact points");
  multiplier_ = s.multiplier;
  has_multiplier_ = s.has_multiplier;
  // The accepted state's record, as transport() left it there (so that the first evaluate
  // does not start a new one).
  accepted_found_ = s.pair.had_contact;
  accepted_lambda_ = s.pair.lambda;
  accepted_before_ = s.previous_lambda;
  accepted_time_before_ = s.previous_time;
  accepted_time_ = s.time;
}

void TubePairDynamics::set_increment(const Snapshot& start, const Vector& du) {
  // The configuration is placed from the step's start; the multipliers are the iteration's own
  // (follow_correction), not the start's.
  pair_.restore(dynamic_cast<const PairSnapshot&>(start).state);
  update(du);
}

void TubePairDynamics::follow_correction(const Vector& delta, double fraction) {
  if (!primal_dual()) return;
  if (base_current_) {
    // A new correction: its base is the configuration the pair evaluated last.
    const std::vector<ContactPoint>& cp = pair_.contacts();
    base_lambda_.assign(cp.size(), 0.0);
    multiplier_.assign(cp.size(), 0.0);
    has_multiplier_.assign(cp.size(), 0);
    for (const ContactPoint& p : cp) {
      const auto i = static_cast<std::size_t>(p.index);
      base_lambda_[i] = p.found ? p.lambda : 0.0;
      has_multiplier_[i] = p.found ? 1 : 0;
    }
    pair_.multiplier_increments(delta, step_lambda_);
    if (guess_pending_) {
      // The guess: the extrapolated multipliers, not the constraint's linearisation.
      for (std::size_t i = 0; i < step_lambda_.size(); ++i)
        step_lambda_[i] = guess_lambda_[i] - base_lambda_[i];
      guess_pending_ = false;
    }
    base_current_ = false;
  }
  for (std::size_t i = 0; i < multiplier_.size(); ++i)
    if (has_multiplier_[i])
      multiplier_[i] = std::max(0.0, base_lambda_[i] + fraction * step_lambda_[i]);
}

void TubePairDynamics::place_multipliers() {
  const std::vector<ContactPoint>& cp = pair_.contacts();
  if (multiplier_.size() != cp.size()) {
    multiplier_.assign(cp.size(), 0.0);
    has_multiplier_.assign(cp.size(), 0);
  }
  const double kappa = options_.dual_band, eps = pair_.options().eps_N;
  for (const ContactPoint& p : cp) {
    const auto i = static_cast<std::size_t>(p.index);
    // A point without a multiplier of the iteration's keeps the pair's local one.
    if (!has_multiplier_[i]) multiplier_[i] = p.lambda;
    has_multiplier_[i] = p.found ? 1 : 0;
    if (p.found && p.gap > 0.0) {
      const double barrier = p.taper * eps / p.gap;
      multiplier_[i] = std::clamp(multiplier_[i], barrier / kappa, barrier * kappa);
    }
  }
  pair_.set_multipliers(multiplier_);
}

bool TubePairDynamics::predict(const Snapshot& start, double t_previous, const Vector& du_previous,
                               double t, const Vector& du) {
  const std::vector<ContactPoint>& cp = pair_.contacts();
  if (primal_dual() && options_.extrapolate_multipliers && accepted_time_ > accepted_time_before_ &&
      accepted_before_.size() == cp.size() && accepted_lambda_.size() == cp.size()) {
    // The multipliers of the previous stage (the last evaluate's) moved at the last step's rate.
    guess_lambda_.assign(cp.size(), 0.0);
    const double dt = accepted_time_ - accepted_time_before_;
    for (const ContactPoint& p : cp) {
      const auto i = static_cast<std::size_t>(p.index);
      const double rate = (accepted_lambda_[i] - accepted_before_[i]) / dt;
      if (p.found) guess_lambda_[i] = std::max(0.0, p.lambda + rate * (t - t_previous));
    }
    guess_pending_ = true;
  }
  const auto& s = dynamic_cast<const PairSnapshot&>(start);
  split(du_previous, xo_, xi_);
  split(du, yo_, yi_);
  const bool o = outer_.predict(*s.outer, t_previous, xo_, t, yo_);
  const bool i = inner_.predict(*s.inner, t_previous, xi_, t, yi_);
  join(yo_, yi_, du);
  return o || i;
}

void TubePairDynamics::set_time(double t) {
  outer_.set_time(t);
  inner_.set_time(t);
}

void TubePairDynamics::accept_contacts() {
  const std::vector<ContactPoint>& cp = pair_.contacts();
  const bool first = accepted_found_.empty();
  ContactChanges ch;
  ch.time = outer_.time();
  if (!first) {
    for (const ContactPoint& p : cp) {
      const auto i = static_cast<std::size_t>(p.index);
      if (p.found && !accepted_found_[i]) ++ch.gained;
      if (!p.found && accepted_found_[i]) {
        ++ch.lost;
        if (ch.max_lost_index < 0 || accepted_lambda_[i] > ch.max_lost_lambda) {
          ch.max_lost_lambda = accepted_lambda_[i];
          ch.max_lost_index = p.index;
        }
      }
    }
    const ContactSummary s = pair_.summary(0.0);
    ch.unprojected = s.unprojected;
    ch.first_unprojected = s.first_unprojected;
    last_changes_ = ch;
    if (ch.lost > 0 || ch.unprojected > 0) events_.push_back(ch);
  }
  accepted_before_ = accepted_lambda_;
  accepted_time_before_ = accepted_time_;
  accepted_time_ = outer_.time();
  accepted_found_.resize(cp.size());
  accepted_lambda_.resize(cp.size());
  for (const ContactPoint& p : cp) {
    accepted_found_[static_cast<std::size_t>(p.index)] = p.found ? 1 : 0;
    accepted_lambda_[static_cast<std::size_t>(p.index)] = p.lambda;
  }
}

void TubePairDynamics::transport(const Vector& du_step, const Vector& v, const Vector& a) {
  accept_contacts();
  Vector vo("pair_dynamics::vo", xo_.size()), vi("pair_dynamics::vi", xi_.size());
  split(du_step, xo_, xi_);
  split(v, vo, vi);
  split(a, yo_, yi_);
  outer_.transport(xo_, vo, yo_);
  inner_.transport(xi_, vi, yi_);
  join(vo, vi, v);
  join(yo_, yi_, a);
}

bool TubePairDynamics::evaluate(bool with_tangent) {
  energy_ = pair_.evaluate(with_tangent);
  if (accepted_found_.empty()) accept_contacts();  // the initial state (TimeIntegrator::initialize)
  rejection_.clear();
  if (!std::isfinite(energy_)) {
    rejection_ = "the shells' strain energy is not finite";
    return false;
  }
  if (pair_.options().law != ContactLaw::constraint_function) return true;
  if (primal_dual()) {
    place_multipliers();
    base_current_ = true;
    return true;
  }
  for (const ContactPoint& p : pair_.contacts())
    if (p.found && !(p.gap > 0.0)) {
      std::ostringstream s;
      s << (p.role == 0 ? "inner" : "outer") << " node " << p.node << " has the gap " << p.gap
        << " mm to " << (p.role == 0 ? "outer" : "inner") << " face " << p.face << " ("
        << to_string(p.status) << "; the constraint function admits only g > 0)";
      const auto k = static_cast<std::size_t>(p.index);
      if (k < last_admitted_.size()) {
        // Where the node stood at the last configuration admitted: a face switch shows here.
        const AdmittedContact& q = last_admitted_[k];
        s << "; at the last admitted state: "
          << (q.found ? "face " + std::to_string(q.face) + " (" + to_string(q.status) + ")"
                      : std::string("no contact point"))
          << ", gap " << q.gap << " mm, lambda " << q.lambda << " N";
      }
      rejection_ = s.str();
      return false;
    }
  const std::vector<ContactPoint>& contacts = pair_.contacts();
  last_admitted_.resize(contacts.size());
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const ContactPoint& p = contacts[k];
    last_admitted_[k] = {p.found, p.face, p.status, p.gap, p.lambda};
  }
  return true;
}

void TubePairDynamics::internal_force(const Vector& f) const {
  pair_.internal_force(f);
  // f -= sum_i lambda_i G_i^T, the multiplier the condensed Newton system balances.
  pair_.rows().add_force(
      -1.0, f, primal_dual() ? ContactRows::Multiplier::condensed : ContactRows::Multiplier::state);
}

double TubePairDynamics::constraint_residual() const {
  if (!primal_dual()) return 0.0;
  if (mismatch_.size() != dofs()) mismatch_ = Vector("pair_dynamics::mismatch", dofs());
  solvers::blas::fill(0.0, mismatch_);
  pair_.rows().add_force(1.0, mismatch_, ContactRows::Multiplier::mismatch);
  return solvers::blas::norm2(mismatch_);
}

void TubePairDynamics::external_force(double t, const Vector& r) const {
  outer_.external_force(t, yo_);
  inner_.external_force(t, yi_);
  join(yo_, yi_, r);
}

double TubePairDynamics::admissible_step(const Vector& delta) const {
  if (pair_.options().law != ContactLaw::constraint_function) return 1.0;
  return pair_.max_step(delta, options_.keep_fraction);
}

bool TubePairDynamics::has_damping() const {
  return options_.damping_normal > 0.0 || options_.damping_tangential > 0.0 ||
         options_.friction > 0.0;
}

bool TubePairDynamics::constant_mass() const {
  return outer_.constant_mass() && inner_.constant_mass();
}

Mat3 TubePairDynamics::dissipation_tangent(const ContactPoint& p, const Vec3& v) const {
  return contact::dissipation_tangent(law(), v, p.normal, p.lambda, p.gap, p.area);
}

void TubePairDynamics::damping_force(const Vector& v, const Vector& d) {
  solvers::blas::copy(v, v_last_);
  solvers::blas::fill(0.0, d);
  pair_.rows().add_dissipation_force(law(), v, d);
}

Mat3 TubePairDynamics::normal_rate_tangent(const ContactPoint& p) const {
  const double lambda = primal_dual() ? p.cf.predicted_multiplier(p.lambda, 0.0) : p.lambda;
  return -0.5 * lambda * (p.normal_rate + p.normal_rate.transpose());
}

void TubePairDynamics::apply(dynamics::Operator op, const Vector& x, const Vector& y) const {
  if (op == dynamics::Operator::damping) {
    solvers::blas::fill(0.0, y);  // the contact's alone
    pair_.rows().add_dissipation_tangent(law(), v_last_, x, y);
    return;
  }
  split(x, xo_, xi_);
  outer_.apply(op, xo_, yo_);
  inner_.apply(op, xi_, yi_);
  join(yo_, yi_, y);
  if (op == dynamics::Operator::mass) return;
  pair_.rows().add_stiffness(x, y);
  if (!options_.normal_rate_stiffness) return;
  // On the host (a few hundred points of 35 entries), through mirrors of x and y.
  const auto xh = exec::create_mirror_view(x);
  const auto yh = exec::create_mirror_view(y);
  exec::deep_copy(xh, x);
  exec::deep_copy(yh, y);
  for (const ContactPoint& p : pair_.contacts()) {
    if (!p.found) continue;
    const auto B = motion_matrix(p);
    Eigen::VectorXd xp(p.count);
    for (int k = 0; k < p.count; ++k) xp(k) = xh(p.dof[static_cast<std::size_t>(k)]);
    const Eigen::VectorXd yp = B.transpose() * (normal_rate_tangent(p) * (B * xp));
    for (int k = 0; k < p.count; ++k)
      if (!is_fixed(p.dof[static_cast<std::size_t>(k)]))
        yh(p.dof[static_cast<std::size_t>(k)]) += yp(k);
  }
  exec::deep_copy(y, yh);
}

dynamics::SparseMatrix TubePairDynamics::assemble(dynamics::Operator op) const {
  switch (op) {
    case dynamics::Operator::mass:
      return block_diagonal_matrix(outer_.assemble(op), inner_.assemble(op));
    case dynamics::Operator::stiffness: {
      dynamics::SparseMatrix k = pair_.assemble();
      if (!options_.normal_rate_stiffness) return k;
      std::vector<Eigen::Triplet<double>> t;
      const auto free = [this](std::size_t d) { return !is_fixed(d); };  // k is masked
      for (const ContactPoint& p : pair_.contacts())
        if (p.found) push_motion_triplets(p, motion_matrix(p), normal_rate_tangent(p), free, t);
      dynamics::SparseMatrix g(k.rows(), k.cols());
      g.setFromTriplets(t.begin(), t.end());
      return k + g;
    }
    case dynamics::Operator::damping:
      break;
  }
  // Host assembly (for the direct solvers), from v_last_'s host mirror.
  const auto v = exec::create_mirror_view(v_last_);
  exec::deep_copy(v, v_last_);
  std::vector<Eigen::Triplet<double>> t;
  for (const ContactPoint& p : pair_.contacts()) {
    if (!p.found) continue;
    const auto B = motion_matrix(p);
    Eigen::VectorXd vp(p.count);
    for (int k = 0; k < p.count; ++k) vp(k) = v(p.dof[static_cast<std::size_t>(k)]);
    push_motion_triplets(
        p, B, dissipation_tangent(p, B * vp), [](std::size_t) { return true; }, t);
  }
  const auto n = static_cast<int>(dofs());
  dynamics::SparseMatrix m(n, n);
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

exec::View<double***> TubePairDynamics::block_diagonal(dynamics::Operator op) const {
  if (op == dynamics::Operator::mass)
    return stacked(outer_.block_diagonal(op), inner_.block_diagonal(op));
  if (op == dynamics::Operator::stiffness) {
    exec::View<double***> blocks =
        stacked(pair_.outer().block_diagonal(), pair_.inner().block_diagonal());
    pair_.rows().add_stiffness_blocks(blocks);
    if (options_.normal_rate_stiffness) {
      const auto bh = exec::create_mirror_view(blocks);
      exec::deep_copy(bh, blocks);
      for (const ContactPoint& p : pair_.contacts()) {
        if (!p.found) continue;
        const auto B = motion_matrix(p);
        const Mat3 T = normal_rate_tangent(p);
        for (int b = 0; b < node_blocks(p); ++b) {
          const auto Bb = B.middleCols(5 * b, 5);
          const Eigen::Matrix<double, 5, 5> c = Bb.transpose() * T * Bb;
          const std::size_t d0 = p.dof[static_cast<std::size_t>(5 * b)];
          for (int i = 0; i < 5; ++i)
            for (int j = 0; j < 5; ++j)
              if (!is_fixed(d0 + std::size_t(i)) && !is_fixed(d0 + std::size_t(j)))
                bh(d0 / 5, std::size_t(i), std::size_t(j)) += c(i, j);
        }
      }
      exec::deep_copy(blocks, bh);
    }
    return blocks;
  }
  exec::View<double***> blocks("pair_dynamics::blocks", dofs() / 5, 5, 5);
  pair_.rows().add_dissipation_blocks(law(), v_last_, blocks);
  return blocks;
}

}  // namespace ctrfe::contact
