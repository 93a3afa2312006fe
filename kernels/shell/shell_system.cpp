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

/// Node data of element e as the element kernels read it: the current state (x, V, V1, V2, a).
/// Copied as whole vectors, not component by component: the kernel reads them back as vectors,
/// and a vector load of separately stored components is not forwarded from the store buffer
/// (measured: locate() went from 8.5% to 3.3% of the tangent's samples).
template <int N>
shell::Nodes<N> gather_current(const exec::View<int**>& conn, const exec::View<double**>& x,
                               const exec::View<double**>& v, const exec::View<double**>& v1,
                               const exec::View<double**>& v2, const exec::View<double*>& a,
                               std::size_t e) {
  const auto vec = [](const exec::View<double**>& w, std::size_t i) {
    return Eigen::Map<const Vec3>(&w(i, 0));
  };
  shell::Nodes<N> nd;
  for (int k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(conn(e, static_cast<std::size_t>(k)));
    nd.x[k] = vec(x, i);
    nd.V[k] = vec(v, i);
    nd.V1[k] = vec(v1, i);
    nd.V2[k] = vec(v2, i);
    nd.a[k] = a(i);
  }
  return nd;
}

/// The kernel's view (a shell::ReferenceView) of element e's stored reference.
template <class RefView>
RefView reference_view(const exec::View<double***>& ref_d, const exec::View<double***>& metric,
                       const exec::View<double**>& tied, std::size_t e) {
  return {&ref_d(e, 0, 0), &metric(e, 0, 0), &tied(e, 0)};
}

/// The flat element list of a colouring and where each colour starts.
exec::View<int*> flatten(const std::vector<std::vector<int>>& colours,
                         std::vector<std::size_t>& offsets) {
  offsets.assign(1, 0);
  std::vector<int> flat;
  for (const auto& c : colours) {
    flat.insert(flat.end(), c.begin(), c.end());
    offsets.push_back(flat.size());
  }
  return exec::device_copy("shell::colour_elements", flat);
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
  {
    const exec::View<double**> ref_x = x0_, ref_d = d0_, x = x_, v = v_, v1 = v1_, v2 = v2_;
    exec::parallel_for(
        "shell::initial_state", n, CTRFE_LAMBDA(ref_x, ref_d, x, v, v1, v2)(std::size_t i) {
          const Vec3 d = row(ref_d, i).normalized();
          Vec3 e1, e2;
          shell::director_frame(d, e1, e2);
          set_row(x, i, row(ref_x, i));
          set_row(v, i, d);
          set_row(v1, i, e1);
          set_row(v2, i, e2);
          set_row(ref_d, i, d);
        });
  }
  host_ = {exec::create_mirror_view(x_),  exec::create_mirror_view(v_),
           exec::create_mirror_view(v1_), exec::create_mirror_view(v2_),
           exec::create_mirror_view(x0_), exec::create_mirror_view(d0_)};
  exec::deep_copy(host_.x0, x0_);
  exec::deep_copy(host_.d0, d0_);  // normalised by the kernel above
  fixed_ = exec::View<char*>("shell::fixed", dofs());
  fixed_host_ = exec::create_mirror_view(fixed_);
  const std::size_t ne = dofs_per_element();
  fe_ = exec::View<double**>("shell::element_force", elements(), ne);
  ke_ = exec::View<double***>("shell::element_tangent", elements(), ne, ne);
  colours_ = colour_elements(conn_, n);
  colour_elements_ = flatten(colours_, colour_offsets_);
  schedule_apply();
  with_element(nodes_per_element(), [&](auto npe) { store_reference<decltype(npe)::value>(); });
}

void ShellSystem::set_reference(const exec::View<double**>& x0,
                                const exec::View<double**>& director0) {
  const std::size_t n = nodes();
  if (x0.extent(0) != n || director0.extent(0) != n || x0.extent(1) != 3 ||
      director0.extent(1) != 3)
    throw std::invalid_argument("ShellSystem::set_reference: x0 and director0 must be (" +
                                std::to_string(n) + ", 3)");
  x0_ = exec::View<double**>("shell::x0", n, 3);
  d0_ = exec::View<double**>("shell::d0", n, 3);
  const exec::View<double**> from_x = x0, from_d = director0, to_x = x0_, to_d = d0_;
  exec::parallel_for(
      "shell::set_reference", n, CTRFE_LAMBDA(from_x, from_d, to_x, to_d)(std::size_t i) {
        set_row(to_x, i, row(from_x, i));
        set_row(to_d, i, row(from_d, i).normalized());
      });
  host_.x0 = exec::create_mirror_view(x0_);
  host_.d0 = exec::create_mirror_view(d0_);
  exec::deep_copy(host_.x0, x0_);
  exec::deep_copy(host_.d0, d0_);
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
  const exec::View<int**> conn = conn_;
  const exec::View<double**> x = x_, v = v_, v1 = v1_, v2 = v2_, x0 = x0_, d0 = d0_;
  const exec::View<double*> a = a_;
  const exec::View<double***> ref_d = ref_d_, ref_metric = ref_metric_;
  const exec::View<double**> ref_tied = ref_tied_;
  const shell::Material material = material_;
  exec::parallel_for(
      "shell::reference", elements(),
      CTRFE_LAMBDA(conn, x, v, v1, v2, x0, d0, a, ref_d, ref_metric, ref_tied,
                   material)(std::size_t e) {
        shell::Nodes<N> nd = gather_current<N>(conn, x, v, v1, v2, a, e);
        for (int k = 0; k < N; ++k) {
          const auto i = static_cast<std::size_t>(conn(e, static_cast<std::size_t>(k)));
          nd.X[k] = Vec3(x0(i, 0), x0(i, 1), x0(i, 2));
          nd.V0[k] = Vec3(d0(i, 0), d0(i, 1), d0(i, 2));
        }
        const Reference r = Element<N>::reference(nd, material);
        for (std::size_t q = 0; q < np; ++q) {
          for (std::size_t i = 0; i < 15; ++i) ref_d(e, q, i) = r.D[q][i];
          for (std::size_t i = 0; i < 3; ++i) ref_metric(e, q, i) = r.metric[q][i];
        }
        for (std::size_t i = 0; i < nt; ++i) ref_tied(e, i) = r.tied[i];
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
  std::vector<int> first_touch(n, -1), last_touch(n, -1), untouched;
  for (std::size_t i = 0; i < n; ++i)
    if (lo[i] == none) untouched.push_back(static_cast<int>(i));
  std::vector<std::size_t> first(n, none), last(n, 0);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t k = 0; k < nodes_per_element(); ++k) {
      const auto i = static_cast<std::size_t>(conn_(e, k));
      if (first[i] == none || order(e) < order(first[i])) first[i] = e;
      if (order(e) >= order(last[i])) last[i] = e;
    }
  for (std::size_t i = 0; i < n; ++i)
    if (lo[i] != none) {
      first_touch[i] = static_cast<int>(first[i]);
      last_touch[i] = static_cast<int>(last[i]);
    }
  first_touch_ = exec::device_copy("shell::first_touch", first_touch);
  last_touch_ = exec::device_copy("shell::last_touch", last_touch);
  untouched_ = exec::device_copy("shell::untouched", untouched);
}

void ShellSystem::sync_fixed() const {
  if (!fixed_dirty_) return;
  exec::deep_copy(fixed_, fixed_host_);
  fixed_dirty_ = false;
}

template <int N>
double ShellSystem::evaluate_elements(bool with_tangent) {
  constexpr int nd = shell::kDofsPerNode * N;
  double energy = 0.0;
  const exec::View<int**> conn = conn_;
  const exec::View<double**> x = x_, v = v_, v1 = v1_, v2 = v2_, fe = fe_;
  const exec::View<double*> a = a_;
  const exec::View<double***> ref_d = ref_d_, ref_metric = ref_metric_, ke = ke_;
  const exec::View<double**> ref_tied = ref_tied_;
  using RefView = typename Element<N>::ReferenceView;
  exec::parallel_reduce(
      Element<N>::kEvaluate, exec::RangePolicy<>(0, elements()),
      CTRFE_LAMBDA(conn, x, v, v1, v2, a, fe, ke, ref_d, ref_metric, ref_tied, with_tangent)(
          std::size_t e, double& sum) {
        const shell::Nodes<N> nodes = gather_current<N>(conn, x, v, v1, v2, a, e);
        const RefView ref = reference_view<RefView>(ref_d, ref_metric, ref_tied, e);
        double* f = &fe(e, 0);
        for (int i = 0; i < nd; ++i) f[i] = 0.0;
        if (with_tangent) {
          typename Element<N>::TangentBuffer T{};
          sum += Element<N>::kernel(nodes, ref, f, &T);
          shell::store_symmetric<nd>(T, &ke(e, 0, 0));
        } else {
          sum += Element<N>::kernel(nodes, ref, f, nullptr);
        }
      },
      energy);
  return energy;
}

double ShellSystem::evaluate(bool with_tangent) {
  sync_device();
  return with_element(nodes_per_element(),
                      [&](auto n) { return evaluate_elements<decltype(n)::value>(with_tangent); });
}

void ShellSystem::internal_force(const Vector& f) const {
  exec::parallel_for(
      "shell::force_init", dofs(), CTRFE_LAMBDA(f)(std::size_t i) { f(i) = 0.0; });
  // Scatter colour by colour: elements of one colour touch disjoint nodes.
  const exec::View<int**> conn = conn_;
  const exec::View<int*> list = colour_elements_;
  const exec::View<double**> fe = fe_;
  with_element(nodes_per_element(), [&](auto n) {
    constexpr int N = decltype(n)::value;
    for (std::size_t c = 0; c + 1 < colour_offsets_.size(); ++c) {
      const std::size_t first = colour_offsets_[c];
      exec::parallel_for(
          Element<N>::kScatter, exec::RangePolicy<>(first, colour_offsets_[c + 1]),
          CTRFE_LAMBDA(conn, list, fe, f)(std::size_t q) {
            const auto e = static_cast<std::size_t>(list(q));
            for (std::size_t k = 0; k < N; ++k)
              for (std::size_t d = 0; d < 5; ++d)
                f(5 * static_cast<std::size_t>(conn(e, k)) + d) += fe(e, 5 * k + d);
          });
    }
  });
}

void ShellSystem::residual(const Vector& f_ext, const Vector& r) const {
  internal_force(r);
  sync_fixed();
  const exec::View<char*> fixed = fixed_;
  exec::parallel_for(
      "shell::residual", dofs(),
      CTRFE_LAMBDA(fixed, f_ext, r)(std::size_t i) { r(i) = fixed(i) ? 0.0 : r(i) - f_ext(i); });
}

namespace {

/// y_e += K_e x_e for one element of N nodes, fixed DOFs masked; K_e from `tangent(i, j)`.
template <int N, class Tangent>
void apply_element(const exec::View<int**>& conn, std::size_t e, const exec::View<char*>& fixed,
                   const ShellSystem::Vector& x, const ShellSystem::Vector& y, Tangent&& tangent) {
  constexpr std::size_t nd = shell::kDofsPerNode * N;
  double xe[nd];
  std::size_t dof[nd];
  for (std::size_t k = 0; k < N; ++k)
    for (std::size_t d = 0; d < 5; ++d) {
      const std::size_t g = 5 * static_cast<std::size_t>(conn(e, k)) + d;
      dof[5 * k + d] = g;
      xe[5 * k + d] = fixed(g) ? 0.0 : x(g);
    }
  for (std::size_t i = 0; i < nd; ++i) {
    if (fixed(dof[i])) continue;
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
  const std::size_t ne = elements(), block = apply_block_, blocks = (ne + block - 1) / block;
  sync_fixed();
  const exec::View<int**> conn = conn_;
  const exec::View<char*> fixed = fixed_;
  const exec::View<int*> first_touch = first_touch_, last_touch = last_touch_;
  const exec::View<double***> ke = ke_;
  for (std::size_t parity = 0; parity < 2; ++parity)
    exec::parallel_for(
        Element<N>::kApply, exec::RangePolicy<>(0, (blocks + 1 - parity) / 2),
        CTRFE_LAMBDA(conn, fixed, first_touch, last_touch, ke, x, y, ne, block,
                     parity)(std::size_t i) {
          const std::size_t b = 2 * i + parity;
          for (std::size_t e = b * block; e < std::min(ne, (b + 1) * block); ++e) {
            double xe[nd];
            for (std::size_t k = 0; k < N; ++k)
              for (std::size_t d = 0; d < 5; ++d) {
                const std::size_t g = 5 * static_cast<std::size_t>(conn(e, k)) + d;
                xe[5 * k + d] = fixed(g) ? 0.0 : x(g);
              }
            const double* Ke = &ke(e, 0, 0);
            for (std::size_t k = 0; k < N; ++k) {
              const auto node = static_cast<std::size_t>(conn(e, k));
              const bool first = first_touch(node) == static_cast<int>(e);
              for (std::size_t d = 0; d < 5; ++d) {
                const double* row = Ke + nd * (5 * k + d);
                double s = 0.0;
                for (std::size_t j = 0; j < nd; ++j) s += row[j] * xe[j];
                const std::size_t g = 5 * node + d;
                y(g) = first ? s : y(g) + s;
              }
              if (last_touch(node) == static_cast<int>(e))
                for (std::size_t g = 5 * node; g < 5 * node + 5; ++g)
                  if (fixed(g)) y(g) = x(g);
            }
          }
        });
  const exec::View<int*> untouched = untouched_;
  if (untouched.size() > 0)
    exec::parallel_for(
        "shell::apply_untouched", untouched.size(),
        CTRFE_LAMBDA(untouched, fixed, x, y)(std::size_t q) {
          const auto node = static_cast<std::size_t>(untouched(q));
          for (std::size_t g = 5 * node; g < 5 * node + 5; ++g) y(g) = fixed(g) ? x(g) : 0.0;
        });
}

template <int N>
void ShellSystem::apply_on_the_fly(const Vector& x, const Vector& y) const {
  sync_fixed();
  const exec::View<int**> conn = conn_;
  const exec::View<int*> list = colour_elements_;
  const exec::View<char*> fixed = fixed_;
  const exec::View<double**> xs = x_, v = v_, v1 = v1_, v2 = v2_;
  const exec::View<double*> a = a_;
  const exec::View<double***> ref_d = ref_d_, ref_metric = ref_metric_;
  const exec::View<double**> ref_tied = ref_tied_;
  using RefView = typename Element<N>::ReferenceView;
  for (std::size_t c = 0; c + 1 < colour_offsets_.size(); ++c)
    exec::parallel_for(
        Element<N>::kApplyOnTheFly, exec::RangePolicy<>(colour_offsets_[c], colour_offsets_[c + 1]),
        CTRFE_LAMBDA(conn, list, fixed, xs, v, v1, v2, a, ref_d, ref_metric, ref_tied, x,
                     y)(std::size_t q) {
          const auto e = static_cast<std::size_t>(list(q));
          typename Element<N>::TangentBuffer T{};
          Element<N>::kernel(gather_current<N>(conn, xs, v, v1, v2, a, e),
                             reference_view<RefView>(ref_d, ref_metric, ref_tied, e), nullptr, &T);
          constexpr std::size_t ld = shell::padded(shell::kDofsPerNode * N);
          apply_element<N>(conn, e, fixed, x, y, [&](std::size_t i, std::size_t j) {
            return i <= j ? T[i + ld * j] : T[j + ld * i];  // the kernel fills the upper triangle
          });
        });
}

void ShellSystem::apply_tangent(const Vector& x, const Vector& y) const {
  with_element(nodes_per_element(), [&](auto n) { apply_stored<decltype(n)::value>(x, y); });
}

void ShellSystem::apply_tangent_on_the_fly(const Vector& x, const Vector& y) const {
  sync_device();
  exec::parallel_for(
      "shell::apply_init", dofs(), CTRFE_LAMBDA(y)(std::size_t i) { y(i) = 0.0; });
  with_element(nodes_per_element(), [&](auto n) { apply_on_the_fly<decltype(n)::value>(x, y); });
  const exec::View<char*> fixed = fixed_;
  exec::parallel_for(
      "shell::mask_apply", dofs(), CTRFE_LAMBDA(fixed, x, y)(std::size_t i) {
        if (fixed(i)) y(i) = x(i);
      });
}

exec::View<double***> ShellSystem::block_diagonal() const {
  exec::View<double***> B("shell::block_diagonal", nodes(), 5, 5);
  sync_fixed();
  const exec::View<int**> conn = conn_;
  const exec::View<int*> list = colour_elements_;
  const exec::View<double***> ke = ke_;
  with_element(nodes_per_element(), [&](auto npe) {
    constexpr int N = decltype(npe)::value;
    for (std::size_t c = 0; c + 1 < colour_offsets_.size(); ++c)
      exec::parallel_for(
          Element<N>::kBlockDiagonal,
          exec::RangePolicy<>(colour_offsets_[c], colour_offsets_[c + 1]),
          CTRFE_LAMBDA(conn, list, ke, B)(std::size_t q) {
            const auto e = static_cast<std::size_t>(list(q));
            for (std::size_t k = 0; k < N; ++k) {
              const auto n = static_cast<std::size_t>(conn(e, k));
              for (std::size_t a = 0; a < 5; ++a)
                for (std::size_t b = 0; b < 5; ++b) B(n, a, b) += ke(e, 5 * k + a, 5 * k + b);
            }
          });
  });
  const exec::View<char*> fixed = fixed_;
  exec::parallel_for(
      "shell::block_diagonal_mask", nodes(), CTRFE_LAMBDA(fixed, B)(std::size_t n) {
        for (std::size_t a = 0; a < 5; ++a)
          if (fixed(5 * n + a))
            for (std::size_t b = 0; b < 5; ++b) B(n, a, b) = B(n, b, a) = (a == b) ? 1.0 : 0.0;
      });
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
        if (fixed_host_(gi)) continue;
        for (std::size_t j = 0; j < nd; ++j) {
          const std::size_t gj = global(e, j);
          if (!fixed_host_(gj)) t.emplace_back(int(gi), int(gj), 0.0);
        }
      }
    for (std::size_t g = 0; g < dofs(); ++g)
      if (fixed_host_(g)) t.emplace_back(int(g), int(g), 0.0);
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
        if (fixed_host_(gi)) continue;
        for (std::size_t j = 0; j < nd; ++j) {
          const std::size_t gj = global(e, j);
          if (!fixed_host_(gj)) assembly_slots_[(e * nd + i) * nd + j] = slot(gi, gj);
        }
      }
    fixed_diagonal_slots_.clear();
    for (std::size_t g = 0; g < dofs(); ++g)
      if (fixed_host_(g)) fixed_diagonal_slots_.push_back(slot(g, g));
  }
  // Refill in element order: every entry's sum is taken in the order of the triplets above. The
  // element matrices come to the host through a mirror (the same memory on a host build).
  const auto ke = exec::create_mirror_view(ke_);
  exec::deep_copy(ke, ke_);
  double* values = assembled_.valuePtr();
  std::fill(values, values + assembled_.nonZeros(), 0.0);
  for (std::size_t e = 0; e < elements(); ++e)
    for (std::size_t i = 0; i < nd; ++i)
      for (std::size_t j = 0; j < nd; ++j) {
        const int s = assembly_slots_[(e * nd + i) * nd + j];
        if (s >= 0) values[s] += ke(e, i, j);
      }
  for (int s : fixed_diagonal_slots_) values[s] = 1.0;
  return assembled_;
}

void ShellSystem::sync_host() const {
  if (!host_stale_) return;
  exec::deep_copy(host_.x, x_);
  exec::deep_copy(host_.v, v_);
  exec::deep_copy(host_.v1, v1_);
  exec::deep_copy(host_.v2, v2_);
  host_stale_ = false;
}

void ShellSystem::sync_device() const {
  if (!device_stale_) return;
  exec::deep_copy(x_, host_.x);
  exec::deep_copy(v_, host_.v);
  exec::deep_copy(v1_, host_.v1);
  exec::deep_copy(v2_, host_.v2);
  device_stale_ = false;
}

void ShellSystem::update(const Vector& du) {
  sync_fixed();
  sync_device();
  host_stale_ = true;
  const exec::View<char*> fixed = fixed_;
  const exec::View<double**> xs = x_, v = v_, v1 = v1_, v2 = v2_;
  exec::parallel_for(
      "shell::update", nodes(), CTRFE_LAMBDA(fixed, xs, v, v1, v2, du)(std::size_t n) {
        Vec3 x = row(xs, n);
        for (std::size_t d = 0; d < 3; ++d)
          if (!fixed(5 * n + d)) x(long(d)) += du(5 * n + d);
        set_row(xs, n, x);
        const double a = fixed(5 * n + 3) ? 0.0 : du(5 * n + 3);
        const double b = fixed(5 * n + 4) ? 0.0 : du(5 * n + 4);
        const Vec3 theta = a * row(v1, n) + b * row(v2, n);
        const double angle = theta.norm();
        if (angle == 0.0) return;
        const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, theta / angle).toRotationMatrix();
        // Re-orthonormalise against drift over many updates.
        const Vec3 vn = (R * row(v, n)).normalized();
        Vec3 v1n = R * row(v1, n);
        v1n = (v1n - v1n.dot(vn) * vn).normalized();
        set_row(v, n, vn);
        set_row(v1, n, v1n);
        set_row(v2, n, vn.cross(v1n));
      });
}

void ShellSystem::move_node(std::size_t node, const Eigen::Matrix3d& R,
                            const Eigen::Vector3d& centre, const Eigen::Vector3d& shift) {
  // On the host mirror (a prescribed motion moves a few nodes, one call each); the kernels get
  // it through sync_device.
  sync_host();
  const auto at = [](const exec::View<double**>::HostMirror& w, std::size_t i) {
    return Vec3(w(i, 0), w(i, 1), w(i, 2));
  };
  const auto put = [](const exec::View<double**>::HostMirror& w, std::size_t i, const Vec3& a) {
    for (std::size_t c = 0; c < 3; ++c) w(i, c) = a(long(c));
  };
  put(host_.x, node, R * (at(host_.x0, node) - centre) + centre + shift);
  const Vec3 d = at(host_.d0, node);
  Vec3 e1, e2;
  shell::director_frame(d, e1, e2);
  put(host_.v, node, R * d);
  put(host_.v1, node, R * e1);
  put(host_.v2, node, R * e2);
  device_stale_ = true;
}

namespace {
Eigen::Vector3d host_row(const exec::View<double**>::HostMirror& w, std::size_t i) {
  return {w(i, 0), w(i, 1), w(i, 2)};
}
}  // namespace

Eigen::Vector3d ShellSystem::position(std::size_t n) const {
  sync_host();
  return host_row(host_.x, n);
}
Eigen::Vector3d ShellSystem::director(std::size_t n) const {
  sync_host();
  return host_row(host_.v, n);
}
Eigen::Vector3d ShellSystem::frame_v1(std::size_t n) const {
  sync_host();
  return host_row(host_.v1, n);
}
Eigen::Vector3d ShellSystem::frame_v2(std::size_t n) const {
  sync_host();
  return host_row(host_.v2, n);
}
Eigen::Vector3d ShellSystem::reference_position(std::size_t n) const {
  return host_row(host_.x0, n);
}

ShellSystem::State ShellSystem::save() const {
  sync_device();
  auto copy = [](const exec::View<double**>& v) {
    const auto h = exec::create_mirror_view(v);
    exec::deep_copy(h, v);
    return std::vector<double>(h.data(), h.data() + h.size());
  };
  return {copy(x_), copy(v_), copy(v1_), copy(v2_)};
}

void ShellSystem::restore(const State& s) {
  auto put = [](const std::vector<double>& from, const exec::View<double**>& v) {
    const auto h = exec::create_mirror_view(v);
    std::copy(from.begin(), from.end(), h.data());
    exec::deep_copy(v, h);
  };
  put(s.x, x_);
  put(s.v, v_);
  put(s.v1, v1_);
  put(s.v2, v2_);
  device_stale_ = false;  // the restored state replaces whatever move_node left on the host
  host_stale_ = true;
}

}  // namespace ctrfe::kernels
