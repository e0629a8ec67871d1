// gas_lattice.hpp: the particle-side view of the lattice gas — a trivially copyable sampler
// with the interface every gas model offers (`Vec3<Real> velocity(const Vec3<Real>&) const`),
// holding the velocity in PHYSICAL units (m/s, converted once from lattice units), with two
// interpolations chosen by a type: LatticeTrilinear and LatticeNearest; and its curl (lift).
//
// Walls: solid cells carry zero velocity in the copy, and the trilinear weights of solid (or
// off-lattice) corners, and of corners behind the draft-tube wall from the point
// (lattice_stencil.hpp), are dropped and the rest renormalised, so no particle reads a solid
// cell's content, whatever it holds, nor the gas on the other side of a wall thinner than a cell.
// No usable corner (a point off the lattice, or within a small fraction of a cell of a curved
// wall with every centre behind it): zero, the no-slip wall's own velocity. Nearest: the cell
// containing the point, zero when it is solid or behind the wall.
// Layout: the copy is (ncell, 3) LayoutRight, the three components of a cell adjacent: the
// gather touches 8 cells, each one cache line, whereas the solver's LayoutLeft u would cost
// three lines per corner.
#pragma once
#include <cstdint>
#include <type_traits>

#include "lattice_d3q19.hpp"
#include "lattice_stencil.hpp"
#include "vec3.hpp"

namespace spoutflow {

struct LatticeTrilinear {};
struct LatticeNearest {};

template <class Real, class Interp = LatticeTrilinear, class Mem = Kokkos::DefaultExecutionSpace::memory_space>
struct GasLattice {
  Kokkos::View<Real* [3], Kokkos::LayoutRight, Mem> vel;       // m/s, (ncell, 3)
  Kokkos::View<const std::uint8_t*, Mem> flags;                // LatticeFlag; 0 = solid
  LatticeDims dims;
  Real ox, oy, oz, inv_dx;
  TubeOcclusion<Real> occ;                                     // walls thinner than a cell

  KOKKOS_INLINE_FUNCTION bool fluid(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < dims.nx && j < dims.ny && k < dims.nz &&
           flags(dims.index(i, j, k)) != lattice_solid;
  }

  KOKKOS_INLINE_FUNCTION Vec3<Real> velocity(const Vec3<Real>& x) const {
    // position in cell units; cell centres at integers + 1/2
    const Real sx = (x.x - ox) * inv_dx, sy = (x.y - oy) * inv_dx, sz = (x.z - oz) * inv_dx;
    const Vec3<Real> zero{Real(0), Real(0), Real(0)};
    if (!on_lattice(sx, sy, sz)) return zero;   // outside (NaN positions too)
    if (std::is_same<Interp, LatticeNearest>::value) {
      const int i = kmath::min(int(sx), dims.nx - 1), j = kmath::min(int(sy), dims.ny - 1),
                k = kmath::min(int(sz), dims.nz - 1);
      if (!fluid(i, j, k)) return zero;
      if (occ.near(x) && occ.crosses(x, Vec3<Real>{(Real(i) + Real(0.5) - sx) * occ.dx, (Real(j) + Real(0.5) - sy) * occ.dx,
                                                   (Real(k) + Real(0.5) - sz) * occ.dx}))
        return zero;   // the cell's centre is behind the wall
      const int c = dims.index(i, j, k);
      return {vel(c, 0), vel(c, 1), vel(c, 2)};
    } else {
      return trilinear<false>(x, sx, sy, sz, nullptr);
    }
  }

  // The velocity at x and its curl (1/s), for the lift forces, from one gather: the curl of the
  // trilinear interpolant itself (the 8 corners' weight derivatives), exact for a field linear
  // over the cells; near a wall it is the derivative of the wall-renormalised interpolation, so
  // the wall's own shear is resolved only to a cell. Off the lattice both are 0.
  KOKKOS_INLINE_FUNCTION Vec3<Real> velocity_and_vorticity(const Vec3<Real>& x, Vec3<Real>& curl) const {
    static_assert(std::is_same<Interp, LatticeTrilinear>::value, "the vorticity is the trilinear interpolant's");
    const Real sx = (x.x - ox) * inv_dx, sy = (x.y - oy) * inv_dx, sz = (x.z - oz) * inv_dx;
    const Vec3<Real> zero{Real(0), Real(0), Real(0)};
    Vec3<Real> g[3] = {zero, zero, zero};   // du/dx, du/dy, du/dz
    const Vec3<Real> u = on_lattice(sx, sy, sz) ? trilinear<true>(x, sx, sy, sz, g) : zero;
    curl = {g[1].z - g[2].y, g[2].x - g[0].z, g[0].y - g[1].x};
    return u;
  }
  KOKKOS_INLINE_FUNCTION Vec3<Real> vorticity(const Vec3<Real>& x) const {
    Vec3<Real> curl;
    velocity_and_vorticity(x, curl);
    return curl;
  }

 private:
  KOKKOS_INLINE_FUNCTION bool on_lattice(Real sx, Real sy, Real sz) const {
    return sx >= Real(0) && sy >= Real(0) && sz >= Real(0) && sx <= Real(dims.nx) && sy <= Real(dims.ny) &&
           sz <= Real(dims.nz);
  }

  // The trilinear sample at x ((sx, sy, sz): x in cell units, on the lattice). With Grad, also
  // the derivative of that renormalised interpolant u = sum w u_c / sum w along each axis,
  // grad[a] = (sum dw/da u_c - u sum dw/da) / sum w, in 1/s.
  template <bool Grad>
  KOKKOS_INLINE_FUNCTION Vec3<Real> trilinear(const Vec3<Real>& x, Real sx, Real sy, Real sz, Vec3<Real>* grad) const {
    const Vec3<Real> zero{Real(0), Real(0), Real(0)};
    const Real gx = sx - Real(0.5), gy = sy - Real(0.5), gz = sz - Real(0.5);
    const int i0 = int(kmath::max(gx, Real(-1)) + Real(1)) - 1;   // floor for gx >= -1
    const int j0 = int(kmath::max(gy, Real(-1)) + Real(1)) - 1;
    const int k0 = int(kmath::max(gz, Real(-1)) + Real(1)) - 1;
    const Real tx = gx - Real(i0), ty = gy - Real(j0), tz = gz - Real(k0);
    const unsigned use = stencil_corners(dims, flags, occ, x, i0, j0, k0, tx, ty, tz);
    Real wsum = Real(0);
    Vec3<Real> s = zero;
    Real dw[3] = {Real(0), Real(0), Real(0)};
    Vec3<Real> ds[3] = {zero, zero, zero};
    for (int c8 = 0; c8 < 8; ++c8) {
      const int di = c8 & 1, dj = (c8 >> 1) & 1, dk = (c8 >> 2) & 1;
      const int i = i0 + di, j = j0 + dj, k = k0 + dk;
      if (!(use & (1u << c8))) continue;   // solid, off-lattice or behind a wall: weight dropped, value never read
      const Real fx = di ? tx : Real(1) - tx, fy = dj ? ty : Real(1) - ty, fz = dk ? tz : Real(1) - tz;
      const Real w = fx * fy * fz;
      const int c = dims.index(i, j, k);
      const Vec3<Real> uc{vel(c, 0), vel(c, 1), vel(c, 2)};
      s.x += w * uc.x;
      s.y += w * uc.y;
      s.z += w * uc.z;
      wsum += w;
      if constexpr (Grad) {   // d fx/d sx = +-1: the corner's side
        const Real wa[3] = {(di ? Real(1) : Real(-1)) * fy * fz, fx * (dj ? Real(1) : Real(-1)) * fz,
                            fx * fy * (dk ? Real(1) : Real(-1))};
        for (int a = 0; a < 3; ++a) {
          ds[a] += uc * wa[a];
          dw[a] += wa[a];
        }
      }
    }
    if (!(wsum > Real(0))) return zero;
    const Vec3<Real> u = s * (Real(1) / wsum);
    if constexpr (Grad)
      for (int a = 0; a < 3; ++a) grad[a] = (ds[a] - u * dw[a]) * (inv_dx / wsum);
    return u;
  }
};

// Sampler from a lattice velocity field u (ncell, 3) in lattice units, e.g. solver.u or
// solver.u_avg; velocity_to_physical = dx/dt (LatticeUnits). Solid cells are set to zero.
// occ: the thin wall stencils must not reach across (TubeOcclusion::of(bed, dx)), or none.
template <class Interp, class Real, class Exec, class Mem>
GasLattice<Real, Interp, Mem> make_gas_lattice(const Exec& exec, const LatticeDims& dims, const double (&origin)[3],
                                               double dx, const Kokkos::View<std::uint8_t*, Mem>& flags,
                                               const CellVectorView<Real, Mem>& u_lattice, double velocity_to_physical,
                                               const TubeOcclusion<Real>& occ = TubeOcclusion<Real>::none()) {
  GasLattice<Real, Interp, Mem> g;
  g.occ = occ;
  const int n = int(dims.ncell());
  g.vel = Kokkos::View<Real* [3], Kokkos::LayoutRight, Mem>("spoutflow::gas_lattice::vel", n);
  g.flags = flags;
  g.dims = dims;
  g.ox = Real(origin[0]);
  g.oy = Real(origin[1]);
  g.oz = Real(origin[2]);
  g.inv_dx = Real(1.0 / dx);
  const auto v = g.vel;
  const Real s = Real(velocity_to_physical);
  auto kernel = KOKKOS_LAMBDA(const int c) {
    const bool fl = flags(c) != lattice_solid;
    for (int d = 0; d < 3; ++d) v(c, d) = fl ? u_lattice(c, d) * s : Real(0);
  };
  Kokkos::parallel_for("spoutflow::gas_lattice::convert", Kokkos::RangePolicy<Exec>(exec, 0, n), kernel);
  exec.fence();
  return g;
}

// Convenience: from a LatticeSolver (its current u, or u_avg when `averaged`).
template <class Interp, class Solver>
auto make_gas_lattice(const Solver& s, bool averaged = false) {
  return make_gas_lattice<Interp>(s.exec(), s.geom.dims, s.geom.origin, s.geom.dx, s.geom.flags,
                                  averaged ? s.u_avg : s.u, s.units().velocity_to_physical());
}

}  // namespace spoutflow
