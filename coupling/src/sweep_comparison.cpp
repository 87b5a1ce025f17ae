#include "zerog/coupling/sweep_comparison.hpp"

#include <cmath>
#include <map>

#include <mpi.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "zerog/continuum/base_state.hpp"
#include "zerog/continuum/flow.hpp"
#include "zerog/continuum/threshold.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/core/field_file.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/run_identity.hpp"
#include "zerog/core/version.hpp"
#include "zerog/coupling/compare.hpp"
#include "zerog/coupling/sweep.hpp"

namespace zerog::coupling {
namespace fs = std::filesystem;
namespace {

bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * (1 + std::abs(a)); }

/// The continuum state of a case averaged onto the particle bins of `bins`, as T and n
/// fields: the hydrostatic base state, or the steady flow where the model, the walls or
/// gravity make one.
FieldSet continuum_on_bins(const Case& c, const FieldGrid& bins) {
  const auto flow_problem = continuum::FlowProblem::from_case(c);
  if (!flow_problem.hydrostatic()) {
    const auto grid = flow_problem.grid(c.continuum.grid);
    const auto flow = continuum::solve_flow(flow_problem, c, grid);
    const auto on_bins = continuum::flow_on_bins(continuum::flow_fields(flow_problem, c, grid, flow.q), bins);
    return {bins, {*on_bins.find("T"), *on_bins.find("n")}, {}, {}};
  }
  const auto problem = continuum::BaseStateProblem::from_case(c);
  const auto s = continuum::solve_base_state(problem, c.continuum.grid[0], c.continuum.grid[1]);
  const FieldGrid grid{s.nx, s.ny, c.derived.L_sigma, c.derived.L_sigma, c.derived.lambda_sigma};
  std::vector<double> n(s.T.size());
  for (std::size_t k = 0; k < n.size(); ++k) n[k] = s.P * c.derived.number_density / s.T[k];
  return {bins, {{"T", "T0", average_onto(grid, s.T, bins), {}}, {"n", "sigma^-2", average_onto(grid, n, bins), {}}}, {}, {}};
}

}  // namespace

nlohmann::json compare_sweep(const SweepComparisonSettings& settings) {
  const auto sweep_json = settings.sweep / "sweep.json";
  if (!fs::exists(sweep_json))
    throw InputError(fmt::format("{}: no sweep.json (a finished zerog sweep folder is expected)", settings.sweep.string()));
  const auto sweep = read_json(sweep_json);
  if (!sweep.contains("sweep_file"))
    throw InputError(fmt::format("{}: sweep.json names no sweep file (aggregated by an older zerog): run the same "
                                 "zerog sweep command again to re-aggregate it", sweep_json.string()));
  std::vector<Override> command_line;
  for (const auto& text : sweep.value("set", nlohmann::json::array())) command_line.push_back(parse_override(text.get<std::string>()));
  auto plan = with_command_line(load_sweep(sweep["sweep_file"].get<std::string>()), command_line);
  plan.overrides.insert(plan.overrides.end(), settings.overrides.begin(), settings.overrides.end());
  auto with_grid = [&](Case c) {
    if (settings.grid) c.continuum.grid = *settings.grid, c.parameters["continuum"]["grid"] = *settings.grid;
    return c;
  };
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  auto say = [&](const std::string& text) {
    if (settings.progress && rank == 0) fmt::print(stderr, "zerog compare: {}\n", text);
  };

  // (a) Fields, point by point.
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : plan.points) {
    nlohmann::json entry;
    for (const auto& q : sweep["points"])
      if (q["name"] == p.name) entry = q;
    if (entry.is_null()) throw InputError(fmt::format("{}: point {} is not in sweep.json", sweep_json.string(), p.name));
    const Case c = with_grid(point_case(plan, p));
    entry["knudsen"] = c.derived.knudsen;
    if (entry.contains("failure")) {
      entry["fields"] = nullptr;
      entry["base_state"] = "not compared: the particle run failed";
      points.push_back(entry);
      continue;
    }
    const FieldSet particles = read_field_file(settings.sweep / "points" / p.name / "fields.h5");
    try {
      entry["fields"] = to_json(compare_fields(particles, continuum_on_bins(c, particles.grid)));
      entry["base_state"] = "solved";
    } catch (const RuntimeFailure& e) {
      entry["fields"] = nullptr;
      entry["base_state"] = e.what();
    }
    points.push_back(entry);
  }
  say(fmt::format("{} points compared with their continuum states", points.size()));

  // (b) Thresholds, per box and alpha: the particles' from the sweep, the continuum's found.
  nlohmann::json previous = nlohmann::json::array();
  if (settings.continuum) {
    const auto s = read_json(*settings.continuum / "summary.json");
    if (s.value("command", "") != "threshold" || !s.contains("thresholds"))
      throw InputError(fmt::format("--continuum {}: not a finished zerog threshold folder", settings.continuum->string()));
    // Its thresholds stand for this sweep's only if everything but the swept keys is the same.
    auto unswept = [](nlohmann::json parameters) {
      parameters.erase("particles");
      for (const char* key : {"alpha", "alpha_w", "L_over_lambda", "N", "L_sigma", "packing_fraction"})
        parameters["physics"].erase(key);
      return parameters;
    };
    const auto differences = parameter_differences(unswept(s.value("parameters", nlohmann::json::object())),
                                                   unswept(with_grid(point_case(plan, plan.points.front())).parameters));
    if (!differences.empty())
      throw InputError(fmt::format("--continuum {}: its thresholds are of another case ({}); run zerog threshold on the "
                                   "sweep's case, or compare without --continuum", settings.continuum->string(),
                                   fmt::join(differences, "; ")));
    previous = s["thresholds"];
  }
  nlohmann::json thresholds = nlohmann::json::array();
  for (const auto& particle : sweep["thresholds"]) {
    const double L = particle["L_over_lambda"].get<double>(), a = particle["alpha"].get<double>();
    nlohmann::json continuum;
    for (const auto& t : previous)
      if (same(t["L_over_lambda"].get<double>(), L) && same(t["alpha"].get<double>(), a)) continuum = t;
    if (continuum.is_null()) {
      say(fmt::format("continuum threshold at L = {:g} lambda, alpha = {:g}", L, a));
      const auto onset = continuum::find_onset([&](double aw) { return with_grid(point_case(plan, {L, a, aw, 0, "", {}})); },
                                               "alpha_w", continuum::alpha_w_scan(settings.steps), settings.tolerance,
                                               settings.nev);
      continuum = continuum::onset_json(onset);
      continuum["alpha_w_th"] = continuum["value"];
    }
    thresholds.push_back({{"L_over_lambda", L}, {"alpha", a}, {"particles", particle}, {"continuum", continuum}});
  }
  return {{"command", "compare"}, {"kind", "sweep"}, {"zerog_version", version()},
          {"sweep", fs::absolute(settings.sweep).string()}, {"criterion", sweep["criterion"]},
          {"continuum_grid", with_grid(point_case(plan, plan.points.front())).continuum.grid},
          {"model", point_case(plan, plan.points.front()).continuum.model},
          {"walls", to_string(point_case(plan, plan.points.front()).continuum.walls)},
          {"points", points}, {"thresholds", thresholds}};
}

std::string sweep_report(const nlohmann::json& r) {
  std::string text = fmt::format("# Particles and the continuum ({}, {} walls) over a sweep\n\n",
                                 r.value("model", "navier-stokes"), r.value("walls", "fixed"));
  text += fmt::format("Sweep `{}`; continuum grid {} x {}. Particle onset criterion: {}.\n\n", r["sweep"].get<std::string>(),
                      r["continuum_grid"][0].get<int>(), r["continuum_grid"][1].get<int>(), r["criterion"].get<std::string>());
  std::map<double, std::vector<const nlohmann::json*>> boxes;
  for (const auto& p : r["points"]) boxes[p["L_over_lambda"].get<double>()].push_back(&p);
  text += "## Fields: particles against the continuum state (base state or steady flow) on the same bins\n\n";
  text += "Relative difference (particle - continuum) / continuum of T and n, mean over the bulk (bins more than a "
          "mean free path from every wall) and over the bins along the bottom (thermal) and left (inelastic) wall, "
          "with the standard error from the particle error bars.\n\n";
  for (const auto& [L, list] : boxes) {
    const double kn = (*list.front())["knudsen"].get<double>();
    text += fmt::format("### L = {:.4g} lambda (Knudsen number {:.3g})\n\n", L, kn);
    text += "| alpha | alpha_w | T bulk | T bottom | T left | n bulk | n bottom | n left | convective |\n";
    text += "|---|---|---|---|---|---|---|---|---|\n";
    int agree = 0, total = 0;
    double worst = 0;
    for (const auto* p : list) {
      const auto& f = (*p)["fields"];
      text += fmt::format("| {:g} | {:g} |", (*p)["alpha"].get<double>(), (*p)["alpha_w"].get<double>());
      const std::string convective = (*p)["convective"].is_null() ? "run failed: " + (*p)["failure"].get<std::string>()
                                     : (*p)["convective"].get<bool>() ? "yes" : "no";
      if (f.is_null()) {
        text += fmt::format(" {} | | | | | | {} |\n", (*p)["base_state"].get<std::string>(), convective);
        continue;
      }
      for (const char* field : {"T", "n"})
        for (const char* region : {"bulk", "bottom", "left"}) {
          const auto& x = f[field][region];
          text += fmt::format(" {:+.1f} ± {:.1f} % |", 100 * x["relative_difference"].get<double>(), 100 * x["error"].get<double>());
        }
      text += fmt::format(" {} |\n", convective);
      const auto& bulk = f["T"]["bulk"];
      ++total;
      agree += std::abs(bulk["relative_difference"].get<double>()) <= 3 * bulk["error"].get<double>();
      worst = std::max(worst, std::abs(bulk["relative_difference"].get<double>()));
    }
    text += fmt::format("\nBulk temperature within 3 standard errors of the continuum at {} of {} points; largest "
                        "bulk difference {:.1f} %.\n\n", agree, total, 100 * worst);
  }
  text += "## Onset thresholds\n\n| L / lambda | alpha | particles: alpha_w_th [interval] | continuum |\n|---|---|---|---|\n";
  for (const auto& t : r["thresholds"]) {
    const auto& p = t["particles"];
    const auto& c = t["continuum"];
    const std::string particle = p["alpha_w_th"].is_null()
                                     ? "no convective point in the swept range"
                                     : fmt::format("{:.3g} [{:.3g}, {:.3g}]", p["alpha_w_th"].get<double>(),
                                                   p["alpha_w_th_low"].get<double>(), p["alpha_w_th_high"].get<double>());
    const std::string continuum = c["value"].is_null()
                                      ? c["status"].get<std::string>()
                                      : fmt::format("{:.4g} ({}, frequency {:.3g} / tau)", c["value"].get<double>(),
                                                    c["sector"].get<std::string>(), c["frequency"].get<double>());
    text += fmt::format("| {:.4g} | {:g} | {} | {} |\n", t["L_over_lambda"].get<double>(), t["alpha"].get<double>(),
                        particle, continuum);
  }
  int both = 0, particle_only = 0, continuum_only = 0, neither = 0;
  for (const auto& t : r["thresholds"]) {
    const bool p = !t["particles"]["alpha_w_th"].is_null(), c = !t["continuum"]["value"].is_null();
    (p && c ? both : p ? particle_only : c ? continuum_only : neither) += 1;
  }
  text += fmt::format("\nOf {} (box, alpha) lines: both find an onset in {}, only the particles in {}, only the "
                      "continuum in {}, neither in {}.\n\n", r["thresholds"].size(), both, particle_only, continuum_only,
                      neither);
  for (const auto& [L, list] : boxes) text += fmt::format("![map](plots/map_L{:.4g}.png)\n", L);
  text += "![fields](plots/fields_vs_knudsen.png)\n";
  return text;
}

}  // namespace zerog::coupling
