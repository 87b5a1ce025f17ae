#include "zerog/coupling/sweep_side_by_side.hpp"

#include <cmath>
#include <map>

#include <fmt/format.h>

#include "zerog/core/errors.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/run_identity.hpp"
#include "zerog/core/version.hpp"

namespace zerog::coupling {
namespace fs = std::filesystem;
namespace {

/// An amplitude counts as a flow of its sign when it is this many errors from zero.
constexpr double kSignificance = 2.0;
/// A continuum amplitude below this (in sqrt(T0/m)) is no flow: round-off of a state at rest.
constexpr double kContinuumRoundOff = 1e-9;

using Key = std::tuple<double, double, double>;  // (L, alpha, alpha_w)

bool close(double a, double b) { return std::abs(a - b) <= 1e-9 * (1 + std::abs(a)); }

const nlohmann::json* find_point(const nlohmann::json& points, double L, double alpha, double alpha_w) {
  for (const auto& p : points)
    if (close(p["L_over_lambda"].get<double>(), L) && close(p["alpha"].get<double>(), alpha) &&
        close(p["alpha_w"].get<double>(), alpha_w))
      return &p;
  return nullptr;
}

/// The physics a point was run with: what must agree between the two sides.
nlohmann::json physics_of(const nlohmann::json& parameters) {
  return {{"physics", parameters.value("physics", nlohmann::json::object())},
          {"walls", parameters.value("walls", nlohmann::json::object())}};
}

double amplitude_of(const nlohmann::json& point, const std::string& pattern, double* error = nullptr) {
  for (const auto& a : point.value("amplitudes", nlohmann::json::array()))
    if (a["name"] == pattern && a["value"].is_number()) {
      if (error) *error = a["error"].is_number() ? a["error"].get<double>() : 0.0;
      return a["value"].get<double>();
    }
  return std::nan("");
}

/// The strongest pattern of a point and its sense, or "none" where no amplitude is a flow
/// (errors: the particles'; none: the continuum's, against round-off).
std::string dominant(const nlohmann::json& point, const std::vector<std::string>& patterns, bool with_errors) {
  std::string best = "none";
  double strongest = 0;
  for (const auto& name : patterns) {
    double error = 0;
    const double value = amplitude_of(point, name, &error);
    if (!std::isfinite(value)) continue;
    const double strength = with_errors ? (error > 0 ? std::abs(value) / error : 0) : std::abs(value);
    const bool flow = with_errors ? strength >= kSignificance : strength > kContinuumRoundOff;
    if (flow && strength > strongest) strongest = strength, best = fmt::format("{} {}", name, value > 0 ? "cw" : "ccw");
  }
  return best;
}

}  // namespace

nlohmann::json compare_sweep_with_continuum(const fs::path& sweep_dir, const fs::path& continuum_dir) {
  const auto sweep = read_json(sweep_dir / "sweep.json");
  const auto continuum = read_json(continuum_dir / "continuum_sweep.json");
  std::vector<std::string> patterns;
  for (const auto& f : sweep["amplitude_fits"])
    if (std::find(patterns.begin(), patterns.end(), f["pattern"].get<std::string>()) == patterns.end())
      patterns.push_back(f["pattern"]);
  // The physics of every shared point must agree (the particle point's summary against the
  // continuum point's); only the particles' and the continuum's own settings may differ.
  int shared = 0;
  std::vector<std::string> mismatches;
  for (const auto& c : continuum["points"]) {
    const auto* p = find_point(sweep["points"], c["L_over_lambda"], c["alpha"], c["alpha_w"]);
    if (!p) continue;
    ++shared;
    const fs::path cs = continuum_dir / "points" / c["name"].get<std::string>() / "summary.json";
    const fs::path ps = sweep_dir / "points" / (*p)["name"].get<std::string>() / "summary.json";
    std::error_code ec;
    if (!fs::exists(cs, ec) || !fs::exists(ps, ec)) continue;  // a failed point: nothing to compare
    const auto differences = parameter_differences(physics_of(read_json(ps)["parameters"]),
                                                   physics_of(read_json(cs)["parameters"]));
    for (const auto& d : differences) mismatches.push_back(fmt::format("{}: {}", c["name"].get<std::string>(), d));
  }
  if (shared == 0)
    throw InputError(fmt::format("{} and {} share no point (L_over_lambda, alpha, alpha_w)", sweep_dir.string(),
                                 continuum_dir.string()));
  if (!mismatches.empty()) {
    std::string text;
    for (std::size_t k = 0; k < std::min<std::size_t>(mismatches.size(), 5); ++k) text += "; " + mismatches[k];
    throw InputError(fmt::format("{} and {} are not of the same physics ({} differences, first: {}); compare sweeps of "
                                 "one base case and [set]",
                                 sweep_dir.string(), continuum_dir.string(), mismatches.size(), text.substr(2)));
  }
  nlohmann::json curves = nlohmann::json::array();
  for (const auto& fit : sweep["amplitude_fits"]) {
    const double L = fit["L_over_lambda"], alpha = fit["alpha"];
    const std::string pattern = fit["pattern"];
    nlohmann::json rows = nlohmann::json::array();
    for (std::size_t k = 0; k < fit["alpha_w"].size(); ++k) {
      const double alpha_w = fit["alpha_w"][k], value = fit["value"][k], error = fit["error"][k];
      const auto* c = find_point(continuum["points"], L, alpha, alpha_w);
      nlohmann::json row = {{"alpha_w", alpha_w}, {"particles", value}, {"particles_error", error}};
      if (c && !c->contains("failure")) {
        const double model = amplitude_of(*c, pattern);
        row["continuum"] = model;
        // The ratio only where the particles' amplitude is a flow: elsewhere it is noise over noise.
        row["ratio"] = std::abs(value) >= kSignificance * error ? nlohmann::json(model / value) : nlohmann::json(nullptr);
      } else {
        row["continuum"] = nullptr, row["ratio"] = nullptr;
      }
      rows.push_back(row);
    }
    curves.push_back({{"L_over_lambda", L}, {"alpha", alpha}, {"pattern", pattern}, {"verdict", fit["verdict"]},
                      {"power_threshold", fit.value("power_threshold", nlohmann::json(nullptr))}, {"points", rows}});
  }
  nlohmann::json columns = nlohmann::json::array();
  for (const auto& column : continuum["columns"]) {
    const double L = column["L_over_lambda"], alpha = column["alpha"];
    nlohmann::json particle_verdicts = nlohmann::json::object(), cell_threshold = nullptr;
    for (const auto& c : curves)
      if (close(c["L_over_lambda"], L) && close(c["alpha"], alpha)) particle_verdicts[c["pattern"].get<std::string>()] = c["verdict"];
    for (const auto& t : sweep["thresholds"])
      if (close(t["L_over_lambda"], L) && close(t["alpha"], alpha)) cell_threshold = t["alpha_w_th"];
    nlohmann::json continuum_verdicts = nlohmann::json::object();
    for (const auto& fit : column.value("fits", nlohmann::json::array()))
      continuum_verdicts[fit["pattern"].get<std::string>()] = fit["verdict"];
    nlohmann::json crossings = nlohmann::json::array(), branch_ends = nlohmann::json::array();
    for (const auto& e : column["events"]) {
      if (e["kind"] == "crossing") crossings.push_back(e);
      if (e["kind"] == "branch_end") branch_ends.push_back(e);
    }
    nlohmann::json patterns_differ = nlohmann::json::array();
    for (const auto& c : continuum["points"]) {
      if (!close(c["L_over_lambda"], L) || !close(c["alpha"], alpha) || c.contains("failure")) continue;
      const auto* p = find_point(sweep["points"], L, alpha, c["alpha_w"]);
      if (!p) continue;
      const std::string mine = dominant(*p, patterns, true), theirs = dominant(c, patterns, false);
      if (mine != "none" && mine != theirs)
        patterns_differ.push_back({{"alpha_w", c["alpha_w"]}, {"particles", mine}, {"continuum", theirs}});
    }
    columns.push_back({{"L_over_lambda", L}, {"alpha", alpha}, {"particles", particle_verdicts},
                       {"particles_cell_threshold", cell_threshold}, {"continuum", continuum_verdicts},
                       {"continuum_crossings", crossings},
                       {"continuum_branch_ends", branch_ends}, {"patterns_differ", patterns_differ}});
  }
  return {{"command", "compare"}, {"kind", "sweep_side_by_side"}, {"zerog_version", version()},
          {"sweep", fs::absolute(sweep_dir).string()}, {"continuum_sweep", fs::absolute(continuum_dir).string()},
          {"model_label", continuum["model_label"]}, {"significance", kSignificance}, {"curves", curves},
          {"columns", columns}};
}

std::string side_by_side_report(const nlohmann::json& r) {
  const std::string model = r["model_label"];
  std::string text = fmt::format("# Particles against {}: onset side by side\n\nParticle sweep `{}`, continuum sweep `{}`.\n\n",
                                 model, r["sweep"].get<std::string>(), r["continuum_sweep"].get<std::string>());
  text += "## Onset per column\n\n| L / lambda | alpha | particles: verdict by pattern | particles: cell threshold | " +
          model + ": verdict by pattern | " + model + ": stability crossings | " + model +
          ": branch ends | patterns that differ |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : r["columns"]) {
    std::string verdicts, model_verdicts, crossings, ends, differ;
    for (const auto& [pattern, verdict] : c["particles"].items()) verdicts += fmt::format("{}: {}; ", pattern, verdict.get<std::string>());
    for (const auto& [pattern, verdict] : c["continuum"].items())
      model_verdicts += fmt::format("{}: {}; ", pattern, verdict.get<std::string>());
    for (const auto& e : c["continuum_crossings"])
      crossings += fmt::format("{} near {:.3f}; ", e["as_alpha_w_falls"].get<std::string>(), e["alpha_w_th"].get<double>());
    for (const auto& e : c["continuum_branch_ends"]) ends += fmt::format("after {:.4g}; ", e["last_alpha_w"].get<double>());
    for (const auto& d : c["patterns_differ"])
      differ += fmt::format("{:g}: {} / {}; ", d["alpha_w"].get<double>(), d["particles"].get<std::string>(),
                            d["continuum"].get<std::string>());
    auto trim = [](std::string s) { return s.empty() ? std::string("none") : s.substr(0, s.size() - 2); };
    text += fmt::format("| {:.4g} | {:g} | {} | {} | {} | {} | {} | {} |\n", c["L_over_lambda"].get<double>(),
                        c["alpha"].get<double>(), trim(verdicts),
                        c["particles_cell_threshold"].is_null() ? "none" : fmt::format("{:.3f}", c["particles_cell_threshold"].get<double>()),
                        trim(model_verdicts), trim(crossings), trim(ends), trim(differ));
  }
  text += fmt::format("\nThe verdicts are those of zerog onset's fits along alpha_w (the continuum's with its "
                      "discretisation error, measured by one grid refinement per column). A pattern is a flow where "
                      "the particles' amplitude is at least {:g} errors from zero (the "
                      "continuum's: above round-off); cw: the lower-left roll turns clockwise.\n\n## Amplitude ratio "
                      "continuum / particles\n\nWhere the particles' amplitude is a flow; `-` elsewhere.\n\n",
                      r["significance"].get<double>());
  for (const auto& curve : r["curves"]) {
    text += fmt::format("- L = {:.4g} lambda, alpha = {:g}, {}:", curve["L_over_lambda"].get<double>(),
                        curve["alpha"].get<double>(), curve["pattern"].get<std::string>());
    for (const auto& p : curve["points"])
      text += p["ratio"].is_null() ? fmt::format(" {:g}: -;", p["alpha_w"].get<double>())
                                   : fmt::format(" {:g}: {:.2f};", p["alpha_w"].get<double>(), p["ratio"].get<double>());
    text.back() = '\n';
  }
  return text;
}

}  // namespace zerog::coupling
