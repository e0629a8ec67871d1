// frame_gather.hpp: a snapshot's particles, held in blocks of ids by the ranks, brought to the first
// rank, which writes the file. Ranks hold ascending blocks (IdBlock), so rank order is id order.
#pragma once
#include "communicator.hpp"
#include "snapshot.hpp"

namespace spoutflow {

// On the first rank `f` becomes the frame of every rank's particles; on the others it is emptied.
void gather_to_root(const Communicator& ranks, ParticleFrame& f);

}  // namespace spoutflow
