// io_error.hpp: the one exception for file-system and file-format failures (exit code 4 in the
// CLI); its message names the file and what went wrong with it.
#pragma once
#include <stdexcept>

namespace spoutflow {

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace spoutflow
