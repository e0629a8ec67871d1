// lattice_d3q19.hpp: the D3Q19 lattice Boltzmann core — velocity set, weights, second-order
// equilibrium, the TRT collision with a Smagorinsky subgrid model and Guo forcing, the
// population storage, and the fused pull stream-collide kernel for the bulk (cells none of whose
// links touch a wall or a periodic seam). Wall and seam cells are finished by the sparse boundary
// pass in lattice_geometry.hpp. Both kernels take the collision operator as a type: CollisionTrt
// here, CollisionRegularized in lattice_regularized.hpp.
//
// Storage (why): populations are View<Real**, LayoutLeft>(ncell, 19): for a fixed q the cells
// are contiguous (structure of arrays). In pull form cell n reads f(n - off_q, q): for
// consecutive n these are 19 unit-stride read streams and 19 unit-stride write streams, which
// coalesce on a GPU (consecutive threads = consecutive cells) and let the CPU's prefetchers run,
// whereas an array-of-structures (cell-major) layout makes every pulled value a separate cache
// line. Two arrays (A read, B written, swapped each step) make the pull race-free without
// ordering tricks and make the result independent of the thread count.
//
// Collision (why TRT): the spout jet needs lattice viscosities near the stability limit
// (tau -> 1/2). TRT (Ginzburg, d'Humieres & Kuzmin 2008, "Two-relaxation-time lattice
// Boltzmann scheme", Commun. Comput. Phys. 3) relaxes the even and odd parts of each pair
// (q, qbar) with omega+ (viscosity) and omega- (free). With the "magic" parameter
// Lambda = (1/omega+ - 1/2)(1/omega- - 1/2) = 3/16 the halfway bounce-back wall sits exactly
// midway for Poiseuille flow independent of viscosity, and Lambda = 1/4 is the most stable.
// But at fixed Lambda, tau+ -> 1/2 sends omega- = 1/(Lambda/(tau+ - 1/2) + 1/2) -> 0: the odd
// non-equilibrium modes are left undamped, and the flagship jet (tau+ - 1/2 = 3e-5, raised to
// ~1e-3 by Smagorinsky) blew up within 120 steps with Lambda = 3/16, 1/4 or 0.01 alike, while BGK
// (omega- = omega+) ran. So omega- is floored at `om_minus_min` (default 1, i.e. tau- <= 1):
// with Lambda = 3/16 the magic relation holds for tau+ >= 7/8 (the Poiseuille tests use 0.9),
// and in the subgrid-dominated jet the odd modes relax at rate 1. om_minus_min = 0: pure TRT.
//
// Subgrid (Smagorinsky in LBM after Hou, Sterling, Chen & Doolen 1996, Fields Inst. Commun. 6):
// nu_eff = nu0 + (C_s Delta)^2 |S|, |S| = sqrt(2 S:S), S = -3/(2 rho tau_eff) Pi_neq (lattice,
// c_s^2 = 1/3, Delta = dx = 1). Solving tau_eff = tau0 + 3 C_s^2 |S| for tau_eff gives
//   tau_eff = (tau0 + sqrt(tau0^2 + 18 sqrt(2) C_s^2 |Pi_neq| / rho)) / 2,
// with |Pi_neq| = sqrt(Pi_ab Pi_ab), Pi_ab = sum_q c_qa c_qb (f_q - f_q^eq) — local, no
// finite differences. Lambda is kept fixed, so omega- follows tau_eff. C_s = 0 turns it off.
// The O(F u) forcing correction to Pi_neq is neglected (small next to the jet's strain).
//
// Forcing (Guo, Zheng & Shi 2002, Phys. Rev. E 65, 046308), split into TRT parts:
//   u = (sum f c + F/2) / rho,
//   S_q = w_q [3 (c_q - u).F + 9 (c_q.u)(c_q.F)]:  even part S+ = w (9 (c.u)(c.F) - 3 u.F),
//   odd part S- = 3 w (c.F), added with factors (1 - omega+/2), (1 - omega-/2).
// With this the lattice momentum grows by exactly F per step (tested).
#pragma once
#include <cstdint>

#include "kokkos_compat.hpp"

#if defined(__CUDA_ARCH__) || defined(__HIP_DEVICE_COMPILE__) || defined(__clang__)
#define SPOUTFLOW_UNROLL _Pragma("unroll")
#elif defined(__CUDACC__) || defined(__HIPCC__)
// The host pass of a device compiler: its front end rejects GCC's pragma ("unrecognized GCC
// pragma"), and host loops of a device build are not the hot path.
#define SPOUTFLOW_UNROLL
#elif defined(__GNUC__)
#define SPOUTFLOW_UNROLL _Pragma("GCC unroll 20")
#else
#define SPOUTFLOW_UNROLL
#endif
// Vectorise a host loop across cells (Kokkos' OpenMP backend compiles with -fopenmp).
#if defined(_OPENMP) && !defined(__CUDA_ARCH__) && !defined(__HIP_DEVICE_COMPILE__)
#define SPOUTFLOW_SIMD _Pragma("omp simd")
#else
#define SPOUTFLOW_SIMD
#endif

namespace spoutflow {

// D3Q19: q = 0 rest; 1..6 axis pairs; 7..18 face-diagonal pairs. Opposites are adjacent:
// opp(q) = q + 1 for odd q, q - 1 for even q > 0 (the TRT pair loop relies on it).
namespace d3q19 {
constexpr int Q = 19;
KOKKOS_INLINE_FUNCTION constexpr int cx(int q) {
  constexpr int c[Q] = {0, 1, -1, 0, 0, 0, 0, 1, -1, 1, -1, 1, -1, 1, -1, 0, 0, 0, 0};
  return c[q];
}
KOKKOS_INLINE_FUNCTION constexpr int cy(int q) {
  constexpr int c[Q] = {0, 0, 0, 1, -1, 0, 0, 1, -1, -1, 1, 0, 0, 0, 0, 1, -1, 1, -1};
  return c[q];
}
KOKKOS_INLINE_FUNCTION constexpr int cz(int q) {
  constexpr int c[Q] = {0, 0, 0, 0, 0, 1, -1, 0, 0, 0, 0, 1, -1, -1, 1, 1, -1, -1, 1};
  return c[q];
}
KOKKOS_INLINE_FUNCTION constexpr int opp(int q) { return q == 0 ? 0 : ((q & 1) ? q + 1 : q - 1); }
template <class Real>
KOKKOS_INLINE_FUNCTION constexpr Real w(int q) {
  return q == 0 ? Real(1) / Real(3) : (q <= 6 ? Real(1) / Real(18) : Real(1) / Real(36));
}
constexpr double cs2 = 1.0 / 3.0;   // lattice speed of sound squared
}  // namespace d3q19

// Cell flags (one byte per cell).
enum LatticeFlag : std::uint8_t {
  lattice_solid = 0,      // not computed; populations stay at rest equilibrium, u = 0
  lattice_bulk = 1,       // all 18 links to fluid cells without a wall or seam: bulk kernel
  lattice_boundary = 2    // fluid with at least one wall link or periodic seam: sparse pass
};

// Second-order equilibrium f_q^eq = w_q rho (1 + 3 c.u + 9/2 (c.u)^2 - 3/2 u.u).
template <class Real>
KOKKOS_INLINE_FUNCTION Real equilibrium(int q, Real rho, Real ux, Real uy, Real uz) {
  const Real cu = Real(d3q19::cx(q)) * ux + Real(d3q19::cy(q)) * uy + Real(d3q19::cz(q)) * uz;
  const Real uu = ux * ux + uy * uy + uz * uz;
  return d3q19::w<Real>(q) * rho * (Real(1) + Real(3) * cu + Real(4.5) * cu * cu - Real(1.5) * uu);
}

// Collision parameters in lattice units, trivially copyable into kernels.
template <class Real>
struct TrtParams {
  Real tau0 = Real(1);          // molecular relaxation time, 3 nu_lb + 1/2
  Real lambda = Real(3) / Real(16);
  Real smag = Real(0);          // 18 sqrt(2) C_s^2 (0: no subgrid model)
  Real om_minus_min = Real(1);  // floor on omega- (see the header comment); 0: pure TRT
};
template <class Real>
TrtParams<Real> make_trt_params(double tau0, double lambda, double smagorinsky_cs, double omega_minus_min = 1.0) {
  TrtParams<Real> p;
  p.tau0 = Real(tau0);
  p.lambda = Real(lambda);
  p.smag = Real(18.0 * 1.4142135623730951 * smagorinsky_cs * smagorinsky_cs);
  p.om_minus_min = Real(omega_minus_min);
  return p;
}

// Density and the Guo-shifted velocity u = (sum f c + F/2) / rho of a cell; returns 1 / rho.
template <class Real, bool Force>
KOKKOS_FORCEINLINE_FUNCTION Real macroscopic(const Real (&f)[d3q19::Q], Real Fx, Real Fy, Real Fz, Real& rho, Real& ux,
                                             Real& uy, Real& uz) {
  using namespace d3q19;
  Real r = Real(0), jx = Real(0), jy = Real(0), jz = Real(0);
  SPOUTFLOW_UNROLL
  for (int q = 0; q < Q; ++q) {
    r += f[q];
    jx += Real(cx(q)) * f[q];
    jy += Real(cy(q)) * f[q];
    jz += Real(cz(q)) * f[q];
  }
  if (Force) {
    jx += Real(0.5) * Fx;
    jy += Real(0.5) * Fy;
    jz += Real(0.5) * Fz;
  }
  const Real inv_r = Real(1) / r;
  ux = jx * inv_r;
  uy = jy * inv_r;
  uz = jz * inv_r;
  rho = r;
  return inv_r;
}

// The non-equilibrium second moment Pi_neq = sum_q c c f_q - (rho c_s^2 I + rho u u) (the second
// moment of f^eq is exact on D3Q19), symmetric: xx, yy, zz, xy, xz, yz.
template <class Real>
struct PiNeq {
  Real xx, yy, zz, xy, xz, yz;
};
template <class Real>
KOKKOS_FORCEINLINE_FUNCTION PiNeq<Real> pi_neq(const Real (&f)[d3q19::Q], Real r, Real ux, Real uy, Real uz) {
  using namespace d3q19;
  PiNeq<Real> a{Real(0), Real(0), Real(0), Real(0), Real(0), Real(0)};
  SPOUTFLOW_UNROLL
  for (int q = 1; q < Q; ++q) {
    const Real x = Real(cx(q)), y = Real(cy(q)), z = Real(cz(q));
    a.xx += x * x * f[q];
    a.yy += y * y * f[q];
    a.zz += z * z * f[q];
    a.xy += x * y * f[q];
    a.xz += x * z * f[q];
    a.yz += y * z * f[q];
  }
  const Real rc = r * Real(cs2);
  a.xx -= rc + r * ux * ux;
  a.yy -= rc + r * uy * uy;
  a.zz -= rc + r * uz * uz;
  a.xy -= r * ux * uy;
  a.xz -= r * ux * uz;
  a.yz -= r * uy * uz;
  return a;
}
// The Smagorinsky relaxation time from Pi_neq (the header comment's closed form).
template <class Real, class Params>
KOKKOS_FORCEINLINE_FUNCTION Real smagorinsky_tau(const PiNeq<Real>& a, const Params& p, Real inv_r) {
  const Real pi2 = a.xx * a.xx + a.yy * a.yy + a.zz * a.zz + Real(2) * (a.xy * a.xy + a.xz * a.xz + a.yz * a.yz);
  return Real(0.5) * (p.tau0 + kmath::sqrt(p.tau0 * p.tau0 + p.smag * kmath::sqrt(pi2) * inv_r));
}

// TRT (+ Smagorinsky when Smag) (+ Guo when Force) collision of one cell, in place: f holds the streamed (pre-collision)
// populations on entry and the post-collision ones on exit; rho and u (the Guo-shifted
// velocity, the physical one) are returned. Fx..Fz: force density (lattice units).
template <class Real, bool Force, bool Smag>
KOKKOS_FORCEINLINE_FUNCTION void collide(Real (&f)[d3q19::Q], const TrtParams<Real>& p, Real Fx, Real Fy, Real Fz,
                                    Real& rho, Real& ux, Real& uy, Real& uz) {
  using namespace d3q19;
  const Real inv_r = macroscopic<Real, Force>(f, Fx, Fy, Fz, rho, ux, uy, uz);
  const Real r = rho;
  const Real uu = ux * ux + uy * uy + uz * uz;

  const Real tau = Smag ? smagorinsky_tau(pi_neq(f, r, ux, uy, uz), p, inv_r) : p.tau0;
  const Real om_p = Real(1) / tau;
  const Real om_trt = kmath::max(p.om_minus_min, Real(1) / (p.lambda / (tau - Real(0.5)) + Real(0.5)));
  const Real om_m = p.lambda > Real(0) ? om_trt : om_p;   // lambda <= 0: BGK
  const Real gp = Real(1) - Real(0.5) * om_p, gm = Real(1) - Real(0.5) * om_m;
  const Real base = Real(1) - Real(1.5) * uu;
  const Real uF = ux * Fx + uy * Fy + uz * Fz;

  // rest population: even only
  {
    const Real w0 = w<Real>(0);
    Real d = -om_p * (f[0] - w0 * r * base);
    if (Force) d += gp * w0 * (Real(-3) * uF);
    f[0] += d;
  }
  SPOUTFLOW_UNROLL
  for (int q = 1; q < Q; q += 2) {
    const Real wq = w<Real>(q);
    const Real x = Real(cx(q)), y = Real(cy(q)), z = Real(cz(q));
    const Real cu = x * ux + y * uy + z * uz;
    const Real fp = Real(0.5) * (f[q] + f[q + 1]), fm = Real(0.5) * (f[q] - f[q + 1]);
    const Real ep = wq * r * (base + Real(4.5) * cu * cu), em = wq * r * Real(3) * cu;
    Real dp = -om_p * (fp - ep), dm = -om_m * (fm - em);
    if (Force) {
      const Real cF = x * Fx + y * Fy + z * Fz;
      dp += gp * wq * (Real(9) * cu * cF - Real(3) * uF);
      dm += gm * wq * Real(3) * cF;
    }
    f[q] += dp + dm;
    f[q + 1] += dp - dm;
  }
}

// The collision operators as types the kernels are templated on (chosen once per run by
// LatticeOptions::collision): apply() collides one cell in place like collide() above.
struct CollisionTrt {
  static constexpr const char* name = "trt";
  template <class Real, bool Force, bool Smag>
  KOKKOS_FORCEINLINE_FUNCTION static void apply(Real (&f)[d3q19::Q], const TrtParams<Real>& p, Real Fx, Real Fy, Real Fz,
                                                Real& rho, Real& ux, Real& uy, Real& uz) {
    collide<Real, Force, Smag>(f, p, Fx, Fy, Fz, rho, ux, uy, uz);
  }
};

// The lattice dimensions and the linear cell index n = i + nx (j + ny k).
struct LatticeDims {
  int nx = 0, ny = 0, nz = 0;
  KOKKOS_INLINE_FUNCTION std::int64_t ncell() const { return std::int64_t(nx) * ny * nz; }
  KOKKOS_INLINE_FUNCTION int index(int i, int j, int k) const { return i + nx * (j + ny * k); }
  // pull offset: the source of f_q at cell n is n - offset(q) (bulk cells only: no wrap)
  KOKKOS_INLINE_FUNCTION int offset(int q) const { return d3q19::cx(q) + nx * (d3q19::cy(q) + ny * d3q19::cz(q)); }
};

template <class Real, class Mem>
using PopulationView = Kokkos::View<Real**, Kokkos::LayoutLeft, Mem>;    // (ncell, 19)
// The 19 pull offsets of a lattice, by value into a kernel (a plain array cannot be captured
// by value; a type local to the function cannot be captured by a CUDA device lambda).
struct LatticePullOffsets {
  int v[d3q19::Q];
};

template <class Real, class Mem>
using CellVectorView = Kokkos::View<Real**, Kokkos::LayoutLeft, Mem>;    // (ncell, 3)

// Cells per work item of the bulk kernel: 1 on a GPU (one thread per cell, coalesced), a block
// on host spaces (see stream_collide_bulk).
template <class Exec>
struct LatticeBulkBlock {
  static constexpr int value =
      Kokkos::SpaceAccessibility<Kokkos::HostSpace, typename Exec::memory_space>::accessible ? 128 : 1;
};

// Fused pull stream + collide (operator Op) over the bulk cells (flag == lattice_bulk). Reads fsrc, writes
// fdst, rho, u. force: (ncell, 3) lattice force density, read only when Force.
// Every bulk cell c lies in [index(1,1,1), index(nx-2,ny-2,nz-2)], where c - offset(q) is inside
// the lattice for every q, so the kernel runs over that range without index checks; within a
// block the span from the first to the last bulk cell is computed, and only bulk cells stored.
// On the host a work item is a block of B cells in three passes — gather each q's B pulled
// values (one unit-stride stream at a time), collide the B cells from that buffer (L1, and a
// loop the compiler can vectorise across cells), scatter each q — because 19 + 19 + 4
// interleaved streams per cell overwhelm the CPU's prefetchers (measured ~4 MLUPS, latency
// bound, with one cell per item). On a GPU B = 1 and this is the plain one-cell kernel.
// `shift`: a local cell index plus shift is the cell's index in the whole lattice (a slab of it,
// lattice_slab.hpp; 0 otherwise). Blocks start where the whole lattice's do, so that a cell of an
// interior block keeps its place in it. Near a slab's border the computed span differs from the
// whole lattice's (the halo cells are not computed), so a cell may take the vector path in one and
// the scalar remainder in the other: a slab's bits equal the whole lattice's because both paths
// compute the same IEEE operations in the same order (no reassociation: no -ffast-math; GCC fuses
// multiply-adds, where the target has them, alike in both). The same holds the thread count's
// chunks to the same bits. tests/test_lattice_slabs.cpp checks it in the default build.
template <class Real, bool Force, bool Smag, class Op, class Exec, class Mem>
void stream_collide_bulk(const Exec& exec, const LatticeDims& dims, const Kokkos::View<const std::uint8_t*, Mem>& flags,
                         const PopulationView<Real, Mem>& fsrc, const PopulationView<Real, Mem>& fdst,
                         const Kokkos::View<Real*, Mem>& rho, const CellVectorView<Real, Mem>& u,
                         const CellVectorView<Real, Mem>& force, const TrtParams<Real>& p, std::int64_t shift = 0) {
  static_assert(Kokkos::SpaceAccessibility<Exec, Mem>::accessible, "lattice views must be accessible from Exec");
  constexpr int B = LatticeBulkBlock<Exec>::value;
  LatticePullOffsets offs;   // precomputed pull offsets
  for (int q = 0; q < d3q19::Q; ++q) offs.v[q] = dims.offset(q);
  if (dims.nx < 3 || dims.ny < 3 || dims.nz < 3) return;   // no bulk cell possible
  const int lo = dims.index(1, 1, 1), hi = dims.index(dims.nx - 2, dims.ny - 2, dims.nz - 2) + 1;
  const int first = lo - int(((shift % B) + B) % B);   // the block start at or below lo
  const int nblock = (hi - first + B - 1) / B;
  auto kernel = KOKKOS_LAMBDA(const int blk) {
    const int c0 = first + blk * B;
    const int len = kmath::min(B, hi - c0);
    Real buf[d3q19::Q][B];
    Real rb[B], uxb[B], uyb[B], uzb[B];
    // Store only the bulk cells, as runs of consecutive bulk cells (a row's bulk cells are
    // contiguous), so every store loop stays unit-stride; other cells are left untouched.
    int run_start[B / 2 + 1], run_len[B / 2 + 1];
    int nrun = 0;
    for (int l = kmath::max(0, lo - c0); l < len;) {
      while (l < len && flags(c0 + l) != lattice_bulk) ++l;
      const int st = l;
      while (l < len && flags(c0 + l) == lattice_bulk) ++l;
      if (l > st) { run_start[nrun] = st; run_len[nrun] = l - st; ++nrun; }
    }
    if (nrun == 0) return;
    const int l0 = run_start[0], l1 = run_start[nrun - 1] + run_len[nrun - 1];   // span computed
    for (int q = 0; q < d3q19::Q; ++q) {
      const Real* s = &fsrc(c0 + l0 - offs.v[q], q);   // (formed inside the lattice: c0 may lie below lo)
      for (int l = l0; l < l1; ++l) buf[q][l] = s[l - l0];
    }
    SPOUTFLOW_SIMD
    for (int l = l0; l < l1; ++l) {
      Real f[d3q19::Q];
      SPOUTFLOW_UNROLL
      for (int q = 0; q < d3q19::Q; ++q) f[q] = buf[q][l];
      Real Fx = Real(0), Fy = Real(0), Fz = Real(0);
      if (Force) { Fx = force(c0 + l, 0); Fy = force(c0 + l, 1); Fz = force(c0 + l, 2); }
      Op::template apply<Real, Force, Smag>(f, p, Fx, Fy, Fz, rb[l], uxb[l], uyb[l], uzb[l]);
      SPOUTFLOW_UNROLL
      for (int q = 0; q < d3q19::Q; ++q) buf[q][l] = f[q];
    }
    for (int q = 0; q < d3q19::Q; ++q) {
      Real* d = &fdst(c0 + l0, q);
      for (int r = 0; r < nrun; ++r)
        for (int l = run_start[r]; l < run_start[r] + run_len[r]; ++l) d[l - l0] = buf[q][l];
    }
    for (int r = 0; r < nrun; ++r)
      for (int l = run_start[r]; l < run_start[r] + run_len[r]; ++l) {
        rho(c0 + l) = rb[l];
        u(c0 + l, 0) = uxb[l];
        u(c0 + l, 1) = uyb[l];
        u(c0 + l, 2) = uzb[l];
      }
  };
  Kokkos::parallel_for("spoutflow::lattice::stream_collide_bulk", Kokkos::RangePolicy<Exec>(exec, 0, nblock), kernel);
}

}  // namespace spoutflow
