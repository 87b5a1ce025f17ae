#include "zerog/core/case.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <tuple>

#include <fmt/format.h>
#include <toml++/toml.h>
#include <unistd.h>

#include "zerog/core/coefficients.hpp"
#include "zerog/core/errors.hpp"

namespace zerog {
namespace {

using Keys = std::vector<std::string_view>;

const std::vector<std::pair<std::string_view, Keys>>& schema() {
  static const std::vector<std::pair<std::string_view, Keys>> sections = {
      {"physics",
       {"L_over_lambda", "L_sigma", "packing_fraction", "N", "alpha", "alpha_w", "T_wall",
        "T_bottom", "T_top", "U_bottom", "U_top", "T_wave", "gravity"}},
      {"walls", {"x", "y"}},
      {"particles",
       {"seed", "warmup", "sample", "warmup_time", "sample_time", "grid",
        "checkpoint_interval", "tc_time", "cell_size", "storage", "sample_interval", "start_from",
        "configuration_every", "log_interval"}},
      {"continuum", {"grid", "sonine", "model", "walls", "jump_coefficient", "slip_coefficient",
                     "creep_coefficient"}},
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

  /// The value of a key as written (for messages); "(missing)" if absent.
  std::string text(std::string_view key) const {
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    return node ? node_text(*node) : "(missing)";
  }

  [[noreturn]] void fail(std::string_view key, const std::string& what) const {
    throw InputError(fmt::format("{}: {}.{} = {}: {}", source_, name_, key, text(key), what));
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
              number_in(time_key, 0, 0, false, 1e300, false, "a time in tau >= 0 and <= 1e300")};
    if (has(collisions_key))
      return {RunLength::Unit::collisions_per_particle,
              number_in(collisions_key, 0, 0, false, 1e300, false,
                        "collisions per particle >= 0 and <= 1e300")};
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

/// A disk count computed in double precision, refused before its conversion to an integer
/// could overflow; ties round to even.
std::int64_t disk_count(double count, const SectionReader& physics, std::string_view key, const std::string& accepted) {
  if (!(count <= kMaxDiskCount))
    physics.fail(key, fmt::format("gives N = {:.6g} disks, more than 2^53 = {:.6g} (exact in double precision): {}",
                                  count, kMaxDiskCount, accepted));
  return static_cast<std::int64_t>(std::nearbyint(count));
}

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
  const std::string size_key = by_lambda ? "L_over_lambda" : "L_sigma";
  const std::string count_key = physics.has("N") ? "N" : "packing_fraction";
  c.size_key = {"physics." + size_key, physics.text(size_key)};
  c.count_key = {"physics." + count_key, physics.has(count_key) ? physics.text(count_key) : "1e-3 (the default)"};
  const std::string lambda_range = fmt::format("L_over_lambda > 0 and <= {:g}", kMaxBoxLambda);
  const std::string sigma_range = fmt::format("L_sigma > 1 (sigma) and <= {:g}", kMaxBoxSigma);

  std::int64_t N = 0;
  double L = 0.0;
  if (physics.has("N")) {
    N = *physics.integer("N");
    if (N < 1 || static_cast<double>(N) > kMaxDiskCount)
      physics.fail("N", fmt::format("accepted an integer N >= 1 and <= 2^53 = {:.6g}", kMaxDiskCount));
    if (by_lambda) {
      const double ratio = physics.number_in("L_over_lambda", 0, 0, true, kMaxBoxLambda, false, lambda_range);
      L = 2.0 * sqrt_pi * static_cast<double>(N) / ratio;  // from lambda = L^2 / (2 sqrt(pi) N)
    } else {
      L = physics.number_in("L_sigma", 0, 1, true, kMaxBoxSigma, false, sigma_range);
    }
  } else {
    const double phi = physics.number_in("packing_fraction", 1e-3, 0, true, kMaxPackingFraction,
                                         true, "0 < packing_fraction < pi/(2 sqrt 3) = 0.9069");
    const double n = 4.0 * phi / pi;
    const double given = by_lambda ? physics.number_in("L_over_lambda", 0, 0, true, kMaxBoxLambda, false, lambda_range)
                                   : physics.number_in("L_sigma", 0, 1, true, kMaxBoxSigma, false, sigma_range);
    L = by_lambda ? given / (2.0 * sqrt_pi * n) : given;
    if (L > kMaxBoxSigma)
      physics.fail(size_key, fmt::format("gives a box side of {:.6g} sigma at packing fraction {:g}: accepted a side "
                                         "of at most {:g} sigma", L, phi, kMaxBoxSigma));
    // From L/lambda the count has the closed form (L/lambda)^2 / (16 phi): computing it as
    // n L^2 would turn the reference work's tie 14062.5 into round-off.
    const double largest = by_lambda ? std::sqrt(16.0 * phi * kMaxDiskCount) : std::sqrt(kMaxDiskCount / n);
    N = disk_count(by_lambda ? given * given / (16.0 * phi) : n * L * L, physics, size_key,
                   fmt::format("accepted {} <= {:.6g} at packing fraction {:g}", size_key, largest, phi));
    if (N < 1)
      physics.fail("packing_fraction",
                   fmt::format("leaves no disk in a box of side {:.6g} sigma (N rounds to 0)", L));
  }
  if (L <= 1.0) physics.fail(size_key, fmt::format("gives a box side of {:.6g} sigma: a disk does not fit", L));
  if (!(L <= kMaxBoxSigma))
    physics.fail(size_key, fmt::format("gives a box side of {:.6g} sigma with N = {}: accepted a side of at most {:g} "
                                       "sigma", L, N, kMaxBoxSigma));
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
  // The bounds above keep these finite (n >= 1e-24, lambda <= 1e23); a safeguard for later rules.
  for (double v : {d.L_sigma, d.number_density, d.packing_fraction, d.lambda_sigma, d.L_over_lambda, d.knudsen})
    if (!std::isfinite(v) || v <= 0)
      physics.fail(size_key, fmt::format("gives N = {}, L = {:.6g} sigma, lambda = {:.6g} sigma: not all finite and "
                                         "positive", N, L, d.lambda_sigma));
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

std::string continuum_label(std::string_view model_key, std::string_view walls) {
  const auto* model = find_continuum_model(model_key);
  return fmt::format("{}, {} walls", model ? model->label : model_key, walls);
}

std::string continuum_label(const Case& c) { return continuum_label(c.continuum.model, to_string(c.continuum.walls)); }

Override parse_override(std::string_view text) {
  // The value is read as one TOML line: a line break would end it and the rest would be
  // dropped (or read as another key), so control characters are refused.
  for (const char ch : text)
    if (static_cast<unsigned char>(ch) < 0x20 && ch != '\t') {
      std::string shown;
      for (const char c : text)
        shown += static_cast<unsigned char>(c) < 0x20 && c != '\t' ? fmt::format("\\x{:02x}", static_cast<int>(c))
                                                                    : std::string(1, c);
      throw InputError(fmt::format("--set {}: holds a control character ({}); accepted: one KEY=VALUE per --set, on "
                                   "one line (give each key its own --set)",
                                   shown, ch == '\n' ? "a line break" : "not printable"));
    }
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
  for (const auto& o : overrides) {
    // A key the schema lacks is the --set's typo, not the case file's.
    toml::table alone;
    apply_override(source, alone, o);
    check_known_keys(fmt::format("--set {}={}", o.key, o.value), alone);
    apply_override(source, root, o);
  }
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
  auto temperature = [&](std::string_view key, double fallback) {
    // "> 0" first for the negative and zero values, then the bounds with their reason.
    const std::string accepted = fmt::format("{} > 0 and, within three decades of T0, {:g} <= {} <= {:g} "
                                             "(temperature ratios up to 1e6 keep the engine's arithmetic and its "
                                             "collapse test sound)", key, kMinTemperature, key, kMaxTemperature);
    return physics.number_in(key, fallback, kMinTemperature, false, kMaxTemperature, false, accepted);
  };
  p.T_wall = temperature("T_wall", 1);
  p.T_bottom = temperature("T_bottom", p.T_wall);
  p.T_top = temperature("T_top", p.T_wall);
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
  for (auto [key, U] : {std::pair{"U_bottom", &p.U_bottom}, std::pair{"U_top", &p.U_top}}) {
    *U = physics.number_in(key, 0, -kMaxWallSpeed, false, kMaxWallSpeed, false,
                           fmt::format("|{}| <= {:g} sqrt(T0/m)", key, kMaxWallSpeed));
    if (*U != 0.0 && c.walls.y != WallKind::thermal)
      physics.fail(key, fmt::format("moves the wall along itself, which only a thermal wall's diffuse emission feels; "
                                    "accepted: 0, or walls.y = \"thermal\" (walls.y is \"{}\")",
                                    to_string(c.walls.y)));
  }
  p.T_wave = physics.number_in("T_wave", 0, -kMaxTemperatureWave, false, kMaxTemperatureWave, false,
                                fmt::format("|T_wave| <= {:g}", kMaxTemperatureWave));
  if (p.T_wave != 0.0 && (c.walls.y != WallKind::thermal || c.walls.x != WallKind::periodic))
    physics.fail("T_wave", fmt::format("is a wave along the thermal walls of a box periodic along them; accepted: 0, or "
                                       "walls.x = \"periodic\" with walls.y = \"thermal\" (walls are \"{}\", \"{}\")",
                                       to_string(c.walls.x), to_string(c.walls.y)));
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
                                               false, 1e300, false, "seconds >= 0 and <= 1e300 (0 = never)");
  pa.tc_time = particles.number_in("tc_time", 0, 0, false, 1e300, false, "a time in tau >= 0 and <= 1e300 (0 = off)");
  pa.cell_size = particles.number_in("cell_size", 0, 0, false, 1e300, false,
                                     "0 (automatic) or a side in sigma >= 1 and <= 1e300");
  if (pa.cell_size != 0.0 && pa.cell_size < 1.0)
    particles.fail("cell_size", "accepted 0 (automatic) or a side in sigma >= 1");
  if (auto storage = particles.string("storage")) {
    if (*storage != "auto" && *storage != "arrays" && *storage != "lists")
      particles.fail("storage", "accepted \"auto\" (chosen and re-chosen by the engine), \"arrays\" (cell by cell, "
                                "field by field) or \"lists\" (one record per disk in linked cell lists)");
    pa.storage = *storage;
  }
  pa.sample_interval = particles.number_in("sample_interval", 0, 0, false, 1e300, false,
                                           "0 (half a mean free time) or a time in tau > 0 and <= 1e300");
  if (auto start = particles.string("start_from")) {
    std::error_code ec;
    if (!start->empty() && !std::filesystem::is_regular_file(*start, ec))
      particles.fail("start_from", "accepted \"\" (placed at random) or the path of a configuration file (configuration.h5 "
                                   "of a zerog run); "
                                   "no such file");
    pa.start_from = *start;
  }
  if (auto every = particles.integer("configuration_every")) {
    if (*every < 0 || *every > 1000000000)
      particles.fail("configuration_every", "accepted 0 (the final configuration only) or K field snapshots from 1 to 1e9");
    pa.configuration_every = static_cast<int>(*every);
  }
  pa.log_interval = particles.number_in("log_interval", 0, 0, false, 1e300, false,
                                        "0 (ten mean free times) or a time in tau > 0 and <= 1e300");

  c.continuum.grid = continuum.grid("grid", c.continuum.grid, kMinContinuumCells,
                                    " (the wall closures reach three cells inward)");
  if (auto sonine = continuum.string("sonine")) {
    if (*sonine != "standard") continuum.fail("sonine", "accepted \"standard\"");
    c.continuum.sonine = *sonine;
  }
  if (auto model = continuum.string("model")) {
    if (!find_continuum_model(*model)) {
      // A model's key differing in case or by a letter or two: name it.
      std::string lower(*model), accepted;
      std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char ch) { return std::tolower(ch); });
      for (const auto& m : kContinuumModels)
        if (edit_distance(lower, m.key) <= 2) accepted = fmt::format("did you mean \"{}\"? ", m.key);
      accepted += "accepted";
      for (std::size_t m = 0; m < kContinuumModels.size(); ++m)
        accepted += fmt::format("{} \"{}\"{}", m == 0 ? "" : m + 1 == kContinuumModels.size() ? " or" : ",",
                                kContinuumModels[m].key,
                                kContinuumModels[m].description.empty()
                                    ? ""
                                    : fmt::format(" ({})", kContinuumModels[m].description));
      continuum.fail("model", accepted);
    }
    c.continuum.model = *model;
  }
  if (auto walls = continuum.string("walls")) {
    if (*walls == "fixed") c.continuum.walls = ContinuumWalls::fixed;
    else if (*walls == "kinetic") c.continuum.walls = ContinuumWalls::kinetic;
    else continuum.fail("walls", "accepted \"fixed\" (T = T_wall, no slip) or \"kinetic\" (jump, slip and creep)");
  }
  // The coefficients belong to kinetic walls: with fixed walls a value would be ignored.
  for (const char* key : {"jump_coefficient", "slip_coefficient", "creep_coefficient"})
    if (c.continuum.walls == ContinuumWalls::fixed && continuum.has(key))
      continuum.fail(key, "only with walls = \"kinetic\" (fixed walls have no jump, slip or creep)");
  c.continuum.jump_coefficient = continuum.number_in(
      "jump_coefficient", kElasticDiskJumpCoefficient, 0, true, 100, false,
      fmt::format("0 < jump_coefficient <= 100 (the default, measured for elastic disks: {:g}; Maxwell's: {:.17g})",
                  kElasticDiskJumpCoefficient, kMaxwellJumpCoefficient));
  c.continuum.slip_coefficient = continuum.number_in(
      "slip_coefficient", kElasticDiskSlipCoefficient, 0, true, 100, false,
      fmt::format("0 < slip_coefficient <= 100 (the default, measured for elastic disks: {:g}; Maxwell's: {:.17g})",
                  kElasticDiskSlipCoefficient, kMaxwellSlipCoefficient));
  c.continuum.creep_coefficient = continuum.number_in(
      "creep_coefficient", kElasticDiskCreepCoefficient, 0, false, 100, false,
      fmt::format("0 <= creep_coefficient <= 100 (the default, measured for elastic disks: {:g}; Maxwell's: {:g})",
                  kElasticDiskCreepCoefficient, kMaxwellCreepCoefficient));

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
  // Walls at rest leave the parameters as they were before these keys (earlier runs' folders
  // and checkpoints keep their identity); kinetic walls always record their coefficients.
  if (p.U_bottom != 0.0 || p.U_top != 0.0) {
    c.parameters["physics"]["U_bottom"] = p.U_bottom;
    c.parameters["physics"]["U_top"] = p.U_top;
  }
  if (p.T_wave != 0.0) c.parameters["physics"]["T_wave"] = p.T_wave;
  // Likewise the particle keys of outputs, recorded where they are set.
  if (!pa.start_from.empty()) c.parameters["particles"]["start_from"] = pa.start_from;
  if (pa.configuration_every > 0) c.parameters["particles"]["configuration_every"] = pa.configuration_every;
  if (pa.log_interval > 0) c.parameters["particles"]["log_interval"] = pa.log_interval;
  if (c.continuum.walls == ContinuumWalls::kinetic) {
    c.parameters["continuum"]["jump_coefficient"] = c.continuum.jump_coefficient;
    c.parameters["continuum"]["slip_coefficient"] = c.continuum.slip_coefficient;
    c.parameters["continuum"]["creep_coefficient"] = c.continuum.creep_coefficient;
  }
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
  // One byte more than the cap tells a file at the cap from a larger (or endless) one.
  std::string text(kMaxCaseFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw InputError(fmt::format("{}: cannot read the case file", file.string()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxCaseFileBytes)
    throw InputError(fmt::format("{}: larger than {} bytes (1 MiB): not a case file; accepted: a TOML case file "
                                 "(a few kB)", file.string(), kMaxCaseFileBytes));
  return parse_case(text, file.string(), overrides);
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


// ---------------------------------------------------------------------------------------
// The rules of each use beyond the loader's.
namespace {

constexpr double kPi = std::numbers::pi;

/// Memory of the particle engine a disk: the cell arena (room in every cell, and as much
/// again for a re-packing), the event queue, the plans, and up to 128 cells a disk at 12
/// bytes. Measured 1.35 kB at packing fraction 1e-3 (many empty cells), 0.4 kB at 0.05.
constexpr double kEngineBytesPerDisk = 2048;
/// The field sampler a bin: 257 mini-blocks of 11 moment sums in doubles, and at the end
/// the block sums twice more (the blocks and their copy for the jackknife): 68 kB.
constexpr double kSamplerBytesPerBin = 3 * 257 * 11 * 8;
/// Six observables a snapshot in doubles, copied once more for their autocorrelation.
constexpr double kSeriesBytesPerSnapshot = 2 * 6 * 8;
/// The LU factor (MUMPS, nested dissection) of the flow Jacobian: about 8 k^2 n log2 n
/// entries of 12 bytes for n cells of k unknowns each: 96 k U log2 n bytes for U = k n
/// unknowns. Measured: Navier-Stokes 128^2 0.22 GB (formula 0.35), Grad13 256^2 6 GB
/// (formula 6.4; docs/continuum.md).
constexpr double kFactorBytes = 96;
/// The base state (one unknown a cell, a five-point stencil, Krylov): 0.16 GB measured on 512^2.
constexpr double kBaseStateBytesPerCell = 1024;
/// A run's snapshot times advance by t += interval: beyond 2^52 intervals t no longer changes.
constexpr double kMaxIntervalsInRun = 4503599627370496.0;  // 2^52

[[noreturn]] void refuse(const Case& c, const std::string& key, const std::string& value, const std::string& what) {
  throw InputError(fmt::format("{}: {} = {}: {}", c.source, key, value, what));
}
[[noreturn]] void refuse(const Case& c, const GivenKey& key, const std::string& what) {
  refuse(c, key.key, key.value, what);
}

std::string bytes_text(double bytes) {
  if (bytes >= 1e9) return fmt::format("{:.3g} GB", bytes / 1e9);
  if (bytes >= 1e6) return fmt::format("{:.3g} MB", bytes / 1e6);
  return fmt::format("{:.3g} kB", bytes / 1e3);
}

std::string walls_text(const Case& c) {
  return fmt::format("walls.x = \"{}\", walls.y = \"{}\"", to_string(c.walls.x), to_string(c.walls.y));
}

bool any_thermal(const Case& c) { return c.walls.x == WallKind::thermal || c.walls.y == WallKind::thermal; }
bool any_periodic(const Case& c) { return c.walls.x == WallKind::periodic || c.walls.y == WallKind::periodic; }

/// The temperature the run's estimates take: the hottest thermal wall in use, the fastest
/// the gas can collide (so the snapshots a phase in collisions takes are not overestimated
/// and a refusal is certain), or T_wall, the initial temperature, which a box without
/// thermal walls keeps.
double reference_temperature(const Case& c) {
  double T = 0;
  if (c.walls.x == WallKind::thermal) T = std::max(T, c.physics.T_wall);
  if (c.walls.y == WallKind::thermal) T = std::max({T, c.physics.T_bottom, c.physics.T_top});
  return T > 0 ? T : c.physics.T_wall;
}

/// The key of a run length as given: in collisions per particle or in tau.
std::string run_key(const RunLength& r, std::string_view phase) {
  return fmt::format("particles.{}{}", phase, r.unit == RunLength::Unit::time ? "_time" : "");
}

/// Below this fraction of T_wall a cooling gas leaves what the engine represents: the
/// sampler's fourth moments of the speed (T^2, and less for the slowest disks) would leave
/// the normal doubles.
constexpr double kMinCoolingTemperature = 1e-100;
void check_particles(const Case& c, const ResourceLimits& limits) {
  const auto& d = c.derived;
  const double N = static_cast<double>(d.N);
  const GivenKey& count = c.count_key.key == "physics.N" ? c.count_key : c.size_key;
  if (d.N > kMaxParticleDisks)
    refuse(c, count, fmt::format("{}the particle engine takes at most {} disks (its cell arena is addressed with 32 "
                                 "bits)", &count == &c.count_key ? "" : fmt::format("gives N = {}: ", d.N),
                                 kMaxParticleDisks));
  if (any_periodic(c) && d.L_sigma < 3.0)
    refuse(c, c.size_key, fmt::format("gives a box side of {:.6g} sigma with {}: accepted a side of at least 3 sigma "
                                      "in a periodic box (three distinct rows of cells)", d.L_sigma, walls_text(c)));
  // Where random insertion jams (from a packing fraction of about 0.55) the engine puts the
  // disks on a square lattice, ceil(sqrt N) a row across the span their centres may take.
  const double span = std::min(c.walls.x == WallKind::periodic ? d.L_sigma : d.L_sigma - 1.0,
                               c.walls.y == WallKind::periodic ? d.L_sigma : d.L_sigma - 1.0);
  const double per_row = std::ceil(std::sqrt(N));
  const auto room = static_cast<std::int64_t>(std::floor(span / (1.0 + 1e-9)));
  if (span / per_row < 1.0 + 1e-9)
    refuse(c, count, fmt::format("{} disks in a box of side {:.6g} sigma: the engine's initial placement falls back on "
                                 "a square lattice of {} a row, which needs a spacing of at least 1 sigma across the "
                                 "{:.6g} sigma its centres may take; accepted at most {} disks in this box (packing "
                                 "fraction {:.4g})", d.N, d.L_sigma, per_row, span, room * room,
                                 static_cast<double>(room * room) * kPi / 4 / (d.L_sigma * d.L_sigma)));
  const double nu = collision_frequency(c);
  const RunEstimate run = estimated_run(c);
  const double sample_collisions = run.collisions_per_disk - run.warmup_collisions_per_disk;
  for (const auto& [phase, length, per_disk] : {std::tuple{"warmup", c.particles.warmup, run.warmup_collisions_per_disk},
                                                std::tuple{"sample", c.particles.sample, sample_collisions}}) {
    const std::string key = run_key(length, phase);
    const std::string value = fmt::format("{}", length.value);
    if (length.unit == RunLength::Unit::collisions_per_particle && length.value > 0 && d.N < 2)
      refuse(c, key, value, fmt::format("counts pair collisions, and N = 1 disk never collides: the run would never "
                                        "end; accepted: particles.{}_time (a length in tau) or N >= 2", phase));
    const double collisions = per_disk * N / 2.0;
    if (collisions > kMaxRunCollisions)
      refuse(c, key, value, fmt::format("about {:.3g} pair collisions (N/2 = {:.6g} a collision per particle{}): accepted "
                                        "at most {:g} (a 64-bit count, and 300 years at 1e8 a second): {} <= {:.3g}",
                                        collisions, N / 2,
                                        length.unit == RunLength::Unit::time
                                            ? fmt::format("; {:.4g} collisions per particle a tau", nu) : "",
                                        kMaxRunCollisions, key, length.value * kMaxRunCollisions / collisions));
  }

  if (run.final_temperature < kMinCoolingTemperature) {
    const bool in_sample = run.warmup_temperature >= kMinCoolingTemperature;
    const RunLength& length = in_sample ? c.particles.sample : c.particles.warmup;
    const char* phase = in_sample ? "sample" : "warmup";
    // The whole run's collisions a disk (or its time) at which Haff's law reaches the bound.
    const double most_time = run.haff_time * (std::pow(kMinCoolingTemperature, -0.5) - 1);
    const double most_collisions = -0.5 * std::log(kMinCoolingTemperature) * nu * run.haff_time;
    refuse(c, run_key(length, phase), fmt::format("{}", length.value),
           fmt::format("the gas loses energy ({}) and no thermal wall feeds it: it cools by Haff's law, T = T_wall / "
                       "(1 + t / t_H)^2 with t_H = {:.4g} tau (estimate), to about {:.3g} T_wall at the run's end "
                       "(t = {:.3g} tau, {:.4g} collisions a disk): below the {:g} T_wall the engine represents; "
                       "accepted: a run of at most {:.4g} collisions a disk or {:.4g} tau in all",
                       c.physics.alpha < 1 ? "inelastic collisions" : "inelastic walls", run.haff_time,
                       run.final_temperature, run.end_time, run.collisions_per_disk, kMinCoolingTemperature,
                       most_collisions, most_time));
  }

  const double interval = sample_interval(c), free_time = 1.0 / nu;
  const std::string interval_value = fmt::format("{}{}", c.particles.sample_interval,
                                                 c.particles.sample_interval > 0
                                                     ? "" : fmt::format(" (the default: {:.4g} tau)", interval));
  const std::string interval_accepted =
      fmt::format("0 (half a mean free time at T_wall) or a time in tau of at least {:.4g} (1/{:g} of the mean free "
                  "time 1/nu = {:.4g} tau, nu = 2 sqrt(pi) n sigma sqrt(T/m) at T = {:g})",
                  free_time / kMaxSnapshotsPerFreeTime, kMaxSnapshotsPerFreeTime, free_time, reference_temperature(c));
  const double snapshots = estimated_snapshots(c);
  if (c.particles.sample.value > 0) {
    if (interval < free_time / kMaxSnapshotsPerFreeTime)
      refuse(c, "particles.sample_interval", interval_value,
             fmt::format("{:.3g} snapshots a mean free time ({:.3g} in the sample phase; each visits every disk): "
                         "accepted {}", free_time / interval, snapshots, interval_accepted));
    if (snapshots > kMaxSnapshots)
      refuse(c, run_key(c.particles.sample, "sample"), fmt::format("{}", c.particles.sample.value),
             fmt::format("takes about {:.3g} field snapshots at particles.sample_interval = {:.4g} tau{}: accepted at "
                         "most {:g} (the field sampler counts them in an int): a shorter sample phase or a longer "
                         "interval", snapshots, interval,
                         std::isfinite(run.haff_time)
                             ? fmt::format(" (the gas cools by Haff's law, t_H = {:.4g} tau: the sample phase lasts "
                                           "{:.3g} tau)", run.haff_time, run.end_time - run.warmup_time)
                             : "",
                         kMaxSnapshots));
    const double end_time = run.end_time;
    if (end_time / interval > kMaxIntervalsInRun)
      refuse(c, "particles.sample_interval", interval_value,
             fmt::format("the run ends near t = {:.3g} tau, {:.3g} intervals: accepted at most 2^52 intervals in a run "
                         "(beyond, t + interval rounds to t): an interval of at least {:.3g} tau",
                         end_time, end_time / interval, end_time / kMaxIntervalsInRun));
  }

  const double engine = kEngineBytesPerDisk * N;
  const double bins = static_cast<double>(c.particles.grid[0]) * c.particles.grid[1];
  const double sampler = kSamplerBytesPerBin * bins, series = kSeriesBytesPerSnapshot * snapshots;
  const double total = engine + sampler + series;
  if (total > limits.memory_bytes) {
    const std::string formula = fmt::format(
        "needs about {} (the engine {:.3g} kB a disk x {}, the field sampler {:.3g} kB a bin x {:g}, the snapshot series "
        "{:g} B a snapshot x {:.3g}): more than this machine's {} of physical memory",
        bytes_text(total), kEngineBytesPerDisk / 1e3, d.N, kSamplerBytesPerBin / 1e3, bins, kSeriesBytesPerSnapshot,
        snapshots, bytes_text(limits.memory_bytes));
    if (sampler >= engine && sampler >= series)
      refuse(c, "particles.grid", fmt::format("[{}, {}]", c.particles.grid[0], c.particles.grid[1]),
             formula + fmt::format("; accepted at most about {:.3g} bins",
                                   std::max(0.0, limits.memory_bytes - engine - series) / kSamplerBytesPerBin));
    if (engine >= series)
      refuse(c, count, formula + fmt::format("; accepted at most about {:.3g} disks",
                                             std::max(0.0, limits.memory_bytes - sampler - series) / kEngineBytesPerDisk));
    refuse(c, "particles.sample_interval", interval_value, formula + "; accepted: a longer interval or a shorter sample");
  }
}

void check_memory_of_continuum(const Case& c, CaseUse use, const ResourceLimits& limits) {
  const double bytes = estimated_memory_bytes(c, use);
  if (bytes <= limits.memory_bytes) return;
  const auto [nx, ny] = c.continuum.grid;
  // The largest square grid that fits, for the message.
  Case fitting = c;
  int side = 4;
  for (int step = 1 << 15; step > 0; step /= 2) {
    fitting.continuum.grid = {side + step, side + step};
    if (side + step <= 65536 && estimated_memory_bytes(fitting, use) <= limits.memory_bytes) side += step;
  }
  const std::string formula =
      use == CaseUse::base_state
          ? fmt::format("about {:g} kB a cell", kBaseStateBytesPerCell / 1e3)
          : fmt::format("{} x {} cells of {} unknowns with continuum.model = \"{}\"; the LU factor about {:g} B x "
                        "unknowns x unknowns a cell x log2(cells)",
                        nx, ny, continuum_model(c.continuum.model).unknowns_per_cell, c.continuum.model,
                        kFactorBytes);
  refuse(c, "continuum.grid", fmt::format("[{}, {}]", nx, ny),
         fmt::format("needs about {} ({}): more than this machine's {} of physical memory; accepted a grid of at most "
                     "about [{}, {}]", bytes_text(bytes), formula, bytes_text(limits.memory_bytes), side, side));
}

/// The continuum models' walls are at rest and at one temperature each. Throws OutOfScope.
void check_walls_within_the_models(const Case& c) {
  if (c.physics.T_wave != 0.0)
    throw OutOfScope(fmt::format("{}: physics.T_wave = {}: the continuum models' thermal walls each have one "
                                 "temperature; a temperature wave along them (thermal creep) is the particle engine's",
                                 c.source, c.physics.T_wave));
  if (c.physics.U_bottom != 0.0 || c.physics.U_top != 0.0)
    throw OutOfScope(fmt::format("{}: physics.U_bottom = {}, physics.U_top = {}: the continuum models have walls at "
                                 "rest; moving walls (Couette flow) are the particle engine's", c.source,
                                 c.physics.U_bottom, c.physics.U_top));
}

void check_base_state(const Case& c, const ResourceLimits& limits) {
  check_walls_within_the_models(c);
  if (c.continuum.walls != ContinuumWalls::fixed)
    throw OutOfScope(fmt::format("{}: continuum.walls = \"{}\": the hydrostatic base state (u = 0) has fixed walls; "
                                 "with kinetic walls the slip and creep drive a flow: use zerog flow", c.source,
                                 to_string(c.continuum.walls)));
  if (c.physics.gravity != 0.0)
    throw OutOfScope(fmt::format("{}: physics.gravity = {}: the hydrostatic base state is computed without gravity "
                                 "(with gravity and dissipative sidewalls none exists): use zerog flow", c.source,
                                 c.physics.gravity));
  if (!any_thermal(c))
    throw OutOfScope(fmt::format("{}: {}: a hydrostatic base state needs a pair of thermal walls (the only energy "
                                 "source)", c.source, walls_text(c)));
  check_memory_of_continuum(c, CaseUse::base_state, limits);
}

void check_flow_problem(const Case& c, const ResourceLimits& limits) {
  check_walls_within_the_models(c);
  const ContinuumModelInfo& model = continuum_model(c.continuum.model);
  const bool walls = c.walls.x != WallKind::periodic || c.walls.y != WallKind::periodic;
  if (model.needs_kinetic_walls && walls && c.continuum.walls != ContinuumWalls::kinetic)
    throw InputError(fmt::format("{}: continuum.model = \"{}\" with continuum.walls = \"fixed\": {} take their wall "
                                 "conditions from the kinetic theory; accepted: continuum.walls = \"kinetic\"",
                                 c.source, c.continuum.model, model.description));
  if (!any_thermal(c)) {
    for (WallKind w : {c.walls.x, c.walls.y})
      if (w == WallKind::inelastic && c.physics.alpha_w < 1.0)
        throw InputError(
            fmt::format("{}: physics.alpha_w = {} with {}: without thermal walls the box has no steady or homogeneous "
                        "state to perturb; accepted: a pair of thermal walls, or walls that lose no energy",
                        c.source, c.physics.alpha_w, walls_text(c)));
    if (c.physics.gravity != 0.0)
      throw OutOfScope(fmt::format("{}: physics.gravity = {} without thermal walls: the continuum solvers need a "
                                   "pair of thermal walls with gravity", c.source, c.physics.gravity));
  }
  check_continuum_grid(model, {c.walls.x, c.walls.y}, c.continuum.grid[0], c.continuum.grid[1]);
  check_memory_of_continuum(c, CaseUse::flow_problem, limits);
}

}  // namespace

std::string_view commands_of(CaseUse use) {
  switch (use) {
    case CaseUse::particles: return "simulate, onset, sweep";
    case CaseUse::base_state: return "basestate";
    case CaseUse::flow_problem: return "stability, threshold";
    case CaseUse::steady_flow: return "flow";
  }
  return "?";
}

ResourceLimits ResourceLimits::of_this_machine() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return {pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page)
                                : std::numeric_limits<double>::infinity()};
}

double collision_frequency(const Case& c) {
  return 2.0 * std::sqrt(kPi) * c.derived.number_density * std::sqrt(reference_temperature(c));
}

double sample_interval(const Case& c) {
  return c.particles.sample_interval > 0 ? c.particles.sample_interval
                                         : 0.5 * c.derived.lambda_sigma / std::sqrt(kPi * c.physics.T_wall / 2);
}

double log_interval(const Case& c) {
  return c.particles.log_interval > 0 ? c.particles.log_interval
                                      : 10 * c.derived.lambda_sigma / std::sqrt(kPi * c.physics.T_wall / 2);
}

double haff_time(const Case& c) {
  if (any_thermal(c)) return std::numeric_limits<double>::infinity();
  // Both losses go as T^(3/2), so zeta(T) = zeta(T_wall) sqrt(T / T_wall) and dT/dt = -zeta T
  // integrates to Haff's law. The collisions: chi nu0 zeta*(alpha). An inelastic wall of side
  // L takes (1 - alpha_w^2) n T sqrt(T / (2 pi)) a unit length from a uniform gas of energy n T
  // a unit area (the flux-weighted mean of v_n^2 / 2 of a Maxwellian).
  const double T0 = c.physics.T_wall;
  const double chi = contact_value(c.derived.packing_fraction);
  double zeta = c.derived.N < 2 ? 0.0 : chi * collision_frequency(c) * transport_coefficients(c.physics.alpha).zeta;
  for (WallKind w : {c.walls.x, c.walls.y})
    if (w == WallKind::inelastic)
      zeta += 2.0 / c.derived.L_sigma * (1 - c.physics.alpha_w * c.physics.alpha_w) * std::sqrt(T0 / (2 * kPi));
  return zeta > 0 ? 2 / zeta : std::numeric_limits<double>::infinity();
}

RunEstimate estimated_run(const Case& c) {
  // Collisions a disk by time t: the integral of nu sqrt(T / T_wall), nu t_H ln(1 + t / t_H)
  // in a cooling gas, nu t otherwise (nu at the reference temperature).
  RunEstimate e;
  e.haff_time = haff_time(c);
  const double nu = collision_frequency(c), t_H = e.haff_time;
  const bool cools = std::isfinite(t_H);
  const auto collisions_by = [&](double t) { return cools ? nu * t_H * std::log1p(t / t_H) : nu * t; };
  const auto time_of = [&](double k) { return cools ? t_H * std::expm1(k / (nu * t_H)) : k / nu; };
  // T / T_wall at collisions a disk k: exp(-2 k / (nu t_H)) (not through t, which may overflow).
  const auto temperature_at = [&](double k) { return cools ? std::exp(-2 * k / (nu * t_H)) : 1.0; };
  const auto advance = [&](const RunLength& r, double& t, double& k) {
    if (r.unit == RunLength::Unit::time) {
      t += r.value;
      k = collisions_by(t);
    } else {
      k += r.value;
      t = time_of(k);
    }
  };
  double t = 0, k = 0;
  advance(c.particles.warmup, t, k);
  e.warmup_time = t, e.warmup_collisions_per_disk = k, e.warmup_temperature = temperature_at(k);
  advance(c.particles.sample, t, k);
  e.end_time = t, e.collisions_per_disk = k, e.final_temperature = temperature_at(k);
  return e;
}

double estimated_snapshots(const Case& c) {
  const RunEstimate e = estimated_run(c);
  return (e.end_time - e.warmup_time) / sample_interval(c);
}

double estimated_memory_bytes(const Case& c, CaseUse use) {
  const double cells = static_cast<double>(c.continuum.grid[0]) * c.continuum.grid[1];
  switch (use) {
    case CaseUse::particles:
      return kEngineBytesPerDisk * static_cast<double>(c.derived.N) +
             kSamplerBytesPerBin * c.particles.grid[0] * c.particles.grid[1] +
             kSeriesBytesPerSnapshot * estimated_snapshots(c);
    case CaseUse::base_state: return kBaseStateBytesPerCell * cells;
    case CaseUse::flow_problem:
    case CaseUse::steady_flow: {
      const double per_cell = continuum_model(c.continuum.model).unknowns_per_cell;
      return kFactorBytes * per_cell * cells * per_cell * std::log2(std::max(cells, 2.0));
    }
  }
  return 0;
}

void check_continuum_grid(const ContinuumModelInfo& model, const std::array<WallKind, 2>& walls, int nx, int ny) {
  auto least_along = [&](WallKind w) {
    return w != WallKind::periodic ? std::max(model.least_cells_between_walls, kMinContinuumCells) : kMinContinuumCells;
  };
  const int least = std::max(least_along(walls[0]), least_along(walls[1]));
  if (nx < least_along(walls[0]) || ny < least_along(walls[1]))
    throw InputError(fmt::format("continuum.grid = [{}, {}]: the discretisation needs at least {} cells a side{}", nx,
                                 ny, least,
                                 least > kMinContinuumCells ? fmt::format(" with continuum.model = \"{}\"", model.key)
                                                            : ""));
}

void check_flow_energy_source(std::string_view source, const std::array<WallKind, 2>& walls) {
  if (walls[0] != WallKind::thermal && walls[1] != WallKind::thermal)
    throw OutOfScope(fmt::format("{}: walls.x = \"{}\", walls.y = \"{}\": a steady flow needs a pair of thermal walls "
                                 "(the only energy source)", source, to_string(walls[0]), to_string(walls[1])));
}

void check_case_for(const Case& c, CaseUse use, const ResourceLimits& limits) {
  switch (use) {
    case CaseUse::particles: return check_particles(c, limits);
    case CaseUse::base_state: return check_base_state(c, limits);
    case CaseUse::flow_problem: return check_flow_problem(c, limits);
    case CaseUse::steady_flow:
      check_flow_problem(c, limits);
      return check_flow_energy_source(c.source, {c.walls.x, c.walls.y});
  }
}

std::vector<CaseVerdict> check_case(const Case& c, const ResourceLimits& limits) {
  std::vector<CaseVerdict> verdicts;
  for (CaseUse use : kCaseUses) {
    CaseVerdict v{use, "", false};
    try {
      check_case_for(c, use, limits);
    } catch (const OutOfScope& e) {
      v.refusal = e.what(), v.out_of_scope = true;
    } catch (const InputError& e) {
      v.refusal = e.what();
    }
    verdicts.push_back(std::move(v));
  }
  // One line a reason, with every use that gives it (stability and flow share their rules).
  std::vector<std::pair<std::string, std::string>> reasons;
  for (const auto& v : verdicts) {
    if (v.refusal.empty() || v.out_of_scope) continue;
    auto same = std::find_if(reasons.begin(), reasons.end(), [&](const auto& r) { return r.first == v.refusal; });
    if (same == reasons.end()) reasons.emplace_back(v.refusal, std::string(commands_of(v.use)));
    else same->second += ", " + std::string(commands_of(v.use));
  }
  if (!reasons.empty()) {
    std::string text;
    for (const auto& [reason, commands] : reasons)
      text += fmt::format("{}{} (refused by {})", text.empty() ? "" : "\n", reason, commands);
    throw InputError(text);
  }
  return verdicts;
}

}  // namespace zerog
