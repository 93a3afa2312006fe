// SPDX-License-Identifier: MIT
#include "kernels/shell/shell_system.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "core/exec/parallel.hpp"
#include "kernels/shell/mitc6.hpp"

namespace ctrfe::kernels {

namespace {

using Vec3 = Eigen::Vector3d;

/// The element of N nodes: its pointwise physics and the labels of its batched kernels (MITC4's
/// are those the profiles have always shown).
template <int N>
struct Element;
template <>
struct Element<4> {
  using Reference = mitc4::Reference;
  using ReferenceView = mitc4::ReferenceView;
  using TangentBuffer = mitc4::TangentBuffer;
  static Reference reference(const mitc4::Nodes& n, const shell::Material& m) {
    return mitc4::reference(n, m);
  }
  static double kernel(const mitc4::Nodes& n, const ReferenceView& r, double* fe,
                       TangentBuffer* T) {
    return mitc4::detail::kernel(n, r, fe, T);
  }
  static constexpr const char* kEvaluate = "mitc4::evaluate";
  static constexpr const char* kScatter = "mitc4::scatter_force";
  static constexpr const char* kApply = "mitc4::apply";
  static constexpr const char* kApplyOnTheFly = "mitc4::apply_on_the_fly";
  static constexpr const char* kBlockDiagonal = "mitc4::block_diagonal";
};
template <>
struct Element<6> {
  using Reference = mitc6::Reference;
  using ReferenceView = mitc6::ReferenceView;
  using TangentBuffer = mitc6::TangentBuffer;
  static Reference reference(const mitc6::Nodes& n, const shell::Material& m) {
    return mitc6::reference(n, m);
  }
  static double kernel(const mitc6::Nodes& n, const ReferenceView& r, double* fe,
                       TangentBuffer* T) {
    return mitc6::detail::kernel(n, r, fe, T);
  }
  static constexpr const char* kEvaluate = "mitc6::evaluate";
  static constexpr const char* kScatter = "mitc6::scatter_force";
  static constexpr const char* kApply = "mitc6::apply";
  static constexpr const char* kApplyOnTheFly = "mitc6::apply_on_the_fly";
  static constexpr const char* kBlockDiagonal = "mitc6::block_diagonal";
};

/// Calls f(std::integral_constant<int, N>) for the element of npe nodes (4 or 6; the constructor
/// rejects others): one branch per batched loop, none per element.
template <class F>
decltype(auto) with_element(std::size_t npe, F&& f) {
  if (npe == 6) return f(std::integral_constant<int, 6>{});
  return f(std::integral_constant<int, 4>{});
}

Vec3 row(const exec::View<double**>& v, std::size_t i) { return {v(i, 0), v(i, 1), v(i, 2)}; }
void set_row(const exec::View<double**>& v, std::size_t i, const Vec3& a) {
  v(i, 0) = a.x();
  v(i, 1) = a.y();
  v(i, 2) = a.z();
}

/// Greedy colouring of elements by shared nodes (Welsh-Powell order: as given).
std::vector<std::vector<int>> colour_elements(const exec::View<int**>& conn, std::size_t n_nodes) {
  const std::size_t ne = conn.extent(0), npe = conn.extent(1);
  std::vector<std::vector<int>> node_elements(n_nodes);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t k = 0; k < npe; ++k)
      node_elements[static_cast<std::size_t>(conn(e, k))].push_back(int(e));
  std::vector<int> colour(ne, -1);
  std::vector<std::vector<int>> out;
  std::vector<char> taken;
  for (std::size_t e = 0; e < ne; ++e) {
    taken.assign(out.size() + 1, 0);
    for (std::size_t k = 0; k < npe; ++k)
      for (int other : node_elements[static_cast<std::size_t>(conn(e, k))])
        if (colour[static_cast<std::size_t>(other)] >= 0)
          taken[static_cast<std::size_t>(colour[static_cast<std::size_t>(other)])] = 1;
    int c = 0;
    while (taken[static_cast<std::size_t>(c)]) ++c;
    colour[e] = c;
    if (static_cast<std::size_t>(c) == out.size()) out.emplace_back();
    out[static_cast<std::size_t>(c)].push_back(int(e));
  }
  return out;
}

}  // namespace

ShellSystem::ShellSystem(exec::View<double**> x0, exec::View<double**> director0,
                         exec::View<double*> thickness, exec::View<int**> connectivity,
                         mitc4::Material material)
    : x0_(x0), d0_(director0), a_(thickness), conn_(connectivity), material_(material) {
  if (conn_.extent(1) != 4 && conn_.extent(1) != 6)
    throw std::invalid_argument("ShellSystem: connectivity must have 4 (MITC4) or 6 (MITC6) " +
                                std::string("nodes per element (got ") +
                                std::to_string(conn_.extent(1)) + ")");
  const std::size_t n = nodes();
  x_ = exec::View<double**>("shell::x", n, 3);
  v_ = exec::View<double**>("shell::director", n, 3);
  v1_ = exec::View<double**>("shell::v1", n, 3);
  v2_ = exec::View<double**>("shell::v2", n, 3);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = row(d0_, i).normalized();
    Vec3 e1, e2;
    shell::director_frame(d, e1, e2);
    set_row(x_, i, row(x0_, i));
    set_row(v_, i, d);
    set_row(v1_, i, e1);
    set_row(v2_, i, e2);
    set_row(d0_, i, d);
  }
  fixed_.assign(dofs(), 0);
  const std::size_t ne = dofs_per_element();
  fe_ = exec::View<double**>("shell::element_force", elements(), ne);
  ke_ = exec::View<double***>("shell::element_tangent", elements(), ne, ne);
  colours_ = colour_elements(conn_, n);
  schedule_apply();
  with_element(nodes_per_element(), [&](auto npe) { store_reference<decltype(npe)::value>(); });
}

template <int N>
void ShellSystem::store_reference() {
  using Reference = typename Element<N>::Reference;
  constexpr auto np = static_cast<std::size_t>(Reference::kPoints);
  constexpr auto nt = static_cast<std::size_t>(Reference::kTied);
  ref_d_ = exec::View<double***>("shell::reference_d", elements(), np, 15);
  ref_metric_ = exec::View<double***>("shell::reference_metric", elements(), np, 3);
  ref_tied_ = exec::View<double**>("shell::reference_tied", elements(), nt);
  exec::host_parallel_for("shell::reference", elements(), [&](std::size_t e) {
    const Reference r = Element<N>::reference(gather<N>(e), material_);
    for (std::size_t q = 0; q < np; ++q) {
      for (std::size_t i = 0; i < 15; ++i) ref_d_(e, q, i) = r.D[q][i];
      for (std::size_t i = 0; i < 3; ++i) ref_metric_(e, q, i) = r.metric[q][i];
    }
    for (std::size_t i = 0; i < nt; ++i) ref_tied_(e, i) = r.tied[i];
  });
}

void ShellSystem::schedule_apply() {
  // A node's elements span at most `band` consecutive indices; with blocks at least that long, no
  // node touches two blocks of one parity (nor more than two blocks), so each parity's blocks can
  // run concurrently, and every y is first written, then added to, in one fixed order.
  const std::size_t ne = elements(), n = nodes();
  constexpr std::size_t none = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> lo(n, none), hi(n, 0);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t k = 0; k < nodes_per_element(); ++k) {
      const auto i = static_cast<std::size_t>(conn_(e, k));
      lo[i] = std::min(lo[i], e);
      hi[i] = std::max(hi[i], e);
    }
  std::size_t band = 1;
  for (std::size_t i = 0; i < n; ++i)
    if (lo[i] != none) band = std::max(band, hi[i] - lo[i] + 1);
  // Enough blocks for the threads to share each parity's evenly (64: up to 16 threads, 2 blocks
  // each per pass).
  apply_block_ = std::max(band, (ne + 63) / 64);
  const auto order = [&](std::size_t e) { return (e / apply_block_) % 2 * ne + e; };
  first_touch_.assign(n, -1);
  last_touch_.assign(n, -1);
  untouched_.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (lo[i] == none) untouched_.push_back(static_cast<int>(i));
  std::vector<std::size_t> first(n, none), last(n, 0);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t k = 0; k < nodes_per_element(); ++k) {
      const auto i = static_cast<std::size_t>(conn_(e, k));
      if (first[i] == none || order(e) < order(first[i])) first[i] = e;
      if (order(e) >= order(last[i])) last[i] = e;
    }
  for (std::size_t i = 0; i < n; ++i)
    if (lo[i] != none) {
      first_touch_[i] = static_cast<int>(first[i]);
      last_touch_[i] = static_cast<int>(last[i]);
    }
}

template <class View>
View ShellSystem::reference_view(std::size_t e) const {
  return {&ref_d_(e, 0, 0), &ref_metric_(e, 0, 0), &ref_tied_(e, 0)};
}

template <int N>
shell::Nodes<N> ShellSystem::gather(std::size_t e) const {
  shell::Nodes<N> nd = gather_current<N>(e);
  for (int k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(conn_(e, static_cast<std::size_t>(k)));
    nd.X[k] = row(x0_, i);
    nd.V0[k] = row(d0_, i);
  }
  return nd;
}

template <int N>
shell::Nodes<N> ShellSystem::gather_current(std::size_t e) const {
  // Copied as whole vectors, not component by component as row() builds them: the kernel reads
  // them back as vectors, and a vector load of separately stored components is not forwarded from
  // the store buffer (measured: locate() went from 8.5% to 3.3% of the tangent's samples).
  const auto vec = [](const exec::View<double**>& v, std::size_t i) {
    return Eigen::Map<const Vec3>(&v(i, 0));
  };
  shell::Nodes<N> nd;
  for (int k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(conn_(e, static_cast<std::size_t>(k)));
    nd.x[k] = vec(x_, i);
    nd.V[k] = vec(v_, i);
    nd.V1[k] = vec(v1_, i);
    nd.V2[k] = vec(v2_, i);
    nd.a[k] = a_(i);
  }
  return nd;
}

template <int N>
double ShellSystem::evaluate_elements(bool with_tangent) {
  constexpr int nd = shell::kDofsPerNode * N;
  double energy = 0.0;
  exec::host_parallel_reduce(
      Element<N>::kEvaluate, elements(),
      [&](std::size_t e, double& sum) {
        const shell::Nodes<N> nodes = gather_current<N>(e);
        double* fe = &fe_(e, 0);
        std::fill(fe, fe + nd, 0.0);
        if (with_tangent) {
          typename Element<N>::TangentBuffer T{};
          sum += Element<N>::kernel(nodes, reference_view<typename Element<N>::ReferenceView>(e),
                                    fe, &T);
          shell::store_symmetric<nd>(T, &ke_(e, 0, 0));
        } else {
          sum += Element<N>::kernel(nodes, reference_view<typename Element<N>::ReferenceView>(e),
                                    fe, nullptr);
        }
      },
      energy);
  return energy;
}

double ShellSystem::evaluate(bool with_tangent) {
  return with_element(nodes_per_element(),
                      [&](auto n) { return evaluate_elements<decltype(n)::value>(with_tangent); });
}

void ShellSystem::internal_force(const Vector& f) const {
  exec::host_parallel_for("shell::force_init", dofs(), [&](std::size_t i) { f(i) = 0.0; });
  // Scatter colour by colour: elements of one colour touch disjoint nodes.
  with_element(nodes_per_element(), [&](auto n) {
    constexpr int N = decltype(n)::value;
    for (const auto& colour : colours_)
      exec::host_parallel_for(Element<N>::kScatter, colour.size(), [&](std::size_t c) {
        const auto e = static_cast<std::size_t>(colour[c]);
        for (std::size_t k = 0; k < N; ++k)
          for (std::size_t d = 0; d < 5; ++d)
            f(5 * static_cast<std::size_t>(conn_(e, k)) + d) += fe_(e, 5 * k + d);
      });
  });
}

void ShellSystem::residual(const Vector& f_ext, const Vector& r) const {
  internal_force(r);
  exec::host_parallel_for("shell::residual", dofs(),
                          [&](std::size_t i) { r(i) = fixed_[i] ? 0.0 : r(i) - f_ext(i); });
}

namespace {

/// y_e += K_e x_e for one element of N nodes, fixed DOFs masked; K_e from `tangent(i, j)`.
template <int N, class Tangent>
void apply_element(const exec::View<int**>& conn, std::size_t e, const std::vector<char>& fixed,
                   const ShellSystem::Vector& x, const ShellSystem::Vector& y, Tangent&& tangent) {
  constexpr std::size_t nd = shell::kDofsPerNode * N;
  double xe[nd];
  std::size_t dof[nd];
  for (std::size_t k = 0; k < N; ++k)
    for (std::size_t d = 0; d < 5; ++d) {
      const std::size_t g = 5 * static_cast<std::size_t>(conn(e, k)) + d;
      dof[5 * k + d] = g;
      xe[5 * k + d] = fixed[g] ? 0.0 : x(g);
    }
  for (std::size_t i = 0; i < nd; ++i) {
    if (fixed[dof[i]]) continue;
    double s = 0.0;
    for (std::size_t j = 0; j < nd; ++j) s += tangent(i, j) * xe[j];
    y(dof[i]) += s;
  }
}

}  // namespace

/// The stored-matrix apply in two dispatches, whatever the colouring (schedule_apply): the element
/// matrices are read in storage order, block by block, so the apply streams them; each y is
/// written at its node's first element, added to at the others, and masked at its last.
template <int N>
void ShellSystem::apply_stored(const Vector& x, const Vector& y) const {
  constexpr std::size_t nd = shell::kDofsPerNode * N;
  const std::size_t ne = elements(), blocks = (ne + apply_block_ - 1) / apply_block_;
  for (std::size_t parity = 0; parity < 2; ++parity)
    exec::host_parallel_for(Element<N>::kApply, (blocks + 1 - parity) / 2, [&](std::size_t i) {
      const std::size_t b = 2 * i + parity;
      for (std::size_t e = b * apply_block_; e < std::min(ne, (b + 1) * apply_block_); ++e) {
        double xe[nd];
        for (std::size_t k = 0; k < N; ++k)
          for (std::size_t d = 0; d < 5; ++d) {
            const std::size_t g = 5 * static_cast<std::size_t>(conn_(e, k)) + d;
            xe[5 * k + d] = fixed_[g] ? 0.0 : x(g);
          }
        const double* Ke = &ke_(e, 0, 0);
        for (std::size_t k = 0; k < N; ++k) {
          const auto node = static_cast<std::size_t>(conn_(e, k));
          const bool first = first_touch_[node] == static_cast<int>(e);
          for (std::size_t d = 0; d < 5; ++d) {
            const double* row = Ke + nd * (5 * k + d);
            double s = 0.0;
            for (std::size_t j = 0; j < nd; ++j) s += row[j] * xe[j];
            const std::size_t g = 5 * node + d;
            y(g) = first ? s : y(g) + s;
          }
          if (last_touch_[node] == static_cast<int>(e))
            for (std::size_t g = 5 * node; g < 5 * node + 5; ++g)
              if (fixed_[g]) y(g) = x(g);
        }
      }
    });
  for (int node : untouched_)
    for (std::size_t g = 5 * static_cast<std::size_t>(node); g < 5 * std::size_t(node) + 5; ++g)
      y(g) = fixed_[g] ? x(g) : 0.0;
}

template <int N>
void ShellSystem::apply_on_the_fly(const Vector& x, const Vector& y) const {
  for (const auto& colour : colours_)
    exec::host_parallel_for(Element<N>::kApplyOnTheFly, colour.size(), [&](std::size_t c) {
      const auto e = static_cast<std::size_t>(colour[c]);
      typename Element<N>::TangentBuffer T{};
      Element<N>::kernel(gather_current<N>(e),
                         reference_view<typename Element<N>::ReferenceView>(e), nullptr, &T);
      constexpr std::size_t ld = shell::padded(shell::kDofsPerNode * N);
      apply_element<N>(conn_, e, fixed_, x, y, [&](std::size_t i, std::size_t j) {
        return i <= j ? T[i + ld * j] : T[j + ld * i];  // the kernel fills the upper triangle
      });
    });
}

void ShellSystem::apply_tangent(const Vector& x, const Vector& y) const {
  with_element(nodes_per_element(), [&](auto n) { apply_stored<decltype(n)::value>(x, y); });
}

void ShellSystem::apply_tangent_on_the_fly(const Vector& x, const Vector& y) const {
  exec::host_parallel_for("shell::apply_init", dofs(), [&](std::size_t i) { y(i) = 0.0; });
  with_element(nodes_per_element(), [&](auto n) { apply_on_the_fly<decltype(n)::value>(x, y); });
  exec::host_parallel_for("shell::mask_apply", dofs(), [&](std::size_t i) {
    if (fixed_[i]) y(i) = x(i);
  });
}

exec::View<double***> ShellSystem::block_diagonal() const {
  exec::View<double***> B("shell::block_diagonal", nodes(), 5, 5);
  with_element(nodes_per_element(), [&](auto npe) {
    constexpr int N = decltype(npe)::value;
    for (const auto& colour : colours_)
      exec::host_parallel_for(Element<N>::kBlockDiagonal, colour.size(), [&](std::size_t c) {
        const auto e = static_cast<std::size_t>(colour[c]);
        for (std::size_t k = 0; k < N; ++k) {
          const auto n = static_cast<std::size_t>(conn_(e, k));
          for (std::size_t a = 0; a < 5; ++a)
            for (std::size_t b = 0; b < 5; ++b) B(n, a, b) += ke_(e, 5 * k + a, 5 * k + b);
        }
      });
  });
  for (std::size_t n = 0; n < nodes(); ++n)
    for (std::size_t a = 0; a < 5; ++a)
      if (fixed_[5 * n + a])
        for (std::size_t b = 0; b < 5; ++b) B(n, a, b) = B(n, b, a) = (a == b) ? 1.0 : 0.0;
  return B;
}

Eigen::SparseMatrix<double> ShellSystem::assemble() const {
  const std::size_t nd = dofs_per_element();
  const auto n = static_cast<Eigen::Index>(dofs());
  const auto global = [&](std::size_t e, std::size_t i) {
    return 5 * static_cast<std::size_t>(conn_(e, i / 5)) + i % 5;
  };
  if (assembly_slots_.empty()) {
    // The pattern, from triplets once; each value's position is the entry's slot.
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(elements() * nd * nd);
    for (std::size_t e = 0; e < elements(); ++e)
      for (std::size_t i = 0; i < nd; ++i) {
        const std::size_t gi = global(e, i);
        if (fixed_[gi]) continue;
        for (std::size_t j = 0; j < nd; ++j) {
          const std::size_t gj = global(e, j);
          if (!fixed_[gj]) t.emplace_back(int(gi), int(gj), 0.0);
        }
      }
    for (std::size_t g = 0; g < dofs(); ++g)
      if (fixed_[g]) t.emplace_back(int(g), int(g), 0.0);
    assembled_ = Eigen::SparseMatrix<double>(n, n);
    assembled_.setFromTriplets(t.begin(), t.end());
    assembled_.makeCompressed();
    const int* ptr = assembled_.outerIndexPtr();
    const int* row = assembled_.innerIndexPtr();
    const auto slot = [&](std::size_t gi, std::size_t gj) {
      const int* b = row + ptr[gj];
      const int* e = row + ptr[gj + 1];
      return int(std::lower_bound(b, e, int(gi)) - row);
    };
    assembly_slots_.assign(elements() * nd * nd, -1);
    for (std::size_t e = 0; e < elements(); ++e)
      for (std::size_t i = 0; i < nd; ++i) {
        const std::size_t gi = global(e, i);
        if (fixed_[gi]) continue;
        for (std::size_t j = 0; j < nd; ++j) {
          const std::size_t gj = global(e, j);
          if (!fixed_[gj]) assembly_slots_[(e * nd + i) * nd + j] = slot(gi, gj);
        }
      }
    fixed_diagonal_slots_.clear();
    for (std::size_t g = 0; g < dofs(); ++g)
      if (fixed_[g]) fixed_diagonal_slots_.push_back(slot(g, g));
  }
  // Refill in element order: every entry's sum is taken in the order of the triplets above.
  double* values = assembled_.valuePtr();
  std::fill(values, values + assembled_.nonZeros(), 0.0);
  for (std::size_t e = 0; e < elements(); ++e)
    for (std::size_t i = 0; i < nd; ++i)
      for (std::size_t j = 0; j < nd; ++j) {
        const int s = assembly_slots_[(e * nd + i) * nd + j];
        if (s >= 0) values[s] += ke_(e, i, j);
      }
  for (int s : fixed_diagonal_slots_) values[s] = 1.0;
  return assembled_;
}

void ShellSystem::update(const Vector& du) {
  exec::host_parallel_for("shell::update", nodes(), [&](std::size_t n) {
    Vec3 x = row(x_, n);
    for (std::size_t d = 0; d < 3; ++d)
      if (!fixed_[5 * n + d]) x(long(d)) += du(5 * n + d);
    set_row(x_, n, x);
    const double a = fixed_[5 * n + 3] ? 0.0 : du(5 * n + 3);
    const double b = fixed_[5 * n + 4] ? 0.0 : du(5 * n + 4);
    const Vec3 theta = a * row(v1_, n) + b * row(v2_, n);
    const double angle = theta.norm();
    if (angle == 0.0) return;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, theta / angle).toRotationMatrix();
    // Re-orthonormalise against drift over many updates.
    Vec3 v = (R * row(v_, n)).normalized();
    Vec3 v1 = R * row(v1_, n);
    v1 = (v1 - v1.dot(v) * v).normalized();
    set_row(v_, n, v);
    set_row(v1_, n, v1);
    set_row(v2_, n, v.cross(v1));
  });
}

void ShellSystem::move_node(std::size_t node, const Eigen::Matrix3d& R,
                            const Eigen::Vector3d& centre, const Eigen::Vector3d& shift) {
  set_row(x_, node, R * (row(x0_, node) - centre) + centre + shift);
  const Vec3 d = row(d0_, node);
  Vec3 e1, e2;
  shell::director_frame(d, e1, e2);
  set_row(v_, node, R * d);
  set_row(v1_, node, R * e1);
  set_row(v2_, node, R * e2);
}

Eigen::Vector3d ShellSystem::position(std::size_t n) const { return row(x_, n); }
Eigen::Vector3d ShellSystem::director(std::size_t n) const { return row(v_, n); }
Eigen::Vector3d ShellSystem::frame_v1(std::size_t n) const { return row(v1_, n); }
Eigen::Vector3d ShellSystem::frame_v2(std::size_t n) const { return row(v2_, n); }
Eigen::Vector3d ShellSystem::reference_position(std::size_t n) const { return row(x0_, n); }

ShellSystem::State ShellSystem::save() const {
  auto copy = [](const exec::View<double**>& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  return {copy(x_), copy(v_), copy(v1_), copy(v2_)};
}

void ShellSystem::restore(const State& s) {
  std::copy(s.x.begin(), s.x.end(), x_.data());
  std::copy(s.v.begin(), s.v.end(), v_.data());
  std::copy(s.v1.begin(), s.v1.end(), v1_.data());
  std::copy(s.v2.begin(), s.v2.end(), v2_.data());
}

}  // namespace ctrfe::kernels
