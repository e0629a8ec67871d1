// test_main.cpp: the one Catch2 main of the test binary; Kokkos is initialised exactly once
// around the whole session (STYLE: one Kokkos lifetime per process).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <Kokkos_Core.hpp>

#include <cstdlib>

int main(int argc, char* argv[]) {
  // Unset, Kokkos prints an OMP_PROC_BIND advice on stdout, which CTest's test discovery
  // (which lists the tests through stdout) would take for test names.
  setenv("OMP_PROC_BIND", "false", /*overwrite=*/0);
  Kokkos::initialize();
  const int rc = Catch::Session().run(argc, argv);
  Kokkos::finalize();
  return rc;
}
