// SPDX-License-Identifier: MIT
#pragma once
/// @file shell_kinematics.hpp
/// What the MITC shell elements (mitc4.hpp, mitc6.hpp) share, templated on the node count N: the
/// nodal data, the material, the director frames, the covariant base vectors of the degenerated
/// continuum x(r, s, t) = sum_k h_k x_k + t/2 sum_k a_k h_k V_k, the Green-Lagrange strain
/// components and their first and second derivatives in the nodal DOF, and the plane-stress
/// constitutive matrix in covariant components. The elements differ only in their shape
/// functions, integration points and assumed-strain (tying) schemes; see mitc4.hpp for the
/// formulation, which both follow.
///
/// DOF per node (u_x, u_y, u_z, alpha, beta), element DOF 5 k + d.

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>

namespace ctrfe::kernels::shell {

using Vec3 = Eigen::Vector3d;
inline constexpr int kDofsPerNode = 5;
template <int N>
using ElementVector = Eigen::Matrix<double, kDofsPerNode * N, 1>;
template <int N>
using ElementMatrix = Eigen::Matrix<double, kDofsPerNode * N, kDofsPerNode * N>;

/// One element's nodal data. Reference: X, V0, a; current: x, V (director), V1, V2 (its frame).
template <int N>
struct Nodes {
  std::array<Vec3, N> X, V0, x, V, V1, V2;
  std::array<double, N> a;
};

struct Material {
  static constexpr bool kernel_value = true;  // plain values: a kernel may capture it
  double youngs_modulus = 0.0;
  double poisson_ratio = 0.0;
  double shear_correction = 5.0 / 6.0;
};

/// An orthonormal frame (V1, V2) perpendicular to the unit director V, V1 x V2 = V: the axes the
/// two rotation DOF of a node turn about. Any such frame serves; this one is the x axis (the y axis
/// when V is near x) projected onto the tangent plane.
inline void director_frame(const Vec3& V, Vec3& V1, Vec3& V2) {
  const Vec3 helper = std::abs(V.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  V1 = (helper - helper.dot(V) * V).normalized();
  V2 = V.cross(V1);
}

/// Base vectors g_i = sum_k (cu_ik x_k + cv_ik V_k) at (r, s, t), and their coefficients: the
/// derivative of g_i with respect to x_k is cu_ik I, with respect to V_k is cv_ik I.
template <int N>
struct Frame {
  Vec3 g[3];
  double cu[3][N], cv[3][N];
};

/// The frame from the shape functions h and their derivatives hr, hs at (r, s), at thickness
/// coordinate t in [-1, 1].
template <int N>
Frame<N> base_frame(const std::array<Vec3, N>& x, const std::array<Vec3, N>& V,
                    const std::array<double, N>& a, const double (&h)[N], const double (&hr)[N],
                    const double (&hs)[N], double t) {
  Frame<N> f;
  for (int k = 0; k < N; ++k) {
    f.cu[0][k] = hr[k];
    f.cu[1][k] = hs[k];
    f.cu[2][k] = 0.0;
    f.cv[0][k] = 0.5 * t * a[k] * hr[k];
    f.cv[1][k] = 0.5 * t * a[k] * hs[k];
    f.cv[2][k] = 0.5 * a[k] * h[k];
  }
  for (int i = 0; i < 3; ++i) {
    f.g[i].setZero();
    for (int k = 0; k < N; ++k) f.g[i] += f.cu[i][k] * x[k] + f.cv[i][k] * V[k];
  }
  return f;
}

/// The strain components e = (E_rr, E_ss, 2 E_rs, 2 E_rt, 2 E_st) as base-vector pairs:
/// e_c = w_c (g_i.g_j - G_i.G_j).
inline constexpr int kPairI[5] = {0, 1, 0, 0, 1};
inline constexpr int kPairJ[5] = {0, 1, 1, 2, 2};
inline constexpr double kPairW[5] = {0.5, 0.5, 1.0, 1.0, 1.0};

/// D = T^T C T detJ w at (r, s, t) of the reference frame (5 x 5, for the covariant e).
template <int N>
Eigen::Matrix<double, 5, 5> constitutive(const Frame<N>& ref, const Material& m, double weight,
                                         double* det_out = nullptr) {
  Eigen::Matrix3d J;
  J << ref.g[0], ref.g[1], ref.g[2];
  const double det = J.determinant();
  if (det_out) *det_out = det;
  const Eigen::Matrix3d contra = J.inverse();  // row i = G^i
  const Vec3 e3 = ref.g[2].normalized();
  const Vec3 e1 = (ref.g[0] - ref.g[0].dot(e3) * e3).normalized();
  const Vec3 e2 = e3.cross(e1);
  const Vec3 ea[3] = {e1, e2, e3};
  double L[3][3];  // L[i][a] = G^i . e_a
  for (int i = 0; i < 3; ++i)
    for (int a = 0; a < 3; ++a) L[i][a] = contra.row(i).dot(ea[a]);
  // Local (a, b) pairs of the engineering strain vector and their factor (1 or 2).
  constexpr int pa[5] = {0, 1, 0, 0, 1}, pb[5] = {0, 1, 1, 2, 2};
  constexpr double pf[5] = {1.0, 1.0, 2.0, 2.0, 2.0};
  Eigen::Matrix<double, 5, 5> T;
  for (int row = 0; row < 5; ++row) {
    const int a = pa[row], b = pb[row];
    for (int c = 0; c < 5; ++c) {
      // E_ab from e_c: e_c = w_c (stored pair term); E_ij = e_c / (2 w_c) for each ordered pair.
      const int i = kPairI[c], j = kPairJ[c];
      const double tensor = (i == j) ? 1.0 : 0.5;  // E_ii = e_c; E_ij = E_ji = e_c / 2
      double v = L[i][a] * L[j][b];
      if (i != j) v += L[j][a] * L[i][b];
      T(row, c) = pf[row] * tensor * v;
    }
  }
  const double E = m.youngs_modulus, nu = m.poisson_ratio, G = E / (2 * (1 + nu));
  Eigen::Matrix<double, 5, 5> C = Eigen::Matrix<double, 5, 5>::Zero();
  const double f = E / (1 - nu * nu);
  C(0, 0) = C(1, 1) = f;
  C(0, 1) = C(1, 0) = f * nu;
  C(2, 2) = G;
  C(3, 3) = C(4, 4) = m.shear_correction * G;
  return T.transpose() * C * T * (det * weight);
}

/// The batched kernels evaluate the strains without building the Frame of each point. With
/// aV_k = a_k V_k / 2, the base vectors at a location (r, s) are linear in t:
///   g_r = xr + t dr,  g_s = xs + t ds,  g_t = d,
///   xr = sum hr_k x_k, xs = sum hs_k x_k, dr = sum hr_k aV_k, ds = sum hs_k aV_k, d = sum h_k
///   aV_k,
/// so one Location serves both thickness points, and the reference metric G_i.G_j, which never
/// changes, is stored per element (Reference) instead of being recomputed from X and V0.

/// Shape functions and their r, s derivatives at one in-plane location.
template <int N>
struct Shape {
  double h[N], hr[N], hs[N];
};

/// What every location needs of the current nodes: aV_k = a_k V_k / 2, a_k / 2, and the axes
/// P_k = [P0_k, P1_k] = [-V2_k, V1_k] the rotation DOF turn the director about (dV_k = P_k dθ_k).
template <int N>
struct NodeBasis {
  Vec3 aV[N], P0[N], P1[N];
  double half_a[N];
};

template <int N>
NodeBasis<N> node_basis(const Nodes<N>& n) {
  NodeBasis<N> b;
  for (int k = 0; k < N; ++k) {
    b.half_a[k] = 0.5 * n.a[k];
    b.aV[k] = b.half_a[k] * n.V[k];
    b.P0[k] = -n.V2[k];
    b.P1[k] = n.V1[k];
  }
  return b;
}

/// The same half-thickness directors for the reference nodes (V0 instead of V). The reference
/// metric must come out of the same arithmetic as the current one, so that the reference state has
/// exactly zero strain.
template <int N>
std::array<Vec3, N> reference_half_directors(const Nodes<N>& n) {
  std::array<Vec3, N> aV;
  for (int k = 0; k < N; ++k) aV[k] = (0.5 * n.a[k]) * n.V0[k];
  return aV;
}

/// What an element keeps of its reference configuration, so that no evaluation recomputes it:
/// at each integration point (index it * in-plane points + p, `it` the thickness point) D packed
/// and the in-plane metric w_c G_i.G_j (c = 0, 1, 2); at each tying value (in the element's own
/// order) G_r.G_t or G_s.G_t.
/// The kernels read it through ReferenceView, which ShellSystem points into its Views
/// (element, point, 15), (element, point, 3), (element, tied value) without copying.
template <int IntegrationPoints, int TiedValues>
struct ReferenceView {
  static constexpr int kPoints = IntegrationPoints, kTied = TiedValues;
  const double* D;       // [kPoints][15]
  const double* metric;  // [kPoints][3]
  const double* tied;    // [kTied]
  const double* d(int q) const { return D + 15 * q; }
  const double* metric_at(int q) const { return metric + 3 * q; }
};

template <int IntegrationPoints, int TiedValues>
struct Reference {
  static constexpr int kPoints = IntegrationPoints, kTied = TiedValues;
  double D[IntegrationPoints][15];
  double metric[IntegrationPoints][3];
  double tied[TiedValues];
  ReferenceView<IntegrationPoints, TiedValues> view() const {
    return {&D[0][0], &metric[0][0], tied};
  }
};

/// The rows of T that material_point updates come in blocks of kRowBlock, the vector length of the
/// target with AVX (4 doubles), so that every column's update is whole vectors; the rows of a
/// block below the diagonal are computed and never read. Without AVX the block is 1 row: with
/// SSE2's 2 lanes the plain triangular loop is as fast (measured, perf/README.md). B and T are
/// stored with leading dimension padded(n), a multiple of the block (B's padding zero).
#ifdef __AVX__
inline constexpr int kRowBlock = 4;
#else
inline constexpr int kRowBlock = 1;
#endif
constexpr int padded(int n) { return (n + kRowBlock - 1) / kRowBlock * kRowBlock; }

/// The t-independent parts of the base vectors at a location.
struct Location {
  Vec3 xr, xs, dr, ds, d;
};

template <int N>
Location locate(const Vec3* x, const Vec3* aV, const Shape<N>& sh) {
  Location l{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  for (int k = 0; k < N; ++k) {
    l.xr += sh.hr[k] * x[k];
    l.xs += sh.hs[k] * x[k];
    l.dr += sh.hr[k] * aV[k];
    l.ds += sh.hs[k] * aV[k];
    l.d += sh.h[k] * aV[k];
  }
  return l;
}

/// The base vectors (g_r, g_s, g_t) at thickness coordinate t.
struct Base {
  Vec3 g[3];
};

inline Base base_at(const Location& l, double t) {
  return {{l.xr + t * l.dr, l.xs + t * l.ds, l.d}};
}

/// w_c g_i.g_j of the in-plane components c = 0, 1, 2.
inline void in_plane_metric(const Base& b, double* m) {
  m[0] = 0.5 * b.g[0].dot(b.g[0]);
  m[1] = 0.5 * b.g[1].dot(b.g[1]);
  m[2] = b.g[0].dot(b.g[1]);
}

/// Which transverse shears a tying point ties: bit 0 2E_rt, bit 1 2E_st.
inline constexpr int kTieRt = 1, kTieSt = 2;

/// g_r.g_t and g_s.g_t (the pair terms of 2E_rt and 2E_st).
inline double tied_metric(const Base& b, int which) {
  return (which == kTieRt ? b.g[0] : b.g[1]).dot(b.g[2]);
}

/// The rows d e_c / dq of the in-plane strains at a point, c = 0, 1, 2 of B (5 x 5N, row-major).
/// For the pair (i, j) node k's displacement part is w (cu_ik g_j + cu_jk g_i) and its rotation
/// part P_k^T w (cv_ik g_j + cv_jk g_i), with cu_k = (hr_k, hs_k, 0) and
/// cv_k = a_k / 2 (t hr_k, t hs_k, h_k) the coefficients of x_k and V_k in g.
template <int N>
void in_plane_rows(const NodeBasis<N>& nb, const Shape<N>& sh, const Base& b, double t,
                   double (&B)[5][padded(5 * N)]) {
  const Vec3 &g0 = b.g[0], &g1 = b.g[1];
  for (int k = 0; k < N; ++k) {
    const double pr0 = nb.P0[k].dot(g0), pr1 = nb.P1[k].dot(g0);
    const double ps0 = nb.P0[k].dot(g1), ps1 = nb.P1[k].dot(g1);
    const double hr = sh.hr[k], hs = sh.hs[k];
    const double th = t * nb.half_a[k] * hr, ts = t * nb.half_a[k] * hs;
    const int o = 5 * k;
    for (int d = 0; d < 3; ++d) {
      B[0][o + d] = hr * g0(d);
      B[1][o + d] = hs * g1(d);
      B[2][o + d] = hr * g1(d) + hs * g0(d);
    }
    B[0][o + 3] = th * pr0;
    B[0][o + 4] = th * pr1;
    B[1][o + 3] = ts * ps0;
    B[1][o + 4] = ts * ps1;
    B[2][o + 3] = th * ps0 + ts * pr0;
    B[2][o + 4] = th * ps1 + ts * pr1;
  }
}

/// The rows of the tied shears at a tying point: 2E_rt (if `rt`) has displacement part hr_k g_t
/// and rotation part a_k / 2 P_k^T (t hr_k g_t + h_k g_r); 2E_st the same with hs_k and g_s.
template <int N, int Which>
void tied_rows(const NodeBasis<N>& nb, const Shape<N>& sh, const Base& b, double t, double* rt,
               double* st) {
  const Vec3 &g0 = b.g[0], &g1 = b.g[1], &g2 = b.g[2];
  for (int k = 0; k < N; ++k) {
    const double p0 = nb.P0[k].dot(g2), p1 = nb.P1[k].dot(g2);
    const double ch = nb.half_a[k] * sh.h[k];
    const int o = 5 * k;
    if constexpr ((Which & kTieRt) != 0) {
      const double ct = t * nb.half_a[k] * sh.hr[k];
      for (int d = 0; d < 3; ++d) rt[o + d] = sh.hr[k] * g2(d);
      rt[o + 3] = ct * p0 + ch * nb.P0[k].dot(g0);
      rt[o + 4] = ct * p1 + ch * nb.P1[k].dot(g0);
    }
    if constexpr ((Which & kTieSt) != 0) {
      const double ct = t * nb.half_a[k] * sh.hs[k];
      for (int d = 0; d < 3; ++d) st[o + d] = sh.hs[k] * g2(d);
      st[o + 3] = ct * p0 + ch * nb.P0[k].dot(g1);
      st[o + 4] = ct * p1 + ch * nb.P1[k].dot(g1);
    }
  }
}

/// D packed as its upper triangle, row by row: (0,0) (0,1) .. (0,4) (1,1) .. (4,4).
inline void pack_symmetric(const Eigen::Matrix<double, 5, 5>& D, double* packed) {
  for (int a = 0, i = 0; a < 5; ++a)
    for (int b = a; b < 5; ++b) packed[i++] = D(a, b);
}

/// One integration point's material part: S = D e, returns e.S / 2; adds B^T S to f (if given)
/// and B^T D B to the upper triangle of T (column-major, leading dimension padded(n); if given)
/// as B^T (D B): each column j of T gets, in rows i <= j, sum_r B_ri (DB)_rj.
template <int n>
double material_point(const double* packed, const double (&e)[5], const double (&B)[5][padded(n)],
                      double* f, double* T, double (&S)[5]) {
  constexpr int ld = padded(n);
  double D[5][5];
  for (int a = 0, i = 0; a < 5; ++a)
    for (int b = a; b < 5; ++b, ++i) D[a][b] = D[b][a] = packed[i];
  double energy = 0.0;
  for (int a = 0; a < 5; ++a) {
    S[a] = D[a][0] * e[0] + D[a][1] * e[1] + D[a][2] * e[2] + D[a][3] * e[3] + D[a][4] * e[4];
    energy += e[a] * S[a];
  }
  if (f)
    for (int i = 0; i < n; ++i)
      f[i] += B[0][i] * S[0] + B[1][i] * S[1] + B[2][i] * S[2] + B[3][i] * S[3] + B[4][i] * S[4];
  if (T) {
    double DB[5][n];
    for (int a = 0; a < 5; ++a)
      for (int j = 0; j < n; ++j)
        DB[a][j] = D[a][0] * B[0][j] + D[a][1] * B[1][j] + D[a][2] * B[2][j] + D[a][3] * B[3][j] +
                   D[a][4] * B[4][j];
    for (int j = 0; j < n; ++j) {
      const double d0 = DB[0][j], d1 = DB[1][j], d2 = DB[2][j], d3 = DB[3][j], d4 = DB[4][j];
      double* Tj = T + ld * j;
      const int rows = (j + kRowBlock) / kRowBlock * kRowBlock;  // j + 1 rounded up to blocks
      for (int ib = 0; ib < rows; ib += kRowBlock)
        for (int i = ib; i < ib + kRowBlock; ++i)
          Tj[i] += B[0][i] * d0 + B[1][i] * d1 + B[2][i] * d2 + B[3][i] * d3 + B[4][i] * d4;
    }
  }
  return 0.5 * energy;
}

/// The geometric stiffness sum_c S_c d^2 e_c of all points, summed before it is expanded.
///
/// Per point, with the symmetric M of its stresses (M_ij = M_ji = w_c S_c for the pair (i, j) of
/// e_c, i != j; M_ii = 2 w_c S_c) and dg_i = sum_k (cu_ik du_k + cv_ik P_k dθ_k),
/// d^2 V_k = -V_k |dθ_k|^2, the quadratic form is sum_ij M_ij (dg_i.dg_j + g_j.d^2 g_i): the node
/// block (k, l) is
///   [ m_uu I3       m_uv P_l          ]     m_uu = sum_ij M_ij cu_ik cu_jl,  m_uv = sum M cu_k
///   cv_l, [ m_vu P_k^T    m_vv P_k^T P_l    ]     m_vu(k, l) = m_uv(l, k),         m_vv = sum M
///   cv_k cv_l,
/// plus rho_k = -sum_ij M_ij cv_ik V_k.g_j on node k's two rotation diagonals. Every one of these
/// is a scalar per node pair times a 3 x 3, 3 x 2 or 2 x 2 that depends on the nodes only, so the
/// scalars are summed over all points and the blocks are built once per element (finish), instead
/// of once per point. With eta_k = (hr_k, hs_k, h_k), cu_ik = eta_ik (i < 2), cv_ik = a_k / 2
/// tau_i eta_ik, tau = (t, t, 1), the sums over the two thickness points of one location reduce to
/// t-moments of M:
/// - in-plane point, M = [S0 S2; S2 S1] (r, s block): m_uu, m_uv / (a_l / 2) and
///   m_vv / (a_k a_l / 4) are eta^T M_q eta over (hr, hs) with M_q = sum_t t^q M, q = 0, 1, 2;
/// - tying point, M_rt = M_tr = sigma_rt, M_st = M_ts = sigma_st (the stresses of all points tied
///   to it): m_uu = 0, m_uv / (a_l / 2) = (s0_rt hr_k + s0_st hs_k) h_l and
///   m_vv / (a_k a_l / 4) = u_k h_l + h_k u_l, u_k = s1_rt hr_k + s1_st hs_k, s_q = sum_t t^q
///   sigma.
/// rho depends on g(t), so it is summed per point as W_k = sum tau_i eta_ik sum_j M_ij g_j, and
/// rho_k = -aV_k.W_k.
template <int N, int Points, int Ties>
class GeometricStiffness {
 public:
  GeometricStiffness() {
    for (auto& w : W_) w.setZero();
  }

  void add_point(int p, const Shape<N>& sh, const Base& b, double t, const double (&S)[5]) {
    const double m[3] = {S[0], S[2], S[1]};  // (rr, rs, ss)
    for (int i = 0; i < 3; ++i) {
      point_[p][0][i] += m[i];
      point_[p][1][i] += t * m[i];
      point_[p][2][i] += t * t * m[i];
    }
    const Vec3 m0 = t * (S[0] * b.g[0] + S[2] * b.g[1]);
    const Vec3 m1 = t * (S[2] * b.g[0] + S[1] * b.g[1]);
    for (int k = 0; k < N; ++k) W_[k] += sh.hr[k] * m0 + sh.hs[k] * m1;
  }

  /// The stresses conjugate to 2E_rt and 2E_st at tying point p, at thickness t.
  template <int Which>
  void add_tie(int p, const Shape<N>& sh, const Base& b, double t, double s_rt, double s_st) {
    Vec3 m2;
    if constexpr (Which == kTieRt) m2 = s_rt * b.g[0];
    if constexpr (Which == kTieSt) m2 = s_st * b.g[1];
    if constexpr (Which == (kTieRt | kTieSt)) m2 = s_rt * b.g[0] + s_st * b.g[1];
    const Vec3 g2 = t * b.g[2];
    for (int k = 0; k < N; ++k) {
      double c = 0.0;
      if constexpr ((Which & kTieRt) != 0) c += s_rt * sh.hr[k];
      if constexpr ((Which & kTieSt) != 0) c += s_st * sh.hs[k];
      W_[k] += c * g2 + sh.h[k] * m2;
    }
    if constexpr ((Which & kTieRt) != 0) {
      tie_[p][0][0] += s_rt;
      tie_[p][1][0] += t * s_rt;
    }
    if constexpr ((Which & kTieSt) != 0) {
      tie_[p][0][1] += s_st;
      tie_[p][1][1] += t * s_st;
    }
  }

  /// Adds the accumulated stiffness to the upper triangle of T (column-major, leading dimension
  /// padded(5 N)).
  void finish(const NodeBasis<N>& nb, const Shape<N> (&points)[Points],
              const Shape<N> (&ties)[Ties], double* T) const {
    double uu[N][N] = {}, uv[N][N] = {}, vv[N][N] = {};
    for (int p = 0; p < Points; ++p) {
      const Shape<N>& sh = points[p];
      for (int q = 0; q < 3; ++q) {
        const double* m = point_[p][q];
        double(&out)[N][N] = q == 0 ? uu : q == 1 ? uv : vv;
        for (int k = 0; k < N; ++k) {
          const double pk = m[0] * sh.hr[k] + m[1] * sh.hs[k];
          const double qk = m[1] * sh.hr[k] + m[2] * sh.hs[k];
          // uv needs both triangles (its in-plane part is symmetric, its tied part is not).
          for (int l = q == 1 ? 0 : k; l < N; ++l) out[k][l] += pk * sh.hr[l] + qk * sh.hs[l];
        }
      }
    }
    for (int p = 0; p < Ties; ++p) {
      const Shape<N>& sh = ties[p];
      const double(&s)[2][2] = tie_[p];
      double v[N], u[N];
      for (int k = 0; k < N; ++k) {
        v[k] = s[0][0] * sh.hr[k] + s[0][1] * sh.hs[k];
        u[k] = s[1][0] * sh.hr[k] + s[1][1] * sh.hs[k];
      }
      for (int k = 0; k < N; ++k)
        for (int l = 0; l < N; ++l) {
          uv[k][l] += v[k] * sh.h[l];
          if (l >= k) vv[k][l] += u[k] * sh.h[l] + sh.h[k] * u[l];
        }
    }
    constexpr int ld = padded(5 * N);
    const auto at = [T](int i, int j) -> double& { return T[i + ld * j]; };
    for (int k = 0; k < N; ++k)
      for (int l = k; l < N; ++l) {
        const int rk = 5 * k, cl = 5 * l;
        for (int d = 0; d < 3; ++d) at(rk + d, cl + d) += uu[k][l];
        const double cuv = nb.half_a[l] * uv[k][l];
        for (int d = 0; d < 3; ++d) {
          at(rk + d, cl + 3) += cuv * nb.P0[l](d);
          at(rk + d, cl + 4) += cuv * nb.P1[l](d);
        }
        if (l > k) {
          const double cvu = nb.half_a[k] * uv[l][k];
          for (int d = 0; d < 3; ++d) {
            at(rk + 3, cl + d) += cvu * nb.P0[k](d);
            at(rk + 4, cl + d) += cvu * nb.P1[k](d);
          }
        }
        const double cvv = nb.half_a[k] * nb.half_a[l] * vv[k][l];
        at(rk + 3, cl + 3) += cvv * nb.P0[k].dot(nb.P0[l]);
        at(rk + 3, cl + 4) += cvv * nb.P0[k].dot(nb.P1[l]);
        if (l > k) at(rk + 4, cl + 3) += cvv * nb.P1[k].dot(nb.P0[l]);
        at(rk + 4, cl + 4) += cvv * nb.P1[k].dot(nb.P1[l]);
      }
    for (int k = 0; k < N; ++k) {
      const double rho = -nb.aV[k].dot(W_[k]);
      at(5 * k + 3, 5 * k + 3) += rho;
      at(5 * k + 4, 5 * k + 4) += rho;
    }
  }

 private:
  double point_[Points][3][3] = {};  // [point][t-moment q][rr, rs, ss]
  double tie_[Ties][2][2] = {};      // [tying point][t-moment q][rt, st]
  Vec3 W_[N];
};

/// The tangent buffer of the element of n DOF: the upper triangle the kernels fill, column-major
/// with leading dimension padded(n).
template <int n>
using TangentBuffer = std::array<double, padded(n) * n>;

/// K += T + T^T - diag(T): the element tangent from the upper triangle the kernels fill.
template <int n>
void add_symmetric(const TangentBuffer<n>& T, Eigen::Matrix<double, n, n>& K) {
  constexpr int ld = padded(n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < j; ++i) {
      K(i, j) += T[i + ld * j];
      K(j, i) += T[i + ld * j];
    }
    K(j, j) += T[j + ld * j];
  }
}

/// out (n x n, either storage order: it is symmetric) = T + T^T - diag(T). T is completed in
/// place first (it is in L1), so that out, usually on its way to memory, is written in order.
template <int n>
void store_symmetric(TangentBuffer<n>& T, double* out) {
  constexpr int ld = padded(n);
  for (int j = 0; j < n; ++j)
    for (int i = j + 1; i < n; ++i) T[i + ld * j] = T[j + ld * i];
  for (int j = 0; j < n; ++j) std::copy_n(T.data() + ld * j, n, out + n * j);
}

}  // namespace ctrfe::kernels::shell
