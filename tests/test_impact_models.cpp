// test_impact_models.cpp: the wall impact models of impact_models.hpp against independent
// references: the docs/physics.md tables (V6 fixed coefficients, GT75/TW81 check values, V7 friction
// table, V8 Thornton-Ning, 2.5 roughness table), the formulas re-evaluated here in plain double
// code (Forder, power law, Tsuji's 2-D stick/slide form 2.4(a)), energy bounds of the friction
// model over random impacts, and the Sommerfeld-Huber roughness statistics against an
// independent std::mt19937_64 Monte Carlo with the same shadow rule. Also the float build.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

#include "impact_models.hpp"

using namespace spoutflow;

namespace {

constexpr double pi = 3.14159265358979323846;
double rad(double deg) { return deg * pi / 180.0; }
double deg(double r) { return r * 180.0 / pi; }

template <class Real>
Vec3<Real> v3(double x, double y, double z) { return {Real(x), Real(y), Real(z)}; }

// Incident velocity of speed s at angle th (rad, from the wall) onto the floor n = +z, moving +x.
template <class Real = double>
Vec3<Real> incident(double s, double th) { return v3<Real>(s * std::cos(th), 0.0, -s * std::sin(th)); }

const CounterRng rng0(1, 2, 3, 4);

template <class Real>
ImpactOutcome<Real> floor_impact(const WallModel<Real>& m, double s, double th, Vec3<Real> omega = {0, 0, 0},
                                 double radius = 1e-3) {
  return resolve_impact(m, incident<Real>(s, th), omega, v3<Real>(0, 0, 1), Real(radius), rng0, 0);
}

// Independent references, written from docs/physics.md with std::pow (not Horner).
double gt_en(double b) { return 0.993 - 1.76 * b + 1.56 * std::pow(b, 2) - 0.49 * std::pow(b, 3); }
double gt_et(double b) { return 0.988 - 1.66 * b + 2.11 * std::pow(b, 2) - 0.67 * std::pow(b, 3); }
double forder_en(double t) {
  return 0.988 - 0.78 * t + 0.19 * std::pow(t, 2) - 0.024 * std::pow(t, 3) + 0.027 * std::pow(t, 4);
}
double forder_et(double t) {
  return 1.0 - 0.78 * t + 0.84 * std::pow(t, 2) - 0.21 * std::pow(t, 3) + 0.028 * std::pow(t, 4) -
         0.022 * std::pow(t, 5);
}
double tn_e(double vi, double vy) {
  if (vi <= vy) return 1.0;
  const double x = vy / vi;
  const double e2 = 6.0 * std::sqrt(3.0) / 5.0 * (1.0 - x * x / 6.0) *
                    std::pow(x / (x + 2.0 * std::sqrt(6.0 / 5.0 - x * x / 5.0)), 0.5);
  return std::sqrt(e2);
}

// Tsuji / Matsumoto 2-D form (docs/physics.md 2.4(a)), mu0 = mu. u1: tangential velocity (+x), v1 > 0:
// approach speed, w1: spin about +y (floor n = +z, so the contact-point slip is u1 - R w1).
struct Tsuji { double u2, v2, w2; bool sliding; };
Tsuji tsuji(double u1, double v1, double w1, double e, double mu, double R) {
  const double D = 2.0 * R, slip = u1 - R * w1;
  if (std::abs(slip) < 3.5 * mu * (1.0 + e) * v1) {
    const double u2 = (5.0 * u1 + D * w1) / 7.0;
    return {u2, e * v1, 2.0 * u2 / D, false};
  }
  const double eps0 = slip > 0 ? 1.0 : -1.0;
  return {u1 - mu * (1.0 + e) * v1 * eps0, e * v1, w1 + 5.0 * mu * (1.0 + e) * (v1 / D) * eps0, true};
}

double ke(const Vec3<double>& v, const Vec3<double>& w, double R) {  // per unit mass, I = 0.4 m R^2
  return 0.5 * dot(v, v) + 0.5 * 0.4 * R * R * dot(w, w);
}

Vec3<double> unit(const Vec3<double>& a) { return a * (1.0 / norm(a)); }

Vec3<double> random_unit(std::mt19937_64& g) {
  std::normal_distribution<double> N(0.0, 1.0);
  for (;;) {
    Vec3<double> a{N(g), N(g), N(g)};
    const double l = norm(a);
    if (l > 1e-3) return a * (1.0 / l);
  }
}

}  // namespace

TEST_CASE("V6: fixed e_n and e_t at 30 degrees", "[impact]") {
  WallModel<double> m;
  m.e_n = 0.9;
  m.e_t = 0.8;
  const auto o = floor_impact(m, 2.0, rad(30));
  CHECK(o.v.x == Approx(1.3856).margin(5e-5));
  CHECK(o.v.y == 0.0);
  CHECK(o.v.z == Approx(0.9000).margin(5e-5));
  CHECK(deg(std::atan2(o.v.z, o.v.x)) == Approx(33.00).margin(5e-3));
  CHECK(dot(o.v, o.v) / 4.0 == Approx(0.6825).margin(5e-5));
  CHECK(o.e_n == 0.9);
  CHECK(o.e_t == 0.8);
  CHECK(o.theta == Approx(rad(30)).epsilon(1e-14));
  CHECK(o.omega.x == 0.0);
  CHECK(o.omega.y == 0.0);
  CHECK(o.omega.z == 0.0);
  // docs/physics.md 2.1 (derived): tan theta' = (e_n/e_t) tan theta, KE'/KE = e_t^2 cos^2 + e_n^2 sin^2.
  CHECK(std::atan2(o.v.z, o.v.x) == Approx(std::atan(0.9 / 0.8 * std::tan(rad(30)))).epsilon(1e-14));

  SECTION("same impact on an arbitrarily oriented wall") {
    std::mt19937_64 g(7);
    for (int k = 0; k < 100; ++k) {
      const Vec3<double> n = random_unit(g);
      const Vec3<double> t = unit(cross(n, random_unit(g)));
      const Vec3<double> v = t * (2.0 * std::cos(rad(30))) - n * (2.0 * std::sin(rad(30)));
      const auto r = resolve_impact(m, v, {0, 0, 0}, n, 1e-3, rng0, 0);
      CHECK(dot(r.v, t) == Approx(0.8 * 2.0 * std::cos(rad(30))).epsilon(1e-12));
      CHECK(dot(r.v, n) == Approx(0.9 * 2.0 * std::sin(rad(30))).epsilon(1e-12));
      CHECK(std::abs(dot(r.v, cross(n, t))) < 1e-12);
    }
  }
  SECTION("grazing: v'_t = e_t v_t, nothing sticks or tunnels") {
    const auto r = floor_impact(m, 2.0, 1e-9);
    CHECK(r.v.x == Approx(0.8 * 2.0 * std::cos(1e-9)).epsilon(1e-14));
    CHECK(r.v.z >= 0.0);
    CHECK(r.v.z == Approx(0.9 * 2.0 * std::sin(1e-9)).epsilon(1e-12));
  }
  SECTION("a particle leaving the wall is left alone") {
    const Vec3<double> v{1.0, 0.0, 0.5};
    const auto r = resolve_impact(m, v, {0, 0, 0}, v3<double>(0, 0, 1), 1e-3, rng0, 0);
    CHECK(r.v.x == 1.0);
    CHECK(r.v.z == 0.5);
  }
}

TEST_CASE("Grant-Tabakoff 1975 against the docs/physics.md 2.2 GT75 check values", "[impact]") {
  WallModel<double> m;
  m.normal = NormalLaw::grant_tabakoff;
  m.tangential = TangentialLaw::grant_tabakoff;
  const double th[] = {0, 15, 30, 45, 60, 75, 90};
  const double en[] = {0.9930, 0.6304, 0.4288, 0.3356, 0.2980, 0.2631, 0.1784};
  const double et[] = {0.9880, 0.6860, 0.6011, 0.6612, 0.7941, 0.9277, 0.9899};
  for (int i = 0; i < 7; ++i) {
    INFO("theta = " << th[i] << " deg");
    const double t = th[i] == 0 ? 1e-9 : rad(th[i]);  // theta = 0 exactly is no impact
    const auto o = floor_impact(m, 3.0, t);
    CHECK(o.e_n == Approx(en[i]).margin(5e-5));
    CHECK(o.e_t == Approx(et[i]).margin(5e-5));
    CHECK(o.v.z == Approx(o.e_n * 3.0 * std::sin(t)).epsilon(1e-12));
    CHECK(o.v.x == Approx(o.e_t * 3.0 * std::cos(t)).epsilon(1e-12));
    CHECK(o.e_n == Approx(gt_en(t)).epsilon(1e-12));
    CHECK(o.e_t == Approx(gt_et(t)).epsilon(1e-12));
  }
}

TEST_CASE("Tabakoff-Wakeman 1981 e_n via the polynomial law (degrees converted to radians)", "[impact]") {
  // docs/physics.md 2.2: e_n = 1 - 0.0211 t + 0.000228 t^2 - 0.000000876 t^3, t in degrees; in radians
  // c_k = a_k (180/pi)^k. e_t: the mean GT75 degree-form line of the PICLas module, likewise.
  const double k = 180.0 / pi;
  WallModel<double> m;
  m.normal = NormalLaw::polynomial;
  m.tangential = TangentialLaw::polynomial;
  const double a[] = {1.0, -0.0211, 0.000228, -0.000000876};
  const double b[] = {0.98723, -3.0354e-2, 7.1913e-4, -4.2979e-6};
  for (int i = 0; i < 4; ++i) {
    m.cn[i] = a[i] * std::pow(k, i);
    m.ct[i] = b[i] * std::pow(k, i);
  }
  const double th[] = {0, 15, 30, 45, 60, 75, 90};
  const double tw[] = {1.0000, 0.7318, 0.5485, 0.4324, 0.3656, 0.3304, 0.3092};
  for (int i = 0; i < 7; ++i) {
    INFO("theta = " << th[i] << " deg");
    const double t = th[i] == 0 ? 1e-12 : rad(th[i]);
    const auto o = floor_impact(m, 1.0, t);
    CHECK(o.e_n == Approx(tw[i]).margin(5e-5));
    const double td = deg(t);
    CHECK(o.e_t ==
          Approx(std::min(1.0, b[0] + b[1] * td + b[2] * td * td + b[3] * td * td * td)).epsilon(1e-10));
  }
  SECTION("polynomial laws are clamped to [0, 1]") {
    WallModel<double> c;
    c.normal = NormalLaw::polynomial;
    c.tangential = TangentialLaw::polynomial;
    c.cn[0] = 1.5;
    c.ct[0] = -0.25;
    const auto o = floor_impact(c, 1.0, rad(40));
    CHECK(o.e_n == 1.0);
    CHECK(o.e_t == 0.0);
    CHECK(o.v.x == 0.0);
    CHECK(o.v.z == Approx(std::sin(rad(40))).epsilon(1e-14));
  }
}

TEST_CASE("Forder et al. 1998 against the formula evaluated here", "[impact]") {
  WallModel<double> m;
  m.normal = NormalLaw::forder;
  m.tangential = TangentialLaw::forder;
  for (double thd : {5.0, 20.0, 37.0, 55.0, 72.0, 89.0}) {
    INFO("theta = " << thd << " deg");
    const double t = rad(thd);
    const auto o = floor_impact(m, 2.5, t);
    CHECK(o.e_n == Approx(forder_en(t)).epsilon(1e-12));
    CHECK(o.e_t == Approx(forder_et(t)).epsilon(1e-12));
    CHECK(o.e_n > 0.0);
    CHECK(o.e_n < 1.0);
  }
}

TEST_CASE("V7: hard sphere with Coulomb friction, non-rotating sphere", "[impact]") {
  WallModel<double> m;
  m.e_n = 0.9;
  m.tangential = TangentialLaw::friction;
  m.friction = 0.3;
  m.beta0 = 0.0;
  REQUIRE(needs_rotation(m));
  const double R = 0.5e-3;
  struct Row { double th; bool slide; double vt, vn, wR, reb, ket, ker; };
  const Row rows[] = {{10, true, 1.7717, 0.3126, 0.4949, 10.01, 0.8091, 0.0245},
                      {20, true, 1.4895, 0.6156, 0.9748, 22.46, 0.6494, 0.0950},
                      {30, false, 1.2372, 0.9000, 1.2372, 36.03, 0.5852, 0.1531},
                      {45, false, 1.0102, 1.2728, 1.0102, 51.56, 0.6601, 0.1020},
                      {60, false, 0.7143, 1.5588, 0.7143, 65.38, 0.7351, 0.0510}};
  for (const Row& r : rows) {
    INFO("theta = " << r.th << " deg");
    const double t = rad(r.th);
    const auto o = floor_impact(m, 2.0, t, {0, 0, 0}, R);
    const double ke0 = 0.5 * 4.0;
    CHECK(o.v.x == Approx(r.vt).margin(5e-5));
    CHECK(o.v.y == 0.0);
    CHECK(o.v.z == Approx(r.vn).margin(5e-5));
    CHECK(norm(o.omega) * R == Approx(r.wR).margin(5e-5));
    CHECK(deg(std::atan2(o.v.z, o.v.x)) == Approx(r.reb).margin(5e-3));
    CHECK(0.5 * dot(o.v, o.v) / ke0 == Approx(r.ket).margin(5e-5));
    CHECK(0.5 * 0.4 * R * R * dot(o.omega, o.omega) / ke0 == Approx(r.ker).margin(5e-5));
    // Sign (derived): n = +z, v along +x. J_t/m = -c x (c > 0), so omega' = -(5/(2R)) z x (-c x)
    // = +(5c/(2R)) y: omega_y > 0, which is rolling towards +x (rolling on a floor at speed v along
    // +x is omega = (0, v/R, 0): the contact point velocity v x + omega x (-R z) vanishes).
    CHECK(o.omega.y > 0.0);
    CHECK(o.omega.x == 0.0);
    CHECK(o.omega.z == 0.0);
    // Against Tsuji's 2-D form, docs/physics.md 2.4(a), to round-off.
    const Tsuji ts = tsuji(2.0 * std::cos(t), 2.0 * std::sin(t), 0.0, 0.9, 0.3, R);
    CHECK(ts.sliding == r.slide);
    CHECK(o.v.x == Approx(ts.u2).epsilon(1e-12));
    CHECK(o.v.z == Approx(ts.v2).epsilon(1e-12));
    CHECK(o.omega.y == Approx(ts.w2).epsilon(1e-12));
    if (!r.slide) {
      // Sticking with beta0 = 0 and no spin: 5/7 of the tangential speed stays, the sphere rolls.
      CHECK(o.v.x == Approx(5.0 / 7.0 * 2.0 * std::cos(t)).epsilon(1e-13));
      CHECK(o.e_t == Approx(5.0 / 7.0).epsilon(1e-13));
      CHECK(std::abs(o.v.x - R * o.omega.y) < 1e-12);
      // ... and 5/7 of the tangential kinetic energy (translational + rotational) remains.
      const double vt0 = 2.0 * std::cos(t);
      CHECK(0.5 * o.v.x * o.v.x + 0.5 * 0.4 * R * R * o.omega.y * o.omega.y ==
            Approx(5.0 / 7.0 * 0.5 * vt0 * vt0).epsilon(1e-12));
    }
  }
  SECTION("stick/slide switch at theta_c = 26.62 deg") {
    const double thc = std::atan(2.0 / (7.0 * 0.3 * 1.9));
    CHECK(deg(thc) == Approx(26.62).margin(5e-3));
    const auto below = floor_impact(m, 2.0, thc - rad(0.01), {0, 0, 0}, R);
    const auto above = floor_impact(m, 2.0, thc + rad(0.01), {0, 0, 0}, R);
    CHECK(below.e_t > 5.0 / 7.0 + 1e-6);  // sliding keeps more tangential speed
    CHECK(above.e_t == Approx(5.0 / 7.0).epsilon(1e-13));
  }
  SECTION("spinning sphere against Tsuji's 2-D form") {
    // topspin, backspin, and spin that makes the contact point slip backwards
    const double spins[] = {0.0, 1500.0, -2000.0, 6000.0, 2.0 * std::cos(rad(25)) / R};
    for (double w : spins) {
      for (double thd : {5.0, 25.0, 50.0, 80.0}) {
        INFO("omega_y = " << w << ", theta = " << thd);
        const double t = rad(thd);
        const auto o = floor_impact(m, 2.0, t, {0.0, w, 0.0}, R);
        const Tsuji ts = tsuji(2.0 * std::cos(t), 2.0 * std::sin(t), w, 0.9, 0.3, R);
        CHECK(o.v.x == Approx(ts.u2).epsilon(1e-12).margin(1e-13));
        CHECK(o.v.z == Approx(ts.v2).epsilon(1e-12));
        CHECK(o.omega.y == Approx(ts.w2).epsilon(1e-12).margin(1e-9));
      }
    }
  }
}

TEST_CASE("friction model: kinetic energy never increases over random impacts", "[impact]") {
  std::mt19937_64 g(20240601);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int N = 100000;
  int worse = 0, not_conserved = 0, smooth_bad = 0, into_wall = 0, normal_bad = 0;
  for (int i = 0; i < N; ++i) {
    const Vec3<double> n = random_unit(g);
    Vec3<double> v = random_unit(g) * (0.05 + 5.0 * U(g));
    if (dot(v, n) > 0) v = v - n * (2.0 * dot(v, n));
    if (!(dot(v, n) < 0)) continue;
    const double R = std::pow(10.0, -4.0 + 2.0 * U(g));
    const Vec3<double> w = random_unit(g) * (5.0 * U(g) / R);
    WallModel<double> m;
    m.tangential = TangentialLaw::friction;
    m.e_n = U(g);
    m.friction = U(g);
    m.beta0 = -1.0 + 2.0 * U(g);
    const double k0 = ke(v, w, R);
    const auto o = resolve_impact(m, v, w, n, R, rng0, 0);
    if (ke(o.v, o.omega, R) > k0 * (1.0 + 1e-12)) ++worse;
    if (dot(o.v, n) < 0) ++into_wall;
    if (std::abs(dot(o.v, n) + m.e_n * dot(v, n)) > 1e-12 * norm(v)) ++normal_bad;

    // e_n = 1, beta0 = 1, sticking always (huge mu): total KE conserved.
    m.e_n = 1.0;
    m.beta0 = 1.0;
    m.friction = 1e6;
    const auto c = resolve_impact(m, v, w, n, R, rng0, 0);
    if (std::abs(ke(c.v, c.omega, R) - k0) > 1e-12 * k0) ++not_conserved;

    // beta0 = -1: smooth wall, J_t = 0.
    m.e_n = U(g);
    m.beta0 = -1.0;
    m.friction = U(g);
    const auto s = resolve_impact(m, v, w, n, R, rng0, 0);
    const Vec3<double> vt0 = v - n * dot(v, n), vt1 = s.v - n * dot(s.v, n);
    if (!(s.omega.x == w.x && s.omega.y == w.y && s.omega.z == w.z) || std::abs(s.e_t - 1.0) > 1e-12 ||
        norm(vt1 - vt0) > 1e-12 * norm(v))
      ++smooth_bad;
  }
  CHECK(worse == 0);
  CHECK(not_conserved == 0);
  CHECK(smooth_bad == 0);
  CHECK(into_wall == 0);
  CHECK(normal_bad == 0);
}

TEST_CASE("V8: Thornton-Ning yield velocity and e(v)", "[impact]") {
  const double vy = thornton_ning_yield_velocity(70e9, 0.24, 70e9, 0.24, 1e9, 2500.0);
  CHECK(vy == Approx(0.7153).margin(5e-5));
  // E* = E/(2(1-nu^2)) = 37.14 GPa for identical bodies (docs/physics.md 2.6)
  const double es = 70e9 / (2.0 * (1.0 - 0.24 * 0.24));
  CHECK(es == Approx(37.14e9).epsilon(1e-4));
  CHECK(vy == Approx(1.56 * std::sqrt(std::pow(1e9, 5) / (std::pow(es, 4) * 2500.0))).epsilon(1e-12));
  CHECK(thornton_ning_yield_velocity(70e9, 0.24, 70e9, 0.24, 0.5e9, 2500.0) == Approx(0.126).margin(5e-4));
  CHECK(thornton_ning_yield_velocity(70e9, 0.24, 70e9, 0.24, 2e9, 2500.0) == Approx(4.05).margin(5e-3));

  WallModel<double> m;
  m.normal = NormalLaw::thornton_ning;
  m.yield_velocity = vy;
  auto e_at = [&](double vi) { return floor_impact(m, vi, pi / 2).e_n; };
  CHECK(e_at(1.0) == Approx(0.9793).margin(5e-5));
  CHECK(e_at(2.0) == Approx(0.8750).margin(5e-5));
  CHECK(e_at(5.0) == Approx(0.7164).margin(5e-5));
  CHECK(e_at(10.0) == Approx(0.6077).margin(5e-5));
  for (double vi : {0.5, 1.0, 3.0, 7.0, 30.0}) CHECK(e_at(vi) == Approx(tn_e(vi, vy)).epsilon(1e-12));
  // elastic at and below v_y, continuous at v_y
  CHECK(e_at(0.1 * vy) == 1.0);
  CHECK(e_at(0.999 * vy) == 1.0);
  CHECK(e_at(vy * (1.0 + 1e-9)) == Approx(1.0).margin(1e-4));
  // plastic scaling: e ~ v^-1/4 far above v_y
  const double slope = std::log(e_at(1e4 * vy) / e_at(1e3 * vy)) / std::log(10.0);
  CHECK(slope == Approx(-0.25).margin(0.01));
  // only the normal speed counts: 2 m/s at 30 deg has v_n = 1 m/s
  const auto o = floor_impact(m, 2.0, rad(30));
  CHECK(o.e_n == Approx(0.9793).margin(5e-5));
  CHECK(o.v.z == Approx(o.e_n * 1.0).epsilon(1e-12));
  // the other rows of the docs/physics.md 2.6 example table (3 decimals)
  const double low[] = {0.814, 0.696, 0.590, 0.471, 0.397};
  m.yield_velocity = thornton_ning_yield_velocity(70e9, 0.24, 70e9, 0.24, 0.5e9, 2500.0);
  const double speeds[] = {0.5, 1, 2, 5, 10};
  for (int i = 0; i < 5; ++i) CHECK(e_at(speeds[i]) == Approx(low[i]).margin(5e-4));
  m.yield_velocity = thornton_ning_yield_velocity(70e9, 0.24, 70e9, 0.24, 2e9, 2500.0);
  CHECK(e_at(2.0) == 1.0);
  CHECK(e_at(5.0) == Approx(0.991).margin(5e-4));
  CHECK(e_at(10.0) == Approx(0.896).margin(5e-4));

  CHECK_THROWS_AS(thornton_ning_yield_velocity(0.0, 0.24, 70e9, 0.24, 1e9, 2500.0), std::invalid_argument);
  CHECK_THROWS_AS(thornton_ning_yield_velocity(70e9, 0.24, 70e9, 0.7, 1e9, 2500.0), std::invalid_argument);
  CHECK_THROWS_AS(thornton_ning_yield_velocity(70e9, 0.24, 70e9, 0.24, -1.0, 2500.0), std::invalid_argument);
  CHECK_THROWS_AS(thornton_ning_yield_velocity(70e9, 0.24, 70e9, 0.24, 1e9, 0.0), std::invalid_argument);
}

TEST_CASE("power law e = min(1, a v^-b)", "[impact]") {
  WallModel<double> m;
  m.normal = NormalLaw::power_law;
  m.power_a = 0.8;
  m.power_b = 0.1;
  for (double vi : {0.3, 1.0, 2.0, 7.5}) {
    const auto o = floor_impact(m, vi, pi / 2);
    CHECK(o.e_n == Approx(std::min(1.0, 0.8 * std::pow(vi, -0.1))).epsilon(1e-12));
  }
  CHECK(floor_impact(m, 1e-4, pi / 2).e_n == 1.0);  // 0.8 * 1e-4^-0.1 = 2.0 > 1: capped
  // Bridges et al. (1984) ice, docs/physics.md 2.8: 0.34 v^-0.234 with v in cm/s -> a = 0.34 * 100^-0.234.
  m.power_a = 0.34 * std::pow(100.0, -0.234);
  m.power_b = 0.234;
  CHECK(floor_impact(m, 0.01, pi / 2).e_n == Approx(0.34).epsilon(1e-12));  // 1 cm/s
  CHECK(floor_impact(m, 1e-5, pi / 2).e_n == 1.0);                          // 0.34 * 1000^0.234 = 1.71
  CHECK(floor_impact(m, 0.01, rad(20)).e_n == Approx(0.34 * std::pow(100.0 * 0.01 * std::sin(rad(20)), -0.234)));
}

TEST_CASE("Sommerfeld-Huber sigma on the docs/physics.md 2.5 roughness table (200 um particle)", "[impact]") {
  // By hand, D = 200 um:
  //  cutting   Ra 100, Rq 25, RSm 50: atan(2*100/50) = atan 4 = 75.964 deg; RSm/sin(that) = 50/0.97014
  //            = 51.54 um < 200 um, so the R_q branch: atan(2*25/50) = atan 1 = 45 deg.
  //  casting   Ra 25, Rq 1, RSm 10: atan 5 = 78.690 deg; 10/0.98058 = 10.20 um < 200: atan(0.2) = 11.3099 deg.
  //  polishing Ra 1, Rq 0.05, RSm 0.5: atan 4; 0.5154 um < 200: atan(0.2) = 11.3099 deg.
  const double um = 1e-6, D = 200 * um;
  CHECK(deg(sommerfeld_huber_sigma(100 * um, 25 * um, 50 * um, D)) == Approx(45.0).epsilon(1e-12));
  CHECK(deg(sommerfeld_huber_sigma(25 * um, 1 * um, 10 * um, D)) == Approx(11.30993247).epsilon(1e-9));
  CHECK(deg(sommerfeld_huber_sigma(1 * um, 0.05 * um, 0.5 * um, D)) == Approx(11.30993247).epsilon(1e-9));
  // A particle smaller than the structure sees the R_a slope: 10 um < 51.54 um on the cutting surface.
  CHECK(deg(sommerfeld_huber_sigma(100 * um, 25 * um, 50 * um, 10 * um)) == Approx(75.96375653).epsilon(1e-9));
  CHECK(deg(sommerfeld_huber_sigma(100 * um, 25 * um, 50 * um, 51.5 * um)) == Approx(75.96375653).epsilon(1e-9));
  CHECK(deg(sommerfeld_huber_sigma(100 * um, 25 * um, 50 * um, 51.6 * um)) == Approx(45.0).epsilon(1e-12));
  CHECK_THROWS_AS(sommerfeld_huber_sigma(0.0, 1e-6, 1e-5, D), std::invalid_argument);
  CHECK_THROWS_AS(sommerfeld_huber_sigma(1e-6, -1e-6, 1e-5, D), std::invalid_argument);
  CHECK_THROWS_AS(sommerfeld_huber_sigma(1e-6, 1e-6, 0.0, D), std::invalid_argument);
  CHECK_THROWS_AS(sommerfeld_huber_sigma(1e-6, 1e-6, 1e-5, -D), std::invalid_argument);
}

namespace {

struct Stats {
  double n = 0, s = 0, s2 = 0;
  void add(double x) { n += 1; s += x; s2 += x * x; }
  double mean() const { return s / n; }
  double sd() const { return std::sqrt((s2 - s * s / n) / (n - 1)); }
};

// Independent Monte Carlo of the rough-wall rebound with a fixed (e_n, e_t) law, floor n = +z:
// an in-plane tilt and an out-of-plane tilt, independent Normal(0, sigma) (Sommerfeld & Huber),
// shadow rule (facet must face the particle, rebound must leave the true wall), 16 tries, then
// the flat wall. The impact plane is the one of v and z (v has a tangential part here).
Vec3<double> mc_rough_rebound(std::mt19937_64& g, const Vec3<double>& v, double sigma, double en, double et) {
  std::normal_distribution<double> N(0.0, sigma);
  const Vec3<double> e_in = unit(Vec3<double>{v.x, v.y, 0.0});
  const Vec3<double> e_out{-e_in.y, e_in.x, 0.0};   // z x e_in
  auto reflect = [&](const Vec3<double>& nn) {
    const double vn = dot(v, nn);
    return (v - nn * vn) * et - nn * (en * vn);
  };
  for (int k = 0; k < 16; ++k) {
    const double g1 = N(g), g2 = N(g);
    const Vec3<double> nn = (Vec3<double>{0, 0, std::cos(g1)} + e_in * std::sin(g1)) * std::cos(g2) + e_out * std::sin(g2);
    if (dot(v, nn) >= 0) continue;
    const Vec3<double> r = reflect(nn);
    if (r.z < 0) continue;
    return r;
  }
  return reflect({0, 0, 1});
}

}  // namespace

TEST_CASE("V10: Sommerfeld-Huber rough wall statistics", "[impact]") {
  const double sigma = rad(10);
  WallModel<double> m;
  m.e_n = 0.9;
  m.e_t = 0.8;
  m.roughness_sigma = sigma;
  const Vec3<double> n{0, 0, 1};
  const int N = 100000;

  SECTION("30 deg incidence: no rebound into the wall, rebound angles match an independent Monte Carlo") {
    const Vec3<double> v = incident(2.0, rad(30));
    Stats reb, lat, reb_mc, lat_mc, en;
    int into_wall = 0, en_off = 0;
    const CounterRng rng(99, 0, 0, 2);
    for (int i = 0; i < N; ++i) {
      const auto o = resolve_impact(m, v, {0, 0, 0}, n, 1e-3, rng, std::uint64_t(64) * i);
      if (dot(o.v, n) < 0) ++into_wall;
      en.add(o.e_n);
      en_off += o.e_n != 0.9;
      reb.add(std::atan2(o.v.z, std::hypot(o.v.x, o.v.y)));
      lat.add(std::atan2(o.v.y, o.v.x));
    }
    std::mt19937_64 g(314159);
    for (int i = 0; i < N; ++i) {
      const Vec3<double> r = mc_rough_rebound(g, v, sigma, 0.9, 0.8);
      reb_mc.add(std::atan2(r.z, std::hypot(r.x, r.y)));
      lat_mc.add(std::atan2(r.y, r.x));
    }
    CHECK(into_wall == 0);
    CHECK(en.mean() == Approx(0.9).epsilon(1e-12));
    CHECK(en_off == 0);  // the fixed law gives exactly e_n on every tilted facet
    // means agree within 5 standard errors, spreads within 5 standard errors of the sd (~s/sqrt(2N))
    const double se_reb = std::sqrt((reb.sd() * reb.sd() + reb_mc.sd() * reb_mc.sd()) / N);
    const double se_lat = std::sqrt((lat.sd() * lat.sd() + lat_mc.sd() * lat_mc.sd()) / N);
    CHECK(std::abs(reb.mean() - reb_mc.mean()) < 5 * se_reb);
    CHECK(std::abs(lat.mean() - lat_mc.mean()) < 5 * se_lat);
    CHECK(std::abs(reb.sd() - reb_mc.sd()) < 5 * reb_mc.sd() * std::sqrt(1.0 / N));
    CHECK(std::abs(lat.sd() - lat_mc.sd()) < 5 * lat_mc.sd() * std::sqrt(1.0 / N));
    // and the roughness does spread them: the smooth rebound is atan(0.9/0.8 tan 30) = 33.0 deg
    CHECK(reb.sd() > rad(5));
    CHECK(std::abs(lat.mean()) < 5 * lat.sd() / std::sqrt(double(N)));
  }

  SECTION("normal incidence: the applied in-plane and out-of-plane tilts are independent Normal(0, sigma)") {
    // At 90 deg the shadow rule rejects only tilts beyond 45 deg (P = exp(-4.5^2/2) = 4e-5), so
    // the applied tilts have the sampled distribution. With v along -z the plane basis is the
    // tangent basis of +z: e_in = x, e_out = y, so g1 = atan2(n'.x, n'.z), g2 = asin(n'.y).
    // (Changed with the two-angle draw: before, one Normal(0, sigma) magnitude at a uniform azimuth.)
    const Vec3<double> v{0, 0, -2.0};
    m.e_n = 1.0;
    m.e_t = 1.0;
    Stats a1, a2, a12;
    int in1 = 0, in2 = 0;
    for (int i = 0; i < N; ++i) {
      const CounterRng rng(5, i, 17, 2);
      Vec3<double> nu;
      detail::resolve_impact_with_normal(m, v, {0, 0, 0}, n, 1e-3, rng, 0, nu);
      const double g1 = std::atan2(nu.x, nu.z), g2 = std::asin(nu.y);
      a1.add(g1);
      a2.add(g2);
      a12.add(g1 * g2);
      in1 += std::abs(g1) < sigma;
      in2 += std::abs(g2) < 2 * sigma;
    }
    const double se_sd = sigma / std::sqrt(2.0 * N), se_mean = sigma / std::sqrt(double(N));
    CHECK(std::abs(a1.sd() - sigma) < 5 * se_sd);
    CHECK(std::abs(a2.sd() - sigma) < 5 * se_sd);
    CHECK(std::abs(a1.mean()) < 5 * se_mean);
    CHECK(std::abs(a2.mean()) < 5 * se_mean);
    CHECK(std::abs(a12.mean()) < 5 * sigma * sigma / std::sqrt(double(N)));   // uncorrelated
    CHECK(in1 / double(N) == Approx(0.682689).margin(0.006));
    CHECK(in2 / double(N) == Approx(0.954500).margin(0.004));
  }

  SECTION("oblique incidence, before the shadow rule: the in-plane tilt has std sigma (issue 12.8)") {
    // sigma = 0.197 rad: one magnitude at a uniform azimuth gave 0.1406 = sigma/sqrt2 in the plane.
    const double s = 0.197;
    const Vec3<double> v = incident(2.0, rad(30));
    Vec3<double> e_in, e_out;
    detail::impact_plane_basis(v, n, e_in, e_out);
    CHECK(e_in.x == Approx(1.0).epsilon(1e-15));   // along the incident tangential velocity
    CHECK(e_out.y == Approx(1.0).epsilon(1e-15));
    Stats in_plane, out_plane;
    int not_unit = 0;
    for (int i = 0; i < N; ++i) {
      const Vec3<double> nt = detail::rough_normal(n, e_in, e_out, s, CounterRng(3, i, 5, 2), 0);
      in_plane.add(std::atan2(dot(nt, e_in), dot(nt, n)));
      out_plane.add(std::asin(dot(nt, e_out)));
      not_unit += std::abs(norm(nt) - 1.0) > 1e-12;
    }
    CHECK(not_unit == 0);
    const double se_sd = s / std::sqrt(2.0 * N);   // 4.4e-4
    CHECK(std::abs(in_plane.sd() - s) < 5 * se_sd);
    CHECK(std::abs(out_plane.sd() - s) < 5 * se_sd);
    CHECK(std::abs(in_plane.mean()) < 5 * s / std::sqrt(double(N)));
  }

  SECTION("determinism and independence of the draws") {
    const Vec3<double> v = incident(2.0, rad(30));
    int same = 0;
    for (int i = 0; i < 1000; ++i) {
      const CounterRng rng(11, i, 3, 2);
      Vec3<double> na, nb, nc;
      const auto a = detail::resolve_impact_with_normal(m, v, {0, 0, 0}, n, 1e-3, rng, 64, na);
      const auto b = detail::resolve_impact_with_normal(m, v, {0, 0, 0}, n, 1e-3, CounterRng(11, i, 3, 2), 64, nb);
      const auto c = detail::resolve_impact_with_normal(m, v, {0, 0, 0}, n, 1e-3, rng, 128, nc);
      CHECK(std::memcmp(&a.v, &b.v, sizeof a.v) == 0);
      CHECK(std::memcmp(&na, &nb, sizeof na) == 0);
      CHECK(a.theta == b.theta);
      if (na.x == nc.x && na.y == nc.y && na.z == nc.z) ++same;
      if (a.v.x == c.v.x && a.v.y == c.v.y && a.v.z == c.v.z) ++same;
    }
    CHECK(same == 0);
    // the public entry point gives the same as the detail one
    const auto p = resolve_impact(m, v, {0, 0, 0}, n, 1e-3, CounterRng(11, 0, 3, 2), 64);
    Vec3<double> nq;
    const auto q = detail::resolve_impact_with_normal(m, v, {0, 0, 0}, n, 1e-3, CounterRng(11, 0, 3, 2), 64, nq);
    CHECK(std::memcmp(&p.v, &q.v, sizeof p.v) == 0);
  }

  SECTION("stress: huge tilts, grazing incidence, friction, e_n = 0: never into the true wall") {
    std::mt19937_64 g(4242);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    WallModel<double> f;
    f.tangential = TangentialLaw::friction;
    f.friction = 0.4;
    f.beta0 = 0.3;
    int into_wall = 0, fallbacks = 0, tilted = 0;
    for (int i = 0; i < 20000; ++i) {
      const Vec3<double> nn = random_unit(g);
      const Vec3<double> t = unit(cross(nn, random_unit(g)));
      const double th = rad(0.01 + 5.0 * U(g));
      const Vec3<double> v = t * (3.0 * std::cos(th)) - nn * (3.0 * std::sin(th));
      f.e_n = i % 2 == 0 ? 0.0 : U(g);
      f.roughness_sigma = i % 3 == 0 ? 1000.0 : rad(20);
      const double R = 1e-3;
      const Vec3<double> w = random_unit(g) * (3.0 * U(g) / R);
      Vec3<double> nu;
      const auto o = detail::resolve_impact_with_normal(f, v, w, nn, R, CounterRng(8, i, 0, 2), 0, nu);
      if (dot(o.v, nn) < 0) ++into_wall;
      if (nu.x == nn.x && nu.y == nn.y && nu.z == nn.z) ++fallbacks; else ++tilted;
      CHECK(std::abs(norm(nu) - 1.0) < 1e-12);
    }
    CHECK(into_wall == 0);
    CHECK(fallbacks > 0);  // the 16-try limit is reached and the flat wall used
    CHECK(tilted > fallbacks);
  }
}

TEST_CASE("tangent basis is orthonormal for any normal", "[impact]") {
  std::mt19937_64 g(3);
  std::vector<Vec3<double>> ns = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {0, -1, 0}, {1e-9, 0, -1}, {0, 1e-12, 1}};
  for (int i = 0; i < 1000; ++i) ns.push_back(random_unit(g));
  for (auto n : ns) {
    n = unit(n);
    Vec3<double> t1, t2;
    detail::tangent_basis(n, t1, t2);
    CHECK(std::abs(norm(t1) - 1.0) < 1e-12);
    CHECK(std::abs(norm(t2) - 1.0) < 1e-12);
    CHECK(std::abs(dot(t1, n)) < 1e-12);
    CHECK(std::abs(dot(t2, n)) < 1e-12);
    CHECK(std::abs(dot(t1, t2)) < 1e-12);
  }
}

TEST_CASE("float instantiation gives the V6 and V7 values", "[impact]") {
  WallModel<float> m;
  m.e_n = 0.9f;
  m.e_t = 0.8f;
  const auto o = floor_impact(m, 2.0, rad(30));
  CHECK(o.v.x == Approx(0.8 * 2.0 * std::cos(rad(30))).margin(1e-5));  // 1.38564
  CHECK(o.v.z == Approx(0.9 * 2.0 * std::sin(rad(30))).margin(1e-5));  // 0.9
  CHECK(o.theta == Approx(rad(30)).margin(1e-5));

  m.tangential = TangentialLaw::friction;
  m.friction = 0.3f;
  m.beta0 = 0.0f;
  const float R = 0.5e-3f;
  for (double thd : {10.0, 20.0, 30.0, 45.0, 60.0}) {
    INFO("theta = " << thd);
    const double t = rad(thd);
    const auto f = floor_impact(m, 2.0, t, {0.f, 0.f, 0.f}, R);
    const Tsuji ts = tsuji(2.0 * std::cos(t), 2.0 * std::sin(t), 0.0, 0.9, 0.3, double(R));
    CHECK(f.v.x == Approx(ts.u2).margin(1e-5));
    CHECK(f.v.z == Approx(ts.v2).margin(1e-5));
    CHECK(double(f.omega.y) * double(R) == Approx(ts.w2 * double(R)).margin(1e-5));
  }
  // rough float path runs and keeps the rebound out of the wall
  m.roughness_sigma = 0.2f;
  int into_wall = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto r = resolve_impact(m, incident<float>(2.0, rad(10)), {0.f, 0.f, 0.f}, v3<float>(0, 0, 1), R,
                                  CounterRng(1, i, 0, 2), 0);
    if (r.v.z < 0.f) ++into_wall;
  }
  CHECK(into_wall == 0);
}
