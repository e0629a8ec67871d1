// particle_fates.hpp: the particles counted by their status at the end of a run, for the summary's
// fates: measured from the status array, not inferred from the error events the push counted, so
// a particle a kernel left in any state but active is never reported as active.
#pragma once
#include <cstdint>
#include "particle_store.hpp"

namespace spoutflow {

struct FateCount {
  std::int64_t active = 0, not_active = 0;
};

template <class Exec, class Real, class Mem>
FateCount count_fates(const Exec& exec, const ParticleStore<Real, Mem>& p) {
  const auto status = p.status;
  std::int64_t active = 0;
  Kokkos::parallel_reduce(
      "spoutflow::count_fates", Kokkos::RangePolicy<Exec>(exec, 0, p.size()),
      KOKKOS_LAMBDA(const std::size_t i, std::int64_t& n) { n += status(i) == status_active ? 1 : 0; }, active);
  return {active, std::int64_t(p.size()) - active};
}

}  // namespace spoutflow
