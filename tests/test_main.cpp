// test_main.cpp: the one Catch2 main of the test binary; Kokkos is initialised exactly once
// around the whole session (STYLE: one Kokkos lifetime per process).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <Kokkos_Core.hpp>

int main(int argc, char* argv[]) {
  Kokkos::initialize();
  const int rc = Catch::Session().run(argc, argv);
  Kokkos::finalize();
  return rc;
}
