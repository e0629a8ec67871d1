// validate_lattice.cpp: the lattice gas on two canonical flows, as tables (stdout):
//  - cavity: the lid-driven cavity (perf/cavity_flow.hpp) at each Reynolds number, lattice size
//    and collision operator asked for, against Ghia, Ghia & Shin (1982); the profiles to --csv;
//  - shear: the stability map of the doubly periodic shear layer (perf/shear_layer.hpp) over
//    lattice size x subgrid constant x lattice velocity, for each operator;
//  - jet: the flagship's nozzle as a free round jet (perf/free_jet.hpp) at each nozzle size,
//    subgrid constant and operator asked for, against the self-similar far field; planes to --jet-csv.
//   spoutflow_validate_lattice [--case cavity,shear,jet] [--re 100,1000] [--cells 32,64,128]
//       [--collision trt,regularized] [--csv FILE] [--shear-cells 32,64] [--shear-cs 0,0.02,0.05,0.1,0.18]
//       [--shear-u 0.05,0.1,0.15] [--shear-dtau 1e-5] [--jet-d 5,8] [--jet-re 6e4] [--jet-cs 0.18] [--jet-precision double]
//       [--jet-spinup 8] [--jet-average 8] [--jet-csv FILE] [--jet-profiles FILE] [--kokkos-...]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bench_cli.hpp"
#include "cavity_flow.hpp"
#include "free_jet.hpp"
#include "kokkos_session.hpp"
#include "shear_layer.hpp"
#include "summary.hpp"

namespace {

spoutflow::LatticeCollision collision_of(const std::string& name) {
  return name == "trt" ? spoutflow::LatticeCollision::trt : spoutflow::LatticeCollision::regularized;
}

// The file written atomically (src/io/summary.hpp); false, with the reason, when it cannot be.
bool write_file(const std::string& path, const std::string& text) {
  try {
    spoutflow::write_file_atomic(path, text);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "spoutflow_validate_lattice: %s\n", e.what());
    return false;
  }
  return true;
}

// The cavity table; false when --csv cannot be written.
bool cavity_table(const std::vector<int>& res, const std::vector<int>& cells, const std::vector<std::string>& ops,
                  const std::string& csv) {
  using namespace spoutflow;
  std::string profiles = "re,cells,collision,profile,station,computed,ghia\n";
  std::printf("# lid-driven cavity, lid u_lb = 0.1, halfway walls, steady to max|du|/max|u| < 1e-7 per 500 steps\n");
  std::printf("| Re | cells | collision | tau | steps | converged | s | max abs error / U | rms error / U | u(1/2) (Ghia) | v(0.8047) (Ghia) |\n");
  std::printf("|--:|--:|:--|--:|--:|:--|--:|--:|--:|--:|--:|\n");
  for (int re : res)
    for (int n : cells)
      for (const auto& name : ops) {
        const cavity::GhiaProfile g = cavity::ghia(re);
        cavity::CavityResult r;
        try {
          r = cavity::run(n, re, collision_of(name));
        } catch (const std::exception& e) {   // an unstable lattice: the field check's message
          std::printf("| %d | %d | %s | - | - | unstable: %s | - | - | - | - | - |\n", re, n, name.c_str(), e.what());
          std::fflush(stdout);
          continue;
        }
        std::printf("| %d | %d | %s | %.4f | %lld | %s | %.0f | %.4f | %.4f | %.4f (%.4f) | %.4f (%.4f) |\n", re, n,
                    name.c_str(), r.tau, r.steps, r.converged ? "yes" : "**no**", r.seconds, r.max_error, r.rms_error,
                    r.u[8], g.u[8], r.v[7], g.v[7]);
        std::fflush(stdout);
        char line[160];
        for (std::size_t k = 0; k < g.y.size(); ++k) {
          std::snprintf(line, sizeof line, "%d,%d,%s,u,%.4f,%.6f,%.5f\n", re, n, name.c_str(), g.y[k], r.u[k], g.u[k]);
          profiles += line;
          std::snprintf(line, sizeof line, "%d,%d,%s,v,%.4f,%.6f,%.5f\n", re, n, name.c_str(), g.x[k], r.v[k], g.v[k]);
          profiles += line;
        }
      }
  return csv.empty() || write_file(csv, profiles);
}

// The shear layer's stability map: one row per (cells, U, C_s), one column per operator.
void shear_table(const std::vector<int>& cells, const std::vector<double>& us, const std::vector<double>& css,
                 double dtau, const std::vector<std::string>& ops) {
  using namespace spoutflow;
  std::printf("\n# doubly periodic shear layer (k = 80, d = 0.05), tau0 - 1/2 = %g, 10 convective times L/U; "
              "stable = finite with E <= E0 throughout (E/E0 at its largest)\n", dtau);
  std::printf("| cells | U (lattice) | Mach | C_s |");
  for (const auto& name : ops) std::printf(" %s |", name.c_str());
  std::printf("\n|--:|--:|--:|--:|");
  for (std::size_t k = 0; k < ops.size(); ++k) std::printf(":--|");
  std::printf("\n");
  for (int L : cells)
    for (double U : us)
      for (double cs : css) {
        std::printf("| %d | %.2f | %.2f | %.2f |", L, U, U * std::sqrt(3.0), cs);
        for (const auto& name : ops) {
          const long long steps = (long long)std::ceil(10.0 * L / U);
          const auto r = shear_layer::run(collision_of(name), dtau, L, U, cs, steps);
          if (r.stable()) std::printf(" stable (%.3f) |", r.max_energy_ratio);
          else if (r.finite && r.steps == steps) std::printf(" **energy grows** (%.3f) |", r.max_energy_ratio);
          else std::printf(" **unstable** at step %lld of %lld |", r.steps, steps);
        }
        std::printf("\n");
        std::fflush(stdout);
      }
}

// The free jet's table: one row per (nozzle size, Reynolds number, C_s, operator); the planes
// to `csv`, the radial profiles to `profiles_csv`.
bool jet_table(const std::vector<double>& ds, const std::vector<double>& res, const std::vector<double>& css,
               const std::vector<std::string>& ops, const std::string& precision, const spoutflow::jet::Params& base,
               const std::string& csv, const std::string& profiles_csv) {
  using namespace spoutflow;
  std::printf("\n# free round jet, U_0 = %.2f (lattice), box %g d x %g d x %g d (open sides and top), %s; spin-up %g "
              "and average %g flow-through times L/U_0; fits over x/d in [%g, %g]\n"
              "# turbulent far field (Hussein et al. 1994 by LDA, other measurements in Pope 2000, Table 5.1; "
              "Ricou & Spalding 1961): B = 5.8 (about 5-6), S = dr_1/2/dx = 0.094 (about 0.086-0.102), E = dQ/Q0 per d = "
              "0.32, u'/u_c on the axis about 0.25; M constant along x. B_M, E_M: B and E for the jet's own momentum "
              "flux M (U_0 d -> U_0 d_eff sqrt(M/M0)).\n"
              "# laminar: Schlichting's jet at the lattice's nu and the measured M (B, S, E), and the viscosity that "
              "the fitted B, S, E imply in a laminar jet, over the lattice's nu\n",
              base.u0, base.width_d, base.width_d, base.length_d, precision.c_str(), base.spinup, base.average,
              base.fit_lo, base.fit_hi);
  std::printf("| d (cells) | d_eff | Re | C_s | collision | box | tau | steps | s | B | B_M | x0/d | S | E | E_M | M/M0 | "
              "u'/u_c on the axis | u_c/U0 at x = d + 1/2 cell | Schlichting B / S / E | nu_eff/nu from B / S / E |\n");
  std::printf("|--:|--:|--:|--:|:--|:--|--:|--:|--:|--:|--:|--:|--:|--:|--:|:--|--:|--:|:--|:--|\n");
  std::string profiles = "d,re,cs,collision,x_over_d,r_over_d,uz_over_uc\n";
  std::string planes = "d,re,cs,collision,x_over_d,uc_over_u0,r_half_over_d,q_over_q0,m_over_m0,m_mean_over_m0,"
                       "m_pressure_over_m0,u_ambient_over_u0,axis_intensity\n";
  for (double d : ds)
    for (double re : res)
      for (double cs : css)
        for (const auto& name : ops) {
          jet::Params p = base;
          p.d = d;
          p.re = re;
          p.cs = cs;
          p.op = collision_of(name);
          jet::Result r;
          try {
            r = precision == "float" ? jet::run<float>(p) : jet::run<double>(p);
          } catch (const std::exception& e) {   // an unstable lattice: the field check's message
            std::printf("| %g | - | %g | %.2f | %s | **unstable**: %s |\n", d, re, cs, name.c_str(), e.what());
            std::fflush(stdout);
            continue;
          }
          std::printf("| %g | %.2f | %g | %.2f | %s | %dx%dx%d | %.6f | %lld | %.0f | %.2f | %.2f | %.1f | %.3f | %.3f | "
                      "%.3f | %.2f-%.2f | %.3f | %.3f | %.3g / %.3g / %.3g | %.3g / %.3g / %.3g |\n",
                      d, r.d_eff, re, cs, name.c_str(), r.w, r.w, r.l, r.tau, r.steps, r.seconds, r.B, r.B_momentum,
                      r.x0_d, r.S, r.entrainment, r.entrainment_momentum, r.momentum_min, r.momentum_max,
                      r.axis_intensity, r.uc_exit, r.laminar_B, r.laminar_S, r.laminar_entrainment, r.nu_ratio_B,
                      r.nu_ratio_S, r.nu_ratio_entrainment);
          std::fflush(stdout);
          char line[256];
          for (std::size_t k = 0; k < r.x_d.size(); ++k) {
            std::snprintf(line, sizeof line, "%g,%g,%g,%s,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", d, re, cs,
                          name.c_str(), r.x_d[k], r.uc[k], r.r_half[k], r.flux[k], r.momentum[k], r.m_mean[k],
                          r.m_pressure[k], r.u_ambient[k], r.intensity[k]);
            planes += line;
          }
          for (std::size_t k = 0; k < r.profile_x.size(); ++k)
            for (const auto& [rr, uu] : r.profile[k]) {
              std::snprintf(line, sizeof line, "%g,%g,%g,%s,%.4f,%.4f,%.5f\n", d, re, cs, name.c_str(), r.profile_x[k],
                            rr, uu);
              profiles += line;
            }
        }
  return (csv.empty() || write_file(csv, planes)) && (profiles_csv.empty() || write_file(profiles_csv, profiles));
}

int run(int argc, char** argv) {
  using namespace spoutflow;
  std::vector<std::string> cases = {"cavity", "shear"};
  std::vector<int> res = {100, 1000};
  std::vector<int> cells = {32, 64, 128};
  std::vector<std::string> ops = {"trt", "regularized"};
  std::string csv;
  std::vector<int> shear_cells = {32, 64};
  std::vector<double> shear_cs = {0.0, 0.02, 0.05, 0.1, 0.18}, shear_u = {0.05, 0.1, 0.15};
  double shear_dtau = 1e-5;
  std::vector<double> jet_d = {5, 8}, jet_cs = {0.18}, jet_re = {6e4};
  std::string jet_precision = "double", jet_csv, jet_profiles;
  jet::Params jet;
  CLI::App app{"spoutflow_validate_lattice: the D3Q19 lattice on canonical flows: the lid-driven cavity against "
               "Ghia, Ghia & Shin (1982), the stability map of a periodic shear layer, and the flagship's nozzle as a free "
               "round jet against the classical far field (tables to stdout).\n"
               "Kokkos options (--kokkos-...) pass through to Kokkos. Exit codes: 0 done, 2 bad input, 4 failure."};
  app.option_defaults()->always_capture_default();
  app.allow_extras();
  app.add_option("--case", cases, "cavity, shear, jet (any of them)")
      ->delimiter(',')
      ->check(CLI::IsMember({"cavity", "shear", "jet"}));
  app.add_option("--re", res, "cavity: Reynolds numbers U L / nu (Ghia's tables: 100 and 1000)")
      ->delimiter(',')
      ->check(CLI::IsMember({100, 1000}));
  app.add_option("--cells", cells, "cavity: cells across (even)")->delimiter(',')->check(CLI::Range(8, 1024));
  app.add_option("--collision", ops, "collision operators")->delimiter(',')->check(CLI::IsMember({"trt", "regularized"}));
  app.add_option("--csv", csv, "cavity: write the profiles (u/U at Ghia's y, v/U at Ghia's x) to this file");
  app.add_option("--shear-cells", shear_cells, "shear layer: cells across")->delimiter(',')->check(CLI::Range(8, 1024));
  app.add_option("--shear-cs", shear_cs, "shear layer: Smagorinsky constants")->delimiter(',')->check(CLI::Range(0.0, 0.5));
  app.add_option("--shear-u", shear_u, "shear layer: velocities (lattice units)")->delimiter(',')->check(CLI::Range(0.001, 0.3));
  app.add_option("--shear-dtau", shear_dtau, "shear layer: tau0 - 1/2")->check(CLI::Range(1e-8, 1.0));
  app.add_option("--jet-d", jet_d, "jet: nozzle diameters, cells (the flagship's: 4.8)")->delimiter(',')->check(CLI::Range(2.0, 40.0));
  app.add_option("--jet-cs", jet_cs, "jet: Smagorinsky constants")->delimiter(',')->check(CLI::Range(0.0, 0.5));
  app.add_option("--jet-precision", jet_precision, "jet: lattice precision")->check(CLI::IsMember({"float", "double"}));
  app.add_option("--jet-re", jet_re, "jet: nozzle Reynolds numbers U_0 d / nu (the flagship's: 6e4; laminar: 100)")
      ->delimiter(',')
      ->check(CLI::Range(10.0, 1e7));
  app.add_option("--jet-u0", jet.u0, "jet: nozzle velocity, lattice units")->check(CLI::Range(0.01, 0.2));
  app.add_option("--jet-length", jet.length_d, "jet: box length, nozzle diameters")->check(CLI::Range(4.0, 100.0));
  app.add_option("--jet-width", jet.width_d, "jet: box width, nozzle diameters")->check(CLI::Range(2.0, 100.0));
  app.add_option("--jet-spinup", jet.spinup, "jet: spin-up, flow-through times L / U_0")->check(CLI::Range(0.1, 100.0));
  app.add_option("--jet-average", jet.average, "jet: averaging window, flow-through times")->check(CLI::Range(0.1, 100.0));
  app.add_option("--jet-fit", jet.fit_lo, "jet: far-field fits from this x/d ...")->check(CLI::Range(1.0, 100.0));
  app.add_option("--jet-fit-to", jet.fit_hi, "jet: ... to this x/d")->check(CLI::Range(1.0, 100.0));
  app.add_option("--jet-csv", jet_csv, "jet: write u_c, r_1/2, Q and M per plane to this file");
  app.add_option("--jet-profiles", jet_profiles, "jet: write the radial profiles u_z / u_c at x/d = 4, 8, 12, 14 to this file");
  std::vector<std::string> kokkos_args;
  if (const auto stop = parse_bench_args(app, argc, argv, "spoutflow_validate_lattice", kokkos_args)) return *stop;
  for (int n : cells)
    if (n % 2) {
      std::fprintf(stderr, "spoutflow_validate_lattice: --cells %d: must be even (the centrelines lie between cells)\n", n);
      return 2;
    }
  if (!(jet.fit_lo < jet.fit_hi) || jet.fit_hi > jet.length_d) {
    std::fprintf(stderr, "spoutflow_validate_lattice: --jet-fit %g --jet-fit-to %g: need fit < fit-to <= --jet-length %g\n",
                 jet.fit_lo, jet.fit_hi, jet.length_d);
    return 2;
  }
  KokkosSession kokkos(0, kokkos_args);
  std::printf("# spoutflow lattice validation, backend %s x %d\n", Kokkos::DefaultExecutionSpace::name(),
              compat::concurrency());
  const auto has = [&](const char* c) { return std::find(cases.begin(), cases.end(), c) != cases.end(); };
  if (has("cavity") && !cavity_table(res, cells, ops, csv)) return 4;
  if (has("shear")) shear_table(shear_cells, shear_u, shear_cs, shear_dtau, ops);
  if (has("jet") && !jet_table(jet_d, jet_re, jet_cs, ops, jet_precision, jet, jet_csv, jet_profiles)) return 4;
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return spoutflow::run_or_report(run, argc, argv, "spoutflow_validate_lattice"); }
