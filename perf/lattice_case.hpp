// lattice_case.hpp: the pieces every canonical lattice case shares (the cavity, the shear layer,
// the free jet, the lattice benchmark and the lattice tests): an SDF that is gas everywhere,
// lattice units equal to SI units, a box of cells, and the re-kinding of the links through the
// lattice's own faces (a moving lid, an inlet, an open boundary).
#pragma once
#include "lattice_geometry.hpp"
#include "lattice_units.hpp"

namespace spoutflow {
namespace lattice_case {

// Gas everywhere: the lattice faces (when not periodic) are the only walls. At namespace scope:
// nvcc rejects a device lambda in a template instantiated on a function-local type.
struct AllGas {
  KOKKOS_INLINE_FUNCTION SdfHit<double> query(const Vec3<double>&) const { return {1e30, {0, 0, 1}, wall_vessel}; }
};

// Lattice units = SI units (dx = dt = rho = 1) with a given tau.
inline LatticeUnits unit_lattice(double tau, double cs = 0.0, double u_lb_max = 0.1) {
  LatticeUnits u;
  u.dx = u.dt = u.rho = 1.0;
  u.tau = tau;
  u.nu_lb = u.nu = (tau - 0.5) / 3.0;
  u.smagorinsky = cs;
  u.u_lb_max = u_lb_max;
  return u;
}

inline LatticeBox cube(int nx, int ny, int nz, bool periodic) {
  LatticeBox b;
  b.n[0] = nx; b.n[1] = ny; b.n[2] = nz;
  for (bool& p : b.periodic) p = periodic;
  return b;
}

// Re-kinds the links through the faces of a lattice built on AllGas (every non-fluid link
// pulls from beyond a face): fn(i, j, k, q, kind, uw) sees the cell, the direction, the link's
// kind (link_noslip as built) and c_q . u_w (0), and may change both.
template <class Real, class Mem, class Fn>
void set_face_links(LatticeGeometry<Real, Mem>& g, Fn&& fn) {
  auto cell = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g.bnd_cell);
  auto kind = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g.bnd_kind);
  auto uw = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g.bnd_uw);
  for (long long& n : g.n_links) n = 0;
  for (int b = 0; b < g.n_boundary; ++b) {
    const int c = cell(b), nx = g.dims.nx, ny = g.dims.ny;
    const int i = c % nx, j = (c / nx) % ny, k = c / (nx * ny);
    for (int q = 1; q < d3q19::Q; ++q) {
      if (kind(b, q) != link_fluid) {
        std::uint8_t kq = kind(b, q);
        double u = double(uw(b, q));
        fn(i, j, k, q, kq, u);
        kind(b, q) = kq;
        uw(b, q) = Real(u);
      }
      ++g.n_links[kind(b, q)];
    }
  }
  Kokkos::deep_copy(g.bnd_kind, kind);
  Kokkos::deep_copy(g.bnd_uw, uw);
}

}  // namespace lattice_case
}  // namespace spoutflow
