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
/// The most columns a row of K P may span (the stations of a node's neighbouring rings: at most
/// four, 24 columns, whatever the stride).
constexpr std::size_t kMaxKpWidth = 48;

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
  stations_dev_ = exec::device_copy("rod::stations", stations_);
  ring_first_station_dev_ = exec::device_copy("rod::ring_first_station", ring_first_station_);
  centre_ = exec::View<double**>("rod::centres", L.rings, 3);
  ring_xi_ = exec::View<double*>("rod::ring_xi", L.rings);

  // Elements around each node, as e * npe + local index (the set-up reads the connectivity
  // through a mirror).
  const auto conn = exec::create_mirror_view(system.connectivity());
  exec::deep_copy(conn, system.connectivity());
  const std::size_t ne = conn.extent(0), npe = conn.extent(1), nn = system.nodes();
  std::vector<int> node_element_ptr(nn + 1, 0);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t a = 0; a < npe; ++a) ++node_element_ptr[std::size_t(conn(e, a)) + 1];
  for (std::size_t n = 0; n < nn; ++n) node_element_ptr[n + 1] += node_element_ptr[n];
  std::vector<int> node_element(static_cast<std::size_t>(node_element_ptr[nn]), 0);
  {
    std::vector<int> fill(node_element_ptr.begin(), node_element_ptr.end() - 1);
    for (std::size_t e = 0; e < ne; ++e)
      for (std::size_t a = 0; a < npe; ++a)
        node_element[std::size_t(fill[std::size_t(conn(e, a))]++)] = int(e * npe + a);
  }
  node_element_ptr_ = exec::device_copy("rod::node_element_ptr", node_element_ptr);
  node_element_ = exec::device_copy("rod::node_element", node_element);

  // Ring blocks, where each block's values start, and the elements that touch each block.
  const std::size_t per_block = options_.rings_per_block * L.nodes_per_ring * kNodeDofs;
  for (std::size_t o = 0; o < system.dofs(); o += per_block) block_offsets_.push_back(o);
  block_offsets_.push_back(system.dofs());
  const std::size_t nb = block_offsets_.size() - 1;
  std::vector<std::size_t> value_offsets(nb + 1, 0);
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t m = block_offsets_[b + 1] - block_offsets_[b];
    value_offsets[b + 1] = value_offsets[b] + m * m;
  }
  std::vector<std::vector<int>> block_elements(nb);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t a = 0; a < npe; ++a) {
      auto& list = block_elements[kNodeDofs * std::size_t(conn(e, a)) / per_block];
      if (list.empty() || list.back() != int(e)) list.push_back(int(e));  // e ascending
    }
  std::vector<int> block_element_ptr(nb + 1, 0), block_element;
  for (std::size_t b = 0; b < nb; ++b) {
    block_element.insert(block_element.end(), block_elements[b].begin(), block_elements[b].end());
    block_element_ptr[b + 1] = int(block_element.size());
  }
  block_offsets_dev_ = exec::device_copy("rod::block_offsets", block_offsets_);
  block_value_offsets_ = exec::device_copy("rod::block_value_offsets", value_offsets);
  block_element_ptr_ = exec::device_copy("rod::block_element_ptr", block_element_ptr);
  block_element_ = exec::device_copy("rod::block_element", block_element);

  // P with every mode, then without the columns that have no free entry.
  const std::size_t modes = kModes * stations_.size();
  kept_.resize(modes);
  for (std::size_t u = 0; u < modes; ++u) kept_[u] = u;
  build_prolongation_pattern();
  fill_prolongation();
  const solvers::CsrMatrix& p_all = prolongation();
  Eigen::VectorXd norm2 = Eigen::VectorXd::Zero(Eigen::Index(modes));
  for (Eigen::Index r = 0; r < p_all.outerSize(); ++r)
    for (solvers::CsrMatrix::InnerIterator it(p_all, r); it; ++it)
      norm2(it.col()) += it.value() * it.value();
  // Entries are O(1) (hat weights) or O(r) (rotations): a column below 1e-20 of the largest is
  // zero up to rounding of the cross products.
  const double floor = 1e-20 * (modes ? norm2.maxCoeff() : 0.0);
  kept_.clear();
  for (std::size_t u = 0; u < modes; ++u)
    if (norm2(Eigen::Index(u)) > floor) kept_.push_back(u);
  build_prolongation_pattern();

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
    for (int q = node_element_ptr[n]; q < node_element_ptr[n + 1]; ++q) {
      const std::size_t e = std::size_t(node_element[std::size_t(q)]) / npe;
      for (std::size_t b = 0; b < npe; ++b) {
        const std::size_t k = std::size_t(conn(e, b)) / L.nodes_per_ring;
        ulo = std::min(ulo, kModes * ring_first_station_[k]);
        uhi = std::max(uhi, kModes * (ring_first_station_[k] + ring_stations_[k]));
      }
    }
    lo[n] = ulo < uhi ? kept_before[ulo] : 0;
    hi[n] = ulo < uhi ? kept_before[uhi] : 0;
    if (std::size_t(hi[n] - lo[n]) > kMaxKpWidth)
      throw std::invalid_argument("RodCoarseSpace: node " + std::to_string(n) +
                                  "'s rows of K P span " + std::to_string(hi[n] - lo[n]) +
                                  " columns, more than " + std::to_string(kMaxKpWidth));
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
  kp_dev_ = solvers::to_device(kp_, "rod::kp");
  update();
}

void RodCoarseSpace::build_prolongation_pattern() {
  const TubeRings& L = options_.layout;
  const ShellSystem& system = system_;
  const std::size_t modes = kModes * stations_.size();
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
  p_dev_ = solvers::to_device(p_, "rod::p");
  kept_dev_ = exec::device_copy("rod::kept", kept_);
}

namespace {
/// Refreshes the host copy `a` (whose pattern is v's) from v's device values.
const solvers::CsrMatrix& refreshed(solvers::CsrMatrix& a, const solvers::CsrView& v) {
  const auto host = exec::create_mirror_view(v.val);
  exec::deep_copy(host, v.val);
  std::copy(host.data(), host.data() + host.size(), a.valuePtr());
  return a;
}
}  // namespace

const solvers::CsrMatrix& RodCoarseSpace::prolongation() const { return refreshed(p_, p_dev_); }
const solvers::CsrMatrix& RodCoarseSpace::tangent_times_prolongation() const {
  return refreshed(kp_, kp_dev_);
}

void RodCoarseSpace::update(const ShiftedTangent& a) {
  fill_prolongation();
  fill_tangent_times_prolongation(a);
  if (a.shift) add_shift_times_prolongation(a);
}

void RodCoarseSpace::fill_prolongation() {
  const TubeRings& L = options_.layout;
  const std::size_t per_ring = L.nodes_per_ring;
  // Ring centroids of the current geometry, and the arc length along them (the hats' variable):
  // a scan over the rings in one iteration (a few hundred rings; the centroids are parallel).
  const exec::View<double**> x = system_.positions(), centre = centre_;
  exec::parallel_for(
      "rod::centroids", L.rings, CTRFE_LAMBDA(x, centre, per_ring)(std::size_t k) {
        for (std::size_t c = 0; c < 3; ++c) {
          double sum = 0.0;
          for (std::size_t j = 0; j < per_ring; ++j) sum += x(k * per_ring + j, c);
          centre(k, c) = sum / double(per_ring);
        }
      });
  const exec::View<double*> xi = ring_xi_;
  const std::size_t rings = L.rings;
  exec::parallel_for(
      "rod::arc_length", 1, CTRFE_LAMBDA(centre, xi, rings)(std::size_t) {
        xi(0) = 0.0;
        for (std::size_t k = 1; k < rings; ++k) {
          double d2 = 0.0;
          for (std::size_t c = 0; c < 3; ++c) {
            const double d = centre(k, c) - centre(k - 1, c);
            d2 += d * d;
          }
          xi(k) = xi(k - 1) + std::sqrt(d2);
        }
      });
  const exec::View<std::size_t*> st = stations_dev_, kept = kept_dev_;
  const std::size_t n_stations = stations_.size();
  const exec::View<double**> v1 = system_.frames_v1(), v2 = system_.frames_v2();
  const exec::View<int*> row_ptr = p_dev_.row_ptr, col = p_dev_.col;
  const exec::View<double*> val = p_dev_.val;
  exec::parallel_for(
      "rod::prolongation", system_.nodes(),
      CTRFE_LAMBDA(x, v1, v2, centre, xi, st, n_stations, kept, row_ptr, col, val,
                   per_ring)(std::size_t n) {
        const std::size_t k = n / per_ring;
        // The hat weight of station i on ring k (1 with one station).
        const auto weight = [&](std::size_t i) {
          if (n_stations == 1 || st(i) == k) return 1.0;
          if (k < st(i)) return (xi(k) - xi(st(i - 1))) / (xi(st(i)) - xi(st(i - 1)));
          return (xi(st(i + 1)) - xi(k)) / (xi(st(i + 1)) - xi(st(i)));
        };
        const Eigen::Vector3d xn(x(n, 0), x(n, 1), x(n, 2));
        const Eigen::Vector3d e1(v1(n, 0), v1(n, 1), v1(n, 2)), e2(v2(n, 0), v2(n, 1), v2(n, 2));
        for (std::size_t d = 0; d < kNodeDofs; ++d) {
          const std::size_t g = kNodeDofs * n + d;
          for (auto q = std::size_t(row_ptr(g)); q < std::size_t(row_ptr(g + 1)); ++q) {
            const std::size_t u = kept(std::size_t(col(q)));
            const std::size_t i = u / kModes, m = u % kModes;
            double v = 0.0;
            if (m < 3) {
              v = d == m ? 1.0 : 0.0;  // translation e_m: no rotation of the director
            } else {
              const Eigen::Vector3d theta = Eigen::Vector3d::Unit(Eigen::Index(m - 3));
              if (d < 3) {
                const std::size_t s = st(i);
                const Eigen::Vector3d c(centre(s, 0), centre(s, 1), centre(s, 2));
                v = theta.cross(xn - c)(Eigen::Index(d));  // u = theta x (x - c_i)
              } else {
                v = theta.dot(d == 3 ? e1 : e2);  // alpha = theta . V1, beta = theta . V2
              }
            }
            val(q) = weight(i) * v;
          }
        }
      });
}

void RodCoarseSpace::fill_tangent_times_prolongation(const ShiftedTangent& st) {
  const exec::View<int**> conn = system_.connectivity();
  const exec::View<double***> ke = system_.element_tangents();
  const std::size_t npe = conn.extent(1);
  const exec::View<int*> ne_ptr = node_element_ptr_, ne = node_element_;
  const exec::View<int*> p_ptr = p_dev_.row_ptr, p_col = p_dev_.col;
  const exec::View<double*> p_val = p_dev_.val;
  const exec::View<int*> k_ptr = kp_dev_.row_ptr, k_col = kp_dev_.col;
  const exec::View<double*> k_val = kp_dev_.val;
  const double stiffness = st.stiffness;
  // (K P)_{n d, :} = sum_{e around n} sum_{j of e} K_e(a d, j) P_{g(j), :}, gathered by node
  // into node n's own rows: every free row of n spans the same columns [lo, lo + width) (fixed
  // rows are empty), so the sums go to a small accumulator first (width <= kMaxKpWidth, checked
  // at construction).
  exec::parallel_for(
      "rod::tangent_times_p", system_.nodes(),
      CTRFE_LAMBDA(conn, ke, npe, ne_ptr, ne, p_ptr, p_col, p_val, k_ptr, k_col, k_val,
                   stiffness)(std::size_t n) {
        std::size_t first = kNodeDofs * n;
        while (first < kNodeDofs * n + kNodeDofs && k_ptr(first) == k_ptr(first + 1)) ++first;
        if (first == kNodeDofs * n + kNodeDofs) return;  // node fully fixed
        const int lo = k_col(std::size_t(k_ptr(first)));
        double acc[kNodeDofs][kMaxKpWidth] = {};
        for (auto q = std::size_t(ne_ptr(n)); q < std::size_t(ne_ptr(n + 1)); ++q) {
          const std::size_t e = std::size_t(ne(q)) / npe, a = std::size_t(ne(q)) % npe;
          for (std::size_t j = 0; j < kNodeDofs * npe; ++j) {
            const std::size_t g = kNodeDofs * std::size_t(conn(e, j / kNodeDofs)) + j % kNodeDofs;
            for (auto r = std::size_t(p_ptr(g)); r < std::size_t(p_ptr(g + 1)); ++r) {
              const double pv = p_val(r);
              const auto c = std::size_t(p_col(r) - lo);
              for (std::size_t d = 0; d < kNodeDofs; ++d)
                acc[d][c] += ke(e, kNodeDofs * a + d, j) * pv;
            }
          }
        }
        for (std::size_t d = 0; d < kNodeDofs; ++d) {
          const std::size_t row = kNodeDofs * n + d;
          for (auto r = std::size_t(k_ptr(row)); r < std::size_t(k_ptr(row + 1)); ++r)
            k_val(r) = stiffness * acc[d][std::size_t(k_col(r) - lo)];
        }
      });
}

const solvers::CsrView& RodCoarseSpace::shift_view(const ShiftedTangent& a) const {
  if (!a.shift) {
    static const solvers::CsrView none{};
    return none;
  }
  const Eigen::SparseMatrix<double>& m = *a.shift;
  if (std::size_t(m.rows()) != system_.dofs() || std::size_t(m.cols()) != system_.dofs())
    throw std::invalid_argument("RodCoarseSpace: shift is " + std::to_string(m.rows()) + " x " +
                                std::to_string(m.cols()) + ", expected " +
                                std::to_string(system_.dofs()) + " square");
  if (!m.isCompressed())
    throw std::invalid_argument("RodCoarseSpace: the shift must be compressed (makeCompressed)");
  const auto nnz = static_cast<std::size_t>(m.nonZeros());
  const bool same = shift_dev_.rows == system_.dofs() && shift_inner_.size() == nnz &&
                    std::equal(shift_outer_.begin(), shift_outer_.end(), m.outerIndexPtr()) &&
                    std::equal(shift_inner_.begin(), shift_inner_.end(), m.innerIndexPtr());
  if (!same) {
    // S is symmetric, so its column-major arrays are its CSR arrays.
    shift_outer_.assign(m.outerIndexPtr(), m.outerIndexPtr() + m.outerSize() + 1);
    shift_inner_.assign(m.innerIndexPtr(), m.innerIndexPtr() + nnz);
    shift_dev_ = solvers::CsrView{exec::device_copy("rod::shift_ptr", shift_outer_),
                                  exec::device_copy("rod::shift_col", shift_inner_),
                                  exec::View<double*>("rod::shift_val", nnz), system_.dofs(),
                                  system_.dofs()};
  }
  exec::copy_from_host(shift_dev_.val, m.valuePtr(), nnz);
  return shift_dev_;
}

void RodCoarseSpace::add_shift_times_prolongation(const ShiftedTangent& a) {
  const solvers::CsrView& shift = shift_view(a);
  const exec::View<int*> s_ptr = shift.row_ptr, s_col = shift.col;
  const exec::View<double*> s_val = shift.val;
  const exec::View<int*> p_ptr = p_dev_.row_ptr, p_col = p_dev_.col;
  const exec::View<double*> p_val = p_dev_.val;
  const exec::View<int*> k_ptr = kp_dev_.row_ptr, k_col = kp_dev_.col;
  const exec::View<double*> k_val = kp_dev_.val;
  // Row i of (S P) is row i of S times P. A P's pattern, fixed at construction, holds the
  // stations of every node sharing an element with i's node, which covers S P where S couples
  // only such nodes; an entry outside it is counted and reported rather than dropped.
  int outside = 0;
  exec::parallel_reduce(
      "rod::shift_times_p", exec::RangePolicy<>(0, system_.dofs()),
      CTRFE_LAMBDA(s_ptr, s_col, s_val, p_ptr, p_col, p_val, k_ptr, k_col, k_val)(std::size_t i,
                                                                                  int& bad) {
        const auto begin = std::size_t(k_ptr(i)), end = std::size_t(k_ptr(i + 1));
        if (begin == end) return;  // a fixed row: the identity's, P has no row there
        for (auto q = std::size_t(s_ptr(i)); q < std::size_t(s_ptr(i + 1)); ++q) {
          const auto j = std::size_t(s_col(q));
          for (auto r = std::size_t(p_ptr(j)); r < std::size_t(p_ptr(j + 1)); ++r) {
            // Binary search of column p_col(r) in row i of A P (its columns are sorted).
            std::size_t lo = begin, hi = end;
            while (lo < hi) {
              const std::size_t mid = lo + (hi - lo) / 2;
              if (k_col(mid) < p_col(r))
                lo = mid + 1;
              else
                hi = mid;
            }
            if (lo == end || k_col(lo) != p_col(r)) {
              ++bad;
              continue;
            }
            k_val(lo) += s_val(q) * p_val(r);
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
  if (values.size() != solvers::packed_block_size(block_offsets_))
    throw std::invalid_argument("RodCoarseSpace::ring_blocks: " + std::to_string(values.size()) +
                                " values, expected " +
                                std::to_string(solvers::packed_block_size(block_offsets_)));
  const solvers::CsrView& shift = shift_view(st);
  const bool shifted = st.shift != nullptr;
  const exec::View<int*> s_ptr = shift.row_ptr, s_col = shift.col;
  const exec::View<double*> s_val = shift.val;
  const exec::View<int**> conn = system_.connectivity();
  const exec::View<double***> ke = system_.element_tangents();
  const exec::View<char*> fixed = system_.fixed_mask();
  const std::size_t npe = conn.extent(1);
  const exec::View<std::size_t*> off = block_offsets_dev_, voff = block_value_offsets_;
  const exec::View<int*> be_ptr = block_element_ptr_, be = block_element_;
  const double stiffness = st.stiffness;
  exec::parallel_for(
      "rod::ring_blocks", nb,
      CTRFE_LAMBDA(values, off, voff, be_ptr, be, conn, ke, npe, fixed, stiffness, shifted, s_ptr,
                   s_col, s_val)(std::size_t b) {
        const std::size_t o = off(b), m = off(b + 1) - o, base = voff(b);
        // Block b, column-major: B(i, j) = values(base + i + j m).
        for (std::size_t q = 0; q < m * m; ++q) values(base + q) = 0.0;
        for (auto q = std::size_t(be_ptr(b)); q < std::size_t(be_ptr(b + 1)); ++q) {
          const auto e = std::size_t(be(q));
          for (std::size_t a = 0; a < npe; ++a) {
            const std::size_t ga = kNodeDofs * std::size_t(conn(e, a));
            if (ga < o || ga >= o + m) continue;
            for (std::size_t c = 0; c < npe; ++c) {
              const std::size_t gc = kNodeDofs * std::size_t(conn(e, c));
              if (gc < o || gc >= o + m) continue;
              for (std::size_t i = 0; i < kNodeDofs; ++i)
                for (std::size_t j = 0; j < kNodeDofs; ++j)
                  values(base + (ga - o + i) + (gc - o + j) * m) +=
                      ke(e, kNodeDofs * a + i, kNodeDofs * c + j);
            }
          }
        }
        for (std::size_t q = 0; q < m * m; ++q) values(base + q) *= stiffness;
        if (shifted)
          for (std::size_t j = o; j < o + m; ++j)
            for (auto q = std::size_t(s_ptr(j)); q < std::size_t(s_ptr(j + 1)); ++q) {
              const auto i = std::size_t(s_col(q));  // S symmetric: row j lists column j
              if (i >= o && i < o + m) values(base + (i - o) + (j - o) * m) += s_val(q);
            }
        // The masked K: identity rows and columns at fixed DOFs.
        for (std::size_t i = 0; i < m; ++i)
          if (fixed(o + i)) {
            for (std::size_t j = 0; j < m; ++j) {
              values(base + i + j * m) = 0.0;
              values(base + j + i * m) = 0.0;
            }
            values(base + i + i * m) = 1.0;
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
  const exec::View<double***> blocks = system_.block_diagonal();
  if (a.stiffness == 1.0 && !a.shift) return blocks;
  const solvers::CsrView& shift = coarse_.shift_view(a);
  const bool shifted = a.shift != nullptr;
  const exec::View<int*> s_ptr = shift.row_ptr, s_col = shift.col;
  const exec::View<double*> s_val = shift.val;
  const exec::View<char*> fixed = system_.fixed_mask();
  const double stiffness = a.stiffness;
  exec::parallel_for(
      "rod::nodal_blocks", blocks.extent(0),
      CTRFE_LAMBDA(blocks, fixed, stiffness, shifted, s_ptr, s_col, s_val)(std::size_t n) {
        constexpr std::size_t b = kNodeDofs;
        for (std::size_t i = 0; i < b; ++i) {
          if (fixed(b * n + i)) continue;  // the identity's row and column stay
          for (std::size_t j = 0; j < b; ++j)
            if (!fixed(b * n + j)) blocks(n, i, j) *= stiffness;
        }
        if (!shifted) return;
        for (std::size_t j = 0; j < b; ++j) {
          if (fixed(b * n + j)) continue;
          for (auto q = std::size_t(s_ptr(b * n + j)); q < std::size_t(s_ptr(b * n + j + 1)); ++q) {
            const auto i = std::size_t(s_col(q));  // S symmetric: row j lists column j
            if (i / b == n && !fixed(i)) blocks(n, i % b, j) += s_val(q);
          }
        }
      });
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
  two_level_->update(coarse_.prolongation_view(), coarse_.tangent_times_prolongation_view());
}

}  // namespace ctrfe::kernels
