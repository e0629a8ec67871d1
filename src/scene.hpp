// scene.hpp: a scene as the engine uses it (SI units, validated), and the TOML loader that
// builds one. Every key of a scene file is checked for type and range; unknown keys are errors.
#pragma once
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "spout_bed.hpp"

namespace spoutflow {

// Any problem with a scene: the message names file:line:col, the key, the value and what is allowed.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Precision { float32, float64 };
enum class IntegratorKind { exponential, euler };
enum class DragKind { schiller_naumann, stokes, none };
enum class GasKind { analytic, quiescent };
enum class RegionKind { annulus, tube, cylinder };

struct WallSpec {
  // model "fixed": v'_n = -e_n v_n, v'_t = e_t v_t (PHYSICS.md 2.1)
  double e_n = 0.9;
  double e_t = 1.0;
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

  // [gas]
  GasKind gas = GasKind::analytic;
  double gas_density = 1.205;       // kg/m^3 (air, 20 C)
  double gas_viscosity = 1.81e-5;   // Pa s
  double spout_velocity = 10.0;     // m/s, plug flow inside the draft tube
  double annulus_velocity = 0.5;    // m/s, plug flow in the annulus (fluidizing air)
  double nozzle_velocity = 30.0;    // m/s, jet through the spout nozzle at the distributor
  double gap_inflow = -1.0;         // m/s radial inflow at the tube's outer radius in the gap; < 0: from continuity
  double fountain_decay = -1.0;     // m, decay length of the jet above the tube; < 0: one tube diameter

  // [geometry]
  SpoutBedParams geometry;

  // [particles]
  std::int64_t count = 100000;
  double diameter = 1e-3;           // m
  double density = 2500.0;          // kg/m^3
  DragKind drag = DragKind::schiller_naumann;
  double gravity = 9.81;            // m/s^2, along -z

  // [injection]
  RegionKind region = RegionKind::annulus;
  double region_z_min = 0.0;        // m; 0 with z_max 0: the lower half of the tube length
  double region_z_max = 0.0;
  double region_r_min = 0.0;        // used by "cylinder"
  double region_r_max = 0.0;
  std::array<double, 3> initial_velocity{0.0, 0.0, 0.0};

  // [walls.<name>] per wall id; [walls.default] fills the ones not named
  std::array<WallSpec, num_walls> walls{};

  // [output]
  std::string output_dir = "spoutflow-out";

  std::int64_t total_steps() const;
};

// Parses and validates a scene; throws SceneError.
Scene parse_scene(std::string_view toml_text, const std::string& source_name);
Scene load_scene(const std::string& path);

// Re-checks the cross-key constraints (after command-line overrides, for instance); throws SceneError.
void validate_scene(const Scene& s);

const char* to_string(Precision);
const char* to_string(IntegratorKind);
const char* to_string(DragKind);
const char* to_string(GasKind);
const char* to_string(RegionKind);

}  // namespace spoutflow
