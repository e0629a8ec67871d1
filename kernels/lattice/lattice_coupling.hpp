// lattice_coupling.hpp: two-way coupling, particle -> gas: point forces (N, physical, e.g. the
// reaction to a particle's drag) deposited onto the lattice force density with trilinear
// weights, DETERMINISTICALLY: each contribution is rounded to an integer fixed-point value and
// added with integer atomics (exact, order-free), then converted to Real once per step. Floating
// atomics would make the sum depend on the order threads arrive in (docs/physics.md 8.3).
//
// Units: a point force F (N) on a cell becomes the lattice force density
// F dt^2 / (rho dx^4) (LatticeUnits::point_force_to_lattice()); the lattice momentum then grows
// by exactly the deposited lattice force per step (Guo forcing), i.e. by F dt in SI.
// Weights of solid or off-lattice corners, and of corners behind the draft-tube wall from the
// point, are dropped and the rest renormalised — the corners the sampler reads the gas from
// (stencil_corners, lattice_stencil.hpp) — so the whole force reaches the gas on the particle's
// side of the wall; a point with no usable corner deposits nothing (and is counted in `lost`).
// Fixed-point unit: `unit` lattice force units per count (default 2^-50 ~ 8.9e-16, range
// +-8192 per cell); a deposit is exact to unit/2 per corner.
#pragma once
#include <cstdint>

#include "int_sum_reducer.hpp"
#include "lattice_d3q19.hpp"
#include "lattice_stencil.hpp"
#include "vec3.hpp"

namespace spoutflow {

template <class Real, class Mem = Kokkos::DefaultExecutionSpace::memory_space>
struct LatticeForceDeposit {
  Kokkos::View<std::int64_t**, Kokkos::LayoutLeft, Mem> acc;   // (ncell, 3) fixed-point sums
  Kokkos::View<const std::uint8_t*, Mem> flags;
  Kokkos::View<std::int64_t*, Mem> lost;                       // (1) deposits with no fluid corner
  LatticeDims dims;
  Real ox, oy, oz, inv_dx;
  TubeOcclusion<Real> occ;   // walls thinner than a cell
  double to_lattice;         // N -> lattice force
  double unit;               // lattice force per count

  // Device-callable: add point force F (N) at x (m).
  KOKKOS_INLINE_FUNCTION void deposit(const Vec3<Real>& x, const Vec3<Real>& F) const {
    const Real gx = (x.x - ox) * inv_dx - Real(0.5), gy = (x.y - oy) * inv_dx - Real(0.5),
               gz = (x.z - oz) * inv_dx - Real(0.5);
    if (!(gx >= Real(-1) && gy >= Real(-1) && gz >= Real(-1) && gx <= Real(dims.nx) && gy <= Real(dims.ny) &&
          gz <= Real(dims.nz))) {
      Kokkos::atomic_add(&lost(0), std::int64_t(1));
      return;
    }
    const int i0 = int(gx + Real(1)) - 1, j0 = int(gy + Real(1)) - 1, k0 = int(gz + Real(1)) - 1;
    const unsigned use = stencil_corners(dims, flags, occ, x, i0, j0, k0, gx - Real(i0), gy - Real(j0), gz - Real(k0));
    const double tx = double(gx) - i0, ty = double(gy) - j0, tz = double(gz) - k0;
    double w[8];
    double wsum = 0.0;
    for (int c8 = 0; c8 < 8; ++c8) {
      const int di = c8 & 1, dj = (c8 >> 1) & 1, dk = (c8 >> 2) & 1;
      w[c8] = (use & (1u << c8)) ? (di ? tx : 1.0 - tx) * (dj ? ty : 1.0 - ty) * (dk ? tz : 1.0 - tz) : 0.0;
      wsum += w[c8];
    }
    if (!(wsum > 0.0)) {
      Kokkos::atomic_add(&lost(0), std::int64_t(1));
      return;
    }
    const double s = to_lattice / wsum;
    for (int c8 = 0; c8 < 8; ++c8) {
      if (w[c8] == 0.0) continue;
      const int c = dims.index(i0 + (c8 & 1), j0 + ((c8 >> 1) & 1), k0 + ((c8 >> 2) & 1));
      Kokkos::atomic_add(&acc(c, 0), to_fixed(w[c8] * s * double(F.x), unit));
      Kokkos::atomic_add(&acc(c, 1), to_fixed(w[c8] * s * double(F.y), unit));
      Kokkos::atomic_add(&acc(c, 2), to_fixed(w[c8] * s * double(F.z), unit));
    }
  }
};

template <class Real, class Mem>
LatticeForceDeposit<Real, Mem> make_force_deposit(const LatticeDims& dims, const double (&origin)[3], double dx,
                                                  const Kokkos::View<std::uint8_t*, Mem>& flags,
                                                  double point_force_to_lattice,
                                                  const TubeOcclusion<Real>& occ = TubeOcclusion<Real>::none(),
                                                  double unit = 0x1p-50) {
  LatticeForceDeposit<Real, Mem> d;
  d.occ = occ;
  d.acc = Kokkos::View<std::int64_t**, Kokkos::LayoutLeft, Mem>("spoutflow::lattice::force_fixed", dims.ncell(), 3);
  d.flags = flags;
  d.lost = Kokkos::View<std::int64_t*, Mem>("spoutflow::lattice::force_lost", 1);
  d.dims = dims;
  d.ox = Real(origin[0]);
  d.oy = Real(origin[1]);
  d.oz = Real(origin[2]);
  d.inv_dx = Real(1.0 / dx);
  d.to_lattice = point_force_to_lattice;
  d.unit = unit;
  return d;
}

// force(c, d) = acc(c, d) * unit (lattice force density), then acc = 0: call once per step
// after all deposits and before LatticeSolver::step (with set_forcing(true)).
template <class Real, class Exec, class Mem>
void finish_force_deposit(const Exec& exec, const LatticeForceDeposit<Real, Mem>& d,
                          const CellVectorView<Real, Mem>& force) {
  const auto acc = d.acc;
  const double unit = d.unit;
  auto kernel = KOKKOS_LAMBDA(const int c) {
    for (int k = 0; k < 3; ++k) {
      force(c, k) = Real(double(acc(c, k)) * unit);
      acc(c, k) = 0;
    }
  };
  Kokkos::parallel_for("spoutflow::lattice::finish_force_deposit", Kokkos::RangePolicy<Exec>(exec, 0, int(acc.extent(0))),
                       kernel);
}

}  // namespace spoutflow
