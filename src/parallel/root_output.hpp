// root_output.hpp: output that only the first rank writes while the run goes on (the gas field,
// snapshots). The other ranks are then on their way to the next collective, so a failure cannot be
// agreed on: it is printed and ends every rank with the I/O exit code (4, src/cli/main.cpp).
#pragma once
#include <cstdio>
#include <exception>

#include "communicator.hpp"

namespace spoutflow {

constexpr int exit_code_io = 4;

template <class F>
void root_output(const Communicator& ranks, F&& write) {
  if (!ranks.root()) return;
  if (ranks.size() == 1) {
    write();
    return;
  }
  try {
    write();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "spoutflow: %s\n", e.what());
    std::fflush(stderr);
    ranks.abort(exit_code_io);
  }
}

}  // namespace spoutflow
