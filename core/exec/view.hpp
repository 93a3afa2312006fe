// SPDX-License-Identifier: MIT
#pragma once
/// @file view.hpp
/// A Kokkos-style multidimensional array: owning, reference-counted (copies share the data, as
/// Kokkos::View does), rank 1 to 3 given by the data type (`View<double*>`, `View<double**>`,
/// `View<double***>`), with the memory layout and the memory space as type parameters:
/// - LayoutRight: the last index is contiguous (C order; the host default, as in Kokkos),
/// - LayoutLeft: the first index is contiguous (Fortran order; coalesced on GPUs when the first
///   index is the parallel one);
/// - DeviceSpace (the default, the kernels' memory) or HostSpace (memory_space.hpp).
/// The same kernel body `a(i, j)` serves both layouts. Keep the Kokkos names so that moving to
/// Kokkos itself is a rename.
///
/// Host code reaches DeviceSpace data through a mirror, as with Kokkos on a GPU:
///   auto h = create_mirror_view(d);   // HostSpace; the same memory when d is host-accessible
///   deep_copy(h, d);                  // a no-op then, a copy when d is (checked) device memory
/// Values are trivially copyable (a device copies bytes). Bounds are checked when
/// CTRFE_BOUNDS_CHECK is defined (debug aid): an index out of range aborts, naming the View, the
/// index and the caller's file and line (a kernel cannot throw).
///
/// Backends. Natively a View owns its bytes (detail::allocate: aligned host memory, or checked
/// device memory). In a Kokkos build (CTRFE_KOKKOS) its one member is a Kokkos::View of the same
/// data type, layout and space (DeviceSpace: the memory space of Kokkos' default execution space),
/// which allocates, labels, counts references, indexes, mirrors and deep-copies: the kernels then
/// run on Kokkos Views, and the handle is exactly as copyable to a device as a Kokkos::View.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstring>
#include <memory>
#include <source_location>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "core/exec/memory_space.hpp"

#ifdef CTRFE_KOKKOS
#include <Kokkos_Core.hpp>
#endif

namespace ctrfe::exec {

struct LayoutRight {};
struct LayoutLeft {};

#ifdef CTRFE_KOKKOS
namespace detail {
template <class L>
using kokkos_layout =
    std::conditional_t<std::is_same_v<L, LayoutRight>, Kokkos::LayoutRight, Kokkos::LayoutLeft>;
template <class M>
using kokkos_memory_space = std::conditional_t<std::is_same_v<M, HostSpace>, Kokkos::HostSpace,
                                               Kokkos::DefaultExecutionSpace::memory_space>;
/// Kokkos::initialize on first use (exec::initialize, or the first View), once per process.
void ensure_kokkos_initialized();
}  // namespace detail
#endif

namespace detail {
/// Value type and rank of a Kokkos data type: T* -> (T, 1), T** -> (T, 2), T*** -> (T, 3);
/// non_const: the data type with const taken off the value type.
template <class D>
struct DataTypeTraits {
  using value_type = D;
  using non_const = std::remove_const_t<D>;
  static constexpr int rank = 0;
};
template <class D>
struct DataTypeTraits<D*> {
  using value_type = typename DataTypeTraits<D>::value_type;
  using non_const = typename DataTypeTraits<D>::non_const*;
  static constexpr int rank = DataTypeTraits<D>::rank + 1;
};

/// The shared label of a new View; aborts first when called from a kernel body (kernels do not
/// allocate), naming the View.
std::shared_ptr<const std::string> view_label(std::string label);

/// Prints "View '<label>': index i out of range [0, n) in dimension d at file:line" and aborts.
[[noreturn]] void out_of_bounds(const char* label, int dim, std::size_t index, std::size_t extent,
                                const std::source_location& where);

#ifdef CTRFE_BOUNDS_CHECK
#define CTRFE_DETAIL_WHERE , const std::source_location& where = std::source_location::current()
#else
#define CTRFE_DETAIL_WHERE
#endif
}  // namespace detail

template <class DataType, class Layout = LayoutRight, class MemorySpace = DeviceSpace>
class View {
  using traits = detail::DataTypeTraits<DataType>;

 public:
  using value_type = typename traits::value_type;
  using non_const_value_type = std::remove_const_t<value_type>;
  using layout_type = Layout;
  using memory_space = MemorySpace;
  using data_type = DataType;
  using non_const_type = View<typename traits::non_const, Layout, MemorySpace>;
  /// The host View type this one mirrors to (Kokkos' View::HostMirror), and the device one.
  using HostMirror = View<DataType, Layout, HostSpace>;
  using DeviceMirror = View<DataType, Layout, DeviceSpace>;
  static constexpr int rank = traits::rank;
  static_assert(rank >= 1 && rank <= 3, "View supports rank 1 to 3");
  static_assert(std::is_same_v<Layout, LayoutRight> || std::is_same_v<Layout, LayoutLeft>);
  static_assert(is_memory_space_v<MemorySpace>);
  static_assert(std::is_trivially_copyable_v<non_const_value_type>,
                "View values must be trivially copyable (a device copies bytes)");

  View() = default;

  /// Allocates n0 x n1 x n2 values, zero-initialised (as Kokkos does). Unused extents must be 0.
#ifdef CTRFE_KOKKOS
  using kokkos_view = Kokkos::View<DataType, detail::kokkos_layout<Layout>,
                                   detail::kokkos_memory_space<MemorySpace>>;

  explicit View(const std::string& label, std::size_t n0, std::size_t n1 = 0, std::size_t n2 = 0) {
    if ((rank < 2 && n1 != 0) || (rank < 3 && n2 != 0))
      throw std::invalid_argument("View '" + label + "': more extents than its rank");
    if (in_kernel()) detail::view_allocated_in_kernel(label.c_str());
    detail::ensure_kokkos_initialized();
    if constexpr (rank == 1) impl_ = kokkos_view(label, n0);
    if constexpr (rank == 2) impl_ = kokkos_view(label, n0, n1);
    if constexpr (rank == 3) impl_ = kokkos_view(label, n0, n1, n2);
  }
#else
  explicit View(std::string label, std::size_t n0, std::size_t n1 = 0, std::size_t n2 = 0)
      : label_(detail::view_label(std::move(label))),
        extents_{n0, rank > 1 ? n1 : 1, rank > 2 ? n2 : 1} {
    if ((rank < 2 && n1 != 0) || (rank < 3 && n2 != 0))
      throw std::invalid_argument("View '" + *label_ + "': more extents than its rank");
    detail::Allocation a = detail::allocate(bytes(), std::is_same_v<MemorySpace, DeviceSpace>);
    owner_ = std::move(a.owner);
    checked_ = a.checked;
    data_ = static_cast<value_type*>(owner_.get());
    set_strides();
  }
#endif

  /// A View of const values from a View of the same data, layout and space (shares ownership).
  template <class OtherData>
  requires(std::is_const_v<value_type>&&
               std::is_same_v<typename detail::DataTypeTraits<OtherData>::value_type,
                              non_const_value_type>&& detail::DataTypeTraits<OtherData>::rank ==
           rank) View(const View<OtherData, Layout, MemorySpace>& other)  // NOLINT: as Kokkos
#ifdef CTRFE_KOKKOS
      : impl_(other.impl_){}
#else
      : label_(other.label_),
        owner_(other.owner_),
        data_(other.data_),
        checked_(other.checked_),
        extents_(other.extents_),
        strides_(other.strides_) {
  }
#endif

        value_type
        &
        operator()(std::size_t i CTRFE_DETAIL_WHERE) const requires(rank == 1) {
#ifdef CTRFE_BOUNDS_CHECK
    check(0, i, where);
#endif
#ifdef CTRFE_KOKKOS
    return impl_(i);
#else
    return data_[i];
#endif
  }
  value_type& operator()(std::size_t i, std::size_t j CTRFE_DETAIL_WHERE) const
      requires(rank == 2) {
#ifdef CTRFE_BOUNDS_CHECK
    check(0, i, where);
    check(1, j, where);
#endif
#ifdef CTRFE_KOKKOS
    return impl_(i, j);
#else
    return data_[i * strides_[0] + j * strides_[1]];
#endif
  }
  value_type& operator()(std::size_t i, std::size_t j, std::size_t k CTRFE_DETAIL_WHERE) const
      requires(rank == 3) {
#ifdef CTRFE_BOUNDS_CHECK
    check(0, i, where);
    check(1, j, where);
    check(2, k, where);
#endif
#ifdef CTRFE_KOKKOS
    return impl_(i, j, k);
#else
    return data_[i * strides_[0] + j * strides_[1] + k * strides_[2]];
#endif
  }

#ifdef CTRFE_KOKKOS
  std::size_t extent(int r) const {
    return r < rank ? static_cast<std::size_t>(impl_.extent(static_cast<unsigned>(r))) : 1;
  }
  std::size_t stride(int r) const {
    return r < rank ? static_cast<std::size_t>(impl_.stride(static_cast<std::size_t>(r))) : 0;
  }
  std::size_t size() const { return static_cast<std::size_t>(impl_.size()); }
  value_type* data() const { return impl_.data(); }
  std::string label() const { return impl_.label(); }
  long use_count() const { return static_cast<long>(impl_.use_count()); }
  bool is_allocated() const { return impl_.data() != nullptr; }
  bool is_checked_device_memory() const { return false; }
  /// The Kokkos::View behind this one.
  const kokkos_view& kokkos() const { return impl_; }
#else
  /// Extent of dimension r (1 for r >= rank, as in Kokkos).
  std::size_t extent(int r) const { return r < 3 ? extents_[static_cast<std::size_t>(r)] : 1; }
  std::size_t stride(int r) const { return r < 3 ? strides_[static_cast<std::size_t>(r)] : 0; }
  std::size_t size() const { return data_ ? extents_[0] * extents_[1] * extents_[2] : 0; }
  value_type* data() const { return data_; }
  const std::string& label() const {
    static const std::string none;
    return label_ ? *label_ : none;
  }
  long use_count() const { return owner_.use_count(); }
  bool is_allocated() const { return data_ != nullptr; }
  /// True when the values are checked device memory: host code reaches them only through a
  /// dispatch or deep_copy.
  bool is_checked_device_memory() const { return checked_; }
#endif

 private:
  template <class, class, class>
  friend class View;
  template <class V>
  friend typename V::HostMirror create_mirror_view(const V& v);
  template <class V>
  friend typename V::DeviceMirror create_device_mirror_view(const V& h);

#ifdef CTRFE_KOKKOS
  template <class D1, class L1, class M1, class D2, class L2, class M2>
  friend void deep_copy(const View<D1, L1, M1>& dst, const View<D2, L2, M2>& src);
  template <class D, class L, class M>
  friend void deep_copy(const View<D, L, M>& dst,
                        const typename View<D, L, M>::non_const_value_type& value);
#ifdef CTRFE_BOUNDS_CHECK
  void check(int dim, std::size_t index, const std::source_location& where) const {
    const std::size_t n = extent(dim);
    if (index >= n) detail::out_of_bounds(impl_.label().c_str(), dim, index, n, where);
  }
#endif
  kokkos_view impl_;
#else
  std::size_t bytes() const { return extents_[0] * extents_[1] * extents_[2] * sizeof(value_type); }
  void set_strides() {
    if constexpr (std::is_same_v<Layout, LayoutRight>) {
      strides_ = {extents_[1] * extents_[2], extents_[2], 1};
    } else {
      strides_ = {1, extents_[0], extents_[0] * extents_[1]};
    }
  }
#ifdef CTRFE_BOUNDS_CHECK
  void check(int dim, std::size_t index, const std::source_location& where) const {
    const std::size_t n = extents_[static_cast<std::size_t>(dim)];
    if (index >= n) detail::out_of_bounds(label().c_str(), dim, index, n, where);
  }
#endif
  /// A View of another space over this one's memory (a mirror of host-accessible data).
  template <class OtherSpace>
  View<DataType, Layout, OtherSpace> alias_in() const {
    View<DataType, Layout, OtherSpace> v;
    v.label_ = label_;
    v.owner_ = owner_;
    v.data_ = data_;
    v.checked_ = checked_;
    v.extents_ = extents_;
    v.strides_ = strides_;
    return v;
  }

  // The label is shared, not copied, so that copying a View into a kernel allocates nothing.
  std::shared_ptr<const std::string> label_;
  std::shared_ptr<void> owner_;
  value_type* data_ = nullptr;
  bool checked_ = false;
  std::array<std::size_t, 3> extents_{0, 1, 1};
  std::array<std::size_t, 3> strides_{0, 0, 0};
#endif
};

template <class V>
struct is_view : std::false_type {};
template <class D, class L, class M>
struct is_view<View<D, L, M>> : std::true_type {};
template <class V>
inline constexpr bool is_view_v = is_view<std::remove_cvref_t<V>>::value;

/// A HostSpace View with the extents and layout of v: v's own memory when the host can touch it
/// (host memory), else a new allocation, to be filled by deep_copy(mirror, v).
template <class V>
typename V::HostMirror create_mirror_view(const V& v) {
  static_assert(is_view_v<V>);
#ifdef CTRFE_KOKKOS
  typename V::HostMirror m;
  m.impl_ = Kokkos::create_mirror_view(Kokkos::HostSpace(), v.impl_);
  return m;
#else
  if (!v.checked_) return v.template alias_in<HostSpace>();
  return typename V::non_const_type::HostMirror(v.label() + "_mirror", v.extent(0),
                                                V::rank > 1 ? v.extent(1) : 0,
                                                V::rank > 2 ? v.extent(2) : 0);
#endif
}

/// A DeviceSpace View with the extents and layout of h: h's own memory while device memory is
/// host memory (the checked device off), else a new device allocation, to be filled by
/// deep_copy(device, h).
template <class V>
typename V::DeviceMirror create_device_mirror_view(const V& h) {
  static_assert(is_view_v<V>);
#ifdef CTRFE_KOKKOS
  typename V::DeviceMirror d;
  d.impl_ = Kokkos::create_mirror_view(detail::kokkos_memory_space<DeviceSpace>(), h.impl_);
  return d;
#else
  if (!checked_device() || h.checked_) return h.template alias_in<DeviceSpace>();
  return typename V::non_const_type::DeviceMirror(
      h.label(), h.extent(0), V::rank > 1 ? h.extent(1) : 0, V::rank > 2 ? h.extent(2) : 0);
#endif
}

/// Copies src into dst: same rank, value type and extents; any layouts and memory spaces (the one
/// way data moves between host and device).
template <class D1, class L1, class M1, class D2, class L2, class M2>
void deep_copy(const View<D1, L1, M1>& dst, const View<D2, L2, M2>& src) {
  static_assert(View<D1, L1, M1>::rank == View<D2, L2, M2>::rank, "deep_copy: ranks differ");
  static_assert(std::is_same_v<typename View<D1, L1, M1>::non_const_value_type,
                               typename View<D2, L2, M2>::non_const_value_type>,
                "deep_copy: value types differ");
  for (int r = 0; r < 3; ++r)
    if (dst.extent(r) != src.extent(r))
      throw std::invalid_argument("deep_copy: extents of '" + dst.label() + "' and '" +
                                  src.label() + "' differ");
  if (dst.data() == src.data()) return;  // a mirror of host-accessible data: nothing to move
#ifdef CTRFE_KOKKOS
  Kokkos::deep_copy(dst.impl_, src.impl_);
#else
  detail::DeviceAccess access;  // checked device memory opens for the copy only
  if constexpr (std::is_same_v<L1, L2>) {
    if (src.size() > 0)
      std::memcpy(static_cast<void*>(dst.data()), src.data(),
                  src.size() * sizeof(typename View<D2, L2, M2>::value_type));
  } else {
    for (std::size_t i = 0; i < dst.extent(0); ++i)
      for (std::size_t j = 0; j < dst.extent(1); ++j)
        for (std::size_t k = 0; k < dst.extent(2); ++k) {
          if constexpr (View<D1, L1, M1>::rank == 1) dst(i) = src(i);
          if constexpr (View<D1, L1, M1>::rank == 2) dst(i, j) = src(i, j);
          if constexpr (View<D1, L1, M1>::rank == 3) dst(i, j, k) = src(i, j, k);
        }
  }
#endif
}

/// Fills every value of dst (in any space).
template <class D, class L, class M>
void deep_copy(const View<D, L, M>& dst,
               const typename View<D, L, M>::non_const_value_type& value) {
#ifdef CTRFE_KOKKOS
  Kokkos::deep_copy(dst.impl_, value);
#else
  detail::DeviceAccess access;
  std::fill(dst.data(), dst.data() + dst.size(), value);
#endif
}

/// Copies n values from host memory into the rank-1 View v (through its mirror; v holds at least
/// n values): how set-up code hands host-built tables to the kernels.
template <class T, class L, class M>
void copy_from_host(const View<T*, L, M>& v, const T* host, std::size_t n) {
  const auto mirror = create_mirror_view(v);
  if (n > 0) std::memcpy(static_cast<void*>(mirror.data()), host, n * sizeof(T));
  deep_copy(v, mirror);
}

/// A new DeviceSpace View holding a copy of `host`.
template <class T>
View<T*> device_copy(const char* label, const std::vector<T>& host) {
  View<T*> v(label, host.size());
  copy_from_host(v, host.data(), host.size());
  return v;
}

/// The values of the rank-1 View v on the host (through its mirror), the reverse of
/// device_copy: what a checkpoint keeps of a solver's vector.
template <class T, class L, class M>
std::vector<std::remove_const_t<T>> host_copy(const View<T*, L, M>& v) {
  const auto mirror = create_mirror_view(v);
  deep_copy(mirror, v);
  return std::vector<std::remove_const_t<T>>(mirror.data(), mirror.data() + mirror.size());
}

}  // namespace ctrfe::exec
