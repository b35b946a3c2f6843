#include "libdem/protocol/scene.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "libdem/io/text_file.hpp"

namespace dem {

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr std::int64_t max_particles = std::int64_t{1} << 27;
// An upper estimate of what a particle costs with friction: its state, the pair list (~8 pairs),
// the tangential history, the force routine's records and a checkpoint's buffers.
constexpr double bytes_per_particle = 2500;


// A value echoed in a message, with control characters (a NUL would end the message) escaped.
std::string printable(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      char code[8];
      std::snprintf(code, sizeof code, "\\x%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += code;
    } else {
      out += c;
    }
  }
  return out;
}

// Reads one TOML table, remembering which keys were used so that leftovers are reported.
class TableReader {
 public:
  TableReader(const toml::table& table, std::string where, const std::string& file)
      : table_(table), where_(std::move(where)), file_(file) {}

  double number(const std::string& key, double lo, double hi, bool lo_open = false) {
    const toml::node* node = find(key);
    const auto v = node->value<double>();
    if (!v) fail(*node, key, "must be a number");
    check_range(*node, key, *v, lo, hi, lo_open);
    return *v;
  }
  double number_or(const std::string& key, double fallback, double lo, double hi,
                   bool lo_open = false) {
    return table_.contains(key) ? number(key, lo, hi, lo_open) : fallback;
  }
  std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi) {
    const toml::node* node = find(key);
    const auto v = node->value_exact<std::int64_t>();
    if (!v) fail(*node, key, "must be an integer");
    if (*v < lo || *v > hi)
      fail(*node, key, "is out of range (must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "])");
    return *v;
  }
  std::int64_t integer_or(const std::string& key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) {
    return table_.contains(key) ? integer(key, lo, hi) : fallback;
  }
  // A non-empty array of numbers in [lo, hi], strictly ascending.
  std::vector<double> ascending_numbers(const std::string& key, double lo, double hi) {
    const toml::node* node = find(key);
    const toml::array* a = node->as_array();
    if (!a || a->empty()) fail(*node, key, "must be a non-empty array of numbers");
    std::vector<double> v;
    for (const toml::node& e : *a) {
      const auto x = e.value<double>();
      if (!x) fail(*node, key, "must be a non-empty array of numbers");
      check_range(e, key, *x, lo, hi, false);
      if (!v.empty() && !(*x > v.back())) fail(e, key, "must be strictly ascending");
      v.push_back(*x);
    }
    return v;
  }
  std::string string(const std::string& key) {
    const toml::node* node = find(key);
    const auto v = node->value<std::string>();
    if (!v) fail(*node, key, "must be a string");
    return *v;
  }
  std::string string_or(const std::string& key, const std::string& fallback) {
    return table_.contains(key) ? string(key) : fallback;
  }
  const toml::table& table(const std::string& key) {
    const toml::node* node = find(key);
    if (!node->is_table()) fail(*node, key, "must be a table");
    return *node->as_table();
  }
  void mark_used(const std::string& key) { used_.insert(key); }
  const toml::node* node(const std::string& key) const { return table_.get(key); }
  // Every key of the table must have been read.
  void finish() const {
    for (const auto& [key, node] : table_)
      if (!used_.count(std::string(key.str())))
        fail(node, std::string(key.str()), "is not a known key here");
  }
  [[noreturn]] void fail(const toml::node& node, const std::string& key, const std::string& why) const {
    std::ostringstream msg;
    msg << "scene " << file_ << ":" << node.source().begin.line << ": " << where_ << " " << key;
    node.visit([&](auto&& v) {
      if constexpr (toml::is_string<decltype(v)>) msg << " = \"" << printable(v.get()) << "\"";
      else if constexpr (toml::is_value<decltype(v)>) msg << " = " << v.get();
    });
    msg << " " << why;
    throw SceneError(msg.str());
  }

 private:
  const toml::node* find(const std::string& key) {
    used_.insert(key);
    const toml::node* node = table_.get(key);
    if (!node) {
      std::ostringstream msg;
      msg << "scene " << file_ << ":" << table_.source().begin.line << ": " << where_
          << " is missing the key " << key;
      throw SceneError(msg.str());
    }
    return node;
  }
  void check_range(const toml::node& node, const std::string& key, double v, double lo, double hi,
                   bool lo_open) const {
    const bool below = lo_open ? !(v > lo) : !(v >= lo);
    if (below || !(v <= hi)) {
      std::ostringstream why;
      why << "is out of range (must be " << (lo_open ? "> " : ">= ") << lo;
      if (hi < inf) why << " and <= " << hi;
      why << ")";
      fail(node, key, why.str());
    }
  }

  const toml::table& table_;
  std::string where_;
  const std::string& file_;
  std::set<std::string> used_;
};

// A force sum over a particle's contacts is exact to a few ulps of its terms: an equilibrium
// asked for below this can never be reached.
constexpr double force_ratio_floor = 1e-12;

// Checkpoint labels become file names in the run folder (<label>.h5, or <label>-<k>.h5 for star
// points): a plain name, not a path, and not one of the files a run writes itself.
void check_label(TableReader& r, const std::string& key, const std::string& label) {
  const toml::node* given = r.node(key);
  if (!given) return;  // the default label, ours
  const toml::node& node = *given;
  if (label.size() > 100) r.fail(node, key, "is longer than 100 characters");
  for (const char c : label)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      r.fail(node, key, "must be a plain file name (letters, digits, '_', '-', '.'), not a path");
  if (label.front() == '.' || label.front() == '-')
    r.fail(node, key, "must not start with '.' or '-'");
  if (label == "history" || label == "restart")
    r.fail(node, key, "is the name of a file every run writes (history.h5, restart.h5)");
}

CompressStage read_compress(TableReader& r, bool relax, const CompressStage* previous) {
  CompressStage s;
  s.relax = relax;
  if (relax) {
    s.pressure = previous ? previous->pressure : 0;
  } else {
    s.pressure = r.number("pressure", 0, inf, true);
  }
  s.friction = r.number("friction", 0, 10);
  s.max_inertial_number = r.number_or("max_inertial_number", s.max_inertial_number, 0, 1, true);
  s.gas_strain_per_step = r.number_or("gas_strain_per_step", s.gas_strain_per_step, 0, 0.01, true);
  s.gain = r.number_or("gain", s.gain, 0, 1e6, true);
  s.unbalanced_force_ratio = r.number_or("unbalanced_force_ratio", s.unbalanced_force_ratio, force_ratio_floor, 1);
  s.pressure_tolerance = r.number_or("pressure_tolerance", s.pressure_tolerance, 0, 1, true);
  s.max_steps = r.integer_or("max_steps", s.max_steps, 1, std::int64_t{1} << 40);
  s.checkpoint = r.string_or("checkpoint", "");
  if (!s.checkpoint.empty()) check_label(r, "checkpoint", s.checkpoint);
  return s;
}

// `stage` is the stage's number in the scene, `earlier` how many triaxial stages precede it.
TriaxialStage read_triaxial(TableReader& r, const CompressStage& previous, int stage, int earlier) {
  TriaxialStage s;
  // The first triaxial stage writes star-<k>.h5 (what the pipeline and the docs name); a later
  // one by default its own star-stage<n>-<k>.h5, so two stages never write the same file.
  if (earlier > 0) s.checkpoint = "star-stage" + std::to_string(stage);
  s.pressure = r.number_or("pressure", previous.pressure, 0, inf, true);
  s.friction = r.number("friction", 0, 10);
  s.strain_per_step = r.number_or("strain_per_step", s.strain_per_step, 0, 1e-3, true);
  s.lateral_gain = r.number_or("lateral_gain", s.lateral_gain, 0, 1e6, true);
  s.lateral_rate_factor = r.number_or("lateral_rate_factor", s.lateral_rate_factor, 0, 1e3, true);
  s.phi0 = r.number("phi0", 0, 1, true);
  s.star_points = r.ascending_numbers("star_points", 0, 1e3);
  s.star_unbalanced_force_ratio = r.number_or("star_unbalanced_force_ratio", s.star_unbalanced_force_ratio, force_ratio_floor, 1);
  s.star_stress_tolerance = r.number_or("star_stress_tolerance", s.star_stress_tolerance, 0, 1, true);
  s.max_steps = r.integer_or("max_steps", s.max_steps, 1, std::int64_t{1} << 40);
  s.checkpoint = r.string_or("checkpoint", s.checkpoint);
  if (s.checkpoint.empty()) r.fail(*r.node("checkpoint"), "checkpoint", "must not be empty");
  check_label(r, "checkpoint", s.checkpoint);
  return s;
}

// What a run of the scene cannot do, found before it starts: the memory it would need, pressures
// whose overlaps double precision cannot resolve, two stages writing the same file.
void check_feasible(const Scene& scene, const std::string& path) {
  const double bytes = bytes_per_particle * static_cast<double>(scene.count);
  const double memory = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
  if (memory > 0 && bytes > memory) {
    std::ostringstream msg;
    msg << "scene " << path << ": [particles] count = " << scene.count << " needs about " << bytes / 1e9
        << " GB of memory; this machine has " << memory / 1e9 << " GB";
    throw SceneError(msg.str());
  }
  const double E_eff = scene.material.shear_modulus / (1.0 - scene.material.poisson);
  std::set<std::string> files;
  auto claim = [&](const std::string& file, int stage) {
    if (!files.insert(file).second)
      throw SceneError("scene " + path + ": [[stage]] #" + std::to_string(stage) + " checkpoint writes " + file +
                       ", which an earlier stage writes too");
  };
  for (std::size_t k = 0; k < scene.stages.size(); ++k) {
    const int stage = static_cast<int>(k) + 1;
    double pressure = 0;
    if (const auto* c = std::get_if<CompressStage>(&scene.stages[k])) {
      pressure = c->pressure;
      if (!c->checkpoint.empty()) claim(c->checkpoint + ".h5", stage);
    } else if (const auto* t = std::get_if<TriaxialStage>(&scene.stages[k])) {
      pressure = t->pressure;
      for (std::size_t i = 0; i < t->star_points.size(); ++i)
        claim(t->checkpoint + "-" + std::to_string(i) + ".h5", stage);
    }
    // Hertz: delta / R ~ (p / E*)^(2/3). Positions carry ~16 digits, so an overlap below ~1e-9 R
    // is mostly round-off, and forces from it are noise.
    const double overlap = std::cbrt((pressure / E_eff) * (pressure / E_eff));
    if (pressure > 0 && overlap < 1e-9) {
      std::ostringstream msg;
      msg << "scene " << path << ": [[stage]] #" << stage << " pressure = " << pressure
          << " against [material] shear_modulus = " << scene.material.shear_modulus
          << " gives overlaps of ~" << overlap << " of the radius, below what double precision resolves";
      throw SceneError(msg.str());
    }
  }
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& path) {
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << "scene " << path << ":" << e.source().begin.line << ": " << e.description();
    throw SceneError(msg.str());
  }
  Scene scene;
  scene.path = path;
  scene.text = text;
  TableReader top(root, "", path);

  TableReader s(top.table("scene"), "[scene]", path);
  scene.name = s.string("name");
  scene.seed = static_cast<std::uint64_t>(s.integer("seed", 0, std::numeric_limits<std::int64_t>::max()));
  scene.threads = static_cast<int>(s.integer_or("threads", 0, 0, 1024));
  scene.checkpoint_interval = s.integer_or("checkpoint_interval", 0, 0, std::int64_t{1} << 40);
  scene.history_interval = s.integer_or("history_interval", 500, 1, std::int64_t{1} << 40);
  s.finish();

  TableReader m(top.table("material"), "[material]", path);
  scene.material.shear_modulus = m.number("shear_modulus", 0, inf, true);
  scene.material.poisson = m.number("poisson", -1, 0.5, true);
  if (scene.material.poisson >= 0.5) m.fail(*root["material"]["poisson"].node(), "poisson", "must be < 0.5");
  scene.material.density = m.number("density", 0, inf, true);
  m.finish();

  TableReader p(top.table("particles"), "[particles]", path);
  // Pair indices are 32-bit and a packing lists ~8 pairs a particle.
  scene.count = p.integer("count", 2, max_particles);
  scene.diameter = p.number("diameter", 0, inf, true);
  scene.dispersity = p.number_or("dispersity", 0, 0, 0.5);
  p.finish();

  TableReader e(top.table("engine"), "[engine]", path);
  scene.engine.material = scene.material;
  // dt = s sqrt(m / k_max): a sphere with six contacts and its rotation has modes near
  // 5 sqrt(k/m), so velocity Verlet needs s below ~0.4; 0.5 leaves no margin.
  scene.engine.time_step_safety = e.number("time_step_safety", 0, 0.5, true);
  scene.engine.skin = e.number("skin", 0, inf, true) * scene.diameter;  // given in diameters
  const std::string relaxation = e.string_or("relaxation", "fire");
  if (relaxation == "fire") {
    scene.engine.relaxation = Relaxation::fire;
    scene.engine.fire.max_step_factor = e.number_or("fire_max_step_factor", 2.5, 1, 10);
  } else if (relaxation == "local_damping") {
    scene.engine.relaxation = Relaxation::local_damping;
    scene.engine.damping = e.number("damping", 0, 1, true);  // 0: nothing ever comes to rest
    if (scene.engine.damping >= 1) e.fail(*root["engine"]["damping"].node(), "damping", "must be < 1");
  } else {
    e.fail(*root["engine"]["relaxation"].node(), "relaxation", "must be \"fire\" or \"local_damping\"");
  }
  e.finish();

  const toml::node* stages = root.get("stage");
  top.mark_used("stage");
  if (!stages || !stages->is_array_of_tables())
    throw SceneError("scene " + path + ": needs at least one [[stage]] table");
  std::optional<CompressStage> previous;
  int index = 0, triaxial_stages = 0;
  for (const auto& node : *stages->as_array()) {
    const toml::table& t = *node.as_table();
    ++index;
    TableReader r(t, "[[stage]] #" + std::to_string(index), path);
    const std::string kind = r.string("kind");
    if (kind == "generate") {
      if (index != 1) r.fail(*t.get("kind"), "kind", "must be the first stage");
      GenerateStage g;
      g.solid_fraction = r.number("solid_fraction", 0, 0.45, true);
      scene.stages.emplace_back(g);
    } else if (kind == "compress" || kind == "relax") {
      if (kind == "relax" && !previous)
        r.fail(*t.get("kind"), "kind", "needs a compress stage before it");
      previous = read_compress(r, kind == "relax", previous ? &*previous : nullptr);
      scene.stages.emplace_back(*previous);
    } else if (kind == "triaxial") {
      if (!previous) r.fail(*t.get("kind"), "kind", "needs a compress stage before it");
      scene.stages.emplace_back(read_triaxial(r, *previous, index, triaxial_stages++));
    } else {
      r.fail(*t.get("kind"), "kind", "is not a stage kind (generate, compress, relax, triaxial)");
    }
    r.finish();
  }
  if (!std::holds_alternative<GenerateStage>(scene.stages.front()))
    throw SceneError("scene " + path + ": the first stage must be kind = \"generate\"");
  check_feasible(scene, path);
  top.finish();
  return scene;
}

Scene read_scene(const std::string& path) {
  std::string text;
  try {
    text = read_text(path);
  } catch (const std::runtime_error& e) {
    throw SceneError(std::string("scene ") + e.what());
  }
  return parse_scene(text, path);
}

}  // namespace dem
