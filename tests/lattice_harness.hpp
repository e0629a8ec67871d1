// lattice_harness.hpp: small lattices for the lattice tests: unit lattice units (dx = dt = rho
// = 1, a given tau), a box of n cells, periodic or walled on every face, and gas everywhere.
#pragma once
#include "lattice_geometry.hpp"
#include "lattice_units.hpp"

namespace spoutflow {
namespace test {

// Gas everywhere: the lattice faces (when not periodic) are the only walls.
struct AllGas {
  KOKKOS_INLINE_FUNCTION SdfHit<double> query(const Vec3<double>&) const { return {1e30, {0, 0, 1}, wall_vessel}; }
};

// Lattice units = SI units (dx = dt = rho = 1) with a given tau.
inline LatticeUnits unit_lattice(double tau, double cs = 0.0) {
  LatticeUnits u;
  u.dx = u.dt = u.rho = 1.0;
  u.tau = tau;
  u.nu_lb = u.nu = (tau - 0.5) / 3.0;
  u.smagorinsky = cs;
  u.u_lb_max = 0.1;
  return u;
}

inline LatticeBox cube(int nx, int ny, int nz, bool periodic) {
  LatticeBox b;
  b.n[0] = nx; b.n[1] = ny; b.n[2] = nz;
  for (bool& p : b.periodic) p = periodic;
  return b;
}

}  // namespace test
}  // namespace spoutflow
