#pragma once
// The key of a pair of disk ids, by which contact history is sorted, looked up and carried
// across rebuilds (verlet_list.cpp) and kept by the reference path (reference.cpp).
#include <cstdint>

#include "granflow/geometry/configuration.hpp"

namespace granflow {

inline std::uint64_t pair_key(std::uint32_t lo, std::uint32_t hi) {
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

inline bool by_key(const ContactHistory& a, const ContactHistory& b) {
  return pair_key(a.lo, a.hi) < pair_key(b.lo, b.hi);
}

}  // namespace granflow
