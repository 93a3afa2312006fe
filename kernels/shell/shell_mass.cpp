// SPDX-License-Identifier: MIT
#include "kernels/shell/shell_mass.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/exec/parallel.hpp"

namespace ctrfe::kernels {

namespace {

using Vec3 = Eigen::Vector3d;

/// The in-plane rule and shape functions (values and r, s derivatives) of the element of N nodes:
/// the points and h_k of mitc4.hpp (2 x 2 Gauss, bilinear) and mitc6.hpp (the 7-point degree-5
/// triangle rule, quadratic), written out here so that the mass depends on the elements' formulas
/// only, not on how their kernels are organised. The tests' closed forms (the MITC4 tube's
/// polygonal annulus, exact to round-off) and the MITC6 tube's O(th^4) convergence check them.
template <int N>
struct MassRule;

template <>
struct MassRule<4> {
  static constexpr int kPoints = 4;
  static void point(int i, double& r, double& s, double& w) {
    constexpr double g = 0.57735026918962576;  // 1/sqrt(3)
    r = (i & 1) ? g : -g;
    s = (i & 2) ? g : -g;
    w = 1.0;
  }
  static void shape(double r, double s, double (&h)[4], double (&hr)[4], double (&hs)[4]) {
    constexpr double nr[4] = {-1.0, 1.0, 1.0, -1.0}, ns[4] = {-1.0, -1.0, 1.0, 1.0};
    for (int k = 0; k < 4; ++k) {
      h[k] = 0.25 * (1 + r * nr[k]) * (1 + s * ns[k]);
      hr[k] = 0.25 * nr[k] * (1 + s * ns[k]);
      hs[k] = 0.25 * ns[k] * (1 + r * nr[k]);
    }
  }
};

template <>
struct MassRule<6> {
  static constexpr int kPoints = 7;
  static void point(int i, double& r, double& s, double& w) {
    // Centroid (weight 9/80) and the orbits (a, a), (b, a), (a, b) with a = (6 -+ sqrt 15) / 21,
    // b = (9 +- 2 sqrt 15) / 21, weights (155 -+ sqrt 15) / 2400 (Radon 1948; Dunavant 1985).
    constexpr double a1 = 0.10128650732345633880, b1 = 0.79742698535308732240;
    constexpr double a2 = 0.47014206410511508977, b2 = 0.05971587178976982046;
    constexpr double w1 = 0.06296959027241357630, w2 = 0.06619707639425309037;
    constexpr double pr[7] = {1.0 / 3, a1, b1, a1, a2, b2, a2};
    constexpr double ps[7] = {1.0 / 3, a1, a1, b1, a2, a2, b2};
    constexpr double pw[7] = {9.0 / 80, w1, w1, w1, w2, w2, w2};
    r = pr[i];
    s = ps[i];
    w = pw[i];
  }
  static void shape(double r, double s, double (&h)[6], double (&hr)[6], double (&hs)[6]) {
    const double L = 1.0 - r - s;
    const double hv[6] = {L * (2 * L - 1), r * (2 * r - 1), s * (2 * s - 1),
                          4 * r * L,       4 * r * s,       4 * s * L};
    const double hrv[6] = {1 - 4 * L, 4 * r - 1, 0.0, 4 * (L - r), 4 * s, -4 * s};
    const double hsv[6] = {1 - 4 * L, 0.0, 4 * s - 1, -4 * r, 4 * r, 4 * (L - s)};
    for (int k = 0; k < 6; ++k) {
      h[k] = hv[k];
      hr[k] = hrv[k];
      hs[k] = hsv[k];
    }
  }
};

Vec3 row(const exec::View<double**>& v, std::size_t i) { return {v(i, 0), v(i, 1), v(i, 2)}; }

/// One element's reference data.
template <int N>
struct Reference {
  std::array<Vec3, N> X, V0;
  std::array<double, N> a;
};

template <int N>
Reference<N> reference(const exec::View<double**>& x0, const exec::View<double**>& d0,
                       const exec::View<double*>& a, const exec::View<int**>& conn, std::size_t e) {
  Reference<N> r;
  for (int k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(conn(e, static_cast<std::size_t>(k)));
    r.X[k] = row(x0, i);
    r.V0[k] = row(d0, i).normalized();
    r.a[k] = a(i);
  }
  return r;
}

/// The integrals m_kl, d_kl, c_kl of one element (shell_mass.hpp), over the element's rule and 2
/// Gauss points through the thickness.
struct ElementMass {
  double m[6][6] = {}, d[6][6] = {}, c[6][6] = {};
};

template <int N>
ElementMass element_mass(const Reference<N>& n, double density) {
  ElementMass out;
  constexpr double g = 0.57735026918962576;
  for (double t : {-g, g})
    for (int i = 0; i < MassRule<N>::kPoints; ++i) {
      double r = 0, s = 0, w = 0;
      MassRule<N>::point(i, r, s, w);
      double h[N], hr[N], hs[N];
      MassRule<N>::shape(r, s, h, hr, hs);
      // Reference base vectors of x(r, s, t) = sum_k h_k (X_k + t a_k / 2 V0_k).
      Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
      for (int k = 0; k < N; ++k) {
        const Vec3 fibre = 0.5 * n.a[k] * n.V0[k];
        J.col(0) += hr[k] * (n.X[k] + t * fibre);
        J.col(1) += hs[k] * (n.X[k] + t * fibre);
        J.col(2) += h[k] * fibre;
      }
      const double det = J.determinant();
      if (!(det > 0.0))
        throw std::invalid_argument(
            "ShellMass: det J0 = " + std::to_string(det) +
            " <= 0 (nodes not counter-clockwise seen along the director, or a degenerate element)");
      const double dm = density * det * w;
      for (int k = 0; k < N; ++k)
        for (int l = 0; l < N; ++l) {
          const double hh = dm * h[k] * h[l];
          out.m[k][l] += hh;
          out.d[k][l] += hh * 0.5 * t * n.a[l];
          out.c[k][l] += hh * 0.25 * t * t * n.a[k] * n.a[l];
        }
    }
  return out;
}

/// The node's tangent-plane basis P = [-V2, V1] of the current frame.
struct Tangent {
  Vec3 p0, p1;
};
Tangent tangent(const ShellSystem& s, std::size_t n) { return {-s.frame_v2(n), s.frame_v1(n)}; }

/// The same from the frames' Views, in a kernel.
Tangent tangent(const exec::View<double**>& v1, const exec::View<double**>& v2, std::size_t n) {
  return {Vec3(-v2(n, 0), -v2(n, 1), -v2(n, 2)), Vec3(v1(n, 0), v1(n, 1), v1(n, 2))};
}

}  // namespace

const char* to_string(MassKind kind) {
  return kind == MassKind::consistent ? "consistent" : "lumped";
}

ShellMass::ShellMass(exec::View<double**> x0, exec::View<double**> director0,
                     exec::View<double*> thickness, exec::View<int**> connectivity, double density,
                     MassKind kind)
    : kind_(kind), density_(density) {
  const std::size_t npe = connectivity.extent(1), ne = connectivity.extent(0);
  const std::size_t nn = x0.extent(0);
  if (npe != 4 && npe != 6)
    throw std::invalid_argument("ShellMass: connectivity must have 4 (MITC4) or 6 (MITC6) nodes " +
                                std::string("per element (got ") + std::to_string(npe) + ")");
  if (!(density > 0.0) || !std::isfinite(density))
    throw std::invalid_argument("ShellMass: density must be > 0 (got " + std::to_string(density) +
                                ")");
  std::vector<ElementMass> em(ne);
  for (std::size_t e = 0; e < ne; ++e)
    em[e] = npe == 4
                ? element_mass<4>(reference<4>(x0, director0, thickness, connectivity, e), density)
                : element_mass<6>(reference<6>(x0, director0, thickness, connectivity, e), density);

  // HRZ, element by element, and the totals.
  lumped_mass_.assign(nn, 0.0);
  lumped_rotary_.assign(nn, 0.0);
  for (std::size_t e = 0; e < ne; ++e) {
    double m = 0, mdiag = 0, c = 0, cdiag = 0;
    for (std::size_t k = 0; k < npe; ++k) {
      mdiag += em[e].m[k][k];
      cdiag += em[e].c[k][k];
      for (std::size_t l = 0; l < npe; ++l) {
        m += em[e].m[k][l];
        c += em[e].c[k][l];
      }
    }
    total_mass_ += m;
    total_rotary_ += c;
    for (std::size_t k = 0; k < npe; ++k) {
      const auto n = static_cast<std::size_t>(connectivity(e, k));
      lumped_mass_[n] += em[e].m[k][k] * m / mdiag;
      lumped_rotary_[n] += em[e].c[k][k] * c / cdiag;
    }
  }

  // The node graph and the summed integrals (for the consistent mass).
  std::vector<std::vector<int>> adj(nn);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t k = 0; k < npe; ++k)
      for (std::size_t l = 0; l < npe; ++l)
        adj[static_cast<std::size_t>(connectivity(e, k))].push_back(connectivity(e, l));
  row_ptr_.assign(nn + 1, 0);
  for (std::size_t n = 0; n < nn; ++n) {
    std::sort(adj[n].begin(), adj[n].end());
    adj[n].erase(std::unique(adj[n].begin(), adj[n].end()), adj[n].end());
    row_ptr_[n + 1] = row_ptr_[n] + adj[n].size();
  }
  col_.resize(row_ptr_[nn]);
  for (std::size_t n = 0; n < nn; ++n) std::copy(adj[n].begin(), adj[n].end(), &col_[row_ptr_[n]]);
  m_.assign(col_.size(), 0.0);
  d_.assign(col_.size(), 0.0);
  dt_.assign(col_.size(), 0.0);
  c_.assign(col_.size(), 0.0);
  auto entry = [&](std::size_t k, int l) {
    const auto b = col_.begin() + static_cast<long>(row_ptr_[k]);
    const auto e = col_.begin() + static_cast<long>(row_ptr_[k + 1]);
    return static_cast<std::size_t>(std::lower_bound(b, e, l) - col_.begin());
  };
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t k = 0; k < npe; ++k)
      for (std::size_t l = 0; l < npe; ++l) {
        const std::size_t i =
            entry(static_cast<std::size_t>(connectivity(e, k)), connectivity(e, l));
        m_[i] += em[e].m[k][l];
        d_[i] += em[e].d[k][l];
        dt_[i] += em[e].d[l][k];
        c_[i] += em[e].c[k][l];
      }
  device_ = {exec::device_copy("shell_mass::row_ptr", row_ptr_),
             exec::device_copy("shell_mass::col", col_),
             exec::device_copy("shell_mass::m", m_),
             exec::device_copy("shell_mass::d", d_),
             exec::device_copy("shell_mass::dt", dt_),
             exec::device_copy("shell_mass::c", c_),
             exec::device_copy("shell_mass::lumped", lumped_mass_),
             exec::device_copy("shell_mass::lumped_rotary", lumped_rotary_)};
}

void ShellMass::apply(const ShellSystem& system, const Vector& x, const Vector& y) const {
  const std::size_t nn = nodes();
  if (kind_ == MassKind::lumped) {
    const exec::View<double*> mass = device_.lumped_mass, rotary = device_.lumped_rotary;
    exec::parallel_for(
        "shell_mass::apply_lumped", nn, CTRFE_LAMBDA(mass, rotary, x, y)(std::size_t n) {
          for (std::size_t d = 0; d < 3; ++d) y(5 * n + d) = mass(n) * x(5 * n + d);
          for (std::size_t d = 3; d < 5; ++d) y(5 * n + d) = rotary(n) * x(5 * n + d);
        });
    return;
  }
  // One gather per node; the spatial director rate w_l = P_l theta_l of each neighbour is formed
  // where it is read (6 flops per entry, instead of a second pass and an n-vector of them).
  const exec::View<std::size_t*> row_ptr = device_.row_ptr;
  const exec::View<int*> col = device_.col;
  const exec::View<double*> m = device_.m, d = device_.d, dt = device_.dt, c = device_.c;
  const exec::View<double**> v1 = system.frames_v1(), v2 = system.frames_v2();
  exec::parallel_for(
      "shell_mass::apply", nn,
      CTRFE_LAMBDA(row_ptr, col, m, d, dt, c, v1, v2, x, y)(std::size_t k) {
        Vec3 yu = Vec3::Zero(), z = Vec3::Zero();
        for (std::size_t i = row_ptr(k); i < row_ptr(k + 1); ++i) {
          const auto l = static_cast<std::size_t>(col(i));
          const Tangent pl = tangent(v1, v2, l);
          const Vec3 wl = x(5 * l + 3) * pl.p0 + x(5 * l + 4) * pl.p1;
          const Vec3 ul(x(5 * l), x(5 * l + 1), x(5 * l + 2));
          yu += m(i) * ul + d(i) * wl;
          z += dt(i) * ul + c(i) * wl;
        }
        const Tangent pk = tangent(v1, v2, k);
        for (std::size_t q = 0; q < 3; ++q) y(5 * k + q) = yu(long(q));
        y(5 * k + 3) = pk.p0.dot(z);
        y(5 * k + 4) = pk.p1.dot(z);
      });
}

Eigen::SparseMatrix<double> ShellMass::assemble(const ShellSystem& system) const {
  const std::size_t nn = nodes();
  std::vector<Eigen::Triplet<double>> t;
  const auto n = static_cast<Eigen::Index>(dofs());
  Eigen::SparseMatrix<double> M(n, n);
  if (kind_ == MassKind::lumped) {
    t.reserve(dofs());
    for (std::size_t k = 0; k < nn; ++k)
      for (std::size_t d = 0; d < 5; ++d)
        t.emplace_back(int(5 * k + d), int(5 * k + d), d < 3 ? lumped_mass_[k] : lumped_rotary_[k]);
    M.setFromTriplets(t.begin(), t.end());
    return M;
  }
  std::vector<Tangent> p(nn);
  for (std::size_t k = 0; k < nn; ++k) p[k] = tangent(system, k);
  t.reserve(col_.size() * 25);
  for (std::size_t k = 0; k < nn; ++k)
    for (std::size_t i = row_ptr_[k]; i < row_ptr_[k + 1]; ++i) {
      const auto l = static_cast<std::size_t>(col_[i]);
      const int rk = int(5 * k), cl = int(5 * l);
      const Vec3 pl[2] = {p[l].p0, p[l].p1}, pk[2] = {p[k].p0, p[k].p1};
      for (int a = 0; a < 3; ++a) {
        t.emplace_back(rk + a, cl + a, m_[i]);
        for (int b = 0; b < 2; ++b) {
          t.emplace_back(rk + a, cl + 3 + b, d_[i] * pl[b](a));
          t.emplace_back(rk + 3 + b, cl + a, dt_[i] * pk[b](a));
        }
      }
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          t.emplace_back(rk + 3 + a, cl + 3 + b, c_[i] * pk[a].dot(pl[b]));
    }
  M.setFromTriplets(t.begin(), t.end());
  return M;
}

exec::View<double***> ShellMass::block_diagonal(const ShellSystem& system) const {
  const std::size_t nn = nodes();
  exec::View<double***> B("shell_mass::block_diagonal", nn, 5, 5);
  const bool lumped = kind_ == MassKind::lumped;
  const exec::View<double*> mass = device_.lumped_mass, rotary = device_.lumped_rotary;
  const exec::View<std::size_t*> row_ptr = device_.row_ptr;
  const exec::View<int*> col = device_.col;
  const exec::View<double*> m = device_.m, d = device_.d, dt = device_.dt, c = device_.c;
  const exec::View<double**> v1 = system.frames_v1(), v2 = system.frames_v2();
  exec::parallel_for(
      "shell_mass::block_diagonal", nn,
      CTRFE_LAMBDA(lumped, mass, rotary, row_ptr, col, m, d, dt, c, v1, v2, B)(std::size_t k) {
        if (lumped) {
          for (std::size_t q = 0; q < 5; ++q) B(k, q, q) = q < 3 ? mass(k) : rotary(k);
          return;
        }
        std::size_t i = row_ptr(k);  // the diagonal entry of the sorted row
        while (i + 1 < row_ptr(k + 1) && col(i) < int(k)) ++i;
        const Tangent p = tangent(v1, v2, k);
        const Vec3 pk[2] = {p.p0, p.p1};
        for (std::size_t a = 0; a < 3; ++a) {
          B(k, a, a) = m(i);
          for (std::size_t q = 0; q < 2; ++q) {
            B(k, a, 3 + q) = d(i) * pk[q](long(a));
            B(k, 3 + q, a) = dt(i) * pk[q](long(a));
          }
        }
        // P_k^T P_k = I_2: the frame drops out of the nodal rotary block.
        B(k, 3, 3) = B(k, 4, 4) = c(i);
      });
  return B;
}

double ShellMass::kinetic_energy(const ShellSystem& system, const Vector& v) const {
  Vector mv("shell_mass::mv", dofs());
  apply(system, v, mv);
  double s = 0.0;
  exec::parallel_reduce(
      "shell_mass::energy", exec::RangePolicy<>(0, dofs()),
      CTRFE_LAMBDA(v, mv)(std::size_t i, double& acc) { acc += v(i) * mv(i); }, s);
  return 0.5 * s;
}

}  // namespace ctrfe::kernels
