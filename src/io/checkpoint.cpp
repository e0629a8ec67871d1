// checkpoint.cpp: the checks a checkpoint passes before any of its state is used.
#include "checkpoint.hpp"

#include "scene.hpp"   // SceneError, restart_changeable_keys

#include <sstream>

namespace spoutflow {

CheckpointWriter::CheckpointWriter(const std::string& path, const std::string& scene_text, const std::string& version)
    : out_(path) {
  out_.attribute("format", std::string(checkpoint_format));
  out_.attribute("array_order", std::string(checkpoint_array_order));
  out_.attribute("version", version);
  out_.attribute("scene", scene_text);
}

CheckpointReader::CheckpointReader(const std::string& path, const std::string& scene_text, const std::string& version)
    : in_(path) {
  const std::string format = in_.has_attribute("format") ? in_.attribute_string("format") : "";
  if (format == "spoutflow-checkpoint-1")
    throw IoError(path + ": a checkpoint of format 1 (spoutflow 0.1.0), which stored 2-D arrays in the memory layout of "
                         "the backend that wrote it without recording it: it cannot be read safely; start the run again");
  if (format != checkpoint_format)
    throw IoError(path + ": not a spoutflow checkpoint (format attribute is not " + checkpoint_format + ")");
  in_.verify();
  const std::string order = in_.has_attribute("array_order") ? in_.attribute_string("array_order") : "(none)";
  if (order != checkpoint_array_order)
    throw IoError(path + ": array_order is " + order + ", this build reads " + checkpoint_array_order + " only");
  const std::string v = in_.attribute_string("version");
  if (v != version)
    throw IoError(path + ": written by spoutflow " + v + ", this is " + version +
                  ": restart with the version that wrote it, or start the run again");
  // A readable checkpoint of another scene is a wrong input, not a failed read: SceneError
  // (exit code 2 in the CLI), where a damaged file, another format or version are IoError (4).
  const std::string there = in_.attribute_string("scene");
  if (there != scene_text)
    throw SceneError(path + ": from another scene: " + first_difference(scene_text, there) +
                     " (a restart may change only " + restart_changeable_keys() +
                     "; every other key, and the options that set one: -n, --seed, --warmup, --precision, must be "
                     "as in the run that wrote it)");
}

std::string CheckpointReader::shape_text(const std::vector<std::size_t>& dims) {
  std::string s;
  for (const std::size_t d : dims) s += (s.empty() ? "" : " x ") + std::to_string(d);
  return s.empty() ? "scalar" : s;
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
