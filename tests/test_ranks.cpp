// test_ranks.cpp: the pieces of a run on MPI ranks that one process can check (the runs on 2 and 3
// ranks themselves are tests/mpi_ranks.py): the id blocks, the one-rank communicator, and the
// checkpoint's rule for how ranks share each array of the state.
#include "kokkos_compat.hpp"

#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "communicator.hpp"
#include "particle_store.hpp"
#include "rank_checkpoint.hpp"
#include "run_statistics.hpp"

using namespace spoutflow;

TEST_CASE("Id blocks cover 0..n-1 once, in rank order, sizes within one of each other", "[ranks]") {
  for (const std::uint64_t total : {0ull, 1ull, 2ull, 10ull, 301ull, 150000ull, 1000000007ull}) {
    for (int ranks = 1; ranks <= 7; ++ranks) {
      INFO(total << " ids on " << ranks << " ranks");
      std::uint64_t next = 0, lo = total, hi = 0;
      for (int r = 0; r < ranks; ++r) {
        const IdBlock b = IdBlock::of(total, r, ranks);
        CHECK(b.first == next);
        next += b.count;
        lo = std::min(lo, b.count);
        hi = std::max(hi, b.count);
        if (r > 0) CHECK(b.count <= IdBlock::of(total, r - 1, ranks).count);   // the remainder goes to the first
      }
      CHECK(next == total);
      CHECK(hi - lo <= 1);
    }
  }
  CHECK(IdBlock::of(10, 0, 3).count == 4);
  CHECK(IdBlock::of(10, 2, 3).first == 7);
}

TEST_CASE("Without MPI or a launcher the communicator is one rank: sums and gathers are the identity", "[ranks]") {
  const Communicator& c = Communicator::world();
  REQUIRE(c.size() == 1);
  CHECK(c.root());
  std::int64_t v[3] = {5, -7, 1ll << 62};
  c.sum(v, 3);
  CHECK(v[0] == 5);
  CHECK(v[2] == (1ll << 62));
  CHECK(c.max(-3) == -3);
  const std::vector<std::int64_t> g = c.all_gather(v, 3);
  CHECK(g == std::vector<std::int64_t>{5, -7, 1ll << 62});
  const char text[] = "abc";
  const std::vector<unsigned char> b = c.gather_bytes(text, 3);
  CHECK(std::string(b.begin(), b.end()) == "abc");
  const std::vector<unsigned char> ab = c.all_gather_bytes(text, 3);
  CHECK(std::string(ab.begin(), ab.end()) == "abc");
  double m[2] = {-1.5, 2.0};
  c.max(m, 2);
  CHECK((m[0] == -1.5 && m[1] == 2.0));
  // a neighbour exchange with itself (a periodic lattice on one rank) copies; with none, nothing
  char got[4] = "---";
  c.exchange(0, text, 0, got, 3);
  CHECK(std::string(got) == "abc");
  char untouched[4] = "---";
  c.exchange(-1, text, -1, untouched, 3);
  CHECK(std::string(untouched) == "---");
  const AgreedFailure none = c.agree(0, "");
  CHECK(none.code == 0);
  const AgreedFailure f = c.agree(4, "disk full");
  CHECK(f.code == 4);
  CHECK(f.rank == 0);
  CHECK(f.message == "disk full");
}

TEST_CASE("Every array of a run's state has a rule for how ranks share it in a checkpoint", "[ranks][restart]") {
  using rank_checkpoint_detail::Share;
  using rank_checkpoint_detail::share_of;
  StatisticsLayout layout;
  const RunStatistics<Kokkos::HostSpace> st(layout, 10, 4);
  std::vector<std::string> per_particle, same;
  // a new accumulator without a rule makes share_of throw: this fails here, not at a user's checkpoint
  st.for_each_view([&](const auto& v) {
    const std::string name = "statistics/" + v.label();
    INFO(name);
    Share s = Share::same;
    REQUIRE_NOTHROW(s = share_of(name));
    if (s == Share::per_particle) per_particle.push_back(v.label());
    if (s == Share::same) same.push_back(v.label());
  });
  CHECK(per_particle == std::vector<std::string>{"spoutflow::stats::pass_start", "spoutflow::stats::last_entry",
                                                 "spoutflow::stats::passes"});
  CHECK(same == std::vector<std::string>{"spoutflow::stats::samples"});
  CHECK(share_of("statistics/spoutflow::stats::zone_moments") == Share::moments);
  CHECK(share_of("statistics/spoutflow::stats::events") == Share::summed);
  const ParticleStore<double, Kokkos::HostSpace> p(3, true);
  p.for_each_view([](const char* name, const auto&) { CHECK(share_of(std::string("particles/") + name) == Share::per_particle); });
  CHECK(share_of("series/rows") == Share::series);
  for (const char* name : {"step", "wall_seconds", "lattice/f", "lattice/sampler", "lattice/spinup/steps"})
    CHECK(share_of(name) == Share::same);
}
