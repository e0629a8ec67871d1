// scene_settings.hpp: a `--set KEY=VALUE` setting as the TOML text the scene loader merges
// (src/scene/scene.cpp), for files that write settings back out (the fitted scene).
#pragma once
#include <string>

namespace spoutflow {

// One `--set KEY=VALUE` as the TOML line `KEY = VALUE`: VALUE as given when it is a TOML value,
// else quoted as a string. Throws SceneError for a malformed setting.
std::string setting_toml(const std::string& setting);

}  // namespace spoutflow
