// scene_keys.hpp: `spoutflow keys`: every scene table and key with its type, unit, range,
// default and meaning, from the schema the loader uses (scene_key_docs). With markdown, the
// page committed as docs/scene-keys.md (a test compares the two), with a preamble on the terms
// and codes a run's output uses.
#pragma once
#include <string>

namespace spoutflow {

std::string scene_keys_text(bool markdown);

}  // namespace spoutflow
