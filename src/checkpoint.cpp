// checkpoint.cpp: the checks a checkpoint passes before any of its state is used.
#include "checkpoint.hpp"

#include <sstream>

namespace spoutflow {

CheckpointWriter::CheckpointWriter(const std::string& path, const std::string& scene_text, const std::string& version)
    : out_(path) {
  out_.attribute("format", std::string(checkpoint_format));
  out_.attribute("version", version);
  out_.attribute("scene", scene_text);
}

CheckpointReader::CheckpointReader(const std::string& path, const std::string& scene_text, const std::string& version)
    : in_(path) {
  if (!in_.has_attribute("format") || in_.attribute_string("format") != checkpoint_format)
    throw IoError(path + ": not a spoutflow checkpoint (format attribute is not " + checkpoint_format + ")");
  in_.verify();
  const std::string v = in_.attribute_string("version");
  if (v != version)
    throw IoError(path + ": written by spoutflow " + v + ", this is " + version +
                  ": restart with the version that wrote it, or start the run again");
  const std::string there = in_.attribute_string("scene");
  if (there != scene_text)
    throw IoError(path + ": from another scene: " + first_difference(scene_text, there) +
                  " (only run.duration, run.steps and [output] may change at a restart)");
}

std::string first_difference(const std::string& here, const std::string& there) {
  std::istringstream a(here), b(there);
  std::string la, lb;
  for (;;) {
    const bool ha = bool(std::getline(a, la)), hb = bool(std::getline(b, lb));
    if (!ha && !hb) return "identical";
    if (!ha) return lb + " in the checkpoint, absent here";
    if (!hb) return la + " here, absent in the checkpoint";
    if (la == lb) continue;
    const std::size_t eq = la.find(" = ");
    if (eq != std::string::npos && lb.compare(0, eq + 3, la, 0, eq + 3) == 0)
      return la + " here, " + lb.substr(eq + 3) + " in the checkpoint";
    return la + " here, " + lb + " in the checkpoint";
  }
}

}  // namespace spoutflow
