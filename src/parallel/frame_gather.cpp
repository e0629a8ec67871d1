// frame_gather.cpp: gather_to_root, one column of the frame at a time.
#include "frame_gather.hpp"

#include <cstring>

namespace spoutflow {

namespace {
template <class T>
void gather_column(const Communicator& ranks, std::vector<T>& v) {
  const std::vector<unsigned char> all = ranks.gather_bytes(v.data(), v.size() * sizeof(T));
  v.resize(all.size() / sizeof(T));
  if (!v.empty()) std::memcpy(v.data(), all.data(), v.size() * sizeof(T));
}
}  // namespace

void gather_to_root(const Communicator& ranks, ParticleFrame& f) {
  if (ranks.size() == 1) return;
  for (auto* c : {&f.x, &f.y, &f.z, &f.vx, &f.vy, &f.vz}) gather_column(ranks, *c);
  gather_column(ranks, f.id);
  gather_column(ranks, f.zone);
  gather_column(ranks, f.last_wall);
}

}  // namespace spoutflow
