// test_particle_sort.cpp: a sort by gas cell (kernels/particle_sort.hpp) is a permutation that
// moves every per-particle array together, orders by cell then id, and leaves the physics alone:
// a run sorted every few steps ends with the same particles and statistics as an unsorted one.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "particle_sort.hpp"
#include "scene.hpp"
#include "simulation.hpp"
#include "snapshot.hpp"

using namespace spoutflow;
namespace fs = std::filesystem;

namespace {
std::uint64_t cell_of(const SortGrid& g, double x, double y, double z) {
  auto c = [&g](double s, int n) { return std::uint64_t(sort_detail::cell_coord(s * g.inv_h, n)); };
  return c(x - g.x0, g.nx) + std::uint64_t(g.nx) * (c(y - g.y0, g.ny) + std::uint64_t(g.ny) * c(z - g.z0, g.nz));
}
}  // namespace

TEST_CASE("A particle sort is a permutation by cell, then id, of every per-particle array", "[sort]") {
  const std::size_t n = GENERATE(std::size_t(1), std::size_t(7), std::size_t(5000));
  INFO(n << " particles");
  const SortGrid g{-0.08, -0.08, 0.0, 1.0 / 0.01, 16, 16, 60};
  ParticleStore<double, Kokkos::HostSpace> p(n, /*rotation*/ true);
  Kokkos::View<std::int32_t*, Kokkos::HostSpace> tracking("tracking", n);
  std::vector<std::uint32_t> ids(n);
  std::iota(ids.begin(), ids.end(), 0u);
  std::mt19937_64 rng(42);
  std::shuffle(ids.begin(), ids.end(), rng);
  // a few particles share a cell with many others (the resting bed), some lie outside the grid
  std::uniform_real_distribution<double> u(-0.1, 0.7);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t k = ids[i];
    p.id(i) = k;
    const bool crowded = k % 3 == 0;
    p.x(i) = crowded ? 0.0301 : u(rng) * 0.25;
    p.y(i) = crowded ? -0.0402 : u(rng) * 0.25;
    p.z(i) = crowded ? 0.0053 : u(rng);
    // every other array is a function of the id, so a row that did not move together shows
    p.vx(i) = 0.5 * k; p.vy(i) = -1.5 * k; p.vz(i) = 2.0 + k; p.d(i) = 1e-4 * (1 + k % 5);
    p.wx(i) = 3.0 * k; p.wy(i) = 4.0 * k; p.wz(i) = 5.0 * k;
    p.impacts(i) = 7 * k; p.status(i) = std::uint8_t(k % 3); p.last_wall(i) = std::uint8_t(k % 6);
    p.clearance(i) = 1e-3f * float(k);
    tracking(i) = 3 * std::int32_t(k) - 5;
  }
  std::vector<double> x0(n), y0(n), z0(n);
  for (std::size_t i = 0; i < n; ++i) { x0[p.id(i)] = p.x(i); y0[p.id(i)] = p.y(i); z0[p.id(i)] = p.z(i); }

  ParticleSorter<Kokkos::DefaultHostExecutionSpace, Kokkos::HostSpace> sorter(n, g);
  auto sort_once = [&] {
    sorter.sort(p, [&tracking](const auto& permute) { permute(tracking); });
    Kokkos::fence();
  };
  auto check_sorted = [&] {
    std::vector<std::uint32_t> seen(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t k = p.id(i);
      REQUIRE(k < n);
      seen[k] += 1;
      CHECK(p.x(i) == x0[k]);
      CHECK(p.y(i) == y0[k]);
      CHECK(p.z(i) == z0[k]);
      CHECK(p.vx(i) == 0.5 * k);
      CHECK(p.vy(i) == -1.5 * k);
      CHECK(p.vz(i) == 2.0 + k);
      CHECK(p.d(i) == 1e-4 * (1 + k % 5));
      CHECK(p.wx(i) == 3.0 * k);
      CHECK(p.wy(i) == 4.0 * k);
      CHECK(p.wz(i) == 5.0 * k);
      CHECK(p.impacts(i) == 7 * k);
      CHECK(unsigned(p.status(i)) == k % 3);
      CHECK(unsigned(p.last_wall(i)) == k % 6);
      CHECK(p.clearance(i) == 1e-3f * float(k));
      CHECK(tracking(i) == 3 * std::int32_t(k) - 5);
      if (i > 0) {   // cell order (the key), then id within a cell
        const std::uint64_t a = cell_of(g, p.x(i - 1), p.y(i - 1), p.z(i - 1)), b = cell_of(g, p.x(i), p.y(i), p.z(i));
        CHECK((a < b || (a == b && p.id(i - 1) < p.id(i))));
      }
    }
    CHECK(std::all_of(seen.begin(), seen.end(), [](std::uint32_t c) { return c == 1; }));
  };
  sort_once();
  check_sorted();

  // sorted input stays as it is
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = p.id(i);
  sort_once();
  for (std::size_t i = 0; i < n; ++i) CHECK(p.id(i) == order[i]);

  // particles that moved are sorted again by the same sorter (its bin counts start from zero)
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t k = p.id(i);
    x0[k] = p.x(i) = k % 2 ? 0.13 - p.x(i) : p.x(i);
    z0[k] = p.z(i) = p.z(i) + 0.01 * double(k % 7);
  }
  sort_once();
  check_sorted();
}

namespace {
struct SortedRun {
  RunResult res;
  ParticleFrame last;
};

// A small flagship; `lattice`: a coarse two-way lattice, so that the deposit of each particle's
// drag on the gas (summed in fixed point) is covered too.
SortedRun run_sorted(bool lattice, std::int64_t sort_interval, const std::string& out) {
  Scene s = load_scene(std::string(SPOUTFLOW_SOURCE_DIR) +
                       (lattice ? "/tests/scenes/wurster_small.toml" : "/scenes/wurster_analytic.toml"));
  if (lattice) {
    s.lattice.coupling = Coupling::two_way;
    s.lattice.cells_across = 12;
  } else {
    set_wall_model(s, "sommerfeld-huber");   // random roughness angles: the RNG must follow the id, not the index
  }
  s.count = 1500;
  s.steps = 300;
  s.warmup = 0.05;
  s.sample_interval = 2e-3;
  s.sort_interval = sort_interval;
  s.output_dir = out;
  s.snapshot_interval = double(s.steps) * s.dt;   // one frame, at the end, of every particle
  s.snapshot_particles = 0;
  s.checkpoint = CheckpointWhen::none;
  validate_scene(s);
  fs::remove_all(out);
  fs::create_directories(out);
  RunOptions o;
  o.quiet = true;
  o.write_outputs = true;
  SortedRun r;
  r.res = run_scene(s, o);
  char name[64];
  std::snprintf(name, sizeof name, "/snapshots/particles_%06lld.h5", (long long)s.steps);
  r.last = read_particle_frame(out + name);
  return r;
}
}  // namespace

TEST_CASE("A run sorted by gas cell every few steps ends with the same particles as an unsorted one", "[sort]") {
  const bool lattice = GENERATE(false, true);
  INFO((lattice ? "two-way lattice gas" : "analytic gas, rough walls"));
  const fs::path root = fs::temp_directory_path() / "spoutflow_test_sort";
  const SortedRun a = run_sorted(lattice, 0, (root / "unsorted").string());
  const SortedRun b = run_sorted(lattice, 7, (root / "sorted").string());
  CHECK(a.res.sort_seconds == 0.0);
  CHECK(b.res.sort_seconds > 0.0);
  REQUIRE(a.last.size() == 1500);
  REQUIRE(b.last.size() == 1500);
  CHECK(a.last.id == b.last.id);
  CHECK(a.last.x == b.last.x);
  CHECK(a.last.y == b.last.y);
  CHECK(a.last.z == b.last.z);
  CHECK(a.last.vx == b.last.vx);
  CHECK(a.last.vy == b.last.vy);
  CHECK(a.last.vz == b.last.vz);
  CHECK(a.last.last_wall == b.last.last_wall);
  CHECK(a.res.impacts == b.res.impacts);
  CHECK(a.res.impacts > 0);
  CHECK(a.res.truncated_steps == b.res.truncated_steps);
  CHECK(a.res.circulation.entries == b.res.circulation.entries);
  CHECK(a.res.circulation.transitions == b.res.circulation.transitions);
  CHECK(a.res.circulation.cycle.hist == b.res.circulation.cycle.hist);
  CHECK(a.res.vz_hist == b.res.vz_hist);
  std::int64_t sampled = 0;   // the comparisons below are of something
  for (int k = 0; k < 4; ++k) {
    CHECK(a.res.zones[k].samples == b.res.zones[k].samples);
    CHECK(a.res.zones[k].mean_vz == b.res.zones[k].mean_vz);
    sampled += a.res.zones[k].samples;
  }
  CHECK(sampled > 0);
  fs::remove_all(root);
}

// A rank holds the ids first .. first + n - 1 (src/parallel/communicator.hpp IdBlock): its keys
// must stay inside the sorter's bins, also for the last cell (the box's far corner, where
// escaped particles are clamped), where keys of ids beyond n would fall past the last bin.
TEST_CASE("A rank's block of ids (first id > 0) sorts by cell, then id, within the sorter's bins", "[sort][ranks]") {
  const std::size_t n = 600;
  const std::uint32_t first = GENERATE(0u, 601u, 4000000u);
  INFO("ids " << first << " .. " << first + n - 1);
  const SortGrid g{0.0, 0.0, 0.0, 1.0 / 0.01, 4, 4, 4};
  ParticleStore<double, Kokkos::HostSpace> p(n, /*rotation*/ false);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 0.04);
  for (std::size_t i = 0; i < n; ++i) {
    p.id(i) = first + std::uint32_t(n - 1 - i);   // reversed
    const bool corner = i % 2 == 0;               // half in the last cell and beyond the box
    p.x(i) = corner ? 0.05 : u(rng);
    p.y(i) = corner ? 0.05 : u(rng);
    p.z(i) = corner ? 0.05 : u(rng);
  }
  ParticleSorter<Kokkos::DefaultHostExecutionSpace, Kokkos::HostSpace> sorter(n, g, first);
  sorter.sort(p, [](const auto&) {});
  Kokkos::fence();
  std::vector<int> seen(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    REQUIRE(p.id(i) >= first);
    REQUIRE(p.id(i) < first + n);
    seen[p.id(i) - first] += 1;
    if (i > 0) {
      const std::uint64_t a = cell_of(g, p.x(i - 1), p.y(i - 1), p.z(i - 1)), b = cell_of(g, p.x(i), p.y(i), p.z(i));
      CHECK((a < b || (a == b && p.id(i - 1) < p.id(i))));
    }
  }
  CHECK(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
  CHECK(cell_of(g, p.x(n - 1), p.y(n - 1), p.z(n - 1)) == g.cells() - 1);
}
