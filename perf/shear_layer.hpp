// shear_layer.hpp: the doubly periodic shear layer on the D3Q19 solver, the stability case of
// Minion & Brown (1997, J. Comput. Phys. 138, 734) used by Coreixas et al. (2017) for the
// recursive-regularised operator. Used by tests/test_lattice_regularized.cpp and by
// perf/validate_lattice.cpp.
//
// u_x = U tanh(k (y/L - 1/4)) below y = L/2, U tanh(k (3/4 - y/L)) above, u_y = d U sin(2 pi (x/L
// + 1/4)), k = 80, d = 0.05, on an L x L x 2 periodic lattice from equilibrium at rho = 1. At
// tau -> 1/2 the layers roll up with almost no viscosity to hold them. In a periodic box without
// forcing the kinetic energy can only fall (or, inviscidly, stay): a run is stable when the field
// stays finite and its energy never exceeds the initial one (checked every 50 steps).
#pragma once
#include <algorithm>
#include <cmath>

#include "lattice_case.hpp"
#include "lattice_solver.hpp"

namespace spoutflow {
namespace shear_layer {

struct Result {
  double max_energy_ratio = 0;   // largest E / E0 seen
  bool finite = true;
  long long steps = 0;           // steps run (fewer than asked when it blew up)
  long long asked = 0;
  bool stable() const { return finite && steps == asked && max_energy_ratio <= 1.0; }
};

// tau0 - 1/2 = dtau, C_s = cs (0: no subgrid model), `steps` lattice steps.
inline Result run(LatticeCollision op, double dtau, int L, double U, double cs, long long steps) {
  using Mem = Kokkos::HostSpace;
  auto geom = build_lattice_geometry<double, Mem>(lattice_case::AllGas{}, lattice_case::cube(L, L, 2, true), LatticeInlet{}, 1.0);
  const LatticeUnits units = lattice_case::unit_lattice(0.5 + dtau, cs, U);
  LatticeOptions opt;
  opt.collision = op;
  opt.limits.max_mach = 1e9;   // the energy judges the run, not the field check
  opt.limits.max_density_deviation = 1e9;
  // Serial: 2048 cells, where a fork/join per kernel costs more than the work
  LatticeSolver<double, Kokkos::Serial> s(geom, units, opt);
  auto u = Kokkos::create_mirror_view(s.u);
  const double pi = 3.141592653589793;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < L; ++j)
      for (int i = 0; i < L; ++i) {
        const int c = geom.dims.index(i, j, k);
        const double x = (i + 0.5) / L, y = (j + 0.5) / L;
        u(c, 0) = U * std::tanh(80.0 * (y <= 0.5 ? y - 0.25 : 0.75 - y));
        u(c, 1) = 0.05 * U * std::sin(2 * pi * (x + 0.25));
        u(c, 2) = 0;
      }
  Kokkos::deep_copy(s.u, u);
  s.set_equilibrium();
  auto energy = [&]() {
    auto h = s.host_velocity();
    double e = 0;
    for (std::size_t c = 0; c < h.extent(0); ++c) e += h(c, 0) * h(c, 0) + h(c, 1) * h(c, 1) + h(c, 2) * h(c, 2);
    return e;
  };
  const double e0 = energy();
  Result r;
  r.asked = steps;
  while (r.steps < steps) {
    const long long n = std::min<long long>(50, steps - r.steps);
    s.step(n);
    r.steps += n;
    const double e = energy();
    if (!std::isfinite(e)) { r.finite = false; break; }
    r.max_energy_ratio = std::max(r.max_energy_ratio, e / e0);
    if (e > 10 * e0) break;   // blown up: no need to reach NaN
  }
  return r;
}

}  // namespace shear_layer
}  // namespace spoutflow
