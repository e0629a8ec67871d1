// scene.cpp: the scene file format. This file owns the schema (every table and key: its type,
// allowed range, unit, and the Scene field it fills), the TOML loader that applies it, and the
// rules that tie keys together. parse_scene and validate_scene run the same checks, so a value
// set on the command line is judged exactly as the same value in a file would be.
//
// Every message reads "FILE:LINE:COL: KEY = VALUE: what is allowed". It has no LINE:COL when
// no position is known: in validate_scene, or when every key a rule involves kept its default.
#include "scene.hpp"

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
  }
  return "?";
}
const char* to_string(DragKind k) {
  switch (k) {
    case DragKind::schiller_naumann: return "schiller-naumann";
    case DragKind::stokes: return "stokes";
    case DragKind::none: return "none";
  }
  return "?";
}
const char* to_string(GasKind k) {
  switch (k) {
    case GasKind::analytic: return "analytic";
    case GasKind::quiescent: return "quiescent";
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

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// Values and how messages print them

using Vec3d = std::array<double, 3>;
// One key's value, read from a file or from a Scene. Choices travel as their TOML spelling.
using Value = std::variant<double, std::int64_t, std::string, Vec3d>;

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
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

std::string show(const Value& v) {
  struct Printer {
    std::string operator()(double x) const { return number(x); }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(const std::string& s) const { return in_quotes(s); }
    std::string operator()(const Vec3d& a) const {
      return "[" + number(a[0]) + ", " + number(a[1]) + ", " + number(a[2]) + "]";
    }
  };
  return std::visit(Printer{}, v);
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

enum class Kind { real, integer, choice, text, vec3 };

struct Key {
  std::string name;                  // inside its table
  Kind kind = Kind::real;
  Limits limits;                     // real, integer, and each vec3 component
  std::string unit;                  // "" when dimensionless
  std::vector<std::string> choices;  // choice
  std::optional<double> unset;       // a stored value meaning "absent: derive it"; never valid in a file
  std::function<void(Scene&, const Value&)> store;
  std::function<Value(const Scene&)> load;  // empty when nothing of it stays in the Scene to re-check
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

template <class Field>
Key vec3(const char* name, Limits each, const char* unit, Field field) {
  Key k = make_key(Kind::vec3, name, each, unit);
  k.store = [field](Scene& s, const Value& v) { field(s) = std::get<Vec3d>(v); };
  k.load = [field](const Scene& s) { return Value(Vec3d(field(s))); };
  return k;
}

Key absent_means(double unset, Key k) {
  k.unset = unset;
  return k;
}

// [walls.<name>]; wall < 0 is [walls.default], which writes every wall and keeps nothing of
// its own (the walls it filled are re-checked instead).
Section wall_section(int wall) {
  auto coefficient = [wall](const char* name, double WallSpec::*member) {
    Key k = make_key(Kind::real, name, between(0.0, 1.0), "");
    if (wall < 0) {
      k.store = [member](Scene& s, const Value& v) {
        for (WallSpec& w : s.walls) w.*member = std::get<double>(v);
      };
    } else {
      k.store = [wall, member](Scene& s, const Value& v) { s.walls[wall].*member = std::get<double>(v); };
      k.load = [wall, member](const Scene& s) { return Value(s.walls[wall].*member); };
    }
    return k;
  };
  // Only "fixed" exists so far; the key is accepted now so that files stay valid when more come.
  Key model = make_key(Kind::choice, "model", {}, "");
  model.choices = {"fixed"};
  model.store = [](Scene&, const Value&) {};

  const std::string name = wall < 0 ? "default" : wall_name(wall);
  return {"walls." + name, {model, coefficient("e_n", &WallSpec::e_n), coefficient("e_t", &WallSpec::e_t)}};
}

const std::vector<Section>& schema() {
  static const std::vector<Section> sections = [] {
    std::vector<Section> out = {
        {"run",
         {
             integer("seed", at_least(0), SCENE_FIELD(seed)),
             real("dt", between(1e-9, 1.0), "s", SCENE_FIELD(dt)),
             real("duration", above(0.0).upto(1e6), "s", SCENE_FIELD(duration)),
             integer("steps", at_least(0), SCENE_FIELD(steps)),
             choice("precision", {Precision::float32, Precision::float64}, SCENE_FIELD(precision)),
             choice("integrator", {IntegratorKind::exponential, IntegratorKind::euler}, SCENE_FIELD(integrator)),
             real("warmup", at_least(0.0), "s", SCENE_FIELD(warmup)),
             real("sample_interval", above(0.0), "s", SCENE_FIELD(sample_interval)),
         }},
        {"gas",
         {
             choice("model", {GasKind::analytic, GasKind::quiescent}, SCENE_FIELD(gas)),
             real("density", above(0.0).upto(1e3), "kg/m^3", SCENE_FIELD(gas_density)),
             real("viscosity", above(0.0).upto(1.0), "Pa s", SCENE_FIELD(gas_viscosity)),
             real("spout_velocity", between(0.0, 200.0), "m/s", SCENE_FIELD(spout_velocity)),
             real("annulus_velocity", between(-50.0, 50.0), "m/s", SCENE_FIELD(annulus_velocity)),
             real("nozzle_velocity", between(0.0, 500.0), "m/s", SCENE_FIELD(nozzle_velocity)),
             absent_means(-1.0, real("gap_inflow", at_least(0.0), "m/s", SCENE_FIELD(gap_inflow))),
             absent_means(-1.0, real("fountain_decay", above(0.0), "m", SCENE_FIELD(fountain_decay))),
         }},
        {"geometry",
         {
             real("vessel_diameter", above(0.0), "m", SCENE_FIELD(geometry.vessel_diameter)),
             real("vessel_height", above(0.0), "m", SCENE_FIELD(geometry.vessel_height)),
             real("cone_bottom_diameter", at_least(0.0), "m", SCENE_FIELD(geometry.cone_bottom_diameter)),
             real("cone_height", at_least(0.0), "m", SCENE_FIELD(geometry.cone_height)),
             real("tube_inner_diameter", above(0.0), "m", SCENE_FIELD(geometry.tube_inner_diameter)),
             real("tube_wall_thickness", above(0.0), "m", SCENE_FIELD(geometry.tube_wall_thickness)),
             real("tube_length", above(0.0), "m", SCENE_FIELD(geometry.tube_length)),
             real("tube_gap", above(0.0), "m", SCENE_FIELD(geometry.tube_gap)),
             real("nozzle_diameter", above(0.0), "m", SCENE_FIELD(geometry.nozzle_diameter)),
         }},
        {"particles",
         {
             integer("count", between(1.0, 4294967295.0), SCENE_FIELD(count)),
             real("diameter", between(1e-7, 0.05), "m", SCENE_FIELD(diameter)),
             real("density", above(0.0).upto(3e4), "kg/m^3", SCENE_FIELD(density)),
             choice("drag", {DragKind::schiller_naumann, DragKind::stokes, DragKind::none}, SCENE_FIELD(drag)),
             real("gravity", between(0.0, 1000.0), "m/s^2", SCENE_FIELD(gravity)),
         }},
        {"injection",
         {
             choice("region", {RegionKind::annulus, RegionKind::tube, RegionKind::cylinder}, SCENE_FIELD(region)),
             real("z_min", at_least(0.0), "m", SCENE_FIELD(region_z_min)),
             real("z_max", at_least(0.0), "m", SCENE_FIELD(region_z_max)),
             real("r_min", at_least(0.0), "m", SCENE_FIELD(region_r_min)),
             real("r_max", at_least(0.0), "m", SCENE_FIELD(region_r_max)),
             vec3("velocity", between(-1000.0, 1000.0), "m/s", SCENE_FIELD(initial_velocity)),
         }},
    };
    out.push_back(wall_section(-1));
    for (int w = 0; w < num_walls; ++w) out.push_back(wall_section(w));
    out.push_back({"output", {text("dir", SCENE_FIELD(output_dir))}});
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
// The checks of one value: its type (only from a file) and its range (from a file or a Scene)

std::string unit_suffix(const Key& k) { return k.unit.empty() ? "" : " (" + k.unit + ")"; }

std::string one_of(const Key& k) {
  std::string out = "must be one of ";
  for (std::size_t i = 0; i < k.choices.size(); ++i) out += (i ? ", " : "") + in_quotes(k.choices[i]);
  return out;
}

// What to say when the file gives a value of the wrong type.
std::string type_rule(const Key& k) {
  switch (k.kind) {
    case Kind::real: return "must be a number" + unit_suffix(k);
    case Kind::integer: return "must be an integer " + describe(k.limits, true);
    case Kind::choice: return one_of(k);
    case Kind::text: return "must be a non-empty string";
    case Kind::vec3: return "must be an array of 3 numbers" + unit_suffix(k);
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
      return std::find(k.choices.begin(), k.choices.end(), s) != k.choices.end() ? "" : one_of(k);
    }
    case Kind::text: return std::get<std::string>(v).empty() ? "must be a non-empty string" : "";
    case Kind::vec3:
      for (const double c : std::get<Vec3d>(v))
        if (!k.limits.admits(c)) return "each component must be " + describe(k.limits, false) + unit_suffix(k);
      return "";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Where messages point

class Report {
 public:
  explicit Report(std::string source) : source_(std::move(source)) {}

  void note(const std::string& dotted, const toml::source_position& at) { at_[dotted] = at; }
  std::optional<toml::source_position> position(std::string_view dotted) const {
    const auto it = at_.find(dotted);
    if (it == at_.end()) return std::nullopt;
    return it->second;
  }

  [[noreturn]] void fail(const std::optional<toml::source_position>& at, const std::string& text) const {
    std::string where = source_;
    if (at) where += ":" + std::to_string(at->line) + ":" + std::to_string(at->column);
    throw SceneError(where + ": " + text);
  }

 private:
  std::string source_;
  std::map<std::string, toml::source_position, std::less<>> at_;
};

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

std::string suggestion(std::string_view word, const std::string& path) {
  const std::vector<std::string> allowed = children(path);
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
  if (best && best_distance <= std::max<std::size_t>(1, word.size() / 3))
    return " (did you mean " + in_quotes(*best) + "?)";
  // A key put in the wrong table, such as gravity under [run].
  for (const Section& s : schema())
    if (s.name != path && s.find(word)) return " (did you mean " + in_quotes(join(s.name, word)) + "?)";
  std::string list;
  for (const std::string& c : allowed) list += (list.empty() ? "" : ", ") + in_quotes(c);
  return " (allowed: " + list + ")";
}

// ---------------------------------------------------------------------------------------------
// Reading a file's tables into a Scene

class Loader {
 public:
  Loader(Scene& scene, Report& report) : scene_(scene), report_(report) {}

  void table(const toml::table& t, const std::string& path) {
    std::vector<std::pair<const toml::key*, const toml::node*>> entries;
    for (auto&& [k, n] : t) entries.emplace_back(&k, &n);
    // [walls.default] must fill every wall before the named walls override it, whatever the
    // order in the file.
    std::stable_partition(entries.begin(), entries.end(), [](const auto& e) { return e.first->str() == "default"; });
    for (const auto& [k, n] : entries) entry(*k, *n, path);
  }

 private:
  void entry(const toml::key& k, const toml::node& n, const std::string& path) {
    const std::string dotted = join(path, k.str());
    const toml::source_position at = k.source().begin;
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

  void value(const Key& key, const std::string& dotted, const toml::node& n, const toml::source_position& at) {
    const std::optional<Value> v = read(key, n);
    if (!v) report_.fail(at, dotted + " = " + show(n) + ": " + type_rule(key));
    if (const std::string why = violation(key, *v); !why.empty())
      report_.fail(at, dotted + " = " + show(n) + ": " + why);
    key.store(scene_, *v);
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
      if (k.unset && std::holds_alternative<double>(v) && std::get<double>(v) == *k.unset) continue;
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

  void require(bool ok, std::initializer_list<std::string_view> keys, const std::string& what) const {
    if (ok) return;
    std::string text;
    std::optional<toml::source_position> at;
    for (const std::string_view key : keys) {
      text += (text.empty() ? "" : ", ") + std::string(key) + " = " + show(key_named(key).load(scene_));
      if (!at) at = report_.position(key);
    }
    report_.fail(at, text + ": " + what);
  }

 private:
  const Scene& scene_;
  const Report& report_;
};

// Radius of the gas region's outer wall at height z: the cone below cone_height, else the vessel.
double outer_radius_at(const SpoutBedParams& g, double z) {
  const double rv = 0.5 * g.vessel_diameter;
  if (!(g.cone_bottom_diameter > 0.0 && g.cone_height > 0.0)) return rv;
  const double rb = 0.5 * g.cone_bottom_diameter;
  return rb + (rv - rb) * std::min(z, g.cone_height) / g.cone_height;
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
}

}  // namespace

Scene parse_scene(std::string_view toml_text, const std::string& source_name) {
  Report report(source_name);
  toml::table root;
  try {
    root = toml::parse(toml_text, std::string_view(source_name));
  } catch (const toml::parse_error& e) {
    report.fail(e.source().begin, "TOML syntax error: " + std::string(e.description()));
  }
  Scene scene;
  scene.source = source_name;
  Loader(scene, report).table(root, "");
  check(scene, report);
  return scene;
}

Scene load_scene(const std::string& path) {
  // A directory opens fine as a stream on Linux and then reads as an empty, valid scene.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw SceneError(path + ": cannot open scene file (a directory)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open scene file");
  std::ostringstream text;
  text << in.rdbuf();  // an empty file is a valid scene of defaults
  if (in.bad()) throw SceneError(path + ": cannot read scene file");
  return parse_scene(text.str(), path);
}

void validate_scene(const Scene& s) { check(s, Report(s.source)); }

}  // namespace spoutflow
