// SPDX-License-Identifier: MIT
#pragma once
/// @file contact_laws.hpp
/// Pointwise contact laws: the constraint function of Bathe & Bouzinov (1997) for the normal
/// contact condition, a penalty law beside it, the contact damping of the paper (eq. (14)), and a
/// regularised Coulomb friction. Pure functions of a contact point's gap, multiplier and relative
/// velocity, so each is tested alone.
///
/// Sign conventions (shared with narrow_phase.hpp):
/// - g is the normal gap along the target's contact normal n, g > 0 open, g < 0 penetration.
/// - lambda >= 0 is the normal contact pressure (force per contact node, N, in the node-to-surface
///   discretisation): it pushes the contactor along +n and the target face along -n, so the
///   contact force vector on the DOFs is f_c = lambda G^T with G = dg/du (the gap gradient), and
///   the residual r = f_int - f_ext - f_c.
/// - Relative velocity v = (velocity of the contactor point) - (velocity of the target point
///   sum_a N_a v_a), split into v_N = (n . v) n and v_T = v - v_N.

#include <Eigen/Core>
#include <cmath>

#include "core/exec/kernel.hpp"

namespace ctrfe::contact {

/// The constraint function and its partial derivatives at (g, lambda).
///
/// Formulation (Bathe & Bouzinov, On the constraint function method for contact problems, Comput.
/// Struct. 64 (1997) 1019-1043):
///   w(g, lambda) = (g + lambda)/2 - sqrt(((g - lambda)/2)^2 + eps_N),
///   w = 0  <=>  g lambda = eps_N with g > 0, lambda > 0: a smoothed complementarity condition
///   (g >= 0, lambda >= 0, g lambda = 0) that tends to it as eps_N -> 0.
/// With s = sqrt(((g - lambda)/2)^2 + eps_N) > 0:
///   w_g = 1/2 - (g - lambda) / (4 s),   w_lambda = 1/2 + (g - lambda) / (4 s),   both in (0, 1).
/// Newton linearisation w + w_g dg + w_lambda dlambda = 0 gives
///   dlambda = -(w + w_g dg) / w_lambda,  so  dlambda/dg = -w_g / w_lambda < 0,
/// and eliminating dlambda from the tangent of r = f_int - f_ext - lambda G^T:
///   K_T = K - G^T (dlambda/dg) G = K + k_c G^T G,   k_c = w_g / w_lambda > 0
/// (DESIGN.md section 7): an adaptive penalty that keeps K_T symmetric positive definite where K
/// is. `-w_g / w_lambda` is the slope of the multiplier; the stiffness factor is its negative.
struct ConstraintFunction {
  double w = 0.0;
  double w_g = 0.0;
  double w_lambda = 0.0;
  /// dlambda/dg = -w_g / w_lambda along w = const (< 0).
  double dlambda_dg() const { return -w_g / w_lambda; }
  /// k_c = w_g / w_lambda (> 0): the factor of G^T G in the condensed tangent.
  double stiffness() const { return w_g / w_lambda; }
  /// The multiplier predicted by the linearised condition for a gap change dg:
  /// lambda + dlambda = lambda - (w + w_g dg) / w_lambda.
  double predicted_multiplier(double lambda, double dg) const {
    return lambda - (w + w_g * dg) / w_lambda;
  }
};

/// Evaluates w and its derivatives. eps_N > 0 [mm N: the units of g lambda].
ConstraintFunction constraint_function(double g, double lambda, double eps_N);

/// The multiplier of w(g, lambda) = 0 at a given gap.
struct MultiplierSolve {
  bool valid = false;   ///< false for g <= 0: no lambda satisfies w = 0 (penetration)
  double lambda = 0.0;  ///< eps_N / g when valid
};
/// Solves w(g, lambda) = 0 for lambda: lambda = eps_N / g (from g lambda = eps_N, written in this
/// closed form rather than by iteration: no cancellation for g >> sqrt(eps_N)). For g <= 0 there is
/// no solution (the constraint function method keeps g > 0 at convergence): returned as invalid.
MultiplierSolve solve_multiplier(double g, double eps_N);

/// Penalty law: lambda = k_p <-g> (the Macaulay bracket: the penetration), stiffness k_p in
/// contact, 0 open.
struct PenaltyResult {
  double penetration = 0.0;  ///< <-g> = max(0, -g) [mm]
  double lambda = 0.0;       ///< k_p <-g> [N]
  double stiffness = 0.0;    ///< -dlambda/dg: k_p if g < 0 else 0 [N/mm]
};
PenaltyResult penalty(double g, double k_p);

/// The relative velocity split along the contact normal n (unit).
struct VelocitySplit {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();      ///< v_N = (n . v) n
  Eigen::Vector3d tangential = Eigen::Vector3d::Zero();  ///< v_T = v - v_N
};
CTRFE_DEVICE_FUNCTION inline VelocitySplit split_velocity(const Eigen::Vector3d& v,
                                                          const Eigen::Vector3d& n) {
  VelocitySplit s;
  s.normal = n.dot(v) * n;
  s.tangential = v - s.normal;
  return s;
}

/// Contact damping, eq. (14) of the paper ("Finite element modeling of concentric-tube continuum
/// robots", sec. 3.2: F_damp = C_N u'_N + C_T u'_T between the nodes in contact), here:
///   F = C_N v_N + C_T v_T   [N],  C_N, C_T >= 0 [N s/mm],
/// the damping force of the relative motion: it acts as -F on the contactor and +F on the target
/// point (distributed N_a F to the face nodes), opposing the relative velocity. Its derivative is
/// dF/dv = C_N n n^T + C_T (I - n n^T) (the damping matrix block of the coupling).
struct DampingResult {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< F
  Eigen::Matrix3d dforce_dv = Eigen::Matrix3d::Zero();
};
DampingResult contact_damping(const Eigen::Vector3d& v_rel, const Eigen::Vector3d& n, double C_N,
                              double C_T);

/// Regularised Coulomb friction on the contactor:
///   f_T = -mu p v_T / sqrt(|v_T|^2 + eps_T^2),
/// a smooth (C-infinity) replacement of the set-valued law f_T in -mu p sign(v_T): the
/// regularisation idea of Oden & Martins, Comput. Methods Appl. Mech. Engrg. 52 (1985) 527-634
/// (see also Wriggers, Computational Contact Mechanics, ch. 5, on regularised friction). For
/// |v_T| >> eps_T, |f_T| -> mu p (sliding); for |v_T| << eps_T, f_T ~ -(mu p / eps_T) v_T (a
/// viscous stick). The target point gets +f_T.
struct FrictionResult {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< f_T on the contactor [N]
  /// df_T/dv_T = -mu p (I / q - v_T v_T^T / q^3), q = sqrt(|v_T|^2 + eps_T^2).
  Eigen::Matrix3d dforce_dv = Eigen::Matrix3d::Zero();
};
/// @param v_T tangential relative velocity [mm/s]; mu >= 0; p >= 0 the normal force [N];
///        eps_T > 0 the regularising velocity [mm/s]
FrictionResult regularized_friction(const Eigen::Vector3d& v_T, double mu, double p, double eps_T);

namespace detail {
/// contact_damping and regularized_friction without their argument checks, for the kernels (which
/// cannot throw; ContactDissipationOptions is checked once, at construction).
CTRFE_DEVICE_FUNCTION inline DampingResult damping_law(const Eigen::Vector3d& v_rel,
                                                       const Eigen::Vector3d& n, double C_N,
                                                       double C_T) {
  const VelocitySplit s = split_velocity(v_rel, n);
  DampingResult r;
  r.force = C_N * s.normal + C_T * s.tangential;  // eq. (14)
  const Eigen::Matrix3d P = n * n.transpose();
  r.dforce_dv = C_N * P + C_T * (Eigen::Matrix3d::Identity() - P);
  return r;
}
CTRFE_DEVICE_FUNCTION inline FrictionResult friction_law(const Eigen::Vector3d& v_T, double mu,
                                                         double p, double eps_T) {
  const double q = std::sqrt(v_T.squaredNorm() + eps_T * eps_T);
  FrictionResult r;
  r.force = -(mu * p / q) * v_T;
  r.dforce_dv = -(mu * p / q) * (Eigen::Matrix3d::Identity() - v_T * v_T.transpose() / (q * q));
  return r;
}
}  // namespace detail

}  // namespace ctrfe::contact
