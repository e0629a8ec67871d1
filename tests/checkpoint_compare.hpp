// checkpoint_compare.hpp: two checkpoints hold the same state, bit for bit (every dataset but the
// wall-clock times): a restart's and a one-pass sweep's tests.
#pragma once
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>

#include "hdf5_file.hpp"

namespace spoutflow {

// Every dataset of the two checkpoints but the wall-clock times, byte for byte.
inline void require_same_state(const std::string& a, const std::string& b) {
  const H5In ia(a), ib(b);
  const std::string names = ia.attribute_string("spoutflow_datasets");
  REQUIRE(names == ib.attribute_string("spoutflow_datasets"));
  std::size_t checked = 0;
  for (std::size_t at = 0; at < names.size();) {
    std::size_t end = names.find(',', at);
    if (end == std::string::npos) end = names.size();
    const std::string n = names.substr(at, end - at);
    at = end + 1;
    if (n == "state/wall_seconds" || n == "state/lattice/spinup/wall_seconds") continue;
    INFO(n);
    const std::string type = ia.element_type(n);
    REQUIRE(type == ib.element_type(n));
    if (type == "float64") CHECK(ia.read<double>(n) == ib.read<double>(n));
    else if (type == "float32") CHECK(ia.read<float>(n) == ib.read<float>(n));
    else if (type == "int64") CHECK(ia.read<std::int64_t>(n) == ib.read<std::int64_t>(n));
    else if (type == "int32") CHECK(ia.read<std::int32_t>(n) == ib.read<std::int32_t>(n));
    else if (type == "uint32") CHECK(ia.read<std::uint32_t>(n) == ib.read<std::uint32_t>(n));
    else if (type == "uint8") CHECK(ia.read<std::uint8_t>(n) == ib.read<std::uint8_t>(n));
    else FAIL("unexpected element type " << type << " of " << n);
    ++checked;
  }
  CHECK(checked > 20);
}

}  // namespace spoutflow
