// collective_failure.hpp: a step that may fail on some ranks only (a file the first rank writes, the
// memory of one node), followed by collectives: every rank learns of the failure there and throws
// it, so that none waits for the others in a collective they will never reach.
#pragma once
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>

#include "communicator.hpp"
#include "io_error.hpp"
#include "scene_setup.hpp"

namespace spoutflow {

// A failure agreed on by every rank: its exit code and message (of the lowest failing rank).
class RankFailure : public std::runtime_error {
 public:
  RankFailure(int code, const std::string& message) : std::runtime_error(message), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

// The command line's exit codes (src/cli/main.cpp): 2 bad input, 4 I/O, 5 memory.
inline int exit_code_of(const std::exception& e) {
  if (const auto* f = dynamic_cast<const RankFailure*>(&e)) return f->code();
  if (dynamic_cast<const ResourceError*>(&e)) return 5;
  if (dynamic_cast<const SceneError*>(&e)) return 2;
  return 4;   // IoError and whatever else a file system throws
}

// Runs `step` on every rank, then agrees: if it failed on any, every rank throws a RankFailure with
// the first failing rank's code and message (naming that rank when it is not the first).
template <class Step>
void collectively(const Communicator& ranks, Step&& step) {
  if (ranks.size() == 1) {
    step();
    return;
  }
  int code = 0;
  std::string message;
  try {
    step();
  } catch (const std::exception& e) {
    code = exit_code_of(e);
    message = e.what();
  }
  const AgreedFailure f = ranks.agree(code, message);
  if (f.code != 0) throw RankFailure(f.code, (f.rank > 0 ? "rank " + std::to_string(f.rank) + ": " : std::string()) + f.message);
}

// Runs `step`, whose collectives the other ranks may be inside when this one fails alone (the
// lattice's slabs: halo exchanges, reductions, gathers). A failure `agreed(e)` says every rank
// meets together (a check reduced over the ranks first) is rethrown, to be agreed on as usual;
// any other is printed with its rank and ends every rank now with its exit code.
template <class Step, class Agreed>
void inside_collectives(const Communicator& ranks, Step&& step, Agreed&& agreed) {
  if (ranks.size() == 1) {
    step();
    return;
  }
  try {
    step();
  } catch (const std::exception& e) {
    if (agreed(e)) throw;
    std::fprintf(stderr, "spoutflow: rank %d: %s\n", ranks.rank(), e.what());
    std::fflush(stderr);
    ranks.abort(exit_code_of(e));
  }
}

}  // namespace spoutflow
