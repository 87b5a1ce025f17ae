#include "zerog/coupling/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "zerog/core/errors.hpp"
#include "zerog/core/field_file.hpp"
#include "zerog/core/flow_diagnostics.hpp"
#include "zerog/coupling/onset.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/version.hpp"
#include "zerog/particles/run.hpp"
#include "point_folders.hpp"

namespace zerog::coupling {
namespace fs = std::filesystem;
namespace {

std::vector<double> number_list(const toml::table& t, const std::string& source, const char* key,
                                double low, bool low_open, double high, const std::vector<double>& fallback) {
  const toml::node* node = t.get(key);
  if (!node) return fallback;
  const auto* array = node->as_array();
  std::vector<double> values;
  if (array)
    for (const auto& item : *array) {
      if (auto v = item.value<double>()) values.push_back(*v);
      else array = nullptr;
    }
  if (!array || values.empty())
    throw InputError(fmt::format("{}: {} must be a non-empty list of numbers", source, key));
  for (double v : values)
    if (!((low_open ? v > low : v >= low) && v <= high))
      throw InputError(fmt::format("{}: {} = {}: out of range: accepted {} {} {} <= {}", source, key, v, low,
                                   low_open ? "<" : "<=", key, high));
  return values;
}

std::optional<nlohmann::json> finished_summary(const fs::path& folder) {
  std::error_code ec;
  if (!fs::exists(folder / "summary.json", ec)) return std::nullopt;
  try {
    auto j = read_json(folder / "summary.json");
    if (j.contains("collisions")) return j;
  } catch (const InputError&) {
  }
  return std::nullopt;  // damaged: rerun
}

/// Why a point failed (failed.json), if it did: such a point is reported, not rerun.
std::optional<std::string> failure_of(const fs::path& folder) {
  std::error_code ec;
  if (!fs::exists(folder / kFailedRecord, ec)) return std::nullopt;
  try {
    return read_json(folder / kFailedRecord).value("failure", "unknown failure");
  } catch (const InputError&) {
    return std::nullopt;  // damaged record: rerun the point
  }
}

}  // namespace

SweepPlan with_command_line(SweepPlan plan, const std::vector<Override>& overrides) {
  plan.command_line.insert(plan.command_line.end(), overrides.begin(), overrides.end());
  plan.overrides.insert(plan.overrides.end(), overrides.begin(), overrides.end());
  if (!overrides.empty()) load_case(plan.base_case, plan.overrides);  // a bad --set fails here, not at a point
  return plan;
}

void keep_sweep_files(const SweepPlan& plan, const fs::path& out) {
  auto table = toml::parse_file(plan.file.string());
  table.insert_or_assign("case", "base_case.toml");
  std::ifstream base(plan.base_case, std::ios::binary);
  std::ostringstream base_text, sweep_text;
  base_text << base.rdbuf();
  sweep_text << "# The sweep file this folder was made from, its case the copy beside it (zerog sweep).\n" << table
             << "\n";
  write_text_atomically(out / "base_case.toml", base_text.str());
  write_text_atomically(out / "sweep.toml", sweep_text.str());
}

bool is_sweep_file(const fs::path& file) {
  try {
    const auto t = toml::parse_file(file.string());
    return t.contains("case") && !t.contains("physics");
  } catch (const toml::parse_error&) {
    return false;
  }
}

SweepPlan load_sweep(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw InputError(fmt::format("{}: no such sweep file", file.string()));
  toml::table t;
  try {
    t = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: malformed TOML: {}", file.string(), e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  const std::string source = file.string();
  for (const auto& [key, node] : t) {
    static const std::set<std::string> known{"case",        "L_over_lambda", "alpha",  "alpha_w",  "replicas",
                                             "warmup_time", "sample_time",   "region", "fit_above", "set"};
    if (!known.count(std::string(key.str())))
      throw InputError(fmt::format("{}: unknown key '{}'; accepted keys: case, L_over_lambda, alpha, alpha_w, "
                                   "replicas, warmup_time, sample_time, region, fit_above, set", source, key.str()));
  }
  SweepPlan plan;
  plan.file = fs::absolute(file);
  const auto case_name = t["case"].value<std::string>();
  if (!case_name) throw InputError(fmt::format("{}: case = \"FILE.toml\" (the base case) is required", source));
  plan.base_case = file.parent_path() / *case_name;
  if (const auto* set = t["set"].as_table())
    for (const auto& [key, node] : *set) {
      std::ostringstream value;
      if (auto s = node.value_exact<std::string>()) value << *s;
      else node.visit([&](const auto& v) { value << v; });
      plan.overrides.push_back({std::string(key.str()), value.str()});
    }
  const Case base = load_case(plan.base_case, plan.overrides);
  plan.base_seed = base.particles.seed;
  const auto Ls = number_list(t, source, "L_over_lambda", 0, true, 1e9, {base.derived.L_over_lambda});
  const auto alphas = number_list(t, source, "alpha", 0, true, 1, {base.physics.alpha});
  const auto alpha_ws = number_list(t, source, "alpha_w", 0, false, 1, {base.physics.alpha_w});
  // Run lengths in time: the sweep's, then the last [[region]] that holds the point.
  auto time_of = [&](const toml::table& table, const std::string& where, const char* key) -> std::optional<double> {
    const toml::node* node = table.get(key);
    if (!node) return std::nullopt;
    const auto v = node->value<double>();
    if (!v || !(*v > 0) || !std::isfinite(*v))
      throw InputError(fmt::format("{}: {}{}: must be a time in tau > 0", source, where, key));
    return *v;
  };
  struct Region {
    double alpha_low = 0, alpha_high = 1, alpha_w_low = 0, alpha_w_high = 1;
    std::optional<double> warmup_time, sample_time;
  };
  const Region global{0, 1, 0, 1, time_of(t, "", "warmup_time"), time_of(t, "", "sample_time")};
  std::vector<Region> regions;
  if (const toml::node* node = t.get("region")) {
    const auto* array = node->as_array();
    if (!array) throw InputError(fmt::format("{}: region must be an array of tables ([[region]])", source));
    for (std::size_t k = 0; k < array->size(); ++k) {
      const auto* table = array->get(k)->as_table();
      const std::string where = fmt::format("region {}: ", k + 1);
      if (!table) throw InputError(fmt::format("{}: {}must be a table ([[region]])", source, where));
      for (const auto& [key, value] : *table)
        if (!std::set<std::string>{"alpha", "alpha_w", "warmup_time", "sample_time"}.count(std::string(key.str())))
          throw InputError(fmt::format("{}: {}unknown key '{}'; accepted keys: alpha = [low, high], alpha_w = [low, "
                                       "high], warmup_time, sample_time", source, where, key.str()));
      Region r{0, 1, 0, 1, time_of(*table, where, "warmup_time"), time_of(*table, where, "sample_time")};
      for (const char* key : {"alpha", "alpha_w"}) {
        const auto range = number_list(*table, source + ": " + where.substr(0, where.size() - 2), key, 0, false, 1, {0, 1});
        if (range.size() != 2 || range[0] > range[1])
          throw InputError(fmt::format("{}: {}{} = [low, high] with low <= high", source, where, key));
        (key == std::string("alpha") ? r.alpha_low : r.alpha_w_low) = range[0];
        (key == std::string("alpha") ? r.alpha_high : r.alpha_w_high) = range[1];
      }
      regions.push_back(r);
    }
  }
  auto lengths_of = [&](double alpha, double alpha_w) {
    Region chosen = global;
    for (const auto& r : regions)
      if (alpha >= r.alpha_low && alpha <= r.alpha_high && alpha_w >= r.alpha_w_low && alpha_w <= r.alpha_w_high) {
        if (r.warmup_time) chosen.warmup_time = r.warmup_time;
        if (r.sample_time) chosen.sample_time = r.sample_time;
      }
    std::vector<Override> lengths;
    if (chosen.warmup_time) lengths.push_back({"particles.warmup_time", fmt::format("{}", *chosen.warmup_time)});
    if (chosen.sample_time) lengths.push_back({"particles.sample_time", fmt::format("{}", *chosen.sample_time)});
    return lengths;
  };
  if (const toml::node* node = t.get("fit_above")) {
    const auto v = node->value<double>();
    if (!v || !(*v >= 0 && *v <= 1))
      throw InputError(fmt::format("{}: fit_above: accepted a number from 0 to 1 (the amplitude fits use the points "
                                   "with alpha_w >= it)", source));
    plan.fit_min = *v;
  }
  const auto replicas = t["replicas"].value<std::int64_t>().value_or(1);
  if (replicas < 1 || replicas > 1000) throw InputError(fmt::format("{}: replicas = {}: accepted 1 to 1000", source, replicas));
  for (double L : Ls)
    for (int r = 0; r < replicas; ++r) {
      std::vector<std::pair<double, double>> pairs;
      for (double a : alphas)
        for (double aw : alpha_ws) pairs.push_back({a, aw});
      if (std::find(pairs.begin(), pairs.end(), std::pair{1.0, 1.0}) == pairs.end()) pairs.insert(pairs.begin(), {1.0, 1.0});
      for (auto [a, aw] : pairs)
        plan.points.push_back({L, a, aw, r, fmt::format("L{:g}_alpha{:g}_alphaw{:g}_r{}", L, a, aw, r), lengths_of(a, aw)});
    }
  return plan;
}

Case point_case(const SweepPlan& plan, const SweepPoint& p) {
  auto overrides = plan.overrides;
  overrides.push_back({"physics.L_over_lambda", fmt::format("{}", p.L_over_lambda)});
  overrides.push_back({"physics.alpha", fmt::format("{}", p.alpha)});
  overrides.push_back({"physics.alpha_w", fmt::format("{}", p.alpha_w)});
  overrides.push_back({"particles.seed", fmt::format("{}", plan.base_seed + static_cast<std::uint64_t>(p.replica))});
  overrides.insert(overrides.end(), p.lengths.begin(), p.lengths.end());
  return load_case(plan.base_case, overrides);
}

std::vector<Case> checked_point_cases(const SweepPlan& plan, const ResourceLimits& limits) {
  std::vector<Case> cases;
  for (const auto& point : plan.points) {
    try {
      cases.push_back(point_case(plan, point));
      check_case_for(cases.back(), CaseUse::particles, limits);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: point {} (L/lambda {:g}, alpha {:g}, alpha_w {:g}): {}", plan.file.string(),
                                   point.name, point.L_over_lambda, point.alpha, point.alpha_w, e.what()));
    }
  }
  return cases;
}

void reconcile_sweep_points(const SweepPlan& plan, const fs::path& out, bool rerun_changed) {
  std::set<std::string> names;
  for (const auto& p : plan.points)  // folder names keep 6 significant digits: closer values would share one
    if (!names.insert(p.name).second)
      throw InputError(fmt::format("{}: two points share the folder {}: accepted values that differ in their first 6 "
                                   "significant digits", plan.file.string(), p.name));
  PointFolders points("sweep", out, rerun_changed);
  for (const auto& p : plan.points) {
    const fs::path folder = out / "points" / p.name;
    points.take(folder, p.name, PointFolders::recorded_identity(folder), point_case(plan, p).parameters);
  }
  points.finish();
}

void run_sweep_points(const SweepPlan& plan, const fs::path& out, int rank, int ranks, bool progress) {
  const auto start = std::chrono::steady_clock::now();
  int done = 0, mine = 0;
  for (std::size_t k = 0; k < plan.points.size(); ++k) mine += static_cast<int>(k % ranks) == rank;
  for (std::size_t k = 0; k < plan.points.size(); ++k) {
    if (static_cast<int>(k % ranks) != rank) continue;
    const auto& p = plan.points[k];
    const fs::path folder = out / "points" / p.name;
    if (!finished_summary(folder) && !failure_of(folder)) {
      const Case c = point_case(plan, p);
      std::error_code ec;
      if (fs::exists(folder / "summary.json", ec)) fs::remove(folder / "summary.json", ec);  // damaged
      // A signal stops the sweep (the point's checkpoint is written); a damaged checkpoint
      // restarts the point; a failure of the physics (inelastic collapse, ...) is recorded
      // in failed.json and the sweep goes on.
      auto attempt = [&](bool fresh) -> std::optional<std::string> {
        try {
          particles::run_simulation(c, {folder, fresh, false});
          return std::nullopt;
        } catch (const DamagedCheckpoint&) {
          throw;
        } catch (const RuntimeFailure& e) {
          if (std::string(e.what()).find("interrupted by signal") != std::string::npos) throw;
          return std::string(e.what());
        }
      };
      std::optional<std::string> failure;
      try {
        failure = attempt(false);
      } catch (const DamagedCheckpoint& e) {
        fmt::print(stderr, "zerog sweep: rank {}: point {}: {}; the point starts again\n", rank, p.name, e.what());
        fs::remove(folder / "checkpoint.bin", ec);
        failure = attempt(true);
      }
      if (failure) {
        write_json_atomically(folder / kFailedRecord, {{"failure", *failure}, {"parameters", c.parameters}});
        if (progress) fmt::print(stderr, "zerog sweep: rank {}: point {} failed: {}\n", rank, p.name, *failure);
      }
    }
    ++done;
    if (progress) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      fmt::print(stderr, "zerog sweep: rank {}: {}/{} points ({}) | {:.0f} s | ETA {:.0f} s\n", rank, done, mine, p.name,
                 elapsed, elapsed / done * (mine - done));
    }
  }
}

nlohmann::json aggregate_sweep(const SweepPlan& plan, const fs::path& out) {
  std::map<std::pair<double, int>, double> baseline;  // (L, replica) -> mean |vorticity|
  std::map<std::pair<double, int>, double> baseline_err;
  std::vector<nlohmann::json> summaries;
  for (const auto& p : plan.points) {
    auto s = finished_summary(out / "points" / p.name);
    if (!s) {
      if (auto failure = failure_of(out / "points" / p.name)) {
        if (p.alpha == 1.0 && p.alpha_w == 1.0)
          throw RuntimeFailure(fmt::format("the noise baseline {} failed: {}", p.name, *failure));
        summaries.push_back({{"failure", *failure}});
        continue;
      }
      throw RuntimeFailure(fmt::format("sweep point {} is not finished", p.name));
    }
    if (!s->contains("n_cells"))
      throw InputError(fmt::format("sweep point {} has no fields: its sample phase is too short for error bars; "
                                   "lengthen particles.sample in the sweep's [set]", p.name));
    summaries.push_back(*s);
    if (p.alpha == 1.0 && p.alpha_w == 1.0)
      baseline[{p.L_over_lambda, p.replica}] = (*s)["mean_abs_vorticity"].get<double>(),
      baseline_err[{p.L_over_lambda, p.replica}] = (*s)["mean_abs_vorticity_err"].get<double>();
  }
  nlohmann::json points = nlohmann::json::array(), not_steady = nlohmann::json::array();
  // (L, alpha) -> alpha_w -> replicas found convective / total
  std::map<std::pair<double, double>, std::map<double, std::pair<int, int>>> table;
  for (std::size_t k = 0; k < plan.points.size(); ++k) {
    const auto& p = plan.points[k];
    const auto& s = summaries[k];
    if (s.contains("failure")) {  // no fields: it counts for no threshold
      points.push_back({{"name", p.name}, {"L_over_lambda", p.L_over_lambda}, {"alpha", p.alpha}, {"alpha_w", p.alpha_w},
                        {"replica", p.replica}, {"failure", s["failure"]}, {"indicator", nullptr},
                        {"indicator_err", nullptr}, {"u_max", nullptr}, {"u_max_err", nullptr}, {"n_cells", nullptr},
                        {"n_flow_centers", nullptr}, {"convective", nullptr}, {"steady_state", nullptr},
                        {"wall_seconds", nullptr}});
      continue;
    }
    const double w0 = baseline[{p.L_over_lambda, p.replica}], e0 = baseline_err[{p.L_over_lambda, p.replica}];
    const double w = s["mean_abs_vorticity"].get<double>(), e = s["mean_abs_vorticity_err"].get<double>();
    // The baseline is equilibrium: whatever it shows is noise (a false alarm at most).
    const bool baseline = p.alpha == 1.0 && p.alpha_w == 1.0;
    const bool convective = !baseline && s["n_cells"].get<int>() >= 1;
    points.push_back({{"name", p.name}, {"L_over_lambda", p.L_over_lambda}, {"alpha", p.alpha}, {"alpha_w", p.alpha_w},
                      {"replica", p.replica}, {"indicator", w - w0}, {"indicator_err", std::hypot(e, e0)},
                      {"u_max", s["u_max"]}, {"u_max_err", s["u_max_err"]}, {"n_cells", s["n_cells"]},
                      {"n_flow_centers", s["n_flow_centers"]}, {"convective", convective}, {"baseline", baseline},
                      {"amplitudes", s.value("amplitudes", nlohmann::json(nullptr))},
                      {"steady_state", s["steady_state"]}, {"error_bars_reliable", s.value("error_bars_reliable", true)},
                      {"sim_time", s.value("sim_time", 0.0)}, {"wall_seconds", s["wall_seconds"]}});
    std::vector<std::string> reasons;
    if (!s["steady_state"].get<bool>())
      reasons.push_back("the kinetic energy drifts between the two halves of the sample: lengthen the warmup");
    if (!s.value("error_bars_reliable", true))
      reasons.push_back(fmt::format("only {} blocks of two correlation times ({:.4g} tau): lengthen the sample",
                                    s.value("blocks", 0), s.value("correlation_time", 0.0)));
    if (!reasons.empty()) not_steady.push_back({{"name", p.name}, {"reasons", reasons}});
    auto& cell = table[{p.L_over_lambda, p.alpha}][p.alpha_w];
    cell.first += convective, cell.second += 1;
  }
  nlohmann::json thresholds = nlohmann::json::array();
  for (const auto& [key, by_alpha_w] : table) {
    // The run of convective alpha_w (by at least half of the replicas) that starts at the
    // lowest one swept; its top and the next higher alpha_w bracket the threshold. A
    // convective point above a quiet one is listed as isolated and moves nothing: with a
    // 1 % false-alarm rate per point, a map of 100 points holds about one.
    std::optional<double> highest, above;
    nlohmann::json isolated = nlohmann::json::array();
    bool run = true;
    for (const auto& [alpha_w, count] : by_alpha_w) {
      const bool convective = 2 * count.first >= count.second && count.first > 0;
      if (run && convective) {
        highest = alpha_w;
      } else if (run) {
        run = false;
        if (highest) above = alpha_w;
      } else if (convective) {
        isolated.push_back(alpha_w);
      }
    }
    nlohmann::json entry = {{"L_over_lambda", key.first}, {"alpha", key.second}, {"isolated_convective", isolated}};
    if (!highest) {
      entry.update({{"alpha_w_th", nullptr}, {"alpha_w_th_low", nullptr}, {"alpha_w_th_high", nullptr}});
    } else {
      const double high = above.value_or(*highest);
      entry.update({{"alpha_w_th", 0.5 * (*highest + high)}, {"alpha_w_th_low", *highest}, {"alpha_w_th_high", high}});
    }
    thresholds.push_back(entry);
  }
  // Amplitude curves along alpha_w per (L, alpha) and pattern: replicas averaged with
  // inverse-variance weights, then both forms fitted.
  nlohmann::json amplitude_fits = nlohmann::json::array();
  for (const auto& [key, by_alpha_w] : table) {
    for (std::size_t a = 0; a < flow_patterns().size(); ++a) {
      AmplitudeData curve;
      for (const auto& [alpha_w, count] : by_alpha_w) {
        double weight = 0, weighted = 0;
        for (const auto& p : points)
          if (p["L_over_lambda"] == key.first && p["alpha"] == key.second && p["alpha_w"] == alpha_w &&
              p.contains("amplitudes") && p["amplitudes"].is_array() && p["amplitudes"][a]["error"].is_number()) {
            const double e = p["amplitudes"][a]["error"].get<double>();
            if (e > 0) weight += 1 / (e * e), weighted += p["amplitudes"][a]["value"].get<double>() / (e * e);
          }
        if (weight > 0)
          curve.alpha_w.push_back(alpha_w), curve.value.push_back(weighted / weight), curve.error.push_back(1 / std::sqrt(weight));
      }
      nlohmann::json entry = fit_amplitude_curve(curve, plan.fit_min);
      entry.update({{"L_over_lambda", key.first}, {"alpha", key.second}, {"pattern", flow_patterns()[a].name},
                    {"alpha_w", curve.alpha_w}, {"value", curve.value}, {"error", curve.error}});
      amplitude_fits.push_back(entry);
    }
  }
  nlohmann::json set = nlohmann::json::array();
  for (const auto& o : plan.command_line) set.push_back(o.key + "=" + o.value);
  return {{"command", "sweep"}, {"zerog_version", version()}, {"sweep_file", plan.file.string()},
          {"base_case", plan.base_case.string()}, {"set", set},
          {"criterion", "convective: at least one convective cell (stream-function extremum above the threshold a "
                        "noise-only field exceeds with probability 1 %), the alpha = alpha_w = 1 baseline never; "
                        "alpha_w_th between the top of the run of convective alpha_w that starts at the lowest one "
                        "swept and the next higher alpha_w swept"},
          {"points", points}, {"thresholds", thresholds}, {"amplitude_fits", amplitude_fits},
          {"not_steady", not_steady}};
}

void write_sweep_table(const fs::path& path, const nlohmann::json& aggregate) {
  std::vector<std::pair<std::string, std::vector<double>>> columns;
  for (const char* key : {"L_over_lambda", "alpha", "alpha_w", "replica", "indicator", "indicator_err", "u_max",
                          "u_max_err", "n_cells", "n_flow_centers", "convective", "steady_state", "wall_seconds"}) {
    std::vector<double> column;
    for (const auto& p : aggregate["points"])
      column.push_back(p[key].is_null()      ? std::nan("")  // a failed point
                       : p[key].is_boolean() ? (p[key].get<bool>() ? 1.0 : 0.0)
                                             : p[key].get<double>());
    columns.emplace_back(key, std::move(column));
  }
  for (std::size_t a = 0; a < flow_patterns().size(); ++a)
    for (const char* part : {"value", "error"}) {
      std::vector<double> column;
      for (const auto& p : aggregate["points"]) {
        const auto* amplitudes = p.contains("amplitudes") && p["amplitudes"].is_array() ? &p["amplitudes"] : nullptr;
        column.push_back(amplitudes && (*amplitudes)[a][part].is_number() ? (*amplitudes)[a][part].get<double>() : std::nan(""));
      }
      columns.emplace_back(fmt::format("A_{}{}", flow_patterns()[a].name, part == std::string("error") ? "_err" : ""),
                           std::move(column));
    }
  nlohmann::json attributes = aggregate;
  attributes.erase("points");  // the columns hold them
  write_table_file(path, attributes, columns);
}

}  // namespace zerog::coupling
