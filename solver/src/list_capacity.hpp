#pragma once
// Capacity of the lists that rebuild() empties and refills (pairs, ball–wall candidates). Without
// headroom, a list that grows by a few entries gets a new block at every rebuild: fresh pages, and
// their page faults cost as much as the pair search. Internal to the solver.
#include <cstddef>

namespace tilth::solver::detail {

// The capacity to reserve for n entries: a quarter more.
inline std::size_t with_headroom(std::size_t n) { return n + n / 4; }

template <class... Lists>
void reserve_all(std::size_t capacity, Lists&... lists) {
  (lists.reserve(capacity), ...);
}

}  // namespace tilth::solver::detail
