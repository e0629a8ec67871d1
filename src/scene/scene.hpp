// scene.hpp: a scene as the engine uses it (SI units, validated), and the TOML loader that
// builds one. Every key of a scene file is checked for type and range; unknown keys are errors.
#pragma once
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "impact_models.hpp"
#include "spout_bed.hpp"

namespace spoutflow {

// Any problem with a scene: the message names file:line:col, the key, the value and what is allowed.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Precision { float32, float64 };
enum class IntegratorKind { exponential, euler, exponential_midpoint };
enum class DragKind { schiller_naumann, stokes, none, morsi_alexander, sphere, haider_levenspiel };
// The drag laws of other codes (docs/physics.md 3.7), built with the default integrator only.
inline bool comparison_drag(DragKind d) {
  return d == DragKind::morsi_alexander || d == DragKind::sphere || d == DragKind::haider_levenspiel;
}
enum class GasKind { analytic, quiescent, lattice };
enum class LiftKind { none, saffman_mei };
enum class MagnusKind { none, oesterle_bui_dinh };
enum class Coupling { frozen, transient, two_way };
enum class BounceBack { interpolated, simple };
enum class CollisionKind { trt, regularized };
enum class GasInterpolation { trilinear, nearest };
enum class SdfKind { analytic, baked };

// lattice.cells_across allows at most this many (the memory check refuses far fewer on most machines).
constexpr std::int64_t max_cells_across = 1024;

// [lattice]: the lattice Boltzmann gas (gas.model = "lattice"; docs/physics.md 5). Physical values; the
// solver derives its time step from the Mach limit and refuses unstable setups.
struct LatticeSpec {
  std::int64_t cells_across = 32;   // cells across the vessel diameter (dx = D / cells_across)
  double mach_limit = 0.1;          // largest inlet velocity in lattice units
  double smagorinsky = 0.18;        // C_s of the subgrid model; 0: none (needs tau well above 1/2)
  CollisionKind collision = CollisionKind::trt;   // the lattice collision operator (docs/physics.md 5.3)
  bool stability_refusals = true;   // refuse what the measured stability map found unstable (scene_setup.cpp)
  BounceBack bounce_back = BounceBack::interpolated;
  GasInterpolation interpolation = GasInterpolation::trilinear;
  Coupling coupling = Coupling::frozen;
  double spinup_time = 0.1;         // s of gas time before the particles move
  double steady_tolerance = 1e-3;   // spin-up stops early when max|du|/max|u| per check falls below
  double average_time = 0.05;       // s over which the frozen field is time-averaged after spin-up
  double average_tolerance = 0.0;   // m/s: average on until every zone's gas u_z is known to +- this (95 %); 0: off
  double average_time_max = 0.5;    // s, the most gas time after the spin-up average_tolerance may take
  std::string field_file;           // a saved gas field (gas_field.h5) to use instead of solving (frozen)
};
enum class RegionKind { annulus, tube, cylinder };
enum class CheckpointWhen { end, none };

// [walls.<name>]: how a wall returns particles (docs/physics.md 2). A preset (`model`) picks the
// normal and tangential laws and the roughness; the other fields are the laws' parameters.
struct WallSpec {
  std::string model = "fixed";   // the preset named in the file (shown in summaries)
  NormalLaw normal = NormalLaw::fixed;
  TangentialLaw tangential = TangentialLaw::fixed;
  bool rough = false;            // Sommerfeld-Huber virtual-wall tilt on top of the laws
  double e_n = 0.9, e_t = 1.0;   // fixed laws
  std::vector<double> en_coeffs, et_coeffs;   // polynomial laws, theta in rad from the wall, c0..c5
  double yield_velocity = -1.0;  // m/s, Thornton-Ning; < 0: from the material keys below
  double youngs_modulus = 70e9, poisson_ratio = 0.24;            // particle (glass)
  double wall_youngs_modulus = 200e9, wall_poisson_ratio = 0.3;  // wall (steel)
  double yield_pressure = 1e9;                                   // Pa, particle yield (limiting contact) pressure
  double power_a = -1.0;         // power law e = min(1, a v^-b); < 0: a = e_n (so e(1 m/s) = e_n)
  double power_b = 0.25;         // plastic scaling, docs/physics.md 2.6, 2.8
  double friction = 0.3;         // Coulomb mu_w (hard-sphere model)
  double tangential_restitution = 0.0;   // Walton's beta0 in [-1, 1]
  double roughness_angle = 0.0;  // deg, std dev of the wall tilt; used when roughness_ra == 0
  double roughness_ra = 0.0, roughness_rq = 0.0, roughness_rsm = 0.0;   // m; when ra > 0 the tilt follows Sommerfeld & Huber
};

// [statistics]: what is accumulated during the run (kernels/run_statistics.hpp defines each).
struct StatisticsSpec {
  bool tracking = true;             // cycle time, residence time per pass, circulation rate (every step)
  bool profiles = true;             // v_z profiles over height and radius, r-z concentration map (every sample)
  int height_bins = 40;             // v_z(z) bins over the tube length, tube and annulus
  int radius_bins = 30;             // v_z(r) bins over the vessel radius
  int radius_bands = 3;             // height bands over the tube length, one v_z(r) profile each
  int concentration_r_bins = 30;    // concentration map: bins over the vessel radius
  int concentration_z_bins = 120;   // and over the vessel height
  int cycle_time_bins = 200;        // cycle-time histogram over [0, cycle_time_max), plus one open bin
  double cycle_time_max = 10.0;     // s
  int residence_time_bins = 100;    // residence-time histogram over [0, residence_time_max), plus one open bin
  double residence_time_max = 1.0;  // s
  double series_interval = 0.01;    // s per row of the time series (src/statistics/zone_series.hpp), from the first step
  double precision = 0.05;          // relative 95 % half-width of the steady means asked for (a warning above it)
};

struct Scene {
  std::string source = "<scene>";   // file name the scene came from, for messages

  // [run]
  std::uint64_t seed = 1;
  double dt = 1e-4;                 // s
  double duration = 1.0;            // s; the run takes ceil(duration/dt) steps unless `steps` > 0
  std::int64_t steps = 0;
  Precision precision = Precision::float64;
  IntegratorKind integrator = IntegratorKind::exponential;
  double warmup = 0.0;              // s of simulated time before statistics are sampled
  double sample_interval = 1e-3;    // s between statistics samples
  std::int64_t sort_interval = 0;   // steps between sorts of the particles by gas-lattice cell (0: never; particle_sort.hpp)
  double rest_speed = 0.01;         // m/s: a wall contact slower than this rests or slides (integrators.hpp)

  // [gas]
  GasKind gas = GasKind::analytic;
  double gas_density = 1.205;       // kg/m^3 (air, 20 C)
  double gas_viscosity = 1.81e-5;   // Pa s
  double spout_velocity = 10.0;     // m/s, plug flow inside the draft tube
  double annulus_velocity = 0.5;    // m/s, plug flow in the annulus (fluidizing air)
  double nozzle_velocity = 30.0;    // m/s, jet through the spout nozzle at the distributor
  double gap_inflow = -1.0;         // m/s radial inflow at the tube's outer radius in the gap; < 0: from continuity
  double fountain_decay = -1.0;     // m, decay length of the jet above the tube; < 0: one tube diameter

  // [lattice]
  LatticeSpec lattice;

  // [geometry]
  SpoutBedParams geometry;
  SdfKind sdf = SdfKind::analytic;  // the wall SDF the push reads: exact, or baked onto a grid
  double sdf_cell = 1e-3;           // m, node spacing of the baked SDF

  // [particles]
  std::int64_t count = 100000;
  double diameter = 1e-3;           // m
  double density = 2500.0;          // kg/m^3
  DragKind drag = DragKind::schiller_naumann;
  double sphericity = 1.0;          // Haider-Levenspiel drag only: surface of the equal-volume sphere / surface
  double gravity = 9.81;            // m/s^2, along -z

  // [forces]: what acts on a particle beyond drag, gravity and the walls (off unless asked for)
  LiftKind lift = LiftKind::none;         // shear lift (kernels/lift_forces.hpp)
  MagnusKind magnus = MagnusKind::none;   // Magnus lift and the gas torque on spin (the same)

  // [injection]
  RegionKind region = RegionKind::annulus;
  double region_z_min = 0.0;        // m; 0 with z_max 0: the lower half of the tube length
  double region_z_max = 0.0;
  double region_r_min = 0.0;        // used by "cylinder"
  double region_r_max = 0.0;
  std::array<double, 3> initial_velocity{0.0, 0.0, 0.0};

  // [walls.<name>] per wall id; [walls.default] fills the ones not named
  std::array<WallSpec, num_walls> walls{};

  // [statistics]
  StatisticsSpec statistics;

  // [output] (not part of the scene's state: may change at a restart)
  std::string output_dir;                // parse_scene always sets it (default_output_dir); "" in a Scene made in code
  double snapshot_interval = 0.0;        // s between HDF5 particle snapshots; 0: none
  std::int64_t snapshot_particles = 0;   // particles per snapshot (the lowest ids); 0: all
  double checkpoint_interval = 0.0;      // s between checkpoints; 0: none on the way
  CheckpointWhen checkpoint = CheckpointWhen::end;   // a checkpoint at the end of the run

  std::int64_t total_steps() const;
};

// Parses and validates a scene; throws SceneError. A top-level `extends = "base.toml"` (relative
// to the file that has it) parses the base first and merges this file's tables on top of it,
// all but the base's output.dir. Every path key (output.dir, lattice.field_file) is stored as
// scene_path() resolves it against the file that sets it; a scene that sets no output.dir gets
// default_output_dir(source_name). parse_scene takes source_name as the file the text is from.
// `settings` are keys set on the command line (`--set KEY=VALUE`, VALUE in TOML: 0.5, "forder",
// [0, 0, 0.1]; a bare word is read as a string), merged over the file's keys last; a path they
// set is relative to the working folder, and a message about them names `--set`.
Scene parse_scene(std::string_view toml_text, const std::string& source_name,
                  const std::vector<std::string>& settings = {});
Scene load_scene(const std::string& path, const std::vector<std::string>& settings = {});

// A path as the scene file `file` means it: a relative one is relative to the file's folder, an
// absolute one is itself. The result is lexically normal (no "a/../", no trailing '/'), not
// canonical, so that messages show it as the user wrote it. With file = "" (the command line), a
// relative path stays relative to the working folder.
std::string scene_path(const std::string& file, const std::string& path);

// The output folder of a scene that names none: spoutflow-out/<its file name without .toml>,
// relative to the working folder (a default comes from no file, so from no file's folder).
std::string default_output_dir(const std::string& scene_file);

// Re-checks the cross-key constraints (after command-line overrides, for instance); throws SceneError.
void validate_scene(const Scene& s);
// Just those of them that say which drag law, gas, SDF and integrator the run dispatch builds
// together: its guard against running a combination it does not build as another one.
void require_built_physics(const Scene& s);

// Every key that changes what a run computes, one `table.key = value` line each, reals exact:
// all keys but those a restart may change (restart_changeable_keys). A checkpoint stores it to
// refuse a restart under another scene.
std::string scene_state_text(const Scene& s);

// The keys a restart may change, as text for messages and help: "run.duration, run.steps, ...
// and [output]". The list itself is in scene.cpp (restart_changeable), and only there.
std::string restart_changeable_keys();

// One scene key as `spoutflow keys` documents it (src/scene/scene_keys.cpp formats them): built from the
// schema the loader checks files against, the default read from a default-constructed Scene.
struct SceneKeyDoc {
  std::string table;          // dotted TOML table: "run", "walls.vessel"
  std::string key;
  std::string type;           // "number", "integer", "choice", "string", "3 numbers", "1 to 6 numbers"
  std::string unit;           // "" when dimensionless
  std::string range;          // what is allowed, as the range messages say it
  std::string default_value;  // what a scene without the key gets; "unset" where unset means "derived"
  std::string meaning;        // one line
};
std::vector<SceneKeyDoc> scene_key_docs();

const char* to_string(Precision);
const char* to_string(IntegratorKind);
const char* to_string(DragKind);
const char* to_string(GasKind);
const char* to_string(LiftKind);
const char* to_string(MagnusKind);
const char* to_string(Coupling);
const char* to_string(BounceBack);
const char* to_string(CollisionKind);
const char* to_string(GasInterpolation);
const char* to_string(SdfKind);
const char* to_string(RegionKind);
const char* to_string(CheckpointWhen);
const char* to_string(NormalLaw);
const char* to_string(TangentialLaw);

// The wall-model presets `model` accepts, in the order messages list them.
std::vector<std::string> wall_model_presets();

// Applies a preset (normal and tangential laws, roughness) to every wall and keeps every
// parameter. Throws SceneError, leaving s unchanged, for an unknown preset (the message names
// the allowed ones) or when a wall lacks a parameter the preset needs (the message names it).
void set_wall_model(Scene& s, const std::string& preset);

}  // namespace spoutflow
