// scene.cpp: the scene file format. This file owns the schema (every table and key: its type,
// allowed range, unit, one line of meaning, and the Scene field it fills), the TOML loader that
// applies it, the rules that tie keys together, and the schema as `spoutflow keys` documents it
// (scene_key_docs: the same Keys, so the documentation cannot list a range the loader does not use). parse_scene and validate_scene run the same checks, so a value
// set on the command line is judged exactly as the same value in a file would be.
//
// Every message reads "FILE:LINE:COL: KEY = VALUE: what is allowed". It has no LINE:COL when
// no position is known: in validate_scene, or when every key a rule involves kept its default.
// FILE is the file the key is in: with `extends`, that may be a base file of the one loaded.
#include "scene.hpp"
#include "scene_settings.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace spoutflow {

std::int64_t Scene::total_steps() const {
  if (steps > 0) return steps;
  // The tolerance keeps duration = k * dt (inexact in binary) from rounding up to k + 1 steps.
  const double n = std::ceil(duration / dt - 1e-9);
  // Callers may ask before validation (dt = 0 from an override): stay defined.
  if (!(n >= 1.0)) return 1;
  if (n >= 9.2e18) return std::numeric_limits<std::int64_t>::max();
  return static_cast<std::int64_t>(n);
}

std::string scene_path(const std::string& file, const std::string& path) {
  std::filesystem::path p = (std::filesystem::path(file).parent_path() / path).lexically_normal();
  // "out/" is the folder "out": without the separator, names joined to it get a single '/'.
  if (p.has_relative_path() && p.filename().empty()) p = p.parent_path();
  return p.string();
}

std::string default_output_dir(const std::string& scene_file) {
  const std::string stem = std::filesystem::path(scene_file).stem().string();
  return stem.empty() ? "spoutflow-out" : "spoutflow-out/" + stem;
}

const char* to_string(Precision p) {
  switch (p) {
    case Precision::float32: return "float";
    case Precision::float64: return "double";
  }
  return "?";
}
const char* to_string(IntegratorKind k) {
  switch (k) {
    case IntegratorKind::exponential: return "exponential";
    case IntegratorKind::euler: return "euler";
    case IntegratorKind::exponential_midpoint: return "exponential-midpoint";
  }
  return "?";
}
const char* to_string(DragKind k) {
  switch (k) {
    case DragKind::schiller_naumann: return "schiller-naumann";
    case DragKind::stokes: return "stokes";
    case DragKind::none: return "none";
    case DragKind::morsi_alexander: return "morsi-alexander";
    case DragKind::sphere: return "sphere";
    case DragKind::haider_levenspiel: return "haider-levenspiel";
  }
  return "?";
}
const char* to_string(GasKind k) {
  switch (k) {
    case GasKind::analytic: return "analytic";
    case GasKind::quiescent: return "quiescent";
    case GasKind::lattice: return "lattice";
  }
  return "?";
}
const char* to_string(LiftKind k) {
  switch (k) {
    case LiftKind::none: return "none";
    case LiftKind::saffman_mei: return "saffman-mei";
  }
  return "?";
}
const char* to_string(MagnusKind k) {
  switch (k) {
    case MagnusKind::none: return "none";
    case MagnusKind::oesterle_bui_dinh: return "oesterle-bui-dinh";
  }
  return "?";
}
const char* to_string(Coupling k) {
  switch (k) {
    case Coupling::frozen: return "frozen";
    case Coupling::transient: return "transient";
    case Coupling::two_way: return "two-way";
  }
  return "?";
}
const char* to_string(BounceBack k) {
  switch (k) {
    case BounceBack::interpolated: return "interpolated";
    case BounceBack::simple: return "simple";
  }
  return "?";
}
const char* to_string(CollisionKind k) {
  switch (k) {
    case CollisionKind::trt: return "trt";
    case CollisionKind::regularized: return "regularized";
  }
  return "?";
}
const char* to_string(GasInterpolation k) {
  switch (k) {
    case GasInterpolation::trilinear: return "trilinear";
    case GasInterpolation::nearest: return "nearest";
  }
  return "?";
}
const char* to_string(SdfKind k) {
  switch (k) {
    case SdfKind::analytic: return "analytic";
    case SdfKind::baked: return "baked";
  }
  return "?";
}
const char* to_string(CheckpointWhen k) {
  switch (k) {
    case CheckpointWhen::end: return "end";
    case CheckpointWhen::none: return "none";
  }
  return "?";
}
const char* to_string(RegionKind k) {
  switch (k) {
    case RegionKind::annulus: return "annulus";
    case RegionKind::tube: return "tube";
    case RegionKind::cylinder: return "cylinder";
  }
  return "?";
}
const char* to_string(NormalLaw k) {
  switch (k) {
    case NormalLaw::fixed: return "fixed";
    case NormalLaw::grant_tabakoff: return "grant-tabakoff";
    case NormalLaw::forder: return "forder";
    case NormalLaw::polynomial: return "polynomial";
    case NormalLaw::thornton_ning: return "thornton-ning";
    case NormalLaw::power_law: return "power-law";
  }
  return "?";
}
const char* to_string(TangentialLaw k) {
  switch (k) {
    case TangentialLaw::fixed: return "fixed";
    case TangentialLaw::grant_tabakoff: return "grant-tabakoff";
    case TangentialLaw::forder: return "forder";
    case TangentialLaw::polynomial: return "polynomial";
    case TangentialLaw::friction: return "friction";
  }
  return "?";
}

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// Wall-model presets: what `model` in [walls.NAME] stands for

struct Preset {
  const char* name;
  NormalLaw normal;
  TangentialLaw tangential;
  bool rough;
};

constexpr Preset presets[] = {
    {"fixed", NormalLaw::fixed, TangentialLaw::fixed, false},                           // docs/physics.md 2.1
    {"grant-tabakoff", NormalLaw::grant_tabakoff, TangentialLaw::grant_tabakoff, false},  // 2.2
    {"forder", NormalLaw::forder, TangentialLaw::forder, false},                        // 2.3
    {"polynomial", NormalLaw::polynomial, TangentialLaw::polynomial, false},            // user coefficients
    {"thornton-ning", NormalLaw::thornton_ning, TangentialLaw::fixed, false},           // 2.6
    {"power-law", NormalLaw::power_law, TangentialLaw::fixed, false},                   // 2.8
    {"hard-sphere", NormalLaw::fixed, TangentialLaw::friction, false},                  // 2.4
    {"sommerfeld-huber", NormalLaw::fixed, TangentialLaw::friction, true},              // 2.5
};

const Preset* find_preset(std::string_view name) {
  for (const Preset& p : presets)
    if (name == p.name) return &p;
  return nullptr;
}

void apply(const Preset& p, WallSpec& w) {
  w.model = p.name;
  w.normal = p.normal;
  w.tangential = p.tangential;
  w.rough = p.rough;
}

// ---------------------------------------------------------------------------------------------
// Values and how messages print them

using Vec3d = std::array<double, 3>;
using Reals = std::vector<double>;
// One key's value, read from a file or from a Scene. Choices travel as their TOML spelling.
using Value = std::variant<double, std::int64_t, std::string, Vec3d, Reals>;

std::string number(double v, int digits = 6) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string in_quotes(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// digits: significant digits of reals (17 round-trips a double exactly)
std::string show(const Value& v, int digits = 6) {
  struct Printer {
    int digits;
    std::string operator()(double x) const { return number(x, digits); }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(const std::string& s) const { return in_quotes(s); }
    std::string operator()(const Vec3d& a) const {
      return "[" + number(a[0], digits) + ", " + number(a[1], digits) + ", " + number(a[2], digits) + "]";
    }
    std::string operator()(const Reals& a) const {
      std::string out = "[";
      for (std::size_t i = 0; i < a.size(); ++i) out += (i ? ", " : "") + number(a[i], digits);
      return out + "]";
    }
  };
  return std::visit(Printer{digits}, v);
}

// What the file said, whatever its type, for messages about values of the wrong type.
std::string show(const toml::node& n) {
  if (const auto* s = n.as_string()) return in_quotes(s->get());
  if (const auto* i = n.as_integer()) return std::to_string(i->get());
  if (const auto* f = n.as_floating_point()) return number(f->get());
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* a = n.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i) out += (i ? ", " : "") + show(*a->get(i));
    return out + "]";
  }
  if (const auto* t = n.as_table()) {
    std::string out = "{";
    for (auto&& [k, v] : *t) out += (out.size() > 1 ? ", " : "") + std::string(k.str()) + " = " + show(v);
    return out + "}";
  }
  std::ostringstream os;  // dates and times: toml++ spells them as TOML does
  if (const auto* d = n.as_date()) os << d->get();
  if (const auto* t = n.as_time()) os << t->get();
  if (const auto* dt = n.as_date_time()) os << dt->get();
  return os.str();
}

// ---------------------------------------------------------------------------------------------
// Allowed ranges

struct Limits {
  double lo = -inf, hi = inf;
  bool lo_open = false, hi_open = false;

  Limits upto(double h) const {
    Limits l = *this;
    l.hi = h;
    return l;
  }
  bool admits(double v) const {
    return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
};
Limits at_least(double lo) { return {lo, inf, false, false}; }
Limits above(double lo) { return {lo, inf, true, false}; }
Limits between(double lo, double hi) { return {lo, hi, false, false}; }

// ">= 1e-09 and <= 1"; integer bounds print in full (4294967295, not 4.29497e+09).
std::string describe(const Limits& l, bool integral) {
  auto bound = [integral](double v) { return integral ? std::to_string(static_cast<long long>(v)) : number(v); };
  std::string out;
  if (l.lo > -inf) out += (l.lo_open ? "> " : ">= ") + bound(l.lo);
  if (l.hi < inf) out += std::string(out.empty() ? "" : " and ") + (l.hi_open ? "< " : "<= ") + bound(l.hi);
  return out;
}

// ---------------------------------------------------------------------------------------------
// The schema: one Key per scene-file key, grouped in Sections (one per TOML table)

enum class Kind { real, integer, choice, text, vec3, reals };

struct Key {
  std::string name;                  // inside its table
  Kind kind = Kind::real;
  Limits limits;                     // real, integer, and each vec3 or reals element
  std::string unit;                  // "" when dimensionless
  std::vector<std::string> choices;  // choice
  std::size_t max_items = 0;         // reals: 1 to max_items numbers
  std::optional<Value> unset;        // a stored value meaning "absent: derive it"; never valid in a file
  std::vector<std::string> also_sets;  // other keys of its table that storing it sets (a wall's model)
  bool takes_bool = false;           // an "off"/"on" choice: TOML false/true stand for them too
  bool is_path = false;              // a file or folder, stored resolved against the file that sets it
  std::string meaning;               // one line for `spoutflow keys` (docs/scene-keys.md is its output)
  std::function<void(Scene&, const Value&)> store;
  std::function<Value(const Scene&)> load;  // empty when nothing of it stays in the Scene to re-check
  // What `spoutflow keys` shows as the default when load is empty ([walls.default]: the first wall's).
  std::function<Value(const Scene&)> shown;

  // The schema below reads key(...).means("..."): the meaning sits beside the range it explains.
  Key means(std::string text) && {
    meaning = std::move(text);
    return std::move(*this);
  }
};

struct Section {
  std::string name;  // dotted table path: "run", "walls.vessel"
  std::vector<Key> keys;

  const Key* find(std::string_view key) const {
    for (const Key& k : keys)
      if (k.name == key) return &k;
    return nullptr;
  }
};

// A Scene field as a generic lambda, so one accessor serves both storing (Scene&) and
// re-checking (const Scene&).
#define SCENE_FIELD(member) [](auto& s) -> auto& { return s.member; }

Key make_key(Kind kind, const char* name, Limits limits, const char* unit) {
  Key k;
  k.name = name;
  k.kind = kind;
  k.limits = limits;
  k.unit = unit;
  return k;
}

template <class Field>
Key real(const char* name, Limits limits, const char* unit, Field field) {
  Key k = make_key(Kind::real, name, limits, unit);
  k.store = [field](Scene& s, const Value& v) { field(s) = std::get<double>(v); };
  k.load = [field](const Scene& s) { return Value(double(field(s))); };
  return k;
}

template <class Field>
Key integer(const char* name, Limits limits, Field field) {
  Key k = make_key(Kind::integer, name, limits, "");
  k.store = [field](Scene& s, const Value& v) {
    auto& f = field(s);
    f = static_cast<std::decay_t<decltype(f)>>(std::get<std::int64_t>(v));
  };
  k.load = [field](const Scene& s) {
    const auto f = field(s);
    // An unsigned field (the seed) above INT64_MAX is still >= 0: clamping keeps the check exact.
    if constexpr (std::is_unsigned_v<decltype(f)>) {
      constexpr auto top = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
      return Value(static_cast<std::int64_t>(std::min<std::uint64_t>(f, top)));
    } else {
      return Value(static_cast<std::int64_t>(f));
    }
  };
  return k;
}

// The TOML spellings are to_string()'s, so the file format and messages cannot drift apart.
template <class Enum, class Field>
Key choice(const char* name, std::initializer_list<Enum> all, Field field) {
  Key k = make_key(Kind::choice, name, {}, "");
  const std::vector<Enum> values(all);
  for (const Enum e : values) k.choices.push_back(to_string(e));
  k.store = [values, names = k.choices, field](Scene& s, const Value& v) {
    const auto it = std::find(names.begin(), names.end(), std::get<std::string>(v));
    field(s) = values[static_cast<std::size_t>(it - names.begin())];
  };
  k.load = [values, names = k.choices, field](const Scene& s) {
    const auto it = std::find(values.begin(), values.end(), field(s));
    return Value(it == values.end() ? std::string("<invalid>") : names[static_cast<std::size_t>(it - values.begin())]);
  };
  return k;
}

template <class Field>
Key text(const char* name, Field field) {
  Key k = make_key(Kind::text, name, {}, "");
  k.store = [field](Scene& s, const Value& v) { field(s) = std::get<std::string>(v); };
  k.load = [field](const Scene& s) { return Value(std::string(field(s))); };
  return k;
}

// A file or folder. The loader stores it as scene_path() resolves it against the file that sets
// it, so the Scene holds a path that means the same file from any working folder.
template <class Field>
Key path(const char* name, Field field) {
  Key k = text(name, field);
  k.is_path = true;
  return k;
}

template <class Field>
Key vec3(const char* name, Limits each, const char* unit, Field field) {
  Key k = make_key(Kind::vec3, name, each, unit);
  k.store = [field](Scene& s, const Value& v) { field(s) = std::get<Vec3d>(v); };
  k.load = [field](const Scene& s) { return Value(Vec3d(field(s))); };
  return k;
}

// 1 to max_items numbers, each within `each`; the empty array stands for "absent".
template <class Field>
Key reals(const char* name, std::size_t max_items, Limits each, const char* unit, Field field) {
  Key k = make_key(Kind::reals, name, each, unit);
  k.max_items = max_items;
  k.unset = Value(Reals{});
  k.store = [field](Scene& s, const Value& v) { field(s) = std::get<Reals>(v); };
  k.load = [field](const Scene& s) { return Value(Reals(field(s))); };
  return k;
}

// A bool spelled as a choice of two words; an "off"/"on" one takes TOML booleans too (a
// roughness = "none"/"sommerfeld-huber" does not: true would not say which roughness).
template <class Field>
Key flag(const char* name, const char* off, const char* on, Field field) {
  Key k = make_key(Kind::choice, name, {}, "");
  k.choices = {off, on};
  k.takes_bool = std::string_view(off) == "off" && std::string_view(on) == "on";
  k.store = [on = std::string(on), field](Scene& s, const Value& v) { field(s) = std::get<std::string>(v) == on; };
  k.load = [off, on, field](const Scene& s) { return Value(std::string(field(s) ? on : off)); };
  return k;
}

Key absent_means(Value unset, Key k) {
  k.unset = std::move(unset);
  return k;
}

// A key of [walls.<name>] for wall id `wall`: make(wall_of) builds it, where wall_of(scene) is
// that wall's WallSpec. [walls.default] (wall < 0) stores into every wall and keeps nothing of
// its own: the walls it filled are re-checked instead.
template <class Make>
Key wall_key(int wall, Make make) {
  auto wall_of = [](int w) { return [w](auto& s) -> auto& { return s.walls[static_cast<std::size_t>(w)]; }; };
  if (wall >= 0) return make(wall_of(wall));
  Key k = make(wall_of(0));
  std::vector<std::function<void(Scene&, const Value&)>> stores;
  for (int w = 0; w < num_walls; ++w) stores.push_back(make(wall_of(w)).store);
  k.store = [stores](Scene& s, const Value& v) {
    for (const auto& store : stores) store(s, v);
  };
  k.shown = std::move(k.load);   // every wall starts from the same WallSpec: the first one's is the default
  k.load = nullptr;
  return k;
}

// `model`: a preset sets the laws and the roughness (the loader reads it before the other keys
// of its table, so that an explicit `normal`, `tangential` or `roughness` there wins).
template <class WallOf>
Key preset_key(WallOf wall_of) {
  Key k = make_key(Kind::choice, "model", {}, "");
  for (const Preset& p : presets) k.choices.push_back(p.name);
  k.also_sets = {"normal", "tangential", "roughness"};
  k.store = [wall_of](Scene& s, const Value& v) { apply(*find_preset(std::get<std::string>(v)), wall_of(s)); };
  k.load = [wall_of](const Scene& s) { return Value(std::string(wall_of(s).model)); };
  return k;
}

// [walls.<name>]; wall < 0 is [walls.default]. docs/physics.md 2 describes the laws.
Section wall_section(int wall) {
  std::vector<Key> keys;
#define WALL_KEY(...) keys.push_back(wall_key(wall, [&](auto wall_of) { return __VA_ARGS__; }))
#define WALL_FIELD(member) [wall_of](auto& s) -> auto& { return wall_of(s).member; }
  const Limits coefficient = between(0.0, 1.0), modulus = between(1e6, 1e13), poisson = between(0.0, 0.5);
  const Limits roughness = between(0.0, 1e-2);
  WALL_KEY(preset_key(wall_of).means(
      "preset of the normal and tangential laws and the roughness (docs/physics.md 2; README table)"));
  WALL_KEY(choice("normal",
                  {NormalLaw::fixed, NormalLaw::grant_tabakoff, NormalLaw::forder, NormalLaw::polynomial,
                   NormalLaw::thornton_ning, NormalLaw::power_law},
                  WALL_FIELD(normal))
               .means("normal restitution law; set here it overrides the model's"));
  WALL_KEY(choice("tangential",
                  {TangentialLaw::fixed, TangentialLaw::grant_tabakoff, TangentialLaw::forder,
                   TangentialLaw::polynomial, TangentialLaw::friction},
                  WALL_FIELD(tangential))
               .means("tangential law; set here it overrides the model's"));
  WALL_KEY(flag("roughness", "none", "sommerfeld-huber", WALL_FIELD(rough))
               .means("virtual-wall roughness: a random wall tilt per impact on top of the laws (docs/physics.md 2.5)"));
  WALL_KEY(real("e_n", coefficient, "", WALL_FIELD(e_n))
               .means("normal restitution coefficient of the fixed law (and power_a when that is unset)"));
  WALL_KEY(real("e_t", coefficient, "", WALL_FIELD(e_t)).means("tangential restitution coefficient of the fixed law"));
  WALL_KEY(reals("en_coeffs", max_poly, {}, "", WALL_FIELD(en_coeffs))
               .means("polynomial normal law: c0, c1, ... of e_n(theta) = sum c_k theta^k, theta in rad from the wall"));
  WALL_KEY(reals("et_coeffs", max_poly, {}, "", WALL_FIELD(et_coeffs))
               .means("polynomial tangential law: c0, c1, ... of e_t(theta), as en_coeffs"));
  WALL_KEY(absent_means(-1.0, real("yield_velocity", above(0.0).upto(100.0), "m/s", WALL_FIELD(yield_velocity))
                                  .means("Thornton-Ning: normal speed at which yield begins; unset: from the "
                                         "moduli, Poisson ratios and yield_pressure")));
  WALL_KEY(real("youngs_modulus", modulus, "Pa", WALL_FIELD(youngs_modulus)).means("particle Young's modulus (Thornton-Ning)"));
  WALL_KEY(real("poisson_ratio", poisson, "", WALL_FIELD(poisson_ratio)).means("particle Poisson ratio (Thornton-Ning)"));
  WALL_KEY(real("wall_youngs_modulus", modulus, "Pa", WALL_FIELD(wall_youngs_modulus)).means("wall Young's modulus (Thornton-Ning)"));
  WALL_KEY(real("wall_poisson_ratio", poisson, "", WALL_FIELD(wall_poisson_ratio)).means("wall Poisson ratio (Thornton-Ning)"));
  WALL_KEY(real("yield_pressure", between(1e5, 1e11), "Pa", WALL_FIELD(yield_pressure))
               .means("particle yield (limiting contact) pressure (Thornton-Ning)"));
  WALL_KEY(absent_means(-1.0, real("power_a", above(0.0).upto(10.0), "", WALL_FIELD(power_a))
                                  .means("power law e_n = min(1, a v^-b), v in m/s: a; unset: e_n (so e_n(1 m/s) = e_n)")));
  WALL_KEY(real("power_b", between(0.0, 2.0), "", WALL_FIELD(power_b)).means("power law: the exponent b (docs/physics.md 2.8)"));
  WALL_KEY(real("friction", between(0.0, 2.0), "", WALL_FIELD(friction))
               .means("Coulomb coefficient mu_w of the friction tangential law, and of sustained (sliding) contact "
                      "on walls with that law"));
  WALL_KEY(real("tangential_restitution", between(-1.0, 1.0), "", WALL_FIELD(tangential_restitution))
               .means("Walton's beta0 of the friction law: tangential restitution of sticking impacts"));
  WALL_KEY(real("roughness_angle", between(0.0, 45.0), "deg", WALL_FIELD(roughness_angle))
               .means("rough wall: standard deviation of the wall tilt, used when roughness_ra = 0"));
  WALL_KEY(real("roughness_ra", roughness, "m", WALL_FIELD(roughness_ra))
               .means("rough wall: mean roughness Ra; > 0: the tilt follows Sommerfeld & Huber from ra, rq and rsm"));
  WALL_KEY(real("roughness_rq", roughness, "m", WALL_FIELD(roughness_rq)).means("rough wall: rms roughness Rq"));
  WALL_KEY(real("roughness_rsm", roughness, "m", WALL_FIELD(roughness_rsm))
               .means("rough wall: mean spacing Rsm of the profile's elements"));
#undef WALL_FIELD
#undef WALL_KEY
  return {"walls." + std::string(wall < 0 ? "default" : wall_name(wall)), std::move(keys)};
}

const std::vector<Section>& schema() {
  static const std::vector<Section> sections = [] {
    std::vector<Section> out = {
        {"run",
         {
             integer("seed", at_least(0), SCENE_FIELD(seed))
                 .means("random seed: injection positions and rough-wall tilts (the same seed gives the same particles on any thread count)"),
             real("dt", between(1e-9, 1.0), "s", SCENE_FIELD(dt)).means("particle time step"),
             real("duration", above(0.0).upto(1e6), "s", SCENE_FIELD(duration))
                 .means("simulated time: ceil(duration / dt) steps, unless steps > 0 (--time)"),
             integer("steps", at_least(0), SCENE_FIELD(steps)).means("number of time steps; 0: from duration (--steps)"),
             choice("precision", {Precision::float32, Precision::float64}, SCENE_FIELD(precision))
                 .means("floating-point type of the particle (and lattice) arrays (--precision)"),
             choice("integrator", {IntegratorKind::exponential, IntegratorKind::exponential_midpoint, IntegratorKind::euler},
                    SCENE_FIELD(integrator))
                 .means("particle integrator over a step (docs/physics.md 4.2 to 4.4)"),
             real("warmup", at_least(0.0), "s", SCENE_FIELD(warmup))
                 .means("simulated time before statistics are sampled; must be < the run's simulated time (--warmup)"),
             real("sample_interval", above(0.0), "s", SCENE_FIELD(sample_interval))
                 .means("time between statistics samples; must be >= dt"),
             integer("sort_interval", between(0.0, 1e9), SCENE_FIELD(sort_interval))
                 .means("steps between sorts of the particles by gas-lattice cell (cache locality, no change in results); 0: never"),
             real("rest_speed", above(0.0).upto(1.0), "m/s", SCENE_FIELD(rest_speed))
                 .means("a wall contact slower than this against a force into the wall rests or slides instead of bouncing; under a force above 1 g (a fast slide on a curved wall) the speed of the same hop height, rest_speed^2/(2 g)"),
         }},
        {"gas",
         {
             choice("model", {GasKind::analytic, GasKind::lattice, GasKind::quiescent}, SCENE_FIELD(gas))
                 .means("gas field: analytic plug flows, the lattice Boltzmann solution ([lattice]), or quiescent (still gas)"),
             real("density", above(0.0).upto(1e3), "kg/m^3", SCENE_FIELD(gas_density)).means("gas density"),
             real("viscosity", above(0.0).upto(1.0), "Pa s", SCENE_FIELD(gas_viscosity)).means("gas dynamic viscosity"),
             real("spout_velocity", between(0.0, 200.0), "m/s", SCENE_FIELD(spout_velocity))
                 .means("analytic gas: plug-flow velocity in the draft tube (the lattice computes its own)"),
             real("annulus_velocity", between(-50.0, 50.0), "m/s", SCENE_FIELD(annulus_velocity))
                 .means("fluidizing air: plug flow in the annulus (analytic), the distributor's inlet velocity (lattice)"),
             real("nozzle_velocity", between(0.0, 500.0), "m/s", SCENE_FIELD(nozzle_velocity))
                 .means("jet velocity through the spout nozzle in the distributor"),
             absent_means(-1.0, real("gap_inflow", at_least(0.0), "m/s", SCENE_FIELD(gap_inflow))
                                    .means("analytic gas: radial inflow at the tube's outer radius in the gap; unset: from continuity")),
             absent_means(-1.0, real("fountain_decay", above(0.0), "m", SCENE_FIELD(fountain_decay))
                                    .means("analytic gas: decay length of the jet above the tube; unset: one tube diameter")),
         }},
        {"lattice",
         {
             integer("cells_across", between(4.0, double(max_cells_across)), SCENE_FIELD(lattice.cells_across))
                 .means("lattice cells across the vessel diameter: dx = geometry.vessel_diameter / cells_across"),
             real("mach_limit", above(0.0).upto(0.3), "", SCENE_FIELD(lattice.mach_limit))
                 .means("largest inlet velocity in lattice units, u dt / dx; sets the lattice time step (a lattice "
                        "velocity: the Mach number is this / c_s, 1.73 times it)"),
             real("smagorinsky", between(0.0, 0.5), "", SCENE_FIELD(lattice.smagorinsky))
                 .means("C_s of the Smagorinsky subgrid model; 0: none, which needs tau - 1/2 >= 0.005 (a very fine lattice); "
                        "0.18: stable on the spout jet at 24-40 cells with trt, 24-48 with regularized (perf/RESULTS.md 12a)"),
             choice("collision", {CollisionKind::trt, CollisionKind::regularized}, SCENE_FIELD(lattice.collision))
                 .means("lattice collision operator: TRT, or recursive-regularised (ghost moments reset each step: stable "
                        "on the flagship's jet at 48 cells and with a smaller smagorinsky than TRT, not everywhere; "
                        "docs/physics.md 5.3a)"),
             flag("stability_refusals", "off", "on", SCENE_FIELD(lattice.stability_refusals))
                 .means("on: refuse a subgrid-held jet lattice in the region the measured stability map found unstable "
                        "(trt with smagorinsky <= 0.1, or beyond 8 cells across the nozzle, at mach_limit >= 0.08; "
                        "regularized below 0.05; perf/RESULTS.md 12); off: run it anyway, the field check stops it if "
                        "it blows up (for measuring the map)"),
             choice("bounce_back", {BounceBack::interpolated, BounceBack::simple}, SCENE_FIELD(lattice.bounce_back))
                 .means("lattice walls: interpolated bounce-back at the SDF's wall distance, or simple (halfway) (docs/physics.md 5.7)"),
             choice("interpolation", {GasInterpolation::trilinear, GasInterpolation::nearest},
                    SCENE_FIELD(lattice.interpolation))
                 .means("how a particle reads the gas velocity from the lattice"),
             choice("coupling", {Coupling::frozen, Coupling::transient, Coupling::two_way}, SCENE_FIELD(lattice.coupling))
                 .means("frozen: the time-averaged spun-up field; transient: the gas advances with the particles; "
                        "two-way: and feels their drag (docs/physics.md 5.10)"),
             real("spinup_time", between(0.0, 100.0), "s", SCENE_FIELD(lattice.spinup_time))
                 .means("gas time solved before the particles move"),
             real("steady_tolerance", between(0.0, 1.0), "", SCENE_FIELD(lattice.steady_tolerance))
                 .means("the spin-up stops early when max|du| / max|u| over a check falls below this"),
             real("average_time", between(0.0, 100.0), "s", SCENE_FIELD(lattice.average_time))
                 .means("frozen coupling: time over which the field is averaged after the spin-up (the shortest window "
                        "when average_tolerance is set)"),
             real("average_tolerance", between(0.0, 10.0), "m/s", SCENE_FIELD(lattice.average_tolerance))
                 .means("frozen coupling: the window grows by average_time / 4 until every zone's gas u_z is known "
                        "to +- this (95 % batch-means half-width and drift, docs/physics.md 5.10a) at two checks in a "
                        "row, and starts again while it drifts by more; 0: the window is average_time"),
             real("average_time_max", between(0.0, 100.0), "s", SCENE_FIELD(lattice.average_time_max))
                 .means("frozen coupling: the most gas time after the spin-up that average_tolerance may take, windows "
                        "given up included (the run goes on, and says so, when the tolerance is not met by then)"),
             absent_means(std::string(), path("field_file", SCENE_FIELD(lattice.field_file)))
                 .means("a saved gas field (an earlier run's gas_field.h5; relative to the folder of the file that sets "
                        "it) used instead of the spin-up, frozen only; unset: solve"),
         }},
        {"geometry",
         {
             choice("sdf", {SdfKind::analytic, SdfKind::baked}, SCENE_FIELD(sdf))
                 .means("the wall distance the push reads: analytic (exact) or baked onto a grid of sdf_cell (trilinear)"),
             real("sdf_cell", between(1e-5, 0.1), "m", SCENE_FIELD(sdf_cell)).means("node spacing of the baked SDF"),
             real("vessel_diameter", above(0.0), "m", SCENE_FIELD(geometry.vessel_diameter)).means("inner diameter of the vessel"),
             real("vessel_height", above(0.0), "m", SCENE_FIELD(geometry.vessel_height))
                 .means("height of the vessel, distributor (z = 0) to lid"),
             real("cone_bottom_diameter", at_least(0.0), "m", SCENE_FIELD(geometry.cone_bottom_diameter))
                 .means("diameter of a conical bottom at the distributor; 0 (with cone_height 0): no cone"),
             real("cone_height", at_least(0.0), "m", SCENE_FIELD(geometry.cone_height))
                 .means("height over which the cone widens to vessel_diameter"),
             real("tube_inner_diameter", above(0.0), "m", SCENE_FIELD(geometry.tube_inner_diameter))
                 .means("inner diameter of the draft tube"),
             real("tube_wall_thickness", above(0.0), "m", SCENE_FIELD(geometry.tube_wall_thickness))
                 .means("wall thickness of the draft tube"),
             real("tube_length", above(0.0), "m", SCENE_FIELD(geometry.tube_length)).means("length of the draft tube"),
             real("tube_gap", above(0.0), "m", SCENE_FIELD(geometry.tube_gap))
                 .means("gap between the distributor and the tube's bottom rim"),
             real("nozzle_diameter", above(0.0), "m", SCENE_FIELD(geometry.nozzle_diameter))
                 .means("diameter of the spout nozzle in the distributor, on the axis"),
         }},
        {"particles",
         {
             integer("count", between(1.0, 4294967295.0), SCENE_FIELD(count)).means("number of particles (--particles)"),
             real("diameter", between(1e-7, 0.05), "m", SCENE_FIELD(diameter)).means("particle diameter"),
             real("density", above(0.0).upto(3e4), "kg/m^3", SCENE_FIELD(density)).means("particle density"),
             choice("drag",
                    {DragKind::schiller_naumann, DragKind::morsi_alexander, DragKind::sphere, DragKind::haider_levenspiel,
                     DragKind::stokes, DragKind::none},
                    SCENE_FIELD(drag))
                 .means("drag law (docs/physics.md 3): schiller-naumann, morsi-alexander (Fluent's default), sphere "
                        "(OpenFOAM's sphereDrag), haider-levenspiel (non-spherical: sphericity); stokes and none on the "
                        "analytic gas only"),
             real("sphericity", between(0.026, 1.0), "", SCENE_FIELD(sphericity))
                 .means("drag = haider-levenspiel: the surface of the equal-volume sphere over the particle's (1: a sphere)"),
             real("gravity", between(0.0, 1000.0), "m/s^2", SCENE_FIELD(gravity))
                 .means("gravitational acceleration along -z (buoyancy included)"),
         }},
        {"forces",
         {
             choice("lift", {LiftKind::none, LiftKind::saffman_mei}, SCENE_FIELD(lift))
                 .means("shear lift (docs/physics.md 3.8): none, or saffman-mei (Saffman 1965 with Mei's 1992 "
                        "finite-Re_p correction) from the lattice gas's vorticity"),
             choice("magnus", {MagnusKind::none, MagnusKind::oesterle_bui_dinh}, SCENE_FIELD(magnus))
                 .means("Magnus lift (docs/physics.md 3.9): none, or oesterle-bui-dinh (1998, with the Rubinow-Keller "
                        "limit); every particle then carries spin, relaxed towards half the lattice gas's vorticity by "
                        "the rotational drag torque of Dennis et al. (1980)"),
         }},
        {"injection",
         {
             choice("region", {RegionKind::annulus, RegionKind::tube, RegionKind::cylinder}, SCENE_FIELD(region))
                 .means("where the particles start: the annulus around the tube, inside the tube, or a cylinder r_min..r_max"),
             real("z_min", at_least(0.0), "m", SCENE_FIELD(region_z_min))
                 .means("bottom of the injection band; z_min = z_max = 0: the lower half of the tube length"),
             real("z_max", at_least(0.0), "m", SCENE_FIELD(region_z_max)).means("top of the injection band"),
             real("r_min", at_least(0.0), "m", SCENE_FIELD(region_r_min)).means("cylinder region: inner radius"),
             real("r_max", at_least(0.0), "m", SCENE_FIELD(region_r_max)).means("cylinder region: outer radius (required)"),
             vec3("velocity", between(-1000.0, 1000.0), "m/s", SCENE_FIELD(initial_velocity))
                 .means("initial velocity of every particle [x, y, z]"),
         }},
    };
    out.push_back(wall_section(-1));
    for (int w = 0; w < num_walls; ++w) out.push_back(wall_section(w));
    const Limits bins = between(1.0, 10000.0);
    out.push_back({"statistics",
                   {
                       flag("tracking", "off", "on", SCENE_FIELD(statistics.tracking))
                           .means("per-particle tracking every step: cycle and residence times, circulation rate, passes"),
                       flag("profiles", "off", "on", SCENE_FIELD(statistics.profiles))
                           .means("v_z profiles over height and radius and the r-z concentration map, every sample"),
                       integer("height_bins", bins, SCENE_FIELD(statistics.height_bins))
                           .means("v_z(z) bins over the tube length, tube and annulus"),
                       integer("radius_bins", bins, SCENE_FIELD(statistics.radius_bins)).means("v_z(r) bins over the vessel radius"),
                       integer("radius_bands", between(1.0, 100.0), SCENE_FIELD(statistics.radius_bands))
                           .means("height bands over the tube length, one v_z(r) profile each"),
                       integer("concentration_r_bins", bins, SCENE_FIELD(statistics.concentration_r_bins))
                           .means("concentration map: bins over the vessel radius"),
                       integer("concentration_z_bins", bins, SCENE_FIELD(statistics.concentration_z_bins))
                           .means("concentration map: bins over the vessel height"),
                       integer("cycle_time_bins", bins, SCENE_FIELD(statistics.cycle_time_bins))
                           .means("cycle-time histogram: bins over [0, cycle_time_max), plus one open bin"),
                       real("cycle_time_max", above(0.0).upto(1e6), "s", SCENE_FIELD(statistics.cycle_time_max))
                           .means("upper edge of the cycle-time histogram's closed bins"),
                       integer("residence_time_bins", bins, SCENE_FIELD(statistics.residence_time_bins))
                           .means("residence-time histogram: bins over [0, residence_time_max), plus one open bin"),
                       real("residence_time_max", above(0.0).upto(1e6), "s", SCENE_FIELD(statistics.residence_time_max))
                           .means("upper edge of the residence-time histogram's closed bins"),
                       real("series_interval", above(0.0).upto(1e6), "s", SCENE_FIELD(statistics.series_interval))
                           .means("time per row of timeseries.csv, from t = 0; must be >= run.sample_interval"),
                       real("precision", above(0.0).upto(1.0), "", SCENE_FIELD(statistics.precision))
                           .means("relative 95 % half-width asked of the steady means; the summary warns above it"),
                   }});
    out.push_back({"output",
                   {
                       absent_means(std::string(), path("dir", SCENE_FIELD(output_dir)))
                           .means("output folder (--out), relative to the folder of the file that sets it; extends "
                                  "does not pass it on; unset: spoutflow-out/NAME in the working folder, NAME the run "
                                  "scene's file name without .toml"),
                       real("snapshot_interval", at_least(0.0), "s", SCENE_FIELD(snapshot_interval))
                           .means("time between HDF5 particle snapshots; 0: none (--snapshots)"),
                       integer("snapshot_particles", between(0.0, 4294967295.0), SCENE_FIELD(snapshot_particles))
                           .means("particles per snapshot (the lowest ids); 0: all"),
                       real("checkpoint_interval", at_least(0.0), "s", SCENE_FIELD(checkpoint_interval))
                           .means("time between checkpoints during the run; 0: none on the way"),
                       choice("checkpoint", {CheckpointWhen::end, CheckpointWhen::none}, SCENE_FIELD(checkpoint))
                           .means("end: checkpoint.h5 at the end of the run (for --restart); none: no final checkpoint"),
                   }});
    return out;
  }();
  return sections;
}

#undef SCENE_FIELD

std::string join(const std::string& path, std::string_view name) {
  return path.empty() ? std::string(name) : path + "." + std::string(name);
}

const Section* find_section(std::string_view path) {
  for (const Section& s : schema())
    if (s.name == path) return &s;
  return nullptr;
}

// "walls" is a table of tables without keys of its own.
bool is_table_path(const std::string& path) {
  for (const Section& s : schema())
    if (s.name == path || s.name.rfind(path + ".", 0) == 0) return true;
  return false;
}

// The names allowed directly inside a table: its keys and its sub-tables.
std::vector<std::string> children(const std::string& path) {
  std::vector<std::string> out;
  if (const Section* sec = find_section(path))
    for (const Key& k : sec->keys) out.push_back(k.name);
  const std::string prefix = path.empty() ? "" : path + ".";
  for (const Section& s : schema()) {
    if (s.name.rfind(prefix, 0) != 0 || s.name.size() == prefix.size()) continue;
    const std::string rest = s.name.substr(prefix.size());
    const std::string child = rest.substr(0, rest.find('.'));
    if (std::find(out.begin(), out.end(), child) == out.end()) out.push_back(child);
  }
  if (path.empty()) out.push_back("extends");  // taken out before the schema applies, see read_tree
  return out;
}

const Key& key_named(std::string_view dotted) {
  const std::size_t dot = dotted.rfind('.');
  const Section* sec = find_section(dotted.substr(0, dot));
  const Key* key = sec ? sec->find(dotted.substr(dot + 1)) : nullptr;
  if (!key || !key->load) throw std::logic_error("scene.cpp: a rule names an unknown key " + std::string(dotted));
  return *key;
}

// ---------------------------------------------------------------------------------------------
// Did-you-mean

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const bool same =
          std::tolower(static_cast<unsigned char>(a[i - 1])) == std::tolower(static_cast<unsigned char>(b[j - 1]));
      const std::size_t next = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = row[j];
      row[j] = next;
    }
  }
  return row[b.size()];
}

// The allowed word nearest to `word`, if near enough to be the one meant.
const std::string* nearest(std::string_view word, const std::vector<std::string>& allowed) {
  const std::string* best = nullptr;
  std::size_t best_distance = 0;
  for (const std::string& c : allowed) {
    const std::size_t d = edit_distance(word, c);
    if (!best || d < best_distance) {
      best = &c;
      best_distance = d;
    }
  }
  // About one typo per three letters; further off, a guess would mislead more than help.
  return best && best_distance <= std::max<std::size_t>(1, word.size() / 3) ? best : nullptr;
}

// ---------------------------------------------------------------------------------------------
// The checks of one value: its type (only from a file) and its range (from a file or a Scene)

std::string unit_suffix(const Key& k) { return k.unit.empty() ? "" : " (" + k.unit + ")"; }

std::string choice_list(const Key& k) {
  std::string out;
  for (std::size_t i = 0; i < k.choices.size(); ++i) out += (i ? ", " : "") + in_quotes(k.choices[i]);
  return out + (k.takes_bool ? " (or false, true)" : "");
}

std::string one_of(const Key& k) { return "must be one of " + choice_list(k); }

std::string items(const Key& k) {
  return "must be an array of 1 to " + std::to_string(k.max_items) + " numbers" + unit_suffix(k);
}

// What to say when the file gives a value of the wrong type.
std::string type_rule(const Key& k) {
  switch (k.kind) {
    case Kind::real: return "must be a number" + unit_suffix(k);
    case Kind::integer: return "must be an integer " + describe(k.limits, true);
    case Kind::choice: return one_of(k);
    case Kind::text: return "must be a non-empty string";
    case Kind::vec3: return "must be an array of 3 numbers" + unit_suffix(k);
    case Kind::reals: return items(k);
  }
  return "?";
}

// nullopt when the node has the wrong type. Integers are fine where numbers are expected; the
// reverse is not, since a count of 1e5 or 2.5 is more likely a mistake than intended.
std::optional<Value> read(const Key& k, const toml::node& n) {
  auto as_number = [](const toml::node& x) -> std::optional<double> {
    if (const auto* f = x.as_floating_point()) return f->get();
    if (const auto* i = x.as_integer()) return static_cast<double>(i->get());
    return std::nullopt;
  };
  switch (k.kind) {
    case Kind::real:
      if (const auto v = as_number(n)) return Value(*v);
      return std::nullopt;
    case Kind::integer:
      if (const auto* i = n.as_integer()) return Value(i->get());
      return std::nullopt;
    case Kind::choice:
      if (const auto* b = n.as_boolean(); b && k.takes_bool) return Value(std::string(b->get() ? "on" : "off"));
      [[fallthrough]];
    case Kind::text:
      if (const auto* s = n.as_string()) return Value(std::string(s->get()));
      return std::nullopt;
    case Kind::vec3: {
      const toml::array* a = n.as_array();
      if (!a || a->size() != 3) return std::nullopt;
      Vec3d v{};
      for (std::size_t i = 0; i < 3; ++i) {
        const auto c = as_number(*a->get(i));
        if (!c) return std::nullopt;
        v[i] = *c;
      }
      return Value(v);
    }
    case Kind::reals: {  // any length: the range check judges it, as it does a Scene's
      const toml::array* a = n.as_array();
      if (!a) return std::nullopt;
      Reals v;
      for (const toml::node& x : *a) {
        const auto c = as_number(x);
        if (!c) return std::nullopt;
        v.push_back(*c);
      }
      return Value(v);
    }
  }
  return std::nullopt;
}

// The one range check of each key; "" when allowed.
std::string violation(const Key& k, const Value& v) {
  switch (k.kind) {
    case Kind::real: {
      const double x = std::get<double>(v);
      if (!std::isfinite(x)) return "must be a finite number" + unit_suffix(k);
      return k.limits.admits(x) ? "" : "must be " + describe(k.limits, false) + unit_suffix(k);
    }
    case Kind::integer:
      return k.limits.admits(double(std::get<std::int64_t>(v))) ? "" : "must be " + describe(k.limits, true);
    case Kind::choice: {
      const std::string& s = std::get<std::string>(v);
      if (std::find(k.choices.begin(), k.choices.end(), s) != k.choices.end()) return "";
      const std::string* best = nearest(s, k.choices);
      return one_of(k) + (best ? " (did you mean " + in_quotes(*best) + "?)" : "");
    }
    case Kind::text: return std::get<std::string>(v).empty() ? "must be a non-empty string" : "";
    case Kind::vec3:
      for (const double c : std::get<Vec3d>(v))
        if (!k.limits.admits(c)) return "each component must be " + describe(k.limits, false) + unit_suffix(k);
      return "";
    case Kind::reals: {
      const Reals& r = std::get<Reals>(v);
      if (r.empty() || r.size() > k.max_items) return items(k);
      const std::string range = describe(k.limits, false);
      for (const double c : r)
        if (!k.limits.admits(c))
          return "each element must be " + (range.empty() ? "a finite number" : range) + unit_suffix(k);
      return "";
    }
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Where messages point

std::string table_of(std::string_view dotted) { return std::string(dotted.substr(0, dotted.rfind('.'))); }
std::string leaf_of(std::string_view dotted) { return std::string(dotted.substr(dotted.rfind('.') + 1)); }

// The source name of the keys set on the command line (--set KEY=VALUE).
constexpr const char* setting_source = "--set";

struct Where {
  std::string file;
  toml::source_position at;
};

class Report {
 public:
  explicit Report(std::string source) : source_(std::move(source)) {}

  // toml++ gives each node the path of the file it was parsed from.
  Where where(const toml::source_region& r) const { return {r.path ? *r.path : source_, r.begin}; }

  void note(const std::string& dotted, const toml::source_region& r) { at_[dotted] = where(r); }
  std::optional<Where> position(std::string_view dotted) const {
    const auto it = at_.find(dotted);
    if (it == at_.end()) return std::nullopt;
    return it->second;
  }

  // The file key that last set a wall's key: "walls.top.e_n" may come from "walls.default.e_n",
  // "walls.top.normal" from "walls.top.model".
  void set_origin(const std::string& dotted, const std::string& from) { origin_[dotted] = from; }
  std::optional<std::string> origin(std::string_view dotted) const {
    const auto it = origin_.find(dotted);
    if (it == origin_.end()) return std::nullopt;
    return it->second;
  }

  [[noreturn]] void fail(const std::optional<Where>& at, const std::string& text) const {
    std::string where = source_;
    if (at) where = at->file + ":" + std::to_string(at->at.line) + ":" + std::to_string(at->at.column);
    if (at && at->file == setting_source) where = setting_source;   // one line each: no position to give
    throw SceneError(where + ": " + text);
  }
  [[noreturn]] void fail(const toml::source_region& r, const std::string& text) const { fail(where(r), text); }

 private:
  std::string source_;
  std::map<std::string, Where, std::less<>> at_;
  std::map<std::string, std::string, std::less<>> origin_;
};

// ---------------------------------------------------------------------------------------------
// Suggestions for unknown keys

std::string suggestion(std::string_view word, const std::string& path) {
  const std::vector<std::string> allowed = children(path);
  if (const std::string* best = nearest(word, allowed)) return " (did you mean " + in_quotes(*best) + "?)";
  // A key put in the wrong table, such as gravity under [run].
  for (const Section& s : schema())
    if (s.name != path && s.find(word)) return " (did you mean " + in_quotes(join(s.name, word)) + "?)";
  std::string list;
  for (const std::string& c : allowed) list += (list.empty() ? "" : ", ") + in_quotes(c);
  return " (allowed: " + list + ")";
}

// ---------------------------------------------------------------------------------------------
// Reading a file's tables into a Scene

bool is_wall_table(std::string_view path) { return path.rfind("walls.", 0) == 0; }

class Loader {
 public:
  Loader(Scene& scene, Report& report) : scene_(scene), report_(report) {}

  void table(const toml::table& t, const std::string& path) {
    std::vector<std::pair<const toml::key*, const toml::node*>> entries;
    for (auto&& [k, n] : t) entries.emplace_back(&k, &n);
    // [walls.default] must fill every wall before the named walls override it, and a wall's
    // preset must set its laws before explicit laws override them, whatever the order in the file.
    std::stable_partition(entries.begin(), entries.end(), [&path](const auto& e) {
      const std::string_view name = e.first->str();
      return (path == "walls" && name == "default") || (is_wall_table(path) && name == "model");
    });
    for (const auto& [k, n] : entries) entry(*k, *n, path);
  }

 private:
  void entry(const toml::key& k, const toml::node& n, const std::string& path) {
    const std::string dotted = join(path, k.str());
    const toml::source_region& at = k.source();
    report_.note(dotted, at);
    const Section* section = find_section(path);
    if (const Key* key = section ? section->find(k.str()) : nullptr) {
      value(*key, dotted, n, at);
    } else if (is_table_path(dotted)) {
      const toml::table* sub = n.as_table();
      if (!sub) report_.fail(at, dotted + " = " + show(n) + ": must be a table");
      table(*sub, dotted);
    } else {
      report_.fail(at,
                   std::string("unknown ") + (n.is_table() ? "table " : "key ") + dotted + suggestion(k.str(), path));
    }
  }

  void value(const Key& key, const std::string& dotted, const toml::node& n, const toml::source_region& at) {
    const std::optional<Value> v = read(key, n);
    if (!v) report_.fail(at, dotted + " = " + show(n) + ": " + type_rule(key));
    if (const std::string why = violation(key, *v); !why.empty())
      report_.fail(at, dotted + " = " + show(n) + ": " + why);
    key.store(scene_, key.is_path ? Value(scene_path(report_.where(at).file, std::get<std::string>(*v))) : *v);
    if (is_wall_table(table_of(dotted))) note_origin(key, dotted);
  }

  // Which walls' keys this one set, for messages about rules between keys.
  void note_origin(const Key& key, const std::string& dotted) {
    const std::string table = table_of(dotted);
    std::vector<std::string> walls;
    if (table == "walls.default") {
      for (int w = 0; w < num_walls; ++w) walls.push_back(std::string("walls.") + wall_name(w));
    } else {
      walls.push_back(table);
    }
    for (const std::string& wall : walls) {
      report_.set_origin(join(wall, key.name), dotted);
      for (const std::string& other : key.also_sets) report_.set_origin(join(wall, other), dotted);
    }
  }

  Scene& scene_;
  Report& report_;
};

// ---------------------------------------------------------------------------------------------
// Checks of a whole Scene

void check_each_key(const Scene& s, const Report& report) {
  for (const Section& sec : schema()) {
    for (const Key& k : sec.keys) {
      if (!k.load) continue;
      const Value v = k.load(s);
      if (k.unset && v == *k.unset) continue;
      const std::string dotted = join(sec.name, k.name);
      if (const std::string why = violation(k, v); !why.empty())
        report.fail(report.position(dotted), dotted + " = " + show(v) + ": " + why);
    }
  }
}

// One constraint between keys: the message lists every key involved with its value, and points
// at the first of them the file set.
class Rules {
 public:
  Rules(const Scene& s, const Report& report) : scene_(s), report_(report) {}

  void require(bool ok, std::initializer_list<std::string> keys, const std::string& what) const {
    if (ok) return;
    // A wall's key is shown as the file key that set it ("walls.default.model" for the law
    // "walls.top.normal"); one the file left unset, in the table the others came from, which is
    // where it would have to go.
    std::vector<std::string> shown;
    std::string home;
    for (const std::string& key : keys) {
      const std::optional<std::string> from = report_.origin(key);
      shown.push_back(from ? *from : key);
      if (from && home.empty()) home = table_of(*from);
    }
    std::string text;
    std::optional<Where> at;
    std::vector<std::string> done;
    std::size_t i = 0;
    for (const std::string& key : keys) {
      std::string name = shown[i++];
      if (name == key && !report_.origin(key) && !home.empty()) name = join(home, leaf_of(key));
      if (std::find(done.begin(), done.end(), name) != done.end()) continue;
      done.push_back(name);
      // The value is the Scene's, of the key of the same name in the key's own table.
      const Value v = key_named(join(table_of(key), leaf_of(name))).load(scene_);
      text += (text.empty() ? "" : ", ") + name + " = " + show(v);
      if (!at) at = report_.position(name);
    }
    report_.fail(at, text + ": " + what);
  }

 private:
  const Scene& scene_;
  const Report& report_;
};

// The laws' parameters: what a wall's model needs besides the keys' own ranges.
void check_walls(const Scene& s, const Report& report) {
  const Rules rule(s, report);
  for (int w = 0; w < num_walls; ++w) {
    const WallSpec& m = s.walls[static_cast<std::size_t>(w)];
    const std::string t = std::string("walls.") + wall_name(w) + ".";
    rule.require(m.normal != NormalLaw::polynomial || !m.en_coeffs.empty(), {t + "normal", t + "en_coeffs"},
                 "the polynomial normal law needs en_coeffs, 1 to " + std::to_string(max_poly) +
                     " numbers c0.. of e_n(theta) = sum c_k theta^k (theta in rad from the wall)");
    rule.require(m.tangential != TangentialLaw::polynomial || !m.et_coeffs.empty(), {t + "tangential", t + "et_coeffs"},
                 "the polynomial tangential law needs et_coeffs, 1 to " + std::to_string(max_poly) +
                     " numbers c0.. of e_t(theta) = sum c_k theta^k (theta in rad from the wall)");
    // roughness_ra > 0 selects the profile, which then needs all three of its lengths.
    const bool profile = m.roughness_rq > 0.0 && m.roughness_rsm > 0.0;
    rule.require(!m.rough || (m.roughness_ra > 0.0 ? profile : m.roughness_angle > 0.0),
                 {t + "roughness", t + "roughness_angle", t + "roughness_ra", t + "roughness_rq", t + "roughness_rsm"},
                 "a rough wall needs roughness_angle > 0, or roughness_ra, roughness_rq and roughness_rsm all > 0 "
                 "(Sommerfeld & Huber's profile, used when roughness_ra > 0)");
  }
}

// Radius of the gas region's outer wall at height z: the cone below cone_height, else the vessel.
double outer_radius_at(const SpoutBedParams& g, double z) {
  const double rv = 0.5 * g.vessel_diameter;
  if (!(g.cone_bottom_diameter > 0.0 && g.cone_height > 0.0)) return rv;
  const double rb = 0.5 * g.cone_bottom_diameter;
  return rb + (rv - rb) * std::min(z, g.cone_height) / g.cone_height;
}

// A lift force ([forces] lift or magnus, kernels/lift_forces.hpp) is built on one combination.
// The analytic field's shear is all in steps between plug flows (gas_analytic.hpp): no vorticity
// a lift could be computed from. The lift's reaction on the gas is not deposited (two-way).
void require_lift_built(const Scene& s, const Rules& rule, const std::string& key, const std::string& name) {
  rule.require(s.gas == GasKind::lattice && s.lattice.interpolation == GasInterpolation::trilinear,
               {key, "gas.model", "lattice.interpolation"},
               name + " needs the lattice gas with interpolation = \"trilinear\" (its vorticity; the analytic field's "
                      "plug flows have no shear but steps)");
  rule.require(s.lattice.coupling != Coupling::two_way, {key, "lattice.coupling"},
               name + " runs with coupling = \"frozen\" or \"transient\" (its reaction on the gas is not deposited)");
  rule.require(s.drag == DragKind::schiller_naumann && s.integrator == IntegratorKind::exponential &&
                   s.sdf == SdfKind::analytic,
               {key, "particles.drag", "run.integrator", "geometry.sdf"},
               name + " runs with drag = \"schiller-naumann\", integrator = \"exponential\" and sdf = \"analytic\"");
}

// The drag law, gas, SDF and integrator combinations the run dispatch builds (pick_physics in
// src/run/simulation_run.hpp). Every drag law is a push instantiation per integrator and wall
// kind: the comparison laws come with the default integrator only (the others are for the
// integrator studies).
void check_built_physics(const Scene& s, const Rules& rule) {
  if (s.gas == GasKind::lattice)
    rule.require(s.drag != DragKind::stokes && s.drag != DragKind::none, {"gas.model", "particles.drag"},
                 "the lattice gas runs with drag = \"schiller-naumann\", \"morsi-alexander\", \"sphere\" or "
                 "\"haider-levenspiel\" (stokes and none are for the analytic field)");
  if (s.sdf == SdfKind::baked)
    rule.require(s.drag == DragKind::schiller_naumann, {"geometry.sdf", "particles.drag"},
                 "the baked SDF runs with drag = \"schiller-naumann\"");
  if (s.lift != LiftKind::none) require_lift_built(s, rule, "forces.lift", "lift");
  if (s.magnus != MagnusKind::none) require_lift_built(s, rule, "forces.magnus", "magnus");
  if (comparison_drag(s.drag))
    rule.require(s.integrator == IntegratorKind::exponential, {"particles.drag", "run.integrator"},
                 std::string("drag = \"") + to_string(s.drag) + "\" runs with integrator = \"exponential\"");
}

void check_across_keys(const Scene& s, const Report& report) {
  const Rules rule(s, report);
  const SpoutBedParams& g = s.geometry;

  // [run]
  if (s.steps > 0) {
    const double simulated = static_cast<double>(s.steps) * s.dt;
    rule.require(s.warmup < simulated, {"run.warmup", "run.steps", "run.dt"},
                 "warmup must be < the simulated time steps * dt = " + number(simulated) + " s");
  } else {
    rule.require(s.warmup < s.duration, {"run.warmup", "run.duration"}, "warmup must be < duration");
  }
  rule.require(s.sample_interval >= s.dt, {"run.sample_interval", "run.dt"}, "sample_interval must be >= dt");
  if (s.sort_interval > 0) {
    // Kokkos::BinSort counts in int, and the sort key cell * count + id must stay exact in a
    // double (particle_sort.hpp); the sort grid is the lattice's, cells_across + 2 wide.
    const double across = double(s.lattice.cells_across) + 2.0;
    const double cells = across * across * (std::ceil(g.vessel_height / (g.vessel_diameter / double(s.lattice.cells_across))) + 2.0);
    rule.require(s.count < 2147483647ll, {"run.sort_interval", "particles.count"},
                 "sorting handles at most 2147483646 particles: set sort_interval = 0 for more");
    rule.require(cells * double(s.count) < 9.0e15, {"run.sort_interval", "particles.count", "lattice.cells_across"},
                 "sort keys (cells x particles = " + number(cells * double(s.count)) +
                     ") must stay below 9e15: fewer lattice cells or particles, or sort_interval = 0");
  }

  // [gas] The analytic field's tube plug flow (kernels/gas_analytic.hpp) must carry what enters
  // under the tube, the nozzle jet and the fluidizing air between nozzle and tube radius, plus
  // what the gap draws in from the annulus; with less, continuity turns the gap flow outward and
  // no particle is carried into the tube. A prescribed gap_inflow sets that flow itself.
  if (s.gas == GasKind::analytic && s.gap_inflow < 0.0 && g.nozzle_diameter <= g.tube_inner_diameter) {
    const double ri = 0.5 * g.tube_inner_diameter, rn = 0.5 * g.nozzle_diameter;
    const double under = (s.nozzle_velocity * rn * rn + s.annulus_velocity * (ri * ri - rn * rn)) / (ri * ri);
    rule.require(s.spout_velocity > under,
                 {"gas.spout_velocity", "gas.nozzle_velocity", "gas.annulus_velocity", "geometry.nozzle_diameter",
                  "geometry.tube_inner_diameter"},
                 "the tube carries less gas than the nozzle jet and the air under the tube bring in (" + number(under) +
                     " m/s over the tube's cross-section): the gap flow would run outward and no particle enter the tube; "
                     "need spout_velocity > " + number(under) + " m/s (or a prescribed gas.gap_inflow)");
  }

  // [geometry] sdf, [lattice]
  if (s.sdf == SdfKind::baked)
    rule.require(s.sdf_cell <= 0.5 * g.tube_wall_thickness, {"geometry.sdf_cell", "geometry.tube_wall_thickness"},
                 "a baked SDF needs two cells across the draft tube wall: sdf_cell <= " +
                     number(0.5 * g.tube_wall_thickness) + " m");
  check_built_physics(s, rule);
  rule.require(s.sphericity == 1.0 || s.drag == DragKind::haider_levenspiel, {"particles.sphericity", "particles.drag"},
               "a sphericity below 1 needs drag = \"haider-levenspiel\" (the other laws are for spheres)");
  if (s.gas == GasKind::lattice && !s.lattice.field_file.empty())
    rule.require(s.lattice.coupling == Coupling::frozen, {"lattice.field_file", "lattice.coupling"},
                 "a saved field can only be used frozen (coupling = \"frozen\")");
  if (s.lattice.average_tolerance > 0.0) {
    rule.require(s.lattice.average_time > 0.0, {"lattice.average_tolerance", "lattice.average_time"},
                 "a tolerance on the averaged field needs a window to start from: average_time > 0");
    // The tolerance must hold at two checks in a row (field_average.hpp): room for the first
    // window and the quarter more of the second.
    rule.require(s.lattice.average_time_max >= 1.25 * s.lattice.average_time,
                 {"lattice.average_time_max", "lattice.average_time"},
                 "average_time_max (the most gas time the averaging may take) must be >= 1.25 x average_time (the "
                 "tolerance must hold at two checks: the first window and a quarter more), here >= " +
                     number(1.25 * s.lattice.average_time) + " s");
  }
  // [statistics]: the tracking arrays hold step numbers in 32 bits.
  rule.require(!s.statistics.tracking || s.total_steps() < 2147483647,
               {"statistics.tracking", "run.steps", "run.duration", "run.dt"},
               "circulation tracking counts steps in 32 bits: the run must take < 2147483647 steps (or tracking = \"off\")");
  rule.require(std::int64_t(s.statistics.concentration_r_bins) * s.statistics.concentration_z_bins <= 4000000,
               {"statistics.concentration_r_bins", "statistics.concentration_z_bins"},
               "the concentration map may have at most 4000000 cells (r bins * z bins)");
  rule.require(s.statistics.cycle_time_max > s.dt, {"statistics.cycle_time_max", "run.dt"}, "cycle_time_max must be > dt");
  rule.require(s.statistics.residence_time_max > s.dt, {"statistics.residence_time_max", "run.dt"},
               "residence_time_max must be > dt");
  rule.require(s.statistics.series_interval >= s.sample_interval, {"statistics.series_interval", "run.sample_interval"},
               "series_interval must be >= sample_interval (a row of the time series holds whole samples)");
  {
    const double rows = double(s.total_steps()) * s.dt / s.statistics.series_interval;
    rule.require(rows <= 1e7, {"statistics.series_interval", "run.duration", "run.steps", "run.dt"},
                 "the time series would hold " + number(rows) + " rows (88 B each), at most 1e7: a longer series_interval");
  }

  // [geometry]
  const bool has_cone = g.cone_bottom_diameter > 0.0 && g.cone_height > 0.0;
  rule.require((g.cone_bottom_diameter > 0.0) == (g.cone_height > 0.0),
               {"geometry.cone_bottom_diameter", "geometry.cone_height"},
               "a conical bottom needs both > 0; without one both must be 0");
  if (has_cone) {
    rule.require(g.cone_bottom_diameter < g.vessel_diameter,
                 {"geometry.cone_bottom_diameter", "geometry.vessel_diameter"},
                 "cone_bottom_diameter must be < vessel_diameter");
    rule.require(g.cone_height < g.vessel_height, {"geometry.cone_height", "geometry.vessel_height"},
                 "cone_height must be < vessel_height");
  }
  const double tube_outer_d = g.tube_inner_diameter + 2.0 * g.tube_wall_thickness;
  rule.require(tube_outer_d < g.vessel_diameter,
               {"geometry.tube_inner_diameter", "geometry.tube_wall_thickness", "geometry.vessel_diameter"},
               "the tube's outer diameter (inner + 2 * wall thickness = " + number(tube_outer_d) +
                   " m) must be < vessel_diameter");
  if (has_cone) {
    // The bottom rim is where the tube comes nearest to a cone widening upwards.
    const double r_cone = outer_radius_at(g, g.tube_gap);
    rule.require(0.5 * tube_outer_d < r_cone,
                 {"geometry.tube_inner_diameter", "geometry.tube_wall_thickness", "geometry.tube_gap",
                  "geometry.cone_bottom_diameter", "geometry.cone_height"},
                 "the tube's outer radius (" + number(0.5 * tube_outer_d) +
                     " m) must be < the cone's radius at its bottom rim, z = tube_gap (" + number(r_cone) + " m)");
  }
  rule.require(
      g.tube_gap + g.tube_length < g.vessel_height,
      {"geometry.tube_gap", "geometry.tube_length", "geometry.vessel_height"},
      "the tube's top (tube_gap + tube_length = " + number(g.tube_gap + g.tube_length) + " m) must be < vessel_height");
  rule.require(g.nozzle_diameter <= g.tube_inner_diameter, {"geometry.nozzle_diameter", "geometry.tube_inner_diameter"},
               "nozzle_diameter must be <= tube_inner_diameter");

  // [particles]: a particle must fit every passage of the bed.
  rule.require(s.density > s.gas_density, {"particles.density", "gas.density"},
               "the particle density must be > the gas density");
  rule.require(s.diameter < g.tube_gap, {"particles.diameter", "geometry.tube_gap"}, "diameter must be < tube_gap");
  const double annulus_width = 0.5 * (g.vessel_diameter - tube_outer_d);
  rule.require(
      s.diameter < annulus_width,
      {"particles.diameter", "geometry.vessel_diameter", "geometry.tube_inner_diameter",
       "geometry.tube_wall_thickness"},
      "diameter must be < the annulus width (vessel radius - tube outer radius = " + number(annulus_width) + " m)");
  rule.require(s.diameter < g.tube_inner_diameter, {"particles.diameter", "geometry.tube_inner_diameter"},
               "diameter must be < tube_inner_diameter");

  // [injection]
  double z_top = 0.0;  // top of the injection band
  if (s.region_z_min == 0.0 && s.region_z_max == 0.0) {
    // The default band: the lower half of the tube length, from its bottom rim up.
    z_top = g.tube_gap + 0.5 * g.tube_length;
    rule.require(0.5 * g.tube_length > s.diameter, {"geometry.tube_length", "particles.diameter"},
                 "the default injection band (the lower half of the tube, " + number(0.5 * g.tube_length) +
                     " m) must be taller than a particle; set injection.z_min and injection.z_max");
  } else {
    z_top = s.region_z_max;
    rule.require(s.region_z_min < s.region_z_max, {"injection.z_min", "injection.z_max"}, "z_min must be < z_max");
    rule.require(s.region_z_max <= g.vessel_height, {"injection.z_max", "geometry.vessel_height"},
                 "z_max must be <= vessel_height");
    rule.require(s.region_z_max - s.region_z_min > s.diameter,
                 {"injection.z_min", "injection.z_max", "particles.diameter"},
                 "z_max - z_min (" + number(s.region_z_max - s.region_z_min) + " m) must be > particles.diameter");
  }
  const double rp = 0.5 * s.diameter;
  const double rv = 0.5 * g.vessel_diameter;
  switch (s.region) {
    case RegionKind::annulus: {
      // With a cone the annulus is widest at the top of the band: there must be room there at least.
      const double r_in = 0.5 * tube_outer_d + rp, r_out = outer_radius_at(g, z_top) - rp;
      rule.require(r_in < r_out,
                   {"injection.region", "particles.diameter", "geometry.vessel_diameter",
                    "geometry.tube_inner_diameter", "geometry.tube_wall_thickness"},
                   "no room for a particle in the annulus: centres would lie between " + number(r_in) + " m and " +
                       number(r_out) + " m");
      break;
    }
    case RegionKind::tube:  // diameter < tube_inner_diameter, checked above, leaves room
      break;
    case RegionKind::cylinder:
      rule.require(s.region_r_max > s.region_r_min, {"injection.region", "injection.r_min", "injection.r_max"},
                   "a \"cylinder\" region needs injection.r_max (required) > injection.r_min");
      rule.require(s.region_r_max <= rv, {"injection.r_max", "geometry.vessel_diameter"},
                   "r_max must be <= the vessel radius (" + number(rv) + " m)");
      rule.require(s.region_r_max - s.region_r_min > s.diameter,
                   {"injection.r_min", "injection.r_max", "particles.diameter"},
                   "r_max - r_min (" + number(s.region_r_max - s.region_r_min) + " m) must be > particles.diameter");
      break;
  }
}

// Re-checking every range after a file load repeats what the loader already did, but it keeps
// a single path into the cross-key rules and costs microseconds.
void check(const Scene& s, const Report& report) {
  check_each_key(s, report);
  check_across_keys(s, report);
  check_walls(s, report);
}

// ---------------------------------------------------------------------------------------------
// Files, and `extends`

constexpr std::size_t max_extends_depth = 8;

// A scene file's text, or nullopt with the reason in `why` and maybe a detail in `note`.
std::optional<std::string> read_text(const std::string& path, std::string& why, std::string& note) {
  // A directory opens fine as a stream on Linux and then reads as an empty, valid scene.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    why = "cannot open scene file";
    note = "a directory";
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    why = "cannot open scene file";
    return std::nullopt;
  }
  std::ostringstream text;
  text << in.rdbuf();  // an empty file is a valid scene of defaults
  if (in.bad()) {
    why = "cannot read scene file";
    return std::nullopt;
  }
  return text.str();
}

std::filesystem::path canonical_or_not(const std::filesystem::path& p) {
  std::error_code ec;
  std::filesystem::path c = std::filesystem::weakly_canonical(p, ec);
  return ec ? p.lexically_normal() : c;
}

// Puts top's keys into base: a table in both is merged key by key; anything else in top replaces
// base's, key included, so that positions point into the file that set the value. Moving the
// nodes keeps their source (toml++ drops it on copies).
void merge_into(toml::table& base, toml::table&& top) {
  for (auto&& [k, n] : top) {
    toml::node* mine = base.get(k.str());
    if (mine && mine->is_table() && n.is_table()) {
      merge_into(*mine->as_table(), std::move(*n.as_table()));
      continue;
    }
    base.erase(k.str());
    base.insert(toml::key(k), std::move(n));
  }
}

// The parsed tree of one file, with its `extends` chain merged under it. `chain` holds the files
// that extend this one (outermost first), canonical, for finding cycles.
toml::table read_tree(std::string_view text, const std::string& name, std::vector<std::filesystem::path>& chain,
                      std::vector<std::string>& names, const Report& report) {
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(name));
  } catch (const toml::parse_error& e) {
    report.fail(e.source(), "TOML syntax error: " + std::string(e.description()));
  }
  const auto it = root.find("extends");
  if (it == root.end()) return root;

  const toml::source_region& at = it->first.source();
  const toml::node& node = it->second;
  const auto* base_name = node.as_string();
  if (!base_name || base_name->get().empty())
    report.fail(at, "extends = " + show(node) + ": must be a non-empty string, the base scene file (relative to " +
                        name + ")");
  const std::string rel = base_name->get();
  const std::string said = "extends = " + in_quotes(rel);
  const std::filesystem::path base = scene_path(name, rel);
  const std::filesystem::path canonical = canonical_or_not(base);

  auto trail = [&names](const std::string& last) {
    std::string out;
    for (const std::string& n : names) out += n + " -> ";
    return out + last;
  };
  if (std::find(chain.begin(), chain.end(), canonical) != chain.end())
    report.fail(at, said + ": extends cycle: " + trail(base.string()));
  if (chain.size() > max_extends_depth)
    report.fail(at, said + ": more than " + std::to_string(max_extends_depth) +
                        " levels of extends: " + trail(base.string()));

  std::string why, note;
  const std::optional<std::string> base_text = read_text(base.string(), why, note);
  if (!base_text) {
    std::error_code ec;
    const std::filesystem::path full = std::filesystem::absolute(base, ec).lexically_normal();
    report.fail(at, said + ": " + why + " " + rel + " (resolved to " + (ec ? base : full).string() +
                        (note.empty() ? "" : ", " + note) + ")");
  }

  chain.push_back(canonical);
  names.push_back(base.string());
  toml::table tree = read_tree(*base_text, base.string(), chain, names, report);
  chain.pop_back();
  names.pop_back();
  // A base's output folder is the base's own: a variant that inherited it would write its results
  // over the base's. Without a dir of its own, the variant gets the default, named after itself.
  if (toml::table* output = tree["output"].as_table()) output->erase("dir");

  root.erase(it);
  merge_into(tree, std::move(root));
  return tree;
}

// One `--set KEY=VALUE` as a table (the dotted key nests: walls.vessel.e_n = 0.5), parsed with
// the source "--set" (its folder: the working folder).
toml::table setting_table(const std::string& setting) {
  return toml::parse(setting_toml(setting), std::string_view(setting_source));
}

}  // namespace

// A VALUE that is no TOML value is read as a string, so that `--set walls.default.model=forder`
// needs no shell quoting.
std::string setting_toml(const std::string& setting) {
  const std::size_t eq = setting.find('=');
  const std::string key = eq == std::string::npos ? "" : setting.substr(0, eq);
  const std::string value = eq == std::string::npos ? "" : setting.substr(eq + 1);
  const bool key_ok = !key.empty() && key.front() != '.' && key.back() != '.' && key.find("..") == std::string::npos &&
                      std::all_of(key.begin(), key.end(), [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-' || c == '.'; });
  if (!key_ok || value.empty())
    throw SceneError(std::string(setting_source) + " " + setting +
                     ": must be KEY=VALUE, KEY a scene key as `spoutflow keys` lists it (table.key) and VALUE a value");
  try {
    (void)toml::parse(key + " = " + value, std::string_view(setting_source));
    return key + " = " + value;
  } catch (const toml::parse_error&) {
  }
  std::string quoted = "\"";
  for (const char c : value) quoted += c == '"' || c == '\\' ? std::string("\\") + c : std::string(1, c);
  quoted += "\"";
  try {
    (void)toml::parse(key + " = " + quoted, std::string_view(setting_source));
    return key + " = " + quoted;
  } catch (const toml::parse_error& e) {
    throw SceneError(std::string(setting_source) + " " + setting + ": not a TOML value (" + std::string(e.description()) + ")");
  }
}

Scene parse_scene(std::string_view toml_text, const std::string& source_name, const std::vector<std::string>& settings) {
  Report report(source_name);
  std::vector<std::filesystem::path> chain{canonical_or_not(source_name)};
  std::vector<std::string> names{source_name};
  toml::table root = read_tree(toml_text, source_name, chain, names, report);
  for (const std::string& setting : settings) merge_into(root, setting_table(setting));
  Scene scene;
  scene.source = source_name;
  Loader(scene, report).table(root, "");
  // A default comes from no file: it is in the working folder, named after the scene run.
  if (scene.output_dir.empty()) scene.output_dir = default_output_dir(source_name);
  check(scene, report);
  return scene;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& settings) {
  std::string why, note;
  const std::optional<std::string> text = read_text(path, why, note);
  if (!text) throw SceneError(path + ": " + why + (note.empty() ? "" : " (" + note + ")"));
  return parse_scene(*text, path, settings);
}

void validate_scene(const Scene& s) { check(s, Report(s.source)); }

void require_built_physics(const Scene& s) {
  const Report report(s.source);
  check_built_physics(s, Rules(s, report));
}

namespace {

// The keys a restart may change, the one list (scene_state_text leaves them out; the refusal,
// `spoutflow run --help` and the README quote restart_changeable_keys()). Each changes how long
// the run goes (duration, steps), only the memory order of the particles (sort_interval:
// particle_sort.hpp), only when the summary warns (statistics.precision), or what is written
// where ([output]), never what a particle does. key nullptr: every key of the table.
struct RestartChangeable {
  const char* section;
  const char* key;
};
constexpr RestartChangeable restart_changeable[] = {
    {"run", "duration"}, {"run", "steps"}, {"run", "sort_interval"}, {"statistics", "precision"}, {"output", nullptr}};

bool restart_may_change(const std::string& section, const std::string& key) {
  for (const RestartChangeable& c : restart_changeable)
    if (section == c.section && (c.key == nullptr || key == c.key)) return true;
  return false;
}

}  // namespace

std::string restart_changeable_keys() {
  std::string out;
  constexpr std::size_t n = sizeof restart_changeable / sizeof restart_changeable[0];
  for (std::size_t i = 0; i < n; ++i) {
    const RestartChangeable& c = restart_changeable[i];
    out += i == 0 ? "" : i + 1 == n ? " and " : ", ";
    out += c.key ? std::string(c.section) + "." + c.key : "[" + std::string(c.section) + "]";
  }
  return out;
}

std::string scene_state_text(const Scene& s) {
  std::string out;
  for (const Section& sec : schema()) {
    for (const Key& k : sec.keys) {
      if (!k.load || restart_may_change(sec.name, k.name)) continue;
      out += sec.name + "." + k.name + " = " + show(k.load(s), 17) + "\n";
    }
  }
  return out;
}

std::vector<SceneKeyDoc> scene_key_docs() {
  const Scene defaults;   // a scene file without the key leaves it so
  std::vector<SceneKeyDoc> out;
  for (const Section& sec : schema()) {
    for (const Key& k : sec.keys) {
      SceneKeyDoc d;
      d.table = sec.name;
      d.key = k.name;
      d.unit = k.unit;
      d.meaning = k.meaning;
      const std::string each = describe(k.limits, k.kind == Kind::integer);
      switch (k.kind) {
        case Kind::real: d.type = "number"; d.range = each.empty() ? "any finite number" : each; break;
        case Kind::integer: d.type = "integer"; d.range = each; break;
        case Kind::choice: d.type = "choice"; d.range = choice_list(k); break;
        case Kind::text: d.type = k.is_path ? "path" : "string"; d.range = "non-empty"; break;
        case Kind::vec3: d.type = "3 numbers"; d.range = "each " + each; break;
        case Kind::reals:
          d.type = "1 to " + std::to_string(k.max_items) + " numbers";
          d.range = each.empty() ? "each finite" : "each " + each;
          break;
      }
      const auto& read_default = k.load ? k.load : k.shown;
      const Value v = read_default(defaults);
      d.default_value = k.unset && v == *k.unset ? "unset" : show(v);
      out.push_back(std::move(d));
    }
  }
  return out;
}

std::vector<std::string> wall_model_presets() {
  std::vector<std::string> out;
  for (const Preset& p : presets) out.push_back(p.name);
  return out;
}

void set_wall_model(Scene& s, const std::string& preset) {
  const Key& model = *find_section("walls.default")->find("model");
  if (const std::string why = violation(model, Value(preset)); !why.empty())
    throw SceneError(s.source + ": wall model " + in_quotes(preset) + ": " + why);
  Scene next = s;
  for (WallSpec& w : next.walls) apply(*find_preset(preset), w);
  check_walls(next, Report(s.source + ": wall model " + in_quotes(preset)));
  s = std::move(next);
}

}  // namespace spoutflow
