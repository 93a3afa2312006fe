// SPDX-License-Identifier: MIT
#pragma once
/// @file pair_vectors.hpp
/// A tube pair's vectors are the outer tube's DOFs followed by the inner tube's
/// (tube_pair_system.hpp): the two kernels that cut a pair vector into a tube's part and put a
/// tube's part back.

#include <cstddef>
#include <stdexcept>

#include "core/exec/parallel.hpp"
#include "core/solvers/linear_operator.hpp"

namespace ctrfe::contact {

/// part(k) = whole(offset + k) for k < part.size().
inline void take_part(const solvers::Vector& whole, std::size_t offset,
                      const solvers::Vector& part) {
  if (offset + part.size() > whole.size())
    throw std::invalid_argument("take_part: the part runs past the pair vector");
  exec::parallel_for(
      "pair::take", part.size(),
      CTRFE_LAMBDA(whole, offset, part)(std::size_t k) { part(k) = whole(offset + k); });
}

/// whole(offset + k) = part(k) for k < part.size().
inline void put_part(const solvers::Vector& part, std::size_t offset,
                     const solvers::Vector& whole) {
  if (offset + part.size() > whole.size())
    throw std::invalid_argument("put_part: the part runs past the pair vector");
  exec::parallel_for(
      "pair::put", part.size(),
      CTRFE_LAMBDA(whole, offset, part)(std::size_t k) { whole(offset + k) = part(k); });
}

}  // namespace ctrfe::contact
