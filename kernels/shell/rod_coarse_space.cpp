// SPDX-License-Identifier: MIT
#include "kernels/shell/rod_coarse_space.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/exec/parallel.hpp"

namespace ctrfe::kernels {

namespace {

constexpr std::size_t kModes = 6;  // per station: 3 translations, 3 rotations
constexpr std::size_t kNodeDofs = 5;

/// Whether mode m (0-2 translation e_m, 3-5 rotation e_{m-3}) moves node DOF d: a translation moves
/// its own displacement only, a rotation the two displacements across its axis and both director
/// angles. Half of P's 6 x 5 block per node and station is zero this way; leaving it out of the
/// pattern halves the work of P and P^T.
bool structurally_nonzero(std::size_t m, std::size_t d) {
  if (m < 3) return d == m;
  return d >= 3 || d != m - 3;
}

}  // namespace

TubeRings tube_rings(const mesh::ShellMesh& mesh) {
  const auto base = mesh.node_sets.find("base");
  if (base == mesh.node_sets.end() || base->second.empty())
    throw std::invalid_argument("tube_rings: the mesh has no \"base\" node set");
  const std::size_t per_ring = base->second.size();
  if (mesh.nodes() % per_ring != 0)
    throw std::invalid_argument("tube_rings: " + std::to_string(mesh.nodes()) +
                                " nodes are not whole rings of " + std::to_string(per_ring));
  return {mesh.nodes() / per_ring, per_ring};
}

RodCoarseSpace::RodCoarseSpace(const ShellSystem& system, const RodCoarseOptions& options)
    : system_(system), options_(options) {
  const TubeRings& L = options_.layout;
  if (L.rings == 0 || L.nodes_per_ring < 3 || L.rings * L.nodes_per_ring != system.nodes())
    throw std::invalid_argument("RodCoarseSpace: layout of " + std::to_string(L.rings) +
                                " rings x " + std::to_string(L.nodes_per_ring) +
                                " nodes (>= 3 per ring) does not match the system's " +
                                std::to_string(system.nodes()) +
                                " nodes (set RodCoarseOptions::layout = tube_rings(mesh))");
  if (options_.rings_per_block == 0)
    throw std::invalid_argument("RodCoarseSpace: rings_per_block must be >= 1");

  // Stations and the stations whose hats cover each ring: one (a station ring) or two.
  if (options_.station_stride == 0) {
    stations_ = {0};
  } else {
    for (std::size_t k = 0; k < L.rings; k += options_.station_stride) stations_.push_back(k);
    if (stations_.back() != L.rings - 1) stations_.push_back(L.rings - 1);
  }
  ring_first_station_.assign(L.rings, 0);
  ring_stations_.assign(L.rings, 1);
  if (stations_.size() > 1)
    for (std::size_t k = 0, i = 0; k < L.rings; ++k) {
      while (i + 1 < stations_.size() && stations_[i + 1] <= k) ++i;
      ring_first_station_[k] = i;
      ring_stations_[k] = stations_[i] == k ? 1 : 2;
    }

  // Elements around each node, as e * npe + local index.
  const exec::View<int**>& conn = system.connectivity();
  const std::size_t ne = conn.extent(0), npe = conn.extent(1), nn = system.nodes();
  node_element_ptr_.assign(nn + 1, 0);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t a = 0; a < npe; ++a) ++node_element_ptr_[std::size_t(conn(e, a)) + 1];
  for (std::size_t n = 0; n < nn; ++n) node_element_ptr_[n + 1] += node_element_ptr_[n];
  node_element_.assign(std::size_t(node_element_ptr_[nn]), 0);
  {
    std::vector<int> fill(node_element_ptr_.begin(), node_element_ptr_.end() - 1);
    for (std::size_t e = 0; e < ne; ++e)
      for (std::size_t a = 0; a < npe; ++a)
        node_element_[std::size_t(fill[std::size_t(conn(e, a))]++)] = int(e * npe + a);
  }

  // Ring blocks and the elements that touch each.
  const std::size_t per_block = options_.rings_per_block * L.nodes_per_ring * kNodeDofs;
  for (std::size_t o = 0; o < system.dofs(); o += per_block) block_offsets_.push_back(o);
  block_offsets_.push_back(system.dofs());
  block_elements_.assign(block_offsets_.size() - 1, {});
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t a = 0; a < npe; ++a) {
      auto& list = block_elements_[kNodeDofs * std::size_t(conn(e, a)) / per_block];
      if (list.empty() || list.back() != int(e)) list.push_back(int(e));  // e ascending
    }

  // P with every mode, then without the columns that have no free entry.
  const std::size_t modes = kModes * stations_.size();
  auto build_pattern = [&] {
    compact_.assign(modes, -1);
    for (std::size_t c = 0; c < kept_.size(); ++c) compact_[kept_[c]] = long(c);
    const auto rows = static_cast<Eigen::Index>(system.dofs());
    p_ = solvers::CsrMatrix(rows, static_cast<Eigen::Index>(kept_.size()));
    Eigen::VectorXi per_row = Eigen::VectorXi::Zero(rows);
    for (std::size_t g = 0; g < system.dofs(); ++g)
      if (!system.is_fixed(g)) per_row(Eigen::Index(g)) = int(kModes * 2);
    p_.reserve(per_row);
    for (std::size_t g = 0; g < system.dofs(); ++g) {
      if (system.is_fixed(g)) continue;
      const std::size_t k = g / kNodeDofs / L.nodes_per_ring;
      const std::size_t first = kModes * ring_first_station_[k];
      const std::size_t d = g % kNodeDofs;
      for (std::size_t u = first; u < first + kModes * ring_stations_[k]; ++u)
        if (compact_[u] >= 0 && structurally_nonzero(u % kModes, d))
          p_.insert(Eigen::Index(g), Eigen::Index(compact_[u])) = 0.0;
    }
    p_.makeCompressed();
  };
  kept_.resize(modes);
  for (std::size_t u = 0; u < modes; ++u) kept_[u] = u;
  build_pattern();
  ring_xi_.assign(L.rings, 0.0);
  fill_prolongation();
  Eigen::VectorXd norm2 = Eigen::VectorXd::Zero(Eigen::Index(modes));
  for (Eigen::Index r = 0; r < p_.outerSize(); ++r)
    for (solvers::CsrMatrix::InnerIterator it(p_, r); it; ++it)
      norm2(it.col()) += it.value() * it.value();
  // Entries are O(1) (hat weights) or O(r) (rotations): a column below 1e-20 of the largest is
  // zero up to rounding of the cross products.
  const double floor = 1e-20 * (modes ? norm2.maxCoeff() : 0.0);
  kept_.clear();
  for (std::size_t u = 0; u < modes; ++u)
    if (norm2(Eigen::Index(u)) > floor) kept_.push_back(u);
  build_pattern();

  // K P: node n's rows hold the columns of every node of the elements around n: a contiguous
  // range of stations, hence of (compacted) columns.
  std::vector<long> kept_before(modes + 1, 0);
  for (std::size_t u = 0; u < modes; ++u) kept_before[u + 1] = kept_before[u] + (compact_[u] >= 0);
  const auto rows = static_cast<Eigen::Index>(system.dofs());
  kp_ = solvers::CsrMatrix(rows, p_.cols());
  std::vector<long> lo(nn), hi(nn);
  Eigen::VectorXi per_row = Eigen::VectorXi::Zero(rows);
  for (std::size_t n = 0; n < nn; ++n) {
    std::size_t ulo = modes, uhi = 0;
    for (int q = node_element_ptr_[n]; q < node_element_ptr_[n + 1]; ++q) {
      const std::size_t e = std::size_t(node_element_[std::size_t(q)]) / npe;
      for (std::size_t b = 0; b < npe; ++b) {
        const std::size_t k = std::size_t(conn(e, b)) / L.nodes_per_ring;
        ulo = std::min(ulo, kModes * ring_first_station_[k]);
        uhi = std::max(uhi, kModes * (ring_first_station_[k] + ring_stations_[k]));
      }
    }
    lo[n] = ulo < uhi ? kept_before[ulo] : 0;
    hi[n] = ulo < uhi ? kept_before[uhi] : 0;
    for (std::size_t d = 0; d < kNodeDofs; ++d)
      if (!system.is_fixed(kNodeDofs * n + d))
        per_row(Eigen::Index(kNodeDofs * n + d)) = int(hi[n] - lo[n]);
  }
  kp_.reserve(per_row);
  for (std::size_t n = 0; n < nn; ++n)
    for (std::size_t d = 0; d < kNodeDofs; ++d) {
      const std::size_t g = kNodeDofs * n + d;
      if (system.is_fixed(g)) continue;
      for (long c = lo[n]; c < hi[n]; ++c) kp_.insert(Eigen::Index(g), Eigen::Index(c)) = 0.0;
    }
  kp_.makeCompressed();
  update();
}

void RodCoarseSpace::update(const ShiftedTangent& a) {
  fill_prolongation();
  fill_tangent_times_prolongation(a);
  if (a.shift) add_shift_times_prolongation(a);
}

void RodCoarseSpace::fill_prolongation() {
  const TubeRings& L = options_.layout;
  const ShellSystem& s = system_;
  // Ring centroids of the current geometry, and the arc length along them (the hats' variable).
  std::vector<Eigen::Vector3d> centre(L.rings);
  exec::host_parallel_for("rod::centroids", L.rings, [&](std::size_t k) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < L.nodes_per_ring; ++j) c += s.position(k * L.nodes_per_ring + j);
    centre[k] = c / double(L.nodes_per_ring);
  });
  ring_xi_[0] = 0.0;
  for (std::size_t k = 1; k < L.rings; ++k)
    ring_xi_[k] = ring_xi_[k - 1] + (centre[k] - centre[k - 1]).norm();
  const std::vector<std::size_t>& st = stations_;
  const std::vector<double>& xi = ring_xi_;
  auto weight = [&](std::size_t i, std::size_t k) {
    if (st.size() == 1 || st[i] == k) return 1.0;
    if (k < st[i]) return (xi[k] - xi[st[i - 1]]) / (xi[st[i]] - xi[st[i - 1]]);
    return (xi[st[i + 1]] - xi[k]) / (xi[st[i + 1]] - xi[st[i]]);
  };
  const int* row_ptr = p_.outerIndexPtr();
  const int* col = p_.innerIndexPtr();
  double* val = p_.valuePtr();
  const std::vector<std::size_t>& kept = kept_;
  exec::host_parallel_for("rod::prolongation", s.nodes(), [&](std::size_t n) {
    const std::size_t k = n / L.nodes_per_ring;
    const Eigen::Vector3d x = s.position(n), v1 = s.frame_v1(n), v2 = s.frame_v2(n);
    for (std::size_t d = 0; d < kNodeDofs; ++d) {
      const std::size_t g = kNodeDofs * n + d;
      for (int q = row_ptr[g]; q < row_ptr[g + 1]; ++q) {
        const std::size_t u = kept[std::size_t(col[q])];
        const std::size_t i = u / kModes, m = u % kModes;
        const double w = weight(i, k);
        double v = 0.0;
        if (m < 3) {
          v = d == m ? 1.0 : 0.0;  // translation e_m: no rotation of the director
        } else {
          const Eigen::Vector3d theta = Eigen::Vector3d::Unit(Eigen::Index(m - 3));
          if (d < 3) {
            v = theta.cross(x - centre[st[i]])(Eigen::Index(d));  // u = theta x (x - c_i)
          } else {
            v = theta.dot(d == 3 ? v1 : v2);  // alpha = theta . V1, beta = theta . V2
          }
        }
        val[q] = w * v;
      }
    }
  });
}

void RodCoarseSpace::fill_tangent_times_prolongation(const ShiftedTangent& st) {
  const ShellSystem& s = system_;
  const exec::View<int**>& conn = s.connectivity();
  const exec::View<double***>& ke = s.element_tangents();
  const std::size_t npe = conn.extent(1);
  const int* p_ptr = p_.outerIndexPtr();
  const int* p_col = p_.innerIndexPtr();
  const double* p_val = p_.valuePtr();
  const int* k_ptr = kp_.outerIndexPtr();
  const int* k_col = kp_.innerIndexPtr();
  double* k_val = kp_.valuePtr();
  exec::host_parallel_for("rod::tangent_times_p", s.nodes(), [&](std::size_t n) {
    // Every free row of node n spans the same columns [lo, lo + width).
    std::size_t first_row = kNodeDofs * n;
    while (first_row < kNodeDofs * n + kNodeDofs && k_ptr[first_row] == k_ptr[first_row + 1])
      ++first_row;
    if (first_row == kNodeDofs * n + kNodeDofs) return;  // node fully fixed
    const int lo = k_col[k_ptr[first_row]];
    const int width = k_ptr[first_row + 1] - k_ptr[first_row];
    std::vector<double> acc(kNodeDofs * std::size_t(width), 0.0);
    // (K P)_{n d, :} = sum_{e around n} sum_{free j of e} K_e(a d, j) P_{g(j), :}
    for (int q = node_element_ptr_[n]; q < node_element_ptr_[n + 1]; ++q) {
      const std::size_t e = std::size_t(node_element_[std::size_t(q)]) / npe;
      const std::size_t a = std::size_t(node_element_[std::size_t(q)]) % npe;
      for (std::size_t j = 0; j < kNodeDofs * npe; ++j) {
        const std::size_t g = kNodeDofs * std::size_t(conn(e, j / kNodeDofs)) + j % kNodeDofs;
        for (int r = p_ptr[g]; r < p_ptr[g + 1]; ++r) {
          const double pv = p_val[r];
          const std::size_t c = std::size_t(p_col[r] - lo);
          for (std::size_t d = 0; d < kNodeDofs; ++d)
            acc[d * std::size_t(width) + c] += ke(e, kNodeDofs * a + d, j) * pv;
        }
      }
    }
    for (std::size_t d = 0; d < kNodeDofs; ++d) {
      const std::size_t g = kNodeDofs * n + d;
      for (int r = k_ptr[g]; r < k_ptr[g + 1]; ++r)
        k_val[r] = st.stiffness * acc[d * std::size_t(width) + std::size_t(k_col[r] - lo)];
    }
  });
}

void RodCoarseSpace::add_shift_times_prolongation(const ShiftedTangent& a) {
  const Eigen::SparseMatrix<double>& m = *a.shift;
  if (std::size_t(m.rows()) != system_.dofs() || std::size_t(m.cols()) != system_.dofs())
    throw std::invalid_argument("RodCoarseSpace: shift is " + std::to_string(m.rows()) + " x " +
                                std::to_string(m.cols()) + ", expected " +
                                std::to_string(system_.dofs()) + " square");
  const int* p_ptr = p_.outerIndexPtr();
  const int* p_col = p_.innerIndexPtr();
  const double* p_val = p_.valuePtr();
  const int* k_ptr = kp_.outerIndexPtr();
  const int* k_col = kp_.innerIndexPtr();
  double* k_val = kp_.valuePtr();
  // Row i of (S P) is column i of S (S symmetric) times P. A P's pattern, fixed at construction,
  // holds the stations of every node sharing an element with i's node, which covers S P where S
  // couples only such nodes; an entry outside it is reported rather than dropped.
  int outside = 0;
  exec::host_parallel_reduce(
      "rod::shift_times_p", system_.dofs(),
      [&](std::size_t i, int& bad) {
        if (k_ptr[i] == k_ptr[i + 1]) return;  // a fixed row: the identity's, P has no row there
        const int* row_begin = k_col + k_ptr[i];
        const int* row_end = k_col + k_ptr[i + 1];
        for (Eigen::SparseMatrix<double>::InnerIterator it(m, Eigen::Index(i)); it; ++it) {
          const auto j = std::size_t(it.index());
          for (int r = p_ptr[j]; r < p_ptr[j + 1]; ++r) {
            const int* c = std::lower_bound(row_begin, row_end, p_col[r]);
            if (c == row_end || *c != p_col[r]) {
              ++bad;
              continue;
            }
            k_val[c - k_col] += it.value() * p_val[r];
          }
        }
      },
      outside);
  if (outside > 0)
    throw std::invalid_argument(
        "RodCoarseSpace: the shift couples DOFs of nodes that share no "
        "element (" +
        std::to_string(outside) + " products outside A P's pattern)");
}

void RodCoarseSpace::ring_blocks(const exec::View<double*>& values,
                                 const ShiftedTangent& st) const {
  const std::size_t nb = block_offsets_.size() - 1;
  std::vector<std::size_t> voff(nb + 1, 0);
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t m = block_offsets_[b + 1] - block_offsets_[b];
    voff[b + 1] = voff[b] + m * m;
  }
  if (values.size() != voff[nb])
    throw std::invalid_argument("RodCoarseSpace::ring_blocks: " + std::to_string(values.size()) +
                                " values, expected " + std::to_string(voff[nb]));
  const ShellSystem& s = system_;
  const exec::View<int**>& conn = s.connectivity();
  const exec::View<double***>& ke = s.element_tangents();
  const std::size_t npe = conn.extent(1);
  exec::host_parallel_for("rod::ring_blocks", nb, [&](std::size_t b) {
    const std::size_t o = block_offsets_[b], m = block_offsets_[b + 1] - o;
    Eigen::Map<Eigen::MatrixXd> B(values.data() + voff[b], Eigen::Index(m), Eigen::Index(m));
    B.setZero();
    for (int e : block_elements_[b]) {
      const auto ue = std::size_t(e);
      for (std::size_t a = 0; a < npe; ++a) {
        const std::size_t ga = kNodeDofs * std::size_t(conn(ue, a));
        if (ga < o || ga >= o + m) continue;
        for (std::size_t c = 0; c < npe; ++c) {
          const std::size_t gc = kNodeDofs * std::size_t(conn(ue, c));
          if (gc < o || gc >= o + m) continue;
          for (std::size_t i = 0; i < kNodeDofs; ++i)
            for (std::size_t j = 0; j < kNodeDofs; ++j)
              B(Eigen::Index(ga - o + i), Eigen::Index(gc - o + j)) +=
                  ke(ue, kNodeDofs * a + i, kNodeDofs * c + j);
        }
      }
    }
    B *= st.stiffness;
    if (st.shift) {
      for (std::size_t j = o; j < o + m; ++j)
        for (Eigen::SparseMatrix<double>::InnerIterator it(*st.shift, Eigen::Index(j)); it; ++it) {
          const auto i = std::size_t(it.index());
          if (i >= o && i < o + m) B(Eigen::Index(i - o), Eigen::Index(j - o)) += it.value();
        }
    }
    // The masked K: identity rows and columns at fixed DOFs.
    for (std::size_t i = 0; i < m; ++i)
      if (s.is_fixed(o + i)) {
        B.row(Eigen::Index(i)).setZero();
        B.col(Eigen::Index(i)).setZero();
        B(Eigen::Index(i), Eigen::Index(i)) = 1.0;
      }
  });
}

// ---------------------------------------------------------------------------------------------

RodTwoLevelPreconditioner::RodTwoLevelPreconditioner(const ShellSystem& system,
                                                     const RodCoarseOptions& options,
                                                     const ShiftedTangent& a)
    : system_(system), options_(options), coarse_(system, options) {
  if (a.stiffness != 1.0 || a.shift) coarse_.update(a);
  const solvers::LinearOperator* smoother = nullptr;
  if (options_.smoother == RodSmoother::nodal_blocks) {
    nodal_ = std::make_unique<solvers::BlockJacobi<>>(nodal_blocks(a));
    smoother = nodal_.get();
  } else {
    ring_values_ = exec::View<double*>("rod::ring_blocks",
                                       solvers::packed_block_size(coarse_.ring_block_offsets()));
    coarse_.ring_blocks(ring_values_, a);
    rings_ = std::make_unique<solvers::VariableBlockJacobi<>>(coarse_.ring_block_offsets(),
                                                              ring_values_, options_.block_storage);
    smoother = rings_.get();
  }
  two_level_ = std::make_unique<solvers::TwoLevel<>>(
      *smoother, coarse_.prolongation(), coarse_.tangent_times_prolongation(), options_.form);
}

RodTwoLevelPreconditioner::~RodTwoLevelPreconditioner() = default;

exec::View<double***> RodTwoLevelPreconditioner::nodal_blocks(const ShiftedTangent& a) const {
  exec::View<double***> blocks = system_.block_diagonal();
  if (a.stiffness == 1.0 && !a.shift) return blocks;
  const std::size_t b = kNodeDofs;
  for (std::size_t n = 0; n < blocks.extent(0); ++n)
    for (std::size_t i = 0; i < b; ++i) {
      if (system_.is_fixed(b * n + i)) continue;  // the identity's row and column stay
      for (std::size_t j = 0; j < b; ++j)
        if (!system_.is_fixed(b * n + j)) blocks(n, i, j) *= a.stiffness;
    }
  if (a.shift)
    for (std::size_t j = 0; j < system_.dofs(); ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator it(*a.shift, Eigen::Index(j)); it; ++it) {
        const auto i = std::size_t(it.index());
        if (i / b == j / b && !system_.is_fixed(i) && !system_.is_fixed(j))
          blocks(j / b, i % b, j % b) += it.value();
      }
  return blocks;
}

void RodTwoLevelPreconditioner::update(const ShiftedTangent& a) {
  coarse_.update(a);
  if (nodal_) {
    nodal_->update(nodal_blocks(a));
  } else {
    coarse_.ring_blocks(ring_values_, a);
    rings_->update(ring_values_);
  }
  two_level_->update(coarse_.prolongation(), coarse_.tangent_times_prolongation());
}

}  // namespace ctrfe::kernels
