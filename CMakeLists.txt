# spoutflow: Euler-Lagrange particles in a spout-fluid bed with a draft tube (Kokkos).
cmake_minimum_required(VERSION 3.16)
project(spoutflow VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# C++17 is the floor; a Kokkos that asks for more (5.x: C++20) raises it through its target.
set(CMAKE_CXX_STANDARD 17 CACHE STRING "C++ standard (17 or higher)")
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SPOUTFLOW_BUILD_TESTS "Build the Catch2 tests" ON)
option(SPOUTFLOW_BUILD_PERF "Build the benchmarks in perf/" ON)
option(SPOUTFLOW_WERROR "Treat warnings as errors" OFF)
option(SPOUTFLOW_REQUIRE_CUDA "Fail unless the Kokkos found has CUDA (the cuda preset)" OFF)
# The default build is for any x86-64 (SSE2): what CI and a user's first build get. The native
# preset compiles for the CPU it runs on (AVX2/AVX-512 where present): faster kernels, binaries
# that may not run on another machine, and results that differ from the default build's in the
# last bits (FMA contraction); perf/RESULTS.md measures both.
option(SPOUTFLOW_NATIVE "Compile for this machine's CPU (-march=native; the native preset)" OFF)

# Kokkos: a user's own (-DKokkos_ROOT=...) wins; otherwise the one tools/bootstrap.sh built.
set(_spoutflow_kokkos_cache "$ENV{HOME}/.cache/spoutflow/kokkos-3.4.01-openmp")
if(DEFINED ENV{SPOUTFLOW_CACHE})
  set(_spoutflow_kokkos_cache "$ENV{SPOUTFLOW_CACHE}/kokkos-3.4.01-openmp")
endif()
find_package(Kokkos REQUIRED HINTS "${_spoutflow_kokkos_cache}")
message(STATUS "spoutflow: Kokkos ${Kokkos_VERSION} from ${Kokkos_DIR}; devices: ${Kokkos_DEVICES}")
if(SPOUTFLOW_REQUIRE_CUDA AND NOT "CUDA" IN_LIST Kokkos_DEVICES)
  message(FATAL_ERROR "spoutflow: SPOUTFLOW_REQUIRE_CUDA is ON but the Kokkos in ${Kokkos_DIR} has no CUDA "
                      "(devices: ${Kokkos_DEVICES}). Build one with tools/bootstrap.sh --cuda and pass "
                      "-DKokkos_ROOT=<the prefix it prints>.")
endif()
if(NOT "OPENMP" IN_LIST Kokkos_DEVICES AND NOT "CUDA" IN_LIST Kokkos_DEVICES)
  message(WARNING "spoutflow: this Kokkos has no OpenMP backend; kernels will run on one thread. "
                  "Run tools/bootstrap.sh to build Kokkos with OpenMP.")
endif()

# MPI (Debian's Open MPI, libopenmpi-dev): a run on several ranks (mpirun -np R spoutflow run ...).
# AUTO (the default) builds with MPI where it is found; OFF builds the same engine for one process.
set(SPOUTFLOW_MPI AUTO CACHE STRING "Build with MPI: AUTO (where found), ON or OFF")
set_property(CACHE SPOUTFLOW_MPI PROPERTY STRINGS AUTO ON OFF)
enable_language(C)   # FindMPI's C component, and FindHDF5's probe
if(NOT SPOUTFLOW_MPI STREQUAL "OFF")
  find_package(MPI COMPONENTS C QUIET)
endif()
if(SPOUTFLOW_MPI STREQUAL "ON" AND NOT MPI_C_FOUND)
  message(FATAL_ERROR "spoutflow: SPOUTFLOW_MPI is ON but no MPI was found: install libopenmpi-dev "
                      "(tools/bootstrap.sh does) or configure with -DSPOUTFLOW_MPI=OFF")
endif()
set(SPOUTFLOW_WITH_MPI OFF)
if(MPI_C_FOUND AND NOT SPOUTFLOW_MPI STREQUAL "OFF")
  set(SPOUTFLOW_WITH_MPI ON)
endif()
message(STATUS "spoutflow: MPI ${SPOUTFLOW_WITH_MPI} (SPOUTFLOW_MPI=${SPOUTFLOW_MPI}; MPI ${MPI_C_VERSION})")

find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)

add_library(spoutflow_warnings INTERFACE)
target_compile_options(spoutflow_warnings INTERFACE -Wall -Wextra
  $<$<BOOL:${SPOUTFLOW_WERROR}>:-Werror>)
if(SPOUTFLOW_NATIVE)
  target_compile_options(spoutflow_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-march=native>)
endif()

add_subdirectory(common)
# CUDA: nvcc only warns when device code calls host-only code (20011/20014, constexpr: 20013/20015)
# or a device lambda captures `this` (20178); make those errors for everything that uses Kokkos.
if("CUDA" IN_LIST Kokkos_DEVICES)
  foreach(_diag 20011 20013 20014 20015 20178)
    target_compile_options(spoutflow_common INTERFACE "SHELL:-Xcudafe --diag_error=${_diag}")
  endforeach()
endif()
add_subdirectory(geometry)
add_subdirectory(kernels)
add_subdirectory(src)
if(SPOUTFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SPOUTFLOW_BUILD_PERF)
  add_subdirectory(perf)
endif()
