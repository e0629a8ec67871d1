// test_scene_setup.cpp: the map from a scene (SI, TOML) to what the kernels take, each value
// against a number worked out by hand from the formula quoted beside it (never from the code
// under test): push_params (gravity's sign and the buoyancy), wall_model() (the Thornton-Ning
// yield velocity from the materials, the Sommerfeld-Huber sigma from R_a/R_q/RS_m or from an
// angle in degrees, the default power-law a = e_n), and the lattice's dt, substeps and
// velocity scaling of scene_lattice_setup.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "lattice_gas.hpp"
#include "scene.hpp"
#include "scene_setup.hpp"

using namespace spoutflow;

TEST_CASE("push_params: gravity points down and is reduced by buoyancy", "[scene][setup]") {
  const Scene s = parse_scene(
      "[run]\ndt = 2.5e-4\n[gas]\ndensity = 1.205\nviscosity = 1.81e-5\n"
      "[particles]\ndensity = 2500.0\ngravity = 9.81\n",
      "push.toml");
  const PushParams<double> p = push_params<double>(s);
  // accel.z = -g (1 - rho_g / rho_p) = -9.81 (1 - 1.205 / 2500) = -9.81 x 0.999518 = -9.80527158 m/s^2
  CHECK(p.accel.z == Approx(-9.80527158).epsilon(1e-12));
  CHECK(p.accel.x == 0.0);
  CHECK(p.accel.y == 0.0);
  CHECK(p.dt == 2.5e-4);
  CHECK(p.particle_density == 2500.0);
  CHECK(p.fluid.density == 1.205);
  CHECK(p.fluid.viscosity == 1.81e-5);
  // a light particle (rho_p = 2 rho_g): half of gravity, still down: -3.0 x (1 - 1/2) = -1.5
  const Scene light = parse_scene("[gas]\ndensity = 1.0\n[particles]\ndensity = 2.0\ngravity = 3.0\n", "light.toml");
  CHECK(push_params<double>(light).accel.z == Approx(-1.5).epsilon(1e-15));
  CHECK(push_params<float>(light).accel.z == Approx(-1.5f).epsilon(1e-7));
}

TEST_CASE("wall_model: derived parameters from the materials and the roughness", "[scene][setup][walls]") {
  const Scene s = parse_scene(R"(
[particles]
density = 2500.0
diameter = 1.0e-3
[walls.default]
model = "thornton-ning"
e_n = 0.8
youngs_modulus = 6.5e10
poisson_ratio = 0.22
wall_youngs_modulus = 1.9e11
wall_poisson_ratio = 0.29
yield_pressure = 8e8
[walls.vessel]
model = "sommerfeld-huber"
friction = 0.41
tangential_restitution = 0.35
roughness_ra = 2.5e-5
roughness_rq = 1e-6
roughness_rsm = 1e-5
[walls.tube_outer]
model = "sommerfeld-huber"
roughness_ra = 2e-6
roughness_rq = 1e-6
roughness_rsm = 2e-4
[walls.top]
model = "sommerfeld-huber"
e_t = 0.77
roughness_ra = 0
roughness_angle = 3.5
[walls.distributor]
model = "power-law"
e_n = 0.7
power_b = 0.25
[walls.tube_rims]
model = "thornton-ning"
yield_velocity = 0.45
)", "walls.toml");
  // Thornton-Ning (PHYSICS 2.8): 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2,
  //   v_y = 1.56 sqrt(p_y^5 / (E*^4 rho_p)).
  // (1 - 0.22^2)/6.5e10 = 1.464000e-11, (1 - 0.29^2)/1.9e11 = 4.820526e-12, sum 1.9460526e-11:
  // E* = 5.138607e10 Pa; p_y^5 = 3.2768e44; E*^4 rho_p = 6.972390e42 x 2500 = 1.743098e46;
  // v_y = 1.56 sqrt(1.879872e-2) = 1.56 x 0.1371084 = 0.2138891 m/s.
  const WallModel<double> tn = wall_model(s, wall_tube_inner);
  CHECK(tn.normal == NormalLaw::thornton_ning);
  CHECK(tn.yield_velocity == Approx(0.2138891).epsilon(1e-6));
  CHECK(wall_model(s, wall_tube_rims).yield_velocity == 0.45);   // given: not derived
  // Sommerfeld-Huber (PHYSICS 2.5): slope = atan(2 R_a / RS_m); D < RS_m / sin(slope) sees the
  // slope, a larger core atan(2 R_q / RS_m).
  // vessel: atan(5) = 1.3734 rad, RS_m / sin = 1.0198e-5 m < D = 1 mm: atan(2e-6/1e-5) = atan(0.2) = 0.19739556 rad
  CHECK(wall_model(s, wall_vessel).roughness_sigma == Approx(0.19739556).epsilon(1e-8));
  // tube_outer: atan(0.02) = 0.019997334 rad, RS_m / sin = 1.0002e-2 m > D: the slope itself
  CHECK(wall_model(s, wall_tube_outer).roughness_sigma == Approx(0.019997334).epsilon(1e-8));
  // top: no R_a, the angle in degrees: 3.5 x pi / 180 = 0.061086524 rad
  CHECK(wall_model(s, wall_top).roughness_sigma == Approx(0.061086524).epsilon(1e-8));
  // the coefficients reach the model as given: mu, Walton's beta0, e_n, e_t (the defaults where unset)
  const WallModel<double> v = wall_model(s, wall_vessel);
  CHECK(v.friction == 0.41);
  CHECK(v.beta0 == 0.35);
  CHECK(wall_model(s, wall_top).e_t == 0.77);
  CHECK(wall_model(s, wall_top).friction == 0.3);
  CHECK(tn.e_n == 0.8);
  // smooth walls have no tilt
  CHECK(wall_model(s, wall_tube_inner).roughness_sigma == 0.0);
  // power law e = a v^-b with a unset: a = e_n = 0.7
  const WallModel<double> pl = wall_model(s, wall_distributor);
  CHECK(pl.normal == NormalLaw::power_law);
  CHECK(pl.power_a == 0.7);
  CHECK(pl.power_b == 0.25);
  // and the kernel's copy (wall_model_set) carries the same numbers, in float too
  const WallModelSet<float> f = wall_model_set<float>(s);
  CHECK(f.wall[wall_tube_inner].yield_velocity == Approx(0.2138891f).epsilon(1e-6));
  CHECK(f.wall[wall_vessel].roughness_sigma == Approx(0.19739556f).epsilon(1e-6));
  CHECK(f.wall[wall_distributor].power_a == Approx(0.7f));
  CHECK(f.wall[wall_vessel].friction == Approx(0.41f));
  CHECK(f.wall[wall_vessel].beta0 == Approx(0.35f));
}

TEST_CASE("scene_lattice_setup: lattice dt divides the particle dt under the Mach limit, velocities scale by dt/dx",
          "[scene][setup][lattice]") {
  const Scene s = parse_scene(
      "[run]\ndt = 4.1e-4\n[gas]\nmodel = \"lattice\"\ndensity = 1.205\nviscosity = 1.81e-5\nnozzle_velocity = 30.0\n"
      "annulus_velocity = 0.5\n[geometry]\nvessel_diameter = 0.15\nnozzle_diameter = 0.03\n[lattice]\ncells_across = 24\nmach_limit = 0.08\n"
      "smagorinsky = 0.18\n",
      "lattice.toml");
  const SceneLatticeSetup L = scene_lattice_setup(s);
  // dx = 0.15 / 24 = 6.25e-3 m. The Mach limit allows dt <= 0.08 dx / 30 m/s = 1.6667e-5 s;
  // 4.1e-4 / 1.6667e-5 = 24.6, so 25 lattice steps per particle step: dt = 4.1e-4 / 25 = 1.64e-5 s.
  CHECK(L.units.dx == Approx(6.25e-3).epsilon(1e-14));
  CHECK(L.substeps == 25);
  CHECK(L.units.dt == Approx(1.64e-5).epsilon(1e-14));
  // u_lb = u dt / dx: 1.64e-5 / 6.25e-3 = 2.624e-3 per m/s; the nozzle's 30 m/s is u_lb = 0.07872
  CHECK(L.units.velocity_to_lattice() == Approx(2.624e-3).epsilon(1e-14));
  CHECK(L.units.velocity_to_physical() == Approx(1.0 / 2.624e-3).epsilon(1e-14));
  CHECK(L.units.u_lb_max == Approx(0.07872).epsilon(1e-14));
  // nu = 1.81e-5 / 1.205 = 1.502075e-5 m^2/s; nu_lb = nu dt / dx^2 = 1.502075e-5 x 1.64e-5 / 3.90625e-5
  // = 6.306307e-6; tau = 3 nu_lb + 1/2 = 0.500018919
  CHECK(L.units.nu_lb == Approx(6.306307e-6).epsilon(1e-6));
  CHECK(L.units.tau == Approx(0.500018919).epsilon(1e-9));
  CHECK(L.units.rho == 1.205);
  CHECK(L.units.smagorinsky == 0.18);
  CHECK(L.inlet.nozzle_velocity == 30.0);
  CHECK(L.inlet.fluidizing_velocity == 0.5);
  CHECK(L.inlet.nozzle_radius == Approx(0.015));   // half of the 30 mm nozzle
  // a particle dt that is a whole multiple of the Mach-limit dt is not rounded up: 5e-4 -> 30 steps
  Scene w = s;
  w.dt = 5e-4;
  CHECK(scene_lattice_setup(w).substeps == 30);
}
