// SPDX-License-Identifier: MIT
#include "contact/contact_rows.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "contact/contact_laws.hpp"
#include "core/exec/parallel.hpp"

namespace ctrfe::contact {

namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// v_rel = B_r x over row r's node blocks (contact_point.hpp).
CTRFE_DEVICE_FUNCTION inline Vec3 relative_motion(const exec::View<int*>& count,
                                                  const exec::View<int**>& dof,
                                                  const exec::View<double**>& weight,
                                                  const exec::View<double***>& arm_alpha,
                                                  const exec::View<double***>& arm_beta,
                                                  const solvers::Vector& x, std::size_t r) {
  Vec3 v = Vec3::Zero();
  const auto blocks = static_cast<std::size_t>(count(r)) / 5;
  for (std::size_t b = 0; b < blocks; ++b) {
    const auto base = static_cast<std::size_t>(dof(r, 5 * b));
    const Vec3 alpha(arm_alpha(r, b, 0), arm_alpha(r, b, 1), arm_alpha(r, b, 2));
    const Vec3 beta(arm_beta(r, b, 0), arm_beta(r, b, 1), arm_beta(r, b, 2));
    v += weight(r, b) * Vec3(x(base), x(base + 1), x(base + 2)) + alpha * x(base + 3) +
         beta * x(base + 4);
  }
  return v;
}

/// Row r's slots of B_r^T F: per block the weight times F, then the arms' dot products with F.
CTRFE_DEVICE_FUNCTION inline void spread(const exec::View<int*>& count,
                                         const exec::View<double**>& weight,
                                         const exec::View<double***>& arm_alpha,
                                         const exec::View<double***>& arm_beta, const Vec3& F,
                                         const exec::View<double**>& slot, std::size_t r) {
  const auto blocks = static_cast<std::size_t>(count(r)) / 5;
  for (std::size_t b = 0; b < blocks; ++b) {
    const Vec3 alpha(arm_alpha(r, b, 0), arm_alpha(r, b, 1), arm_alpha(r, b, 2));
    const Vec3 beta(arm_beta(r, b, 0), arm_beta(r, b, 1), arm_beta(r, b, 2));
    for (std::size_t d = 0; d < 3; ++d) slot(r, 5 * b + d) = weight(r, b) * F(long(d));
    slot(r, 5 * b + 3) = alpha.dot(F);
    slot(r, 5 * b + 4) = beta.dot(F);
  }
}

}  // namespace

void ContactRows::assign(const std::vector<ContactPoint>& points,
                         const std::vector<Eigen::MatrixXd>& hessians, std::size_t dofs) {
  std::vector<const ContactPoint*> found;
  bool any_hessian = false;
  for (const ContactPoint& p : points) {
    if (!p.found) continue;
    if (p.count < 0 || std::size_t(p.count) > kEntries || p.count % 5 != 0)
      throw std::invalid_argument("ContactRows: contact point " + std::to_string(p.index) +
                                  " has " + std::to_string(p.count) +
                                  " row entries (5 per node, at most " + std::to_string(kEntries) +
                                  ")");
    found.push_back(&p);
    if (!hessians.empty() && hessians[std::size_t(p.index)].size() > 0) any_hessian = true;
  }
  rows_ = found.size();
  dofs_ = dofs;
  if (rows_ > capacity_ || !count_.is_allocated()) {
    capacity_ = std::max<std::size_t>(rows_, capacity_ + capacity_ / 4 + 8);
    count_ = exec::View<int*>("contact_rows::count", capacity_);
    dof_ = exec::View<int**>("contact_rows::dof", capacity_, kEntries);
    grad_ = exec::View<double**>("contact_rows::grad", capacity_, kEntries);
    scalars_ = exec::View<double**>("contact_rows::scalars", capacity_, 6);
    normal_ = exec::View<double**>("contact_rows::normal", capacity_, 3);
    weight_ = exec::View<double**>("contact_rows::weight", capacity_, kBlocks);
    arm_alpha_ = exec::View<double***>("contact_rows::arm_alpha", capacity_, kBlocks, 3);
    arm_beta_ = exec::View<double***>("contact_rows::arm_beta", capacity_, kBlocks, 3);
    slot_ = exec::View<double**>("contact_rows::slot", capacity_, kEntries);
    slot2_ = exec::View<double**>("contact_rows::slot2", capacity_, kEntries);
    block_slot_ = exec::View<double***>("contact_rows::block_slot", capacity_, kBlocks, 25);
    gather_slot_ = exec::View<int*>("contact_rows::gather_slot", capacity_ * kEntries);
    hessian_ = {};
  }
  has_hessian_ = any_hessian;
  if (has_hessian_ && hessian_.extent(0) < capacity_)
    hessian_ = exec::View<double***>("contact_rows::hessian", capacity_, kEntries, kEntries);
  if (gather_ptr_.size() != dofs + 1) gather_ptr_ = exec::View<int*>("contact_rows::ptr", dofs + 1);

  // The rows on the host (mirrors: the same memory unless the device's is apart), then moved.
  const auto count = exec::create_mirror_view(count_);
  const auto dof = exec::create_mirror_view(dof_);
  const auto grad = exec::create_mirror_view(grad_);
  const auto scalars = exec::create_mirror_view(scalars_);
  const auto normal = exec::create_mirror_view(normal_);
  const auto weight = exec::create_mirror_view(weight_);
  const auto arm_alpha = exec::create_mirror_view(arm_alpha_);
  const auto arm_beta = exec::create_mirror_view(arm_beta_);
  std::vector<int> ptr(dofs + 1, 0);
  for (std::size_t r = 0; r < rows_; ++r) {
    const ContactPoint& p = *found[r];
    count(r) = p.count;
    for (std::size_t k = 0; k < kEntries; ++k) {
      const bool used = int(k) < p.count;
      if (used && p.dof[k] >= dofs)
        throw std::invalid_argument("ContactRows: contact point " + std::to_string(p.index) +
                                    " names DOF " + std::to_string(p.dof[k]) + " of " +
                                    std::to_string(dofs));
      dof(r, k) = used ? int(p.dof[k]) : 0;
      grad(r, k) = used ? p.grad[k] : 0.0;
      if (used) ++ptr[p.dof[k] + 1];
    }
    const bool own_hessian = has_hessian_ && hessians[std::size_t(p.index)].size() > 0;
    scalars(r, 0) = p.lambda;
    scalars(r, 1) = p.cf.stiffness();
    scalars(r, 2) = p.gap;
    scalars(r, 3) = own_hessian ? 1.0 : 0.0;
    scalars(r, 4) = p.area;
    scalars(r, 5) = p.cf.predicted_multiplier(p.lambda, 0.0);
    for (std::size_t d = 0; d < 3; ++d) normal(r, d) = p.normal(long(d));
    for (std::size_t b = 0; b < kBlocks; ++b) {
      weight(r, b) = p.weight[b];
      for (std::size_t d = 0; d < 3; ++d) {
        arm_alpha(r, b, d) = p.arm_alpha[b](long(d));
        arm_beta(r, b, d) = p.arm_beta[b](long(d));
      }
    }
  }
  if (has_hessian_) {
    const auto hessian = exec::create_mirror_view(hessian_);
    for (std::size_t r = 0; r < rows_; ++r) {
      const Eigen::MatrixXd& h = hessians[std::size_t(found[r]->index)];
      for (std::size_t i = 0; i < kEntries; ++i)
        for (std::size_t j = 0; j < kEntries; ++j)
          hessian(r, i, j) = long(i) < h.rows() && long(j) < h.cols() ? h(long(i), long(j)) : 0.0;
    }
    exec::deep_copy(hessian_, hessian);
  }
  exec::deep_copy(count_, count);
  exec::deep_copy(dof_, dof);
  exec::deep_copy(grad_, grad);
  exec::deep_copy(scalars_, scalars);
  exec::deep_copy(normal_, normal);
  exec::deep_copy(weight_, weight);
  exec::deep_copy(arm_alpha_, arm_alpha);
  exec::deep_copy(arm_beta_, arm_beta);

  // By DOF, its row entries in row order.
  for (std::size_t d = 0; d < dofs; ++d) ptr[d + 1] += ptr[d];
  std::vector<int> slots(std::size_t(ptr[dofs])), fill(ptr.begin(), ptr.end() - 1);
  for (std::size_t r = 0; r < rows_; ++r)
    for (std::size_t k = 0; k < std::size_t(found[r]->count); ++k)
      slots[std::size_t(fill[found[r]->dof[k]]++)] = int(r * kEntries + k);
  exec::copy_from_host(gather_ptr_, ptr.data(), ptr.size());
  exec::copy_from_host(gather_slot_, slots.data(), slots.size());
}

void ContactRows::gather(const Vector& y, bool subtract, bool second) const {
  const exec::View<int*> ptr = gather_ptr_, slot_of = gather_slot_;
  const exec::View<double**> slot = slot_, slot2 = slot2_;
  exec::parallel_for(
      "contact::gather", dofs_,
      CTRFE_LAMBDA(ptr, slot_of, slot, slot2, y, subtract, second)(std::size_t d) {
        double s = y(d);
        for (auto q = std::size_t(ptr(d)); q < std::size_t(ptr(d + 1)); ++q) {
          const auto r = std::size_t(slot_of(q)) / kEntries, k = std::size_t(slot_of(q)) % kEntries;
          s = subtract ? s - slot(r, k) : s + slot(r, k);
          if (second) s += slot2(r, k);
        }
        y(d) = s;
      });
}

void ContactRows::add_force(double scale, const Vector& y, Multiplier m) const {
  if (scale != 1.0 && scale != -1.0)
    throw std::invalid_argument("ContactRows::add_force: scale must be +1 or -1");
  if (rows_ == 0) return;
  const exec::View<int*> count = count_;
  const exec::View<double**> grad = grad_, scalars = scalars_, slot = slot_;
  // Column 0 is lambda, column 5 the condensed multiplier; the mismatch is their difference.
  const std::size_t plus = m == Multiplier::state ? 0 : 5;
  const bool minus_state = m == Multiplier::mismatch;
  exec::parallel_for(
      "contact::force_rows", rows_,
      CTRFE_LAMBDA(count, grad, scalars, slot, plus, minus_state)(std::size_t r) {
        const double lambda = scalars(r, plus) - (minus_state ? scalars(r, 0) : 0.0);
        for (std::size_t k = 0; k < std::size_t(count(r)); ++k) slot(r, k) = lambda * grad(r, k);
      });
  gather(y, scale < 0.0, false);
}

void ContactRows::add_stiffness(const Vector& x, const Vector& y) const {
  if (rows_ == 0) return;
  const exec::View<int*> count = count_;
  const exec::View<int**> dof = dof_;
  const exec::View<double**> grad = grad_, scalars = scalars_, slot = slot_, slot2 = slot2_;
  const exec::View<double***> hessian = hessian_;
  const bool has_hessian = has_hessian_;
  exec::parallel_for(
      "contact::stiffness_rows", rows_,
      CTRFE_LAMBDA(count, dof, grad, scalars, hessian, has_hessian, slot, slot2, x)(std::size_t r) {
        const auto n = std::size_t(count(r));
        double gx = 0.0;
        for (std::size_t k = 0; k < n; ++k) gx += grad(r, k) * x(std::size_t(dof(r, k)));
        const double s = scalars(r, 1) * gx;  // k_i G_i x
        for (std::size_t k = 0; k < n; ++k) slot(r, k) = s * grad(r, k);
        if (!has_hessian) return;
        const bool own = scalars(r, 3) != 0.0;
        for (std::size_t k = 0; k < n; ++k) {
          double hx = 0.0;  // the geometric term -lambda_i d2g_i/du2 x
          if (own)
            for (std::size_t j = 0; j < n; ++j) hx += hessian(r, k, j) * x(std::size_t(dof(r, j)));
          slot2(r, k) = -scalars(r, 0) * hx;
        }
      });
  gather(y, false, has_hessian_);
}

void ContactRows::add_dissipation_force(const DissipationLaw& law, const Vector& v,
                                        const Vector& d) const {
  if (rows_ == 0) return;
  const exec::View<int*> count = count_;
  const exec::View<int**> dof = dof_;
  const exec::View<double**> scalars = scalars_, normal = normal_, weight = weight_, slot = slot_;
  const exec::View<double***> arm_alpha = arm_alpha_, arm_beta = arm_beta_;
  exec::parallel_for(
      "contact::dissipation_rows", rows_,
      CTRFE_LAMBDA(count, dof, scalars, normal, weight, arm_alpha, arm_beta, slot, law,
                   v)(std::size_t r) {
        const Vec3 n(normal(r, 0), normal(r, 1), normal(r, 2));
        const Vec3 vr = relative_motion(count, dof, weight, arm_alpha, arm_beta, v, r);
        Vec3 F = scalars(r, 4) * damping_share(scalars(r, 2), law.damping_distance) *
                 detail::damping_law(vr, n, law.damping_normal, law.damping_tangential).force;
        if (law.friction > 0.0)
          F -= detail::friction_law(split_velocity(vr, n).tangential, law.friction, scalars(r, 0),
                                    law.friction_velocity)
                   .force;
        spread(count, weight, arm_alpha, arm_beta, F, slot, r);
      });
  gather(d, false, false);
}

void ContactRows::add_dissipation_tangent(const DissipationLaw& law, const Vector& v,
                                          const Vector& x, const Vector& y) const {
  if (rows_ == 0) return;
  const exec::View<int*> count = count_;
  const exec::View<int**> dof = dof_;
  const exec::View<double**> scalars = scalars_, normal = normal_, weight = weight_, slot = slot_;
  const exec::View<double***> arm_alpha = arm_alpha_, arm_beta = arm_beta_;
  exec::parallel_for(
      "contact::dissipation_tangent_rows", rows_,
      CTRFE_LAMBDA(count, dof, scalars, normal, weight, arm_alpha, arm_beta, slot, law, v,
                   x)(std::size_t r) {
        const Vec3 n(normal(r, 0), normal(r, 1), normal(r, 2));
        const Vec3 vr = relative_motion(count, dof, weight, arm_alpha, arm_beta, v, r);
        const Mat3 t = dissipation_tangent(law, vr, n, scalars(r, 0), scalars(r, 2), scalars(r, 4));
        const Vec3 F = t * relative_motion(count, dof, weight, arm_alpha, arm_beta, x, r);
        spread(count, weight, arm_alpha, arm_beta, F, slot, r);
      });
  gather(y, false, false);
}

void ContactRows::gather_blocks(const exec::View<double***>& blocks) const {
  if (blocks.extent(0) * 5 != dofs_ || blocks.extent(1) != 5 || blocks.extent(2) != 5)
    throw std::invalid_argument("ContactRows: blocks must be (" + std::to_string(dofs_ / 5) +
                                ", 5, 5)");
  const exec::View<int*> ptr = gather_ptr_, slot_of = gather_slot_;
  const exec::View<double***> slot = block_slot_;
  // Node n's entries are those of its DOF 5 n (a row holds a node's five DOFs together).
  exec::parallel_for(
      "contact::gather_blocks", blocks.extent(0),
      CTRFE_LAMBDA(ptr, slot_of, slot, blocks)(std::size_t n) {
        for (auto q = std::size_t(ptr(5 * n)); q < std::size_t(ptr(5 * n + 1)); ++q) {
          const auto r = std::size_t(slot_of(q)) / kEntries;
          const auto b = std::size_t(slot_of(q)) % kEntries / 5;
          for (std::size_t i = 0; i < 5; ++i)
            for (std::size_t j = 0; j < 5; ++j) blocks(n, i, j) += slot(r, b, 5 * i + j);
        }
      });
}

void ContactRows::add_stiffness_blocks(const exec::View<double***>& blocks) const {
  if (rows_ == 0) return;
  const exec::View<int*> count = count_;
  const exec::View<double**> grad = grad_, scalars = scalars_;
  const exec::View<double***> hessian = hessian_, slot = block_slot_;
  const bool has_hessian = has_hessian_;
  exec::parallel_for(
      "contact::stiffness_block_rows", rows_,
      CTRFE_LAMBDA(count, grad, scalars, hessian, has_hessian, slot)(std::size_t r) {
        const bool own = has_hessian && scalars(r, 3) != 0.0;
        for (std::size_t b = 0; b < std::size_t(count(r)) / 5; ++b)
          for (std::size_t i = 0; i < 5; ++i)
            for (std::size_t j = 0; j < 5; ++j) {
              const std::size_t ki = 5 * b + i, kj = 5 * b + j;
              double c = scalars(r, 1) * grad(r, ki) * grad(r, kj);  // k_i G^T G
              if (own) c -= scalars(r, 0) * hessian(r, ki, kj);      // - lambda_i H_i
              slot(r, b, 5 * i + j) = c;
            }
      });
  gather_blocks(blocks);
}

void ContactRows::add_dissipation_blocks(const DissipationLaw& law, const Vector& v,
                                         const exec::View<double***>& blocks) const {
  if (rows_ == 0) return;
  const exec::View<int*> count = count_;
  const exec::View<int**> dof = dof_;
  const exec::View<double**> scalars = scalars_, normal = normal_, weight = weight_;
  const exec::View<double***> arm_alpha = arm_alpha_, arm_beta = arm_beta_, slot = block_slot_;
  exec::parallel_for(
      "contact::dissipation_block_rows", rows_,
      CTRFE_LAMBDA(count, dof, scalars, normal, weight, arm_alpha, arm_beta, slot, law,
                   v)(std::size_t r) {
        const Vec3 n(normal(r, 0), normal(r, 1), normal(r, 2));
        const Vec3 vr = relative_motion(count, dof, weight, arm_alpha, arm_beta, v, r);
        const Mat3 t = dissipation_tangent(law, vr, n, scalars(r, 0), scalars(r, 2), scalars(r, 4));
        for (std::size_t b = 0; b < std::size_t(count(r)) / 5; ++b) {
          // B's block b: 3 x 5 (weight I_3, arm_alpha, arm_beta); its block of B^T T B.
          Eigen::Matrix<double, 3, 5> B = Eigen::Matrix<double, 3, 5>::Zero();
          for (int d = 0; d < 3; ++d) {
            B(d, d) = weight(r, b);
            B(d, 3) = arm_alpha(r, b, std::size_t(d));
            B(d, 4) = arm_beta(r, b, std::size_t(d));
          }
          const Eigen::Matrix<double, 5, 5> c = B.transpose() * (t * B);
          for (std::size_t i = 0; i < 5; ++i)
            for (std::size_t j = 0; j < 5; ++j) slot(r, b, 5 * i + j) = c(long(i), long(j));
        }
      });
  gather_blocks(blocks);
}

}  // namespace ctrfe::contact
