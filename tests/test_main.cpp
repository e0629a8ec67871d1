// test_main.cpp: the one Catch2 main of the test binary; Kokkos is initialised exactly once
// around the whole session (Kokkos may be initialised only once per process).
#define CATCH_CONFIG_RUNNER
// CTest discovers tests from Catch's name list; wrapped long names would become entries that
// match nothing. Wide enough for any name here, and an unmatched filter is an error below.
#define CATCH_CONFIG_CONSOLE_WIDTH 300
#include <catch2/catch.hpp>

#include <Kokkos_Core.hpp>

#include <cstdio>
#include <cstdlib>

int main(int argc, char* argv[]) {
  Catch::Session session;
  if (const int rc = session.applyCommandLine(argc, argv)) return rc;
  const Catch::Config& cfg = session.config();
  // A filter that selects nothing would "pass" without running a test: refuse it.
  if (cfg.hasTestFilters() && !cfg.listTestNamesOnly() &&
      Catch::filterTests(Catch::getAllTestCasesSorted(cfg), cfg.testSpec(), cfg).empty()) {
    std::fprintf(stderr, "spoutflow_tests: no test case matches the filter given\n");
    return 3;
  }
  // Unset, Kokkos prints an OMP_PROC_BIND advice on stdout, which CTest's test discovery
  // (which lists the tests through stdout) would take for test names.
  setenv("OMP_PROC_BIND", "false", /*overwrite=*/0);
  Kokkos::initialize();
  const int rc = session.run();
  Kokkos::finalize();
  return rc;
}
