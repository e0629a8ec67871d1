// lattice_harness.hpp: small lattices for the lattice tests, from the cases' shared pieces
// (perf/lattice_case.hpp): gas everywhere, unit lattice units, a box of cells.
#pragma once
#include "lattice_case.hpp"

namespace spoutflow {
namespace test {
using lattice_case::AllGas;
using lattice_case::cube;
using lattice_case::unit_lattice;
}  // namespace test
}  // namespace spoutflow
