// SPDX-License-Identifier: MIT
#include "contact/tube_pair_system.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "contact/pair_vectors.hpp"
#include "core/solvers/krylov.hpp"

namespace ctrfe::contact {

namespace {

using Vec3 = Eigen::Vector3d;

/// d2g/du2 over a contact point's row DOFs from the gap's Hessian in the surface points y_b:
/// y_b = x_b + o_b V_b (o_b = sigma_b t_b / 2), dy_b/du_b = J_b = [I, -o_b V2_b, o_b V1_b], and
/// the directors' second variation d2V/dalpha2 = d2V/dbeta2 = -V (exp of alpha V1 + beta V2
/// applied to the frame; no mixed term): H_u = J^T H_y J + diag over each node's rotations of
/// (dg/dy_b) . (-o_b V_b) = -c_b o_b n . V_b. Fixed DOFs' rows and columns 0 (as G's entries).
Eigen::MatrixXd gap_hessian_in_dofs(const ContactPoint& p, const GapSecondVariation& v,
                                    const ContactSurface& contactor, const ContactSurface& target,
                                    const kernels::ShellSystem& contactor_shell,
                                    const kernels::ShellSystem& target_shell,
                                    std::size_t contactor_base, std::size_t target_base,
                                    const TubePairSystem& pair) {
  if (!v.valid) return {};
  const int nb = p.count / 5;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3 * nb, 5 * nb);
  Eigen::VectorXd rotational = Eigen::VectorXd::Zero(5 * nb);
  for (int b = 0; b < nb; ++b) {
    const auto bb = static_cast<std::size_t>(b);
    const std::size_t node = (p.dof[5 * bb] - (b == 0 ? contactor_base : target_base)) / 5;
    const kernels::ShellSystem& s = b == 0 ? contactor_shell : target_shell;
    const double o = (b == 0 ? contactor : target).offset(node);
    J.block<3, 3>(3 * b, 5 * b).setIdentity();
    J.block<3, 1>(3 * b, 5 * b + 3) = -o * s.frame_v2(node);
    J.block<3, 1>(3 * b, 5 * b + 4) = o * s.frame_v1(node);
    const double second = -p.weight[bb] * o * p.normal.dot(s.director(node));
    rotational(5 * b + 3) = second;
    rotational(5 * b + 4) = second;
  }
  Eigen::MatrixXd H = J.transpose() * v.hessian.topLeftCorner(3 * nb, 3 * nb) * J;
  H.diagonal() += rotational;
  for (int k = 0; k < p.count; ++k)
    if (pair.is_fixed(p.dof[static_cast<std::size_t>(k)])) {
      H.row(k).setZero();
      H.col(k).setZero();
    }
  return H;
}

}  // namespace

TubePairSystem::TubePairSystem(kernels::ShellSystem& outer, const mesh::ShellMesh& outer_mesh,
                               kernels::ShellSystem& inner, const mesh::ShellMesh& inner_mesh,
                               TubePairOptions options)
    : outer_(outer), inner_(inner), options_(options) {
  if (outer_mesh.nodes() != outer.nodes() || inner_mesh.nodes() != inner.nodes())
    throw std::invalid_argument("TubePairSystem: a mesh does not match its shell system");
  if (!(options_.eps_N > 0.0)) throw std::invalid_argument("TubePairSystem: eps_N must be > 0");
  if (options_.law == ContactLaw::penalty && !(options_.penalty_stiffness > 0.0))
    throw std::invalid_argument("TubePairSystem: penalty_stiffness must be > 0");
  if (!(options_.projection.free_edge_band >= 0.0 &&
        options_.projection.free_edge_band < options_.broad.search_radius))
    throw std::invalid_argument(
        "TubePairSystem: projection.free_edge_band must be in [0, broad.search_radius)");
  surfaces_ = std::make_unique<TubePairSurfaces>(outer_mesh, inner_mesh, options_.symmetric);
  const std::size_t points = inner.nodes() + (options_.symmetric ? outer.nodes() : 0);
  lambda_.assign(points, 0.0);
  had_contact_.assign(points, 0);
  contacts_.resize(points);
  hessian_.resize(points);
  saddle_index_.assign(points, -1);
  refresh_surfaces();
  broad_ =
      std::make_unique<BroadPhase>(surfaces_->inner_outside, surfaces_->outer_bore, options_.broad);
  if (options_.symmetric)
    broad_swapped_ = std::make_unique<BroadPhase>(surfaces_->outer_bore, surfaces_->inner_outside,
                                                  options_.broad);
}

TubePairSystem::~TubePairSystem() = default;

bool TubePairSystem::is_fixed(std::size_t dof) const {
  return dof < outer_.dofs() ? outer_.is_fixed(dof) : inner_.is_fixed(dof - outer_.dofs());
}

ConstraintFunction TubePairSystem::law_function(const ContactPoint& p) const {
  if (options_.law == ContactLaw::constraint_function)
    return constraint_function(p.gap, p.lambda, p.taper * options_.eps_N);
  const PenaltyResult pr = penalty(p.gap, p.taper * options_.penalty_stiffness);
  return ConstraintFunction{.w = p.lambda - pr.lambda, .w_g = pr.stiffness, .w_lambda = 1.0};
}

MultiplierSolve TubePairSystem::local_multiplier(const ContactPoint& p) const {
  if (options_.law == ContactLaw::constraint_function)
    return solve_multiplier(p.gap, p.taper * options_.eps_N);
  return MultiplierSolve{.valid = true,
                         .lambda = penalty(p.gap, p.taper * options_.penalty_stiffness).lambda};
}

void TubePairSystem::number_multipliers() {
  multipliers_ = 0;
  for (std::size_t i = 0; i < contacts_.size(); ++i)
    saddle_index_[i] = contacts_[i].found ? static_cast<long>(multipliers_++) : -1;
}

void TubePairSystem::refresh_surfaces() {
  // The shells' own state Views: the surfaces' update is a kernel reading them.
  surfaces_->outer_bore.update(outer_.positions(), outer_.directors());
  surfaces_->inner_outside.update(inner_.positions(), inner_.directors());
}

double TubePairSystem::evaluate(bool with_tangent) {
  const double energy = outer_.evaluate(with_tangent) + inner_.evaluate(with_tangent);
  update_contacts();
  return energy;
}

void TubePairSystem::update_contacts() {
  refresh_surfaces();
  const std::size_t n_inner = inner_.nodes();
  for (std::size_t i = 0; i < contacts_.size(); ++i) {
    hessian_[i].resize(0, 0);
    contacts_[i] = ContactPoint{};
    contacts_[i].index = static_cast<int>(i);
    contacts_[i].role = i < n_inner ? 0 : 1;
    contacts_[i].node = static_cast<int>(i < n_inner ? i : i - n_inner);
    const ContactSurface& contactor =
        i < n_inner ? surfaces_->inner_outside : surfaces_->outer_bore;
    contacts_[i].area = contactor.tributary_area(static_cast<std::size_t>(contacts_[i].node));
  }
  const double eps = options_.eps_N;
  const std::size_t off = inner_offset();
  for (int role = 0; role < (options_.symmetric ? 2 : 1); ++role) {
    // Role 0: inner nodes (DOFs from off) against bore faces (DOFs from 0); role 1 the reverse.
    BroadPhase& broad = role == 0 ? *broad_ : *broad_swapped_;
    const ContactSurface& contactor = role == 0 ? surfaces_->inner_outside : surfaces_->outer_bore;
    const ContactSurface& target = role == 0 ? surfaces_->outer_bore : surfaces_->inner_outside;
    const kernels::ShellSystem& contactor_shell = role == 0 ? inner_ : outer_;
    const kernels::ShellSystem& target_shell = role == 0 ? outer_ : inner_;
    const std::size_t contactor_base = role == 0 ? off : 0, target_base = role == 0 ? 0 : off;
    broad.update();
    const std::vector<NodeContact> nc =
        closest_faces(contactor, target, broad.candidate_pairs(), options_.projection);
    for (const NodeContact& c : nc) {
      const std::size_t i = (role == 0 ? 0 : n_inner) + static_cast<std::size_t>(c.node);
      ContactPoint& p = contacts_[i];
      p.candidates = c.candidates;
      p.status = c.projection.status;
      if (!c.found()) continue;
      p.found = true;
      p.face = c.face;
      p.status = c.projection.status;
      p.gap = c.projection.gap;
      p.taper = c.projection.taper;
      p.normal = c.projection.normal;
      p.normal_rate = c.projection.normal_rate;
      const GapGradient gg = gap_gradient(c.projection);
      const Vec3& n = p.normal;
      // Row entries: node b's 5 DOFs. b = 0: the contactor node; b >= 1: the face's nodes.
      p.count = 5 * gg.count;
      for (int b = 0; b < gg.count; ++b) {
        const double cb = gg.coeff[static_cast<std::size_t>(b)];
        const kernels::ShellSystem& s = b == 0 ? contactor_shell : target_shell;
        const std::size_t node = b == 0 ? static_cast<std::size_t>(c.node)
                                        : static_cast<std::size_t>(target.face_node(
                                              static_cast<std::size_t>(c.face), b - 1));
        const double offset = (b == 0 ? contactor : target).offset(node);  // sigma t / 2
        const std::size_t base = (b == 0 ? contactor_base : target_base) + 5 * node;
        const double entries[5] = {cb * n.x(), cb * n.y(), cb * n.z(),
                                   -cb * offset * n.dot(s.frame_v2(node)),
                                   cb * offset * n.dot(s.frame_v1(node))};
        for (std::size_t d = 0; d < 5; ++d) {
          const std::size_t k = 5 * static_cast<std::size_t>(b) + d;
          p.dof[k] = base + d;
          p.grad[k] = s.is_fixed(5 * node + d) ? 0.0 : entries[d];
        }
        const auto bb = static_cast<std::size_t>(b);
        p.weight[bb] = cb;
        p.arm_alpha[bb] = -cb * offset * s.frame_v2(node);
        p.arm_beta[bb] = cb * offset * s.frame_v1(node);
      }
      if (options_.geometric_stiffness)
        hessian_[i] = gap_hessian_in_dofs(
            p, gap_second_variation(c.projection, target.face(static_cast<std::size_t>(c.face))),
            contactor, target, contactor_shell, target_shell, contactor_base, target_base, *this);
      const MultiplierSolve m = local_multiplier(p);
      if (!had_contact_[i]) {
        lambda_[i] = m.valid ? m.lambda : std::sqrt(p.taper * eps);
      } else if (options_.multipliers == MultiplierUpdate::local && m.valid) {
        lambda_[i] = m.lambda;
      }
    }
  }
  for (std::size_t i = 0; i < contacts_.size(); ++i) {
    ContactPoint& p = contacts_[i];
    if (!p.found) lambda_[i] = 0.0;
    had_contact_[i] = p.found ? 1 : 0;
    p.lambda = lambda_[i];
    if (p.found) p.cf = law_function(p);
  }
  number_multipliers();
  rows_stale_ = true;
}

void TubePairSystem::internal_force(const Vector& f) const {
  Vector fo("pair::fo", outer_.dofs()), fi("pair::fi", inner_.dofs());
  outer_.internal_force(fo);
  inner_.internal_force(fi);
  put_part(fo, 0, f);
  put_part(fi, inner_offset(), f);
}

const ContactRows& TubePairSystem::rows() const {
  if (rows_stale_) {
    rows_.assign(contacts_, hessian_, dofs());
    rows_stale_ = false;
  }
  return rows_;
}

void TubePairSystem::contact_force(const Vector& f) const {
  solvers::blas::fill(0.0, f);
  rows().add_force(1.0, f);
}

void TubePairSystem::local_contact_force(const Vector& f) const {
  for (std::size_t k = 0; k < dofs(); ++k) f(k) = 0.0;
  for (const ContactPoint& p : contacts_) {
    if (!p.found) continue;
    const MultiplierSolve m = local_multiplier(p);
    if (!m.valid) continue;
    for (int k = 0; k < p.count; ++k)
      f(p.dof[static_cast<std::size_t>(k)]) += m.lambda * p.grad[static_cast<std::size_t>(k)];
  }
}

void TubePairSystem::set_local_multipliers() {
  for (std::size_t i = 0; i < contacts_.size(); ++i) {
    ContactPoint& p = contacts_[i];
    if (!p.found) continue;
    const MultiplierSolve m = local_multiplier(p);
    if (m.valid) lambda_[i] = m.lambda;
    p.lambda = lambda_[i];
    p.cf = law_function(p);
  }
  rows_stale_ = true;
}

void TubePairSystem::set_multipliers(const std::vector<double>& lambda) {
  if (lambda.size() != contacts_.size())
    throw std::invalid_argument(
        "TubePairSystem::set_multipliers: " + std::to_string(lambda.size()) + " multipliers for " +
        std::to_string(contacts_.size()) + " contact points");
  for (std::size_t i = 0; i < contacts_.size(); ++i) {
    ContactPoint& p = contacts_[i];
    if (!p.found) continue;
    lambda_[i] = std::max(0.0, lambda[i]);
    p.lambda = lambda_[i];
    p.cf = law_function(p);
  }
  rows_stale_ = true;
}

void TubePairSystem::residual(const Vector& f_ext, const Vector& r) const {
  Vector fc("pair::fc", dofs());
  internal_force(r);
  contact_force(fc);
  const exec::View<char*> fixed_o = outer_.fixed_mask(), fixed_i = inner_.fixed_mask();
  const std::size_t off = inner_offset();
  exec::parallel_for(
      "pair::residual", dofs(), CTRFE_LAMBDA(fixed_o, fixed_i, off, r, f_ext, fc)(std::size_t k) {
        const bool fixed = k < off ? fixed_o(k) != 0 : fixed_i(k - off) != 0;
        r(k) = fixed ? 0.0 : r(k) - f_ext(k) - fc(k);
      });
}

namespace {

/// One column of the base matrix: a shell block's column, its rows shifted by `offset`.
struct BaseColumn {
  const int* rows = nullptr;
  const double* values = nullptr;
  int count = 0;
  int offset = 0;
};

/// base + sum_i k_i G_i^T G_i (n x n, compressed, column-major, rows sorted), built column by
/// column: base(j) gives column j of the base (its rows sorted, no duplicates). The result is
/// bitwise the setFromTriplets of the base's entries followed by the contact triplets
/// (dof_a, dof_b, k_i g_a g_b) in contact-point order (a-major, zero g entries skipped), which
/// is what assemble() built before: the same pattern (explicit zeros kept) and each entry summed
/// in the same order, ((base + c_1) + c_2) + ... over the contact points in order (a contact
/// point's G row has distinct DOFs: the contactor node and the face's distinct nodes, so it adds
/// at most once to an entry), each term k * g_a * g_b evaluated as before. No triplet list:
/// the work is one multiply-add per contact term into a dense column accumulator, a sort of
/// each contact column's new rows and one pass over the base.
template <class Base>
Eigen::SparseMatrix<double> with_contact_terms(const std::vector<ContactPoint>& contacts, int n,
                                               Eigen::Index base_nonzeros, Base base,
                                               detail::ContactAssembly& w) {
  // Incidence: per column DOF, the (contact point, entry) pairs with a nonzero G entry there.
  const auto un = static_cast<std::size_t>(n);
  w.start.assign(un + 1, 0);
  Eigen::Index contact_terms = 0;
  for (const ContactPoint& p : contacts) {
    if (!p.found) continue;
    Eigen::Index nonzero = 0;
    for (std::size_t b = 0; b < static_cast<std::size_t>(p.count); ++b)
      if (p.grad[b] != 0.0) {
        ++w.start[p.dof[b] + 1];
        ++nonzero;
      }
    contact_terms += nonzero * nonzero;
  }
  for (std::size_t j = 0; j < un; ++j) w.start[j + 1] += w.start[j];
  w.hits.resize(static_cast<std::size_t>(w.start[un]));
  for (std::size_t c = 0; c < contacts.size(); ++c) {
    const ContactPoint& p = contacts[c];
    if (!p.found) continue;
    for (std::size_t b = 0; b < static_cast<std::size_t>(p.count); ++b)
      if (p.grad[b] != 0.0)
        w.hits[static_cast<std::size_t>(w.start[p.dof[b]]++)] = {static_cast<int>(c),
                                                                 static_cast<int>(b)};
  }
  for (std::size_t j = un; j > 0; --j) w.start[j] = w.start[j - 1];
  w.start[0] = 0;
  w.column.resize(un);
  w.stamp.assign(un, -1);

  Eigen::SparseMatrix<double> K(n, n);
  K.resizeNonZeros(base_nonzeros + contact_terms);  // an upper bound; trimmed below
  int* outer = K.outerIndexPtr();
  int* inner = K.innerIndexPtr();
  double* value = K.valuePtr();
  int nnz = 0;
  for (int j = 0; j < n; ++j) {
    outer[j] = nnz;
    const BaseColumn bc = base(j);
    const int h0 = w.start[static_cast<std::size_t>(j)];
    const int h1 = w.start[static_cast<std::size_t>(j) + 1];
    if (h0 == h1) {
      for (int k = 0; k < bc.count; ++k, ++nnz) {
        inner[nnz] = bc.rows[k] + bc.offset;
        value[nnz] = bc.values[k];
      }
      continue;
    }
    for (int k = 0; k < bc.count; ++k) {
      const auto r = static_cast<std::size_t>(bc.rows[k] + bc.offset);
      w.column[r] = bc.values[k];
      w.stamp[r] = j;
    }
    w.rows.clear();
    for (int h = h0; h < h1; ++h) {
      const std::array<int, 2> hit = w.hits[static_cast<std::size_t>(h)];
      const ContactPoint& p = contacts[static_cast<std::size_t>(hit[0])];
      const double k = p.cf.stiffness();
      const double gb = p.grad[static_cast<std::size_t>(hit[1])];
      for (std::size_t a = 0; a < static_cast<std::size_t>(p.count); ++a) {
        const double ga = p.grad[a];
        if (ga == 0.0) continue;
        const std::size_t r = p.dof[a];
        const double term = k * ga * gb;
        if (w.stamp[r] == j) {
          w.column[r] += term;
        } else {
          w.stamp[r] = j;
          w.column[r] = term;
          w.rows.push_back(static_cast<int>(r));
        }
      }
    }
    std::sort(w.rows.begin(), w.rows.end());
    // Merge the base's rows with the new ones (disjoint, both sorted).
    int kb = 0;
    std::size_t kn = 0;
    while (kb < bc.count || kn < w.rows.size()) {
      const int r = (kn == w.rows.size() || (kb < bc.count && bc.rows[kb] + bc.offset < w.rows[kn]))
                        ? bc.rows[kb++] + bc.offset
                        : w.rows[kn++];
      inner[nnz] = r;
      value[nnz] = w.column[static_cast<std::size_t>(r)];
      ++nnz;
    }
  }
  outer[n] = nnz;
  K.data().resize(nnz);
  return K;
}

/// The base column j of the block diagonal [Ko 0; 0 Ki] (both compressed; Ki's rows and columns
/// shifted by Ko's size).
BaseColumn block_column(const Eigen::SparseMatrix<double>& Ko,
                        const Eigen::SparseMatrix<double>& Ki, int j) {
  const int no = static_cast<int>(Ko.cols());
  const Eigen::SparseMatrix<double>& K = j < no ? Ko : Ki;
  const int c = j < no ? j : j - no;
  const int begin = K.outerIndexPtr()[c];
  return BaseColumn{K.innerIndexPtr() + begin, K.valuePtr() + begin,
                    K.outerIndexPtr()[c + 1] - begin, j < no ? 0 : no};
}

}  // namespace

Eigen::SparseMatrix<double> TubePairSystem::contact_tangent() const {
  Eigen::SparseMatrix<double> k = with_contact_terms(
      contacts_, static_cast<int>(dofs()), 0, [](int) { return BaseColumn{}; }, work_);
  if (options_.geometric_stiffness) k += geometric_tangent();
  return k;
}

Eigen::SparseMatrix<double> TubePairSystem::geometric_tangent() const {
  std::vector<Eigen::Triplet<double>> t;
  for (const ContactPoint& p : contacts_) {
    const Eigen::MatrixXd& H = hessian_[static_cast<std::size_t>(p.index)];
    if (!p.found || H.size() == 0) continue;
    for (int j = 0; j < p.count; ++j)
      for (int i = 0; i < p.count; ++i)
        if (H(i, j) != 0.0)
          t.emplace_back(static_cast<int>(p.dof[static_cast<std::size_t>(i)]),
                         static_cast<int>(p.dof[static_cast<std::size_t>(j)]), -p.lambda * H(i, j));
  }
  const auto n = static_cast<int>(dofs());
  Eigen::SparseMatrix<double> m(n, n);
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

namespace {

/// The two shells' masked K as triplets (outer block first, inner shifted by off).
void add_shell_triplets(const kernels::ShellSystem& outer, const kernels::ShellSystem& inner,
                        int off, std::vector<Eigen::Triplet<double>>& t) {
  const Eigen::SparseMatrix<double> Ko = outer.assemble(), Ki = inner.assemble();
  for (int c = 0; c < Ko.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(Ko, c); it; ++it)
      t.emplace_back(static_cast<int>(it.row()), static_cast<int>(it.col()), it.value());
  for (int c = 0; c < Ki.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(Ki, c); it; ++it)
      t.emplace_back(off + static_cast<int>(it.row()), off + static_cast<int>(it.col()),
                     it.value());
}

}  // namespace

Eigen::SparseMatrix<double> TubePairSystem::assemble() const {
  Eigen::SparseMatrix<double> Ko = outer_.assemble(), Ki = inner_.assemble();
  Ko.makeCompressed();
  Ki.makeCompressed();
  Eigen::SparseMatrix<double> k = with_contact_terms(
      contacts_, static_cast<int>(dofs()), Ko.nonZeros() + Ki.nonZeros(),
      [&](int j) { return block_column(Ko, Ki, j); }, work_);
  if (options_.geometric_stiffness) k += geometric_tangent();
  return k;
}

Eigen::SparseMatrix<double> TubePairSystem::assemble_shells() const {
  Eigen::SparseMatrix<double> Ko = outer_.assemble(), Ki = inner_.assemble();
  Ko.makeCompressed();
  Ki.makeCompressed();
  const std::vector<ContactPoint> none;
  return with_contact_terms(
      none, static_cast<int>(dofs()), Ko.nonZeros() + Ki.nonZeros(),
      [&](int j) { return block_column(Ko, Ki, j); }, work_);
}

bool TubePairSystem::saddle_coupled(const ContactPoint& p) const {
  return p.found && p.cf.w_g > 1e-12 * p.cf.w_lambda;
}

Eigen::SparseMatrix<double> TubePairSystem::assemble_saddle() const {
  std::vector<Eigen::Triplet<double>>& t = triplets_;
  t.clear();
  add_shell_triplets(outer_, inner_, static_cast<int>(inner_offset()), t);
  if (options_.geometric_stiffness) {
    // The normal's variation belongs to K (it is -lambda d2g/du2, not part of the condensation).
    const Eigen::SparseMatrix<double> kg = geometric_tangent();
    for (int c = 0; c < kg.outerSize(); ++c)
      for (Eigen::SparseMatrix<double>::InnerIterator it(kg, c); it; ++it)
        t.emplace_back(static_cast<int>(it.row()), static_cast<int>(it.col()), it.value());
  }
  const auto n = static_cast<int>(dofs());
  for (const ContactPoint& p : contacts_) {
    if (!p.found) continue;
    const int j = n + static_cast<int>(saddle_index_[static_cast<std::size_t>(p.index)]);
    if (!saddle_coupled(p)) {
      t.emplace_back(j, j, -1.0);
      continue;
    }
    t.emplace_back(j, j, -p.cf.w_lambda / p.cf.w_g);
    for (int k = 0; k < p.count; ++k) {
      const double g = p.grad[static_cast<std::size_t>(k)];
      if (g == 0.0) continue;
      const auto d = static_cast<int>(p.dof[static_cast<std::size_t>(k)]);
      t.emplace_back(d, j, -g);
      t.emplace_back(j, d, -g);
    }
  }
  const auto size = static_cast<Eigen::Index>(dofs() + multipliers_);
  Eigen::SparseMatrix<double> A(size, size);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

void TubePairSystem::saddle_rhs(const Vector& r, const Vector& b) const {
  const std::size_t n = dofs();
  for (std::size_t k = 0; k < n; ++k) b(k) = -r(k);
  for (const ContactPoint& p : contacts_) {
    if (!p.found) continue;
    const auto j = n + static_cast<std::size_t>(saddle_index_[static_cast<std::size_t>(p.index)]);
    if (saddle_coupled(p)) {
      b(j) = p.cf.w / p.cf.w_g;
      continue;
    }
    // Decoupled: dlambda = -w / w_lambda is known; its force -G^T dlambda goes to the right.
    const double dl = -p.cf.w / p.cf.w_lambda;
    b(j) = -dl;
    for (int k = 0; k < p.count; ++k)
      b(p.dof[static_cast<std::size_t>(k)]) += dl * p.grad[static_cast<std::size_t>(k)];
  }
  for (std::size_t k = 0; k < n; ++k)
    if (is_fixed(k)) b(k) = 0.0;
}

void TubePairSystem::update_saddle(const Vector& x, double step) {
  const std::size_t n = dofs();
  for (const ContactPoint& p : contacts_) {
    if (!p.found) continue;
    const auto j = n + static_cast<std::size_t>(saddle_index_[static_cast<std::size_t>(p.index)]);
    lambda_[static_cast<std::size_t>(p.index)] = std::max(0.0, p.lambda + step * x(j));
  }
  Vector uo("pair::duo", outer_.dofs()), ui("pair::dui", inner_.dofs());
  for (std::size_t k = 0; k < uo.size(); ++k) uo(k) = step * x(k);
  for (std::size_t k = 0; k < ui.size(); ++k) ui(k) = step * x(inner_offset() + k);
  outer_.update(uo);
  inner_.update(ui);
}

void TubePairSystem::condensed_rhs(const Vector& r, const Vector& b) const {
  for (std::size_t k = 0; k < dofs(); ++k) b(k) = -r(k);
  for (const ContactPoint& p : contacts_) {
    if (!p.found) continue;
    const double s = p.cf.w / p.cf.w_lambda;
    for (int k = 0; k < p.count; ++k)
      b(p.dof[static_cast<std::size_t>(k)]) -= s * p.grad[static_cast<std::size_t>(k)];
  }
  for (std::size_t k = 0; k < dofs(); ++k)
    if (is_fixed(k)) b(k) = 0.0;
}

namespace {

double predicted_gap_change(const ContactPoint& p, const TubePairSystem::Vector& du) {
  double dg = 0.0;
  for (int k = 0; k < p.count; ++k)
    dg += p.grad[static_cast<std::size_t>(k)] * du(p.dof[static_cast<std::size_t>(k)]);
  return dg;
}

}  // namespace

double TubePairSystem::max_step(const Vector& du, double keep) const {
  double step = 1.0;
  for (const ContactPoint& p : contacts_) {
    if (!p.found || !(p.gap > 0.0)) continue;
    const double dg = predicted_gap_change(p, du);
    if (dg < 0.0) step = std::min(step, (1.0 - keep) * p.gap / -dg);
  }
  return step;
}

void TubePairSystem::multiplier_increments(const Vector& du, std::vector<double>& dlambda) const {
  dlambda.assign(contacts_.size(), 0.0);
  for (const ContactPoint& p : contacts_)
    if (p.found)
      dlambda[static_cast<std::size_t>(p.index)] =
          p.cf.predicted_multiplier(p.lambda, predicted_gap_change(p, du)) - p.lambda;
}

void TubePairSystem::update(const Vector& du, double step) {
  multiplier_increments(du, dlambda_);
  for (const ContactPoint& p : contacts_) {
    if (!p.found) continue;
    const auto i = static_cast<std::size_t>(p.index);
    lambda_[i] = std::max(0.0, p.lambda + step * dlambda_[i]);
  }
  Vector uo("pair::duo", outer_.dofs()), ui("pair::dui", inner_.dofs());
  take_part(du, 0, uo);
  take_part(du, inner_offset(), ui);
  solvers::blas::scale(step, uo, uo);
  solvers::blas::scale(step, ui, ui);
  outer_.update(uo);
  inner_.update(ui);
}

TubePairSystem::State TubePairSystem::save() const {
  return {outer_.save(), inner_.save(), lambda_, had_contact_, contacts_, hessian_};
}

void TubePairSystem::restore(const State& s) {
  outer_.restore(s.outer);
  inner_.restore(s.inner);
  lambda_ = s.lambda;
  had_contact_ = s.had_contact;
  contacts_ = s.contacts;
  hessian_ = s.hessian;
  rows_stale_ = true;
  number_multipliers();
}

void TubePairSystem::set_contact_history(const ContactHistory& h) {
  if (h.lambda.size() != lambda_.size() || h.had_contact.size() != had_contact_.size())
    throw std::invalid_argument(
        "TubePairSystem::set_contact_history: " + std::to_string(h.lambda.size()) +
        " multipliers for " + std::to_string(lambda_.size()) + " contact points");
  lambda_ = h.lambda;
  had_contact_ = h.had_contact;
}

ContactSummary TubePairSystem::summary(double active_threshold) const {
  ContactSummary s;
  s.contactor_nodes = static_cast<int>(contacts_.size());
  s.min_gap = std::numeric_limits<double>::infinity();
  for (const ContactPoint& p : contacts_) {
    if (!p.found) {
      if (p.candidates > 0 && s.unprojected++ == 0) s.first_unprojected = p.index;
      continue;
    }
    ++s.found;
    if (p.lambda > active_threshold) ++s.active;
    if (p.gap < s.min_gap) s.closest = p.index;
    s.min_gap = std::min(s.min_gap, p.gap);
    s.max_lambda = std::max(s.max_lambda, p.lambda);
    s.total_lambda += p.lambda;
    if (s.worst_constraint < 0 || std::abs(p.cf.w) > s.max_constraint) s.worst_constraint = p.index;
    s.max_constraint = std::max(s.max_constraint, std::abs(p.cf.w));
    s.max_penetration = std::max(s.max_penetration, -p.gap);
  }
  return s;
}

std::string describe(const ContactPoint& p) {
  std::ostringstream s;
  s << (p.role == 0 ? "inner" : "outer") << " node " << p.node << " (";
  if (p.found)
    s << (p.role == 0 ? "outer" : "inner") << " face " << p.face << ", gap " << p.gap
      << " mm, lambda " << p.lambda << " N, w " << p.cf.w << ", ";
  else
    s << "no contact point, " << p.candidates << " candidate faces, ";
  s << to_string(p.status) << ")";
  return s.str();
}

}  // namespace ctrfe::contact
