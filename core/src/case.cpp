#include "zerog/core/case.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "zerog/core/errors.hpp"

namespace zerog {
namespace {

using Keys = std::vector<std::string_view>;

const std::vector<std::pair<std::string_view, Keys>>& schema() {
  static const std::vector<std::pair<std::string_view, Keys>> sections = {
      {"physics",
       {"L_over_lambda", "L_sigma", "packing_fraction", "N", "alpha", "alpha_w", "T_wall",
        "T_bottom", "T_top", "gravity"}},
      {"walls", {"x", "y"}},
      {"particles",
       {"seed", "warmup", "sample", "warmup_time", "sample_time", "grid",
        "checkpoint_interval", "tc_time", "cell_size", "storage", "sample_interval"}},
      {"continuum", {"grid", "sonine", "model", "walls"}},
  };
  return sections;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string suggestion(std::string_view wrong, const Keys& valid, std::string_view prefix) {
  std::string_view best;
  std::size_t best_distance = std::string_view::npos;
  for (auto candidate : valid) {
    const auto d = edit_distance(wrong, candidate);
    if (d < best_distance) best_distance = d, best = candidate;
  }
  std::string text;
  if (!best.empty() && best_distance <= std::max<std::size_t>(2, wrong.size() / 3))
    text = fmt::format(" (did you mean '{}{}'?)", prefix, best);
  std::string all;
  for (auto k : valid) all += (all.empty() ? "" : ", ") + std::string(prefix) + std::string(k);
  return text + "; accepted keys: " + all;
}

/// A value as the user would write it in the case file (shortest round-trip numbers).
std::string node_text(const toml::node& node) {
  if (auto v = node.value_exact<std::string>()) return "\"" + *v + "\"";
  if (auto v = node.value_exact<double>()) return fmt::format("{}", *v);
  if (auto v = node.value_exact<std::int64_t>()) return fmt::format("{}", *v);
  if (auto v = node.value_exact<bool>()) return *v ? "true" : "false";
  if (const auto* array = node.as_array()) {
    std::string text = "[";
    for (const auto& item : *array) text += (text.size() > 1 ? ", " : "") + node_text(item);
    return text + "]";
  }
  if (node.is_table()) return "{...}";
  std::ostringstream out;
  node.visit([&](const auto& value) { out << value; });
  return out.str();
}

/// Reads the keys of one section with their types and ranges; every error names the
/// dotted key, the value given and what is accepted.
class SectionReader {
 public:
  SectionReader(const std::string& source, std::string_view name, const toml::table* table)
      : source_(source), name_(name), table_(table) {}

  bool has(std::string_view key) const { return table_ && table_->contains(key); }

  [[noreturn]] void fail(std::string_view key, const std::string& what) const {
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    const std::string value = node ? node_text(*node) : "(missing)";
    throw InputError(fmt::format("{}: {}.{} = {}: {}", source_, name_, key, value, what));
  }

  std::optional<double> number(std::string_view key) const {
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    if (!node) return std::nullopt;
    if (auto v = node->value_exact<double>()) {
      if (!std::isfinite(*v)) fail(key, "must be a finite number");
      return *v;
    }
    if (auto v = node->value_exact<std::int64_t>()) return static_cast<double>(*v);
    fail(key, "has the wrong type: a number is accepted");
  }

  double number_in(std::string_view key, double fallback, double low, bool low_open,
                   double high, bool high_open, const std::string& accepted) const {
    const double v = number(key).value_or(fallback);
    const bool ok = (low_open ? v > low : v >= low) && (high_open ? v < high : v <= high);
    if (!ok) fail(key, "out of range: accepted " + accepted);
    return v;
  }

  std::optional<std::int64_t> integer(std::string_view key) const {
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    if (!node) return std::nullopt;
    if (auto v = node->value_exact<std::int64_t>()) return *v;
    fail(key, "has the wrong type: an integer is accepted");
  }

  std::optional<std::string> string(std::string_view key) const {
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    if (!node) return std::nullopt;
    if (auto v = node->value_exact<std::string>()) return *v;
    fail(key, "has the wrong type: a string is accepted");
  }

  std::array<int, 2> grid(std::string_view key, std::array<int, 2> fallback, int smallest = 1,
                          std::string_view why = "") const {
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    if (!node) return fallback;
    const auto* array = node->as_array();
    const std::string accepted = fmt::format("[nx, ny], two integers from {} to 65536{}", smallest, why);
    if (!array || array->size() != 2) fail(key, "accepted " + accepted);
    std::array<int, 2> cells{};
    for (std::size_t i = 0; i < 2; ++i) {
      auto v = (*array)[i].value_exact<std::int64_t>();
      if (!v || *v < smallest || *v > 65536) fail(key, "accepted " + accepted);
      cells[i] = static_cast<int>(*v);
    }
    return cells;
  }

  WallKind wall(std::string_view key, WallKind fallback) const {
    auto text = string(key);
    if (!text) return fallback;
    for (WallKind kind : {WallKind::thermal, WallKind::inelastic, WallKind::elastic,
                          WallKind::periodic})
      if (*text == to_string(kind)) return kind;
    fail(key, "accepted \"thermal\", \"inelastic\", \"elastic\" or \"periodic\"");
  }

  RunLength run_length(std::string_view collisions_key, std::string_view time_key,
                       RunLength fallback) const {
    if (has(collisions_key) && has(time_key))
      fail(time_key, fmt::format("give either {}.{} (collisions per particle) or {}.{} (tau), not both",
                                 name_, collisions_key, name_, time_key));
    if (has(time_key))
      return {RunLength::Unit::time,
              number_in(time_key, 0, 0, false, 1e300, false, "a time in tau >= 0")};
    if (has(collisions_key))
      return {RunLength::Unit::collisions_per_particle,
              number_in(collisions_key, 0, 0, false, 1e300, false,
                        "collisions per particle >= 0")};
    return fallback;
  }

 private:
  const std::string& source_;
  std::string_view name_;
  const toml::table* table_;
};

void check_known_keys(const std::string& source, const toml::table& root) {
  Keys section_names;
  for (const auto& [name, keys] : schema()) section_names.push_back(name);
  for (const auto& [key, node] : root) {
    auto it = std::find_if(schema().begin(), schema().end(),
                           [&](const auto& s) { return s.first == key.str(); });
    if (it == schema().end())
      throw InputError(fmt::format("{}: unknown section or key '{}'{}", source, key.str(),
                                   suggestion(key.str(), section_names, "")));
    if (!node.is_table())
      throw InputError(fmt::format("{}: '{}' must be a table ([{}])", source, key.str(), key.str()));
    for (const auto& [sub, value] : *node.as_table()) {
      if (std::find(it->second.begin(), it->second.end(), sub.str()) == it->second.end())
        throw InputError(fmt::format("{}: unknown key '{}.{}'{}", source, key.str(), sub.str(),
                                     suggestion(sub.str(), it->second, std::string(key.str()) + ".")));
    }
  }
}

void apply_override(const std::string& source, toml::table& root, const Override& o) {
  std::vector<std::string> path;
  std::stringstream parts(o.key);
  for (std::string part; std::getline(parts, part, '.');) path.push_back(part);
  if (path.empty() || std::any_of(path.begin(), path.end(), [](auto& p) { return p.empty(); }))
    throw InputError(fmt::format("--set {}={}: the key must be a dotted path such as physics.alpha",
                                 o.key, o.value));
  toml::table value_table;
  try {
    value_table = toml::parse("v = " + o.value);
  } catch (const toml::parse_error&) {
    value_table.insert_or_assign("v", o.value);  // a bare word is a string
  }
  toml::table* table = &root;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    auto* node = table->get(path[i]);
    if (!node) node = &table->insert_or_assign(path[i], toml::table{}).first->second;
    if (!node->is_table())
      throw InputError(fmt::format("{}: --set {}: '{}' is not a table", source, o.key, path[i]));
    table = node->as_table();
  }
  // Keys that are alternatives to each other: overriding one replaces the other, so that
  // --set particles.sample_time=... works on a case that gives particles.sample.
  static const std::vector<std::pair<std::string, std::string>> alternatives = {
      {"particles.warmup", "particles.warmup_time"}, {"particles.sample", "particles.sample_time"},
      {"physics.L_over_lambda", "physics.L_sigma"}, {"physics.packing_fraction", "physics.N"}};
  for (const auto& [a, b] : alternatives) {
    if (o.key == a) table->erase(b.substr(b.find('.') + 1));
    if (o.key == b) table->erase(a.substr(a.find('.') + 1));
  }
  table->insert_or_assign(path.back(), *value_table.get("v"));
}

std::int64_t round_half_even(double x) { return static_cast<std::int64_t>(std::nearbyint(x)); }

void derive(Case& c, const SectionReader& physics) {
  constexpr double pi = std::numbers::pi;
  const double sqrt_pi = std::sqrt(pi);
  const bool by_lambda = physics.has("L_over_lambda"), by_sigma = physics.has("L_sigma");
  if (by_lambda == by_sigma)
    throw InputError(fmt::format("{}: [physics] needs exactly one of L_over_lambda (box side in "
                                 "mean free paths) and L_sigma (box side in sigma); got {}",
                                 c.source, by_lambda ? "both" : "neither"));
  if (physics.has("packing_fraction") && physics.has("N"))
    physics.fail("N", "give either physics.packing_fraction or physics.N, not both");

  std::int64_t N = 0;
  double L = 0.0;
  if (physics.has("N")) {
    N = *physics.integer("N");
    if (N < 1) physics.fail("N", "accepted an integer N >= 1");
    if (by_lambda) {
      const double ratio = physics.number_in("L_over_lambda", 0, 0, true, 1e12, false, "L_over_lambda > 0");
      L = 2.0 * sqrt_pi * static_cast<double>(N) / ratio;  // from lambda = L^2 / (2 sqrt(pi) N)
    } else {
      L = physics.number_in("L_sigma", 0, 1, true, 1e12, false, "L_sigma > 1 (sigma)");
    }
  } else {
    const double phi = physics.number_in("packing_fraction", 1e-3, 0, true, kMaxPackingFraction,
                                         true, "0 < packing_fraction < pi/(2 sqrt 3) = 0.9069");
    const double n = 4.0 * phi / pi;
    L = by_lambda ? physics.number_in("L_over_lambda", 0, 0, true, 1e12, false, "L_over_lambda > 0") /
                        (2.0 * sqrt_pi * n)
                  : physics.number_in("L_sigma", 0, 1, true, 1e12, false, "L_sigma > 1 (sigma)");
    // From L/lambda the count has the closed form (L/lambda)^2 / (16 phi): computing it as
    // n L^2 would turn the reference work's tie 14062.5 into round-off.
    N = round_half_even(by_lambda ? std::pow(*physics.number("L_over_lambda"), 2) / (16.0 * phi)
                                  : n * L * L);
    if (N < 1)
      physics.fail("packing_fraction",
                   fmt::format("leaves no disk in a box of side {:.6g} sigma (N rounds to 0)", L));
  }
  const std::string size_key = by_lambda ? "L_over_lambda" : "L_sigma";
  if (L <= 1.0) physics.fail(size_key, fmt::format("gives a box side of {:.6g} sigma: a disk does not fit", L));
  auto& d = c.derived;
  d.N = N;
  d.L_sigma = L;
  d.number_density = static_cast<double>(N) / (L * L);
  d.packing_fraction = d.number_density * pi / 4.0;
  if (d.packing_fraction >= kMaxPackingFraction)
    physics.fail(physics.has("N") ? "N" : size_key,
                 fmt::format("{} disks in a box of side {:.6g} sigma give packing fraction {:.6g} >= "
                             "pi/(2 sqrt 3): the disks do not fit", N, L, d.packing_fraction));
  d.lambda_sigma = 1.0 / (2.0 * sqrt_pi * d.number_density);
  d.L_over_lambda = L / d.lambda_sigma;
  d.knudsen = d.lambda_sigma / L;
}

nlohmann::json run_length_json(const RunLength& r) {
  return {{"unit", r.unit == RunLength::Unit::time ? "tau" : "collisions_per_particle"},
          {"value", r.value}};
}

}  // namespace

std::string_view to_string(WallKind kind) {
  switch (kind) {
    case WallKind::thermal: return "thermal";
    case WallKind::inelastic: return "inelastic";
    case WallKind::elastic: return "elastic";
    case WallKind::periodic: return "periodic";
  }
  return "?";
}

std::string_view to_string(ContinuumWalls walls) { return walls == ContinuumWalls::kinetic ? "kinetic" : "fixed"; }

Override parse_override(std::string_view text) {
  const auto eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw InputError(fmt::format("--set {}: expected KEY=VALUE, for example physics.alpha=0.9", text));
  return {std::string(text.substr(0, eq)), std::string(text.substr(eq + 1))};
}

Case parse_case(std::string_view text, std::string source, const std::vector<Override>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(source));
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: malformed TOML: {}", source, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  for (const auto& o : overrides) apply_override(source, root, o);
  check_known_keys(source, root);

  Case c;
  c.source = std::move(source);
  const SectionReader physics(c.source, "physics", root["physics"].as_table());
  const SectionReader walls(c.source, "walls", root["walls"].as_table());
  const SectionReader particles(c.source, "particles", root["particles"].as_table());
  const SectionReader continuum(c.source, "continuum", root["continuum"].as_table());

  auto& p = c.physics;
  if (!physics.has("alpha")) physics.fail("alpha", "is required: 0 < alpha <= 1");
  p.alpha = physics.number_in("alpha", 1, 0, true, 1, false, "0 < alpha <= 1");
  p.alpha_w = physics.number_in("alpha_w", 1, 0, false, 1, false, "0 <= alpha_w <= 1");
  p.T_wall = physics.number_in("T_wall", 1, 0, true, 1e300, false, "T_wall > 0");
  p.T_bottom = physics.number_in("T_bottom", p.T_wall, 0, true, 1e300, false, "T_bottom > 0");
  p.T_top = physics.number_in("T_top", p.T_wall, 0, true, 1e300, false, "T_top > 0");
  // The engine follows parabolic flights between events: with a barometric height T/(m g)
  // below a disk diameter the gas is a layer one disk thick whose wall events come faster
  // than time can advance in double precision.
  const double g_max = std::min({p.T_wall, p.T_bottom, p.T_top});
  p.gravity = physics.number_in("gravity", 0, -g_max, false, g_max, false,
                                fmt::format("|gravity| <= {:g} sigma/tau^2, a barometric height T/(m g) of at least "
                                            "one disk diameter at the coldest wall", g_max));
  derive(c, physics);

  c.walls.x = walls.wall("x", WallKind::inelastic);
  c.walls.y = walls.wall("y", WallKind::thermal);
  if (p.gravity != 0.0 && c.walls.y == WallKind::periodic)
    walls.fail("y", "gravity along -y needs walls at bottom and top, not \"periodic\"");

  auto& pa = c.particles;
  if (auto seed = particles.integer("seed")) {
    if (*seed < 0) particles.fail("seed", "accepted an integer >= 0");
    pa.seed = static_cast<std::uint64_t>(*seed);
  }
  pa.warmup = particles.run_length("warmup", "warmup_time", pa.warmup);
  pa.sample = particles.run_length("sample", "sample_time", pa.sample);
  pa.grid = particles.grid("grid", pa.grid);
  pa.checkpoint_interval = particles.number_in("checkpoint_interval", pa.checkpoint_interval, 0,
                                               false, 1e300, false, "seconds >= 0 (0 = never)");
  pa.tc_time = particles.number_in("tc_time", 0, 0, false, 1e300, false, "a time in tau >= 0 (0 = off)");
  pa.cell_size = particles.number_in("cell_size", 0, 0, false, 1e300, false,
                                     "0 (automatic) or a side in sigma >= 1");
  if (pa.cell_size != 0.0 && pa.cell_size < 1.0)
    particles.fail("cell_size", "accepted 0 (automatic) or a side in sigma >= 1");
  if (auto storage = particles.string("storage")) {
    if (*storage != "auto" && *storage != "arrays" && *storage != "lists")
      particles.fail("storage", "accepted \"auto\" (chosen and re-chosen by the engine), \"arrays\" (cell by cell, "
                                "field by field) or \"lists\" (one record per disk in linked cell lists)");
    pa.storage = *storage;
  }
  pa.sample_interval = particles.number_in("sample_interval", 0, 0, false, 1e300, false,
                                           "0 (half a mean free time) or a time in tau > 0");

  c.continuum.grid = continuum.grid("grid", c.continuum.grid, kMinContinuumCells,
                                    " (the wall closures reach three cells inward)");
  if (auto sonine = continuum.string("sonine")) {
    if (*sonine != "standard") continuum.fail("sonine", "accepted \"standard\"");
    c.continuum.sonine = *sonine;
  }
  if (auto model = continuum.string("model")) {
    if (*model != "navier-stokes" && *model != "grad13" && *model != "r13")
      continuum.fail("model", "accepted \"navier-stokes\", \"grad13\" (Grad's 13-moment equations) or \"r13\" "
                              "(the regularised 13-moment equations)");
    c.continuum.model = *model;
  }
  if (auto walls = continuum.string("walls")) {
    if (*walls == "fixed") c.continuum.walls = ContinuumWalls::fixed;
    else if (*walls == "kinetic") c.continuum.walls = ContinuumWalls::kinetic;
    else continuum.fail("walls", "accepted \"fixed\" (T = T_wall, no slip) or \"kinetic\" (jump, slip and creep)");
  }

  c.parameters = {
      {"physics",
       {{"alpha", p.alpha}, {"alpha_w", p.alpha_w}, {"T_wall", p.T_wall}, {"T_bottom", p.T_bottom},
        {"T_top", p.T_top}, {"gravity", p.gravity}, {"N", c.derived.N},
        {"L_sigma", c.derived.L_sigma}, {"L_over_lambda", c.derived.L_over_lambda},
        {"packing_fraction", c.derived.packing_fraction}}},
      {"walls", {{"x", to_string(c.walls.x)}, {"y", to_string(c.walls.y)}}},
      {"particles",
       {{"seed", pa.seed}, {"warmup", run_length_json(pa.warmup)},
        {"sample", run_length_json(pa.sample)}, {"grid", pa.grid},
        {"checkpoint_interval", pa.checkpoint_interval}, {"tc_time", pa.tc_time},
        {"cell_size", pa.cell_size}, {"storage", pa.storage}, {"sample_interval", pa.sample_interval}}},
      {"continuum",
       {{"grid", c.continuum.grid}, {"sonine", c.continuum.sonine}, {"model", c.continuum.model},
        {"walls", to_string(c.continuum.walls)}}},
  };
  return c;
}

Case load_case(const std::filesystem::path& file, const std::vector<Override>& overrides) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    throw InputError(fmt::format("{}: no such case file", file.string()));
  if (std::filesystem::is_directory(file, ec))
    throw InputError(fmt::format("{}: is a directory, not a case file", file.string()));
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot read the case file", file.string()));
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("{}: cannot read the case file", file.string()));
  return parse_case(text.str(), file.string(), overrides);
}

nlohmann::json derived_json(const Case& c) {
  const auto& d = c.derived;
  return {{"N", d.N},
          {"L_sigma", d.L_sigma},
          {"lambda_sigma", d.lambda_sigma},
          {"L_over_lambda", d.L_over_lambda},
          {"packing_fraction", d.packing_fraction},
          {"number_density", d.number_density},
          {"knudsen", d.knudsen}};
}

}  // namespace zerog
