// root_output.hpp: output that only the first rank writes while the run goes on (the gas field,
// snapshots). The other ranks are then on their way to the next collective, so a failure cannot be
// agreed on: it is printed and ends every rank with its exit code (4 for I/O, src/cli/main.cpp).
#pragma once
#include <exception>

#include "collective_failure.hpp"
#include "communicator.hpp"

namespace spoutflow {

template <class F>
void root_output(const Communicator& ranks, F&& write) {
  if (!ranks.root()) return;
  inside_collectives(ranks, write, [](const std::exception&) { return false; });
}

}  // namespace spoutflow
