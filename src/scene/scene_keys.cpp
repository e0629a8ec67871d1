// scene_keys.cpp: `spoutflow keys [--markdown]`. The keys come from scene_key_docs() (the
// loader's own schema and a default Scene), the codes and budgets in the preamble from the
// constants the kernels use, so that docs/scene-keys.md cannot say something the binary does not.
#include "scene_keys.hpp"

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "injection.hpp"
#include "output_folder.hpp"
#include "particle_push.hpp"
#include "scene.hpp"
#include "scene_setup.hpp"
#include "spout_bed.hpp"

namespace spoutflow {

namespace {

struct Table {
  std::string name;
  std::vector<SceneKeyDoc> keys;
};

// Tables in schema order. A named wall whose keys and defaults are those of [walls.default]
// (all of them, today) is listed by name only: printing the same 22 keys six more times would
// bury the rest of the page.
void group(std::vector<Table>& tables, std::vector<std::string>& folded_walls) {
  const Table* fallback = nullptr;
  std::vector<Table> all;
  for (SceneKeyDoc& d : scene_key_docs()) {
    if (all.empty() || all.back().name != d.table) all.push_back({d.table, {}});
    all.back().keys.push_back(std::move(d));
  }
  for (const Table& t : all) {
    if (t.name == "walls.default") fallback = &t;
    bool same = fallback && t.name.rfind("walls.", 0) == 0 && t.name != "walls.default" &&
                t.keys.size() == fallback->keys.size();
    for (std::size_t i = 0; same && i < t.keys.size(); ++i)
      same = t.keys[i].key == fallback->keys[i].key && t.keys[i].default_value == fallback->keys[i].default_value;
    if (same) folded_walls.push_back(t.name);
    else tables.push_back(t);
  }
}

std::string markdown_cell(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string code(const std::string& s) { return "`" + s + "`"; }

// Where each zone is (SpoutBed::zone, geometry/spout_bed.hpp), indexed by the Zone enum.
const char* zone_where(int z) {
  switch (z) {
    case zone_tube: return "between the tube's bottom and top (z from tube_gap to tube_gap + tube_length), r < tube_inner_diameter / 2";
    case zone_annulus: return "the same heights, r >= tube_inner_diameter / 2 (the tube wall's radii count to this side)";
    case zone_gap: return "below the tube: z < tube_gap";
    case zone_fountain: return "above the tube: z > tube_gap + tube_length";
  }
  return "?";
}

const char* wall_where(int w) {
  switch (w) {
    case wall_vessel: return "the cylindrical (and conical) vessel wall";
    case wall_tube_inner: return "the draft tube's inner face";
    case wall_tube_outer: return "the draft tube's outer face";
    case wall_tube_rims: return "the draft tube's two annular end faces and their edges";
    case wall_distributor: return "the distributor plate (with the spout nozzle in it)";
    case wall_top: return "the vessel's lid";
  }
  return "?";
}

// "`a`, `b` and `c`"
std::string code_list(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i == 0 ? "" : i + 1 == items.size() ? " and " : ", ") + code(items[i]);
  return out;
}

// The path rule (scene.cpp's scene_path, default_output_dir) and the output folder's
// (output_folder.hpp), with the path keys from the schema and the names the rule removes from
// the code's own list.
void paths(std::ostream& o) {
  std::vector<std::string> path_keys;
  for (const SceneKeyDoc& d : scene_key_docs())
    if (d.type == "path") path_keys.push_back(d.table + "." + d.key);
  o << "## Paths and the output folder\n\n"
       "A relative path in a scene file (`extends` and the keys of type *path*, "
    << code_list(path_keys)
    << ") is relative to the folder of the file that sets it, so a scene means the same files from any working "
       "folder; an absolute path is used as it is. Paths on the command line (the scene, `--out`, `--restart`) are "
       "relative to the working folder. `output.dir` is the one key `extends` does not pass on: a scene writes "
       "where it says itself, or, when it sets no `dir`, into `spoutflow-out/<its file name without .toml>` in the "
       "working folder (`spoutflow run scenes/wurster_forder.toml` writes `spoutflow-out/wurster_forder`), never "
       "into the folder of the scene it extends. `spoutflow compare` writes `compare.csv` there and one folder per "
       "wall model below it.\n\n"
       "A run into a folder that holds an earlier run's results writes its files over theirs and then, once all "
       "of its own are written, removes the files with spoutflow's output names that it did not write, so that "
       "the results of two runs never mix (a run that fails first leaves the earlier results as they were), and "
       "says on stderr how many it removed and which. The names are "
    << code_list(run_output_names()) << ". Files of any other name, `compare.csv` and folders other than `snapshots/` are never touched. A "
       "restart (`--restart`) in the folder of its checkpoint continues that run: it keeps the checkpoint and the "
       "snapshots up to the step it continues from, and removes only the later snapshots that it does not "
       "write again.\n\n";
}

void preamble(std::ostream& o) {
  const PushParams<double> push{};
  const InjectionRegion injection{};
  o << "# Scene keys\n\n"
       "<!-- Generated: build/release/bin/spoutflow keys --markdown > docs/scene-keys.md -->\n"
       "This page is the output of `spoutflow keys --markdown`, built from the schema the scene loader checks "
       "every file against (`src/scene/scene.cpp`), with the defaults of a scene that does not set the key. The test "
       "`docs.scene_keys` fails when it differs from what the binary prints; regenerate it with the command in "
       "the comment above.\n\n"
       "A scene is a TOML file. Values are SI (the unit column); a table or key not listed here is an error (with "
       "a \"did you mean\"); a key left out takes its default, so an empty file is a valid scene. A default of "
       "*unset* means the value is derived from other keys (the meaning says how); a file cannot write it. "
       "Choices are the quoted words; the keys whose choices are \"off\" and \"on\" also take TOML `false` and "
       "`true`. At the top level, `extends = \"base.toml\"` loads that scene first and applies this file's tables "
       "on top of it. Rules between keys (warmup < simulated time, a particle that fits the gap, ...) are checked "
       "after all keys are read; `spoutflow validate SCENE` runs every check `spoutflow run` does before it "
       "starts.\n\n";
  paths(o);

  o << "## Terms in a run's output\n\n"
    << "- **free** (`spoutflow validate`: \"... % of the injection region is free\"): of "
    << injection_pilot_points
    << " pilot points drawn with the scene's seed in the injection region (uniform over its area in r and "
       "in z), the share where a particle of `particles.diameter` fits with a clearance of "
    << 100.0 * injection.clearance
    << " % of its radius from every wall. 0 is refused (the region lies in walls). A small share means a "
       "costly injection: each particle gets "
    << injection_attempts << " tries, and a run where one finds no free spot stops with exit code 2.\n"
    << "- **truncated particle-steps** (the summary's last line; `truncated_particle_steps` in summary.json): "
       "particle-steps that ran out of the push's budget of "
    << push.max_impacts << " wall impacts or " << push.max_trace
    << " wall-distance evaluations in one step. Such a particle stays at its last safe point for the rest of "
       "that step, losing that part of it (docs/physics.md 4.8, which gives the flagship's count: about 1 in "
       "45 000 particle-steps).\n"
    << "- **resting contacts** (`resting_contacts` in summary.json): wall contacts that were sustained instead "
       "of bounced: one for each particle-step that starts held against a wall (resting, sliding or rolling on "
       "from the step before), and one each time a contact within a step is slower than `run.rest_speed` "
       "against a force into the wall (under a force above 1 g, the speed of the same hop height; "
       "docs/physics.md 4.7). They are not impacts: no impact count or table "
       "includes them.\n\n";

  o << "## Codes in particle snapshots\n\n"
       "`snapshots/*.h5` hold `/particles/zone` and `/particles/last_wall` as 8-bit integers (also in "
       "`particles.xdmf` for ParaView). The zone is that of the particle's position when the snapshot was "
       "written (docs/physics.md 7.1):\n\n"
       "| zone | name | where |\n|---|---|---|\n";
  for (int z = 0; z < num_zones; ++z) o << "| " << z << " | " << code(zone_name(z)) << " | " << zone_where(z) << " |\n";
  o << "\n`last_wall` is the wall of the particle's latest impact (sustained contacts do not set it), the "
       "names as in impacts.csv and the `[walls.NAME]` tables:\n\n"
       "| last_wall | name | wall |\n|---|---|---|\n"
       "| -1 | none | no impact yet |\n";
  for (int w = 0; w < num_walls; ++w) o << "| " << w << " | " << code(wall_name(w)) << " | " << wall_where(w) << " |\n";
  o << "\n## Keys\n";
}

void markdown(std::ostream& o) {
  std::vector<Table> tables;
  std::vector<std::string> folded;
  group(tables, folded);
  preamble(o);
  for (const Table& t : tables) {
    o << "\n### [" << t.name << "]\n\n";
    if (t.name == "walls.default") {
      o << "Fills every wall; a `[walls.NAME]` table sets the same keys for one wall, over these.\n\n";
    }
    o << "| key | type | unit | allowed | default | meaning |\n|---|---|---|---|---|---|\n";
    for (const SceneKeyDoc& d : t.keys)
      o << "| " << code(d.key) << " | " << d.type << " | " << markdown_cell(d.unit) << " | " << markdown_cell(d.range)
        << " | " << markdown_cell(d.default_value) << " | " << markdown_cell(d.meaning) << " |\n";
    if (t.name == "walls.default" && !folded.empty()) {
      o << "\n";
      for (std::size_t i = 0; i < folded.size(); ++i) o << (i ? ", " : "") << "`[" << folded[i] << "]`";
      o << ": the keys of `[walls.default]`, with the same defaults, for that wall alone.\n";
    }
  }
}

// Display columns of UTF-8 text: continuation bytes take none.
std::size_t columns(const std::string& s) {
  return std::size_t(std::count_if(s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

std::string padded(const std::string& s, std::size_t width) {
  const std::size_t n = columns(s);
  return s + std::string(n < width ? width - n : 0, ' ');
}

void plain(std::ostream& o) {
  std::vector<Table> tables;
  std::vector<std::string> folded;
  group(tables, folded);
  o << "Scene keys: type, unit, allowed values, default, meaning (SI units; `spoutflow keys --markdown` writes "
       "docs/scene-keys.md,\nwhich also explains the terms and codes of a run's output).\n";
  for (const Table& t : tables) {
    std::size_t wk = 0, wt = 0, wu = 0, wr = 0, wd = 0;
    for (const SceneKeyDoc& d : t.keys) {
      wk = std::max(wk, columns(d.key));
      wt = std::max(wt, columns(d.type));
      wu = std::max(wu, columns(d.unit));
      wr = std::max(wr, columns(d.range));
      wd = std::max(wd, columns(d.default_value));
    }
    o << "\n[" << t.name << "]\n";
    for (const SceneKeyDoc& d : t.keys)
      o << "  " << padded(d.key, wk) << "  " << padded(d.type, wt) << "  " << padded(d.unit, wu) << "  "
        << padded(d.range, wr) << "  " << padded(d.default_value, wd) << "  " << d.meaning << "\n";
    if (t.name == "walls.default" && !folded.empty()) {
      o << "  (";
      for (std::size_t i = 0; i < folded.size(); ++i) o << (i ? ", " : "") << "[" << folded[i] << "]";
      o << ": the same keys and defaults, for that wall alone)\n";
    }
  }
}

}  // namespace

std::string scene_keys_text(bool as_markdown) {
  std::ostringstream o;
  if (as_markdown) markdown(o);
  else plain(o);
  return o.str();
}

}  // namespace spoutflow
