// scene_harness.hpp: what the scene tests share: a scene's refusal as the text a user reads.
#pragma once
#include <string>

#include "scene.hpp"

namespace spoutflow::test {

// The message validate_scene refuses s with; empty when it accepts it.
inline std::string validation_error(const Scene& s) {
  try {
    validate_scene(s);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace spoutflow::test
