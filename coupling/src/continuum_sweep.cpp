#include "zerog/coupling/continuum_sweep.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <map>
#include <optional>

#include <fmt/format.h>

#include "zerog/continuum/flow.hpp"
#include "zerog/continuum/flow_outputs.hpp"
#include "zerog/continuum/stability.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/run_identity.hpp"
#include "zerog/coupling/onset.hpp"
#include "point_folders.hpp"

namespace zerog::coupling {
namespace fs = std::filesystem;
namespace {

/// A column: its points by decreasing alpha_w (the order the branch is followed in).
struct Column {
  double L_over_lambda = 0, alpha = 0;
  std::vector<SweepPoint> points;
};

std::vector<Column> columns_of(const SweepPlan& plan) {
  std::map<std::pair<double, double>, Column> by_key;
  for (const auto& p : continuum_points(plan)) {
    auto& column = by_key[{p.L_over_lambda, p.alpha}];
    column.L_over_lambda = p.L_over_lambda, column.alpha = p.alpha;
    column.points.push_back(p);
  }
  std::vector<Column> columns;
  for (auto& [key, column] : by_key) {
    std::sort(column.points.begin(), column.points.end(),
              [](const SweepPoint& a, const SweepPoint& b) { return a.alpha_w > b.alpha_w; });
    columns.push_back(std::move(column));
  }
  return columns;
}

/// The summary of a finished point of this case (its parameters and a spectrum of `nev`),
/// else nothing; `stale` says why a summary present is not taken.
std::optional<nlohmann::json> finished_point(const fs::path& folder, const Case& c, int nev, std::string& stale) {
  std::error_code ec;
  if (!fs::exists(folder / "summary.json", ec)) return std::nullopt;
  try {
    auto s = read_json(folder / "summary.json");
    if (!s.contains("stability") || s["stability"].value("nev", 0) != nev) {
      stale = "its spectrum is missing or of another --nev";
      return std::nullopt;
    }
    if (s["parameters"] != c.parameters) {
      stale = "it is of another case (";
      for (const auto& d : parameter_differences(s["parameters"], c.parameters)) stale += d + "; ";
      stale.resize(stale.size() - 2);
      stale += ")";
      return std::nullopt;
    }
    return s;
  } catch (const InputError&) {
    stale = "its summary is damaged";
    return std::nullopt;
  }
}

/// The recorded failure of a point of this case, if any (a failure is deterministic: the
/// same start fails again, so it is reported, not retried).
std::optional<nlohmann::json> failed_point(const fs::path& folder, const Case& c) {
  std::error_code ec;
  if (!fs::exists(folder / kFailedRecord, ec)) return std::nullopt;
  try {
    auto f = read_json(folder / kFailedRecord);
    if (f["parameters"] == c.parameters) return f;
  } catch (const InputError&) {
  }
  return std::nullopt;
}

/// The exact unknowns a finished point's flow.h5 holds.
std::vector<double> state_of(const fs::path& folder, const continuum::FlowGrid& g) {
  const auto fields = read_field_file(folder / "flow.h5");
  for (const auto& [name, values] : fields.series)
    if (name == continuum::kFlowUnknownsSeries && values.size() == g.size()) return values;
  throw RuntimeFailure(fmt::format("{}/flow.h5 holds no unknowns of this grid", folder.string()));
}

/// An amplitude's error floor in the fits (sqrt(T0/m)): round-off of a state at rest.
constexpr double kAmplitudeRoundOff = 1e-9;

/// The smallest step in alpha_w the branch is followed with before it is said to end.
constexpr double kLeastStep = 1e-3;

/// Follows the branch from the state `q` at alpha_w = `from` to the point's alpha_w by
/// natural continuation: the whole step first, halved where Newton fails (or stalls) and
/// lengthened again after a success. Returns the solution at the point, or nothing, with
/// `end_at` the last alpha_w reached (the branch ends between it and the next step: a fold,
/// or a jump).
std::optional<continuum::FlowSolution> follow_branch(const SweepPlan& plan, const SweepPoint& point, std::vector<double> q,
                                                     double from, double& end_at, int& steps) {
  double at = from, step = point.alpha_w - from;
  steps = 0;
  while (true) {
    const double next = std::abs(point.alpha_w - at) <= std::abs(step) ? point.alpha_w : at + step;
    SweepPoint there = point;
    there.alpha_w = next;
    const Case c = point_case(plan, there);
    const auto problem = continuum::FlowProblem::from_case(c);
    const auto grid = problem.grid(c.continuum.grid);
    try {
      auto solution = continuum::solve_flow(problem, c, grid, &q, {}, {.give_up_when_stalled = true});
      ++steps;
      if (next == point.alpha_w) return solution;
      at = next, q = std::move(solution.q);
      step *= 1.5;
    } catch (const RuntimeFailure&) {
      step /= 2;
      if (std::abs(step) < kLeastStep) {
        end_at = at;
        return std::nullopt;
      }
    }
  }
}

/// The file of a column's grid refinement (out/columns/NAME.json).
fs::path refinement_file(const fs::path& out, const Column& column) {
  return out / "columns" / fmt::format("L{:g}_alpha{:g}.json", column.L_over_lambda, column.alpha);
}

/// The discretisation error of a column's amplitudes, measured once: its strongest flow
/// solved again on the grid of half the cells (from the fine state), both grids' amplitudes
/// on the particle bins; where that coarse solve fails, the next strongest flows (up to
/// kRefinementTries in all). Kept in refinement_file with the strongest point's case (the
/// column's identity on resume); nothing where the column has no flow or the coarse grid is
/// below the model's least.
constexpr int kRefinementTries = 3;
void refine_column(const SweepPlan& plan, const Column& column, const fs::path& out, int nev,
                   const std::function<void(const std::string&)>& say) {
  const fs::path file = refinement_file(out, column);
  std::error_code ec;
  struct Flow {
    double largest;  // the largest |A| of its patterns
    const SweepPoint* point;
    nlohmann::json amplitudes;  // on the particle bins
  };
  std::vector<Flow> flows;  // strongest first
  for (const auto& point : column.points) {
    std::string stale;
    const auto s = finished_point(out / "points" / point.name, point_case(plan, point), nev, stale);
    if (!s) continue;
    double largest = 0;
    for (const auto& a : (*s)["bins"]["amplitudes"])
      if (a["value"].is_number()) largest = std::max(largest, std::abs(a["value"].get<double>()));
    if (largest > 1e-9) flows.push_back({largest, &point, (*s)["bins"]["amplitudes"]});
  }
  if (flows.empty()) return;
  std::stable_sort(flows.begin(), flows.end(), [](const Flow& a, const Flow& b) { return a.largest > b.largest; });
  const Case strongest = point_case(plan, *flows.front().point);
  if (fs::exists(file, ec)) {
    try {
      const auto kept = read_json(file);
      if (kept.value("strongest_parameters", nlohmann::json()) == strongest.parameters) return;
    } catch (const InputError&) {
    }
  }
  nlohmann::json failures = nlohmann::json::array(), record;
  for (std::size_t k = 0; k < flows.size() && k < static_cast<std::size_t>(kRefinementTries); ++k) {
    const SweepPoint& point = *flows[k].point;
    const Case c = point_case(plan, point);
    Case coarse = c;
    coarse.continuum.grid = {c.continuum.grid[0] / 2, c.continuum.grid[1] / 2};
    coarse.parameters["continuum"]["grid"] = coarse.continuum.grid;
    const auto problem = continuum::FlowProblem::from_case(coarse);
    const int least = problem.info().least_cells_between_walls;
    if (coarse.continuum.grid[0] < least || coarse.continuum.grid[1] < least) return;
    const auto grid = problem.grid(coarse.continuum.grid);
    const auto start = continuum::flow_start_from_folder(grid, (out / "points" / point.name).string());
    record = {{"strongest_parameters", strongest.parameters}, {"parameters", c.parameters}, {"point", point.name},
              {"alpha_w", point.alpha_w}, {"fine_grid", c.continuum.grid}, {"coarse_grid", coarse.continuum.grid},
              {"fine", flows[k].amplitudes}, {"coarse", nullptr}};
    try {
      const auto solution = continuum::solve_flow(problem, coarse, grid, &start);
      const FieldGrid bins{c.particles.grid[0], c.particles.grid[1], c.derived.L_sigma, c.derived.L_sigma,
                           c.derived.lambda_sigma};
      const auto d = continuum::flow_diagnostics(
          continuum::flow_on_bins(continuum::flow_fields(problem, coarse, grid, solution.q), bins));
      record["coarse"] = amplitudes_json(d.amplitudes);
      break;
    } catch (const RuntimeFailure& e) {
      failures.push_back({{"point", point.name}, {"failure", e.what()}});
    }
  }
  record["failures"] = failures;  // the stronger flows whose coarse solve failed
  fs::create_directories(file.parent_path());
  write_json_atomically(file, record);
  say(fmt::format("column L = {:g}, alpha = {:g}: grid refinement at alpha_w = {:g} ({}x{} against {}x{}){}",
                  column.L_over_lambda, column.alpha, record["alpha_w"].get<double>(), record["fine_grid"][0].get<int>(),
                  record["fine_grid"][1].get<int>(), record["coarse_grid"][0].get<int>(),
                  record["coarse_grid"][1].get<int>(),
                  failures.empty() ? ""
                  : record["coarse"].is_null()
                      ? fmt::format(": the coarse solve failed at the {} strongest flows", failures.size())
                      : fmt::format(", after the coarse solve failed at the {} stronger", failures.size())));
}

/// Per pattern the relative discretisation error of the column's amplitudes from its grid
/// refinement: |A_fine - A_coarse| / (3 |A_fine|), the error of the fine grid for a
/// second-order method (Richardson); nothing where the column has no refinement.
std::map<std::string, double> relative_errors(const fs::path& file) {
  std::map<std::string, double> errors;
  std::error_code ec;
  if (!fs::exists(file, ec)) return errors;
  const auto r = read_json(file);
  if (!r["coarse"].is_array()) return errors;
  for (const auto& f : r["fine"])
    for (const auto& c : r["coarse"])
      if (f["name"] == c["name"] && f["value"].is_number() && c["value"].is_number() && f["value"].get<double>() != 0)
        errors[f["name"]] = std::abs(f["value"].get<double>() - c["value"].get<double>()) /
                            (3 * std::abs(f["value"].get<double>()));
  return errors;
}

nlohmann::json leading_json(const continuum::Spectrum& s) {
  if (s.leading < 0) return nullptr;
  const auto& m = s.modes[static_cast<std::size_t>(s.leading)];
  return {{"re", m.re}, {"im", m.im}, {"sector", m.sector}};
}

}  // namespace

std::vector<SweepPoint> continuum_points(const SweepPlan& plan) {
  std::vector<SweepPoint> points;
  for (auto p : plan.points) {
    if (p.replica != 0) continue;
    p.name = fmt::format("L{:g}_alpha{:g}_alphaw{:g}", p.L_over_lambda, p.alpha, p.alpha_w);
    points.push_back(p);
  }
  return points;
}

void run_continuum_columns(const SweepPlan& plan, const fs::path& out, int rank, int ranks,
                           const ContinuumSweepOptions& options) {
  const auto columns = columns_of(plan);
  const auto say = [&](const std::string& text) {
    if (options.progress) fmt::print(stderr, "zerog sweep --continuum: rank {}: {}\n", rank, text);
  };
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (static_cast<int>(k % static_cast<std::size_t>(ranks)) != rank) continue;
    const Column& column = columns[k];
    say(fmt::format("column {} of {} (L = {:g} lambda, alpha = {:g}): {} points", k + 1, columns.size(),
                    column.L_over_lambda, column.alpha, column.points.size()));
    std::optional<std::vector<double>> neighbour;  // the last converged state up the column
    double neighbour_alpha_w = 0;
    bool below_branch_end = false;  // solve_flow's continuation from alpha_w = 1 would retrace the column
    auto note_branch_end = [&](const nlohmann::json& record) {
      if (!record["branch_end"].is_null()) below_branch_end = true;
    };
    for (const auto& point : column.points) {
      const Case c = point_case(plan, point);
      const fs::path folder = out / "points" / point.name;
      fs::create_directories(folder);
      const auto problem = continuum::FlowProblem::from_case(c);
      const auto grid = problem.grid(c.continuum.grid);
      std::string stale;
      if (const auto done = finished_point(folder, c, options.nev, stale)) {
        note_branch_end(*done);
        neighbour = state_of(folder, grid), neighbour_alpha_w = point.alpha_w;
        say(fmt::format("alpha_w = {:g}: finished, kept", point.alpha_w));
        continue;
      }
      if (const auto failed = failed_point(folder, c)) {
        note_branch_end(*failed);
        say(fmt::format("alpha_w = {:g}: failed before (failed.json), not retried", point.alpha_w));
        continue;
      }
      if (!stale.empty()) say(fmt::format("alpha_w = {:g}: solving again: {}", point.alpha_w, stale));
      std::error_code ec;
      fs::remove(folder / kFailedRecord, ec);
      const auto started = std::chrono::steady_clock::now();
      nlohmann::json start = {{"from", "solver"}}, branch_end = nullptr;
      std::optional<continuum::FlowSolution> solution;
      std::string failure;
      if (neighbour) {
        double end_at = neighbour_alpha_w;
        int steps = 0;
        solution = follow_branch(plan, point, *neighbour, neighbour_alpha_w, end_at, steps);
        if (solution) {
          start = {{"from", "neighbour"}, {"alpha_w", neighbour_alpha_w}, {"continuation_steps", steps}};
        } else {
          branch_end = {{"from_alpha_w", neighbour_alpha_w}, {"last_alpha_w", end_at}};
          neighbour.reset();  // the branch is over: the points below start afresh
          below_branch_end = true;
          say(fmt::format("alpha_w = {:g}: the branch from alpha_w = {:g} ends after {:.6g} (Newton fails on steps "
                          "below {:g}); solving directly, without the continuation from alpha_w = 1",
                          point.alpha_w, neighbour_alpha_w, end_at, kLeastStep));
        }
      }
      if (!solution) {
        try {
          solution = continuum::solve_flow(problem, c, grid, nullptr, {},
                                           {below_branch_end ? continuum::FlowFallbacks::without_sidewall_continuation
                                                             : continuum::FlowFallbacks::all});
        } catch (const RuntimeFailure& e) {
          failure = e.what();
        }
      }
      if (!solution) {
        write_json_atomically(folder / kFailedRecord, {{"parameters", c.parameters}, {"failure", failure},
                                                     {"branch_end", branch_end}});
        say(fmt::format("alpha_w = {:g}: no steady state: {}", point.alpha_w, failure));
        continue;
      }
      auto summary = continuum::write_flow_outputs(folder, problem, c, grid, *solution, start);
      const auto spectrum = continuum::solve_stability(problem, grid, solution->q, options.nev);
      summary["stability"] = continuum::spectrum_json(spectrum);
      summary["stability"]["nev"] = options.nev;
      summary["stability"]["verdict"] = continuum::stability_verdict(spectrum);
      summary["stability"]["seconds"] = spectrum.seconds;
      summary["leading"] = leading_json(spectrum);
      summary["branch_end"] = branch_end;
      summary["point_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      write_json_atomically(folder / "summary.json", summary);
      neighbour = solution->q, neighbour_alpha_w = point.alpha_w;
      say(fmt::format("alpha_w = {:g}: {} Newton iterations, u_max {:.4g}, {}, {:.3g} s", point.alpha_w,
                      solution->newton_iterations, summary["bins"]["u_max"].get<double>(),
                      summary["stability"]["verdict"].get<std::string>(), summary["point_seconds"].get<double>()));
    }
    refine_column(plan, column, out, options.nev, say);
  }
}

nlohmann::json aggregate_continuum_sweep(const SweepPlan& plan, const fs::path& out, int nev) {
  nlohmann::json points = nlohmann::json::array(), columns = nlohmann::json::array();
  std::string model_label;
  for (const auto& column : columns_of(plan)) {
    nlohmann::json events = nlohmann::json::array();
    std::optional<std::pair<double, double>> above;  // the converged neighbour: (alpha_w, leading growth rate)
    bool branch_ended = false;                       // between `above` and this point
    for (const auto& point : column.points) {
      const Case c = point_case(plan, point);
      model_label = continuum_label(c);
      const fs::path folder = out / "points" / point.name;
      nlohmann::json row = {{"name", point.name}, {"L_over_lambda", point.L_over_lambda}, {"alpha", point.alpha},
                            {"alpha_w", point.alpha_w}};
      std::string stale;
      const auto s = finished_point(folder, c, nev, stale);
      const auto failed = s ? std::nullopt : failed_point(folder, c);
      if (!s && !failed)
        throw RuntimeFailure(fmt::format("point {} is not finished{}: run the same command to finish it", point.name,
                                         stale.empty() ? "" : " (" + stale + ")"));
      const nlohmann::json branch_end = s ? (*s)["branch_end"] : (*failed)["branch_end"];
      if (!branch_end.is_null()) {
        const double last = branch_end["last_alpha_w"].get<double>();
        events.push_back({{"kind", "branch_end"}, {"from_alpha_w", branch_end["from_alpha_w"]},
                          {"last_alpha_w", last}, {"at_alpha_w", point.alpha_w},
                          {"what", fmt::format("the branch followed from alpha_w = {:g} ends between {:.6g} and {:.6g} "
                                               "(Newton fails on every step down to {:g}: a fold, or a jump)",
                                               branch_end["from_alpha_w"].get<double>(), last,
                                               last - kLeastStep, kLeastStep)}});
        branch_ended = true;
      }
      if (failed) {
        row["failure"] = (*failed)["failure"];
        points.push_back(row);
        continue;
      }
      const auto& bins = (*s)["bins"];
      for (const char* key : {"start", "T_center", "normal_stress_difference_bulk", "leading", "newton_iterations",
                              "continuation_steps", "wall_seconds", "point_seconds"})
        row[key] = (*s)[key];
      for (const char* key : {"u_max", "amplitudes", "n_cells", "cells", "n_flow_centers"}) row[key] = bins[key];
      row["verdict"] = (*s)["stability"]["verdict"];
      const auto& leading = (*s)["leading"];
      row["growth_rate"] = leading.is_null() ? nlohmann::json(nullptr) : leading["re"];
      row["stable"] = leading.is_null() ? nlohmann::json(nullptr) : nlohmann::json(leading["re"].get<double>() < 0);
      if (!branch_end.is_null())
        events.push_back({{"kind", "restart"}, {"at_alpha_w", point.alpha_w},
                          {"what", "solved from the solver's own starts: the column goes on on the state found"}});
      if (!leading.is_null()) {
        const double re = leading["re"].get<double>();
        if (above && (above->second < 0) != (re < 0)) {
          const double zero = above->first + (point.alpha_w - above->first) * above->second / (above->second - re);
          events.push_back({{"kind", "crossing"}, {"between", {above->first, point.alpha_w}}, {"alpha_w_th", zero},
                            {"as_alpha_w_falls", re >= 0 ? "loses stability" : "gains stability"},
                            {"across_branch_end", branch_ended}});
        }
        above = {point.alpha_w, re};
        branch_ended = false;
      }
      points.push_back(row);
    }
    // The fits of zerog onset along the column, with the discretisation error as the error bar.
    nlohmann::json fits = nlohmann::json::array();
    const auto errors = relative_errors(refinement_file(out, column));
    for (const auto& pattern : flow_patterns()) {
      AmplitudeData curve;
      const auto relative = errors.find(pattern.name);
      for (const auto& row : points)
        if (row["L_over_lambda"] == column.L_over_lambda && row["alpha"] == column.alpha && row.contains("amplitudes"))
          for (const auto& a : row["amplitudes"])
            if (a["name"] == pattern.name && a["value"].is_number() && relative != errors.end()) {
              curve.alpha_w.push_back(row["alpha_w"]);
              curve.value.push_back(a["value"]);
              curve.error.push_back(relative->second * std::abs(a["value"].get<double>()) + kAmplitudeRoundOff);
            }
      if (relative == errors.end()) {
        fits.push_back({{"pattern", pattern.name}, {"verdict", "undecided"},
                        {"reason", "no grid refinement: the column has no flow, or its coarse solve failed"}});
        continue;
      }
      std::reverse(curve.alpha_w.begin(), curve.alpha_w.end());  // increasing alpha_w, as the particle curves
      std::reverse(curve.value.begin(), curve.value.end());
      std::reverse(curve.error.begin(), curve.error.end());
      auto fit = fit_amplitude_curve(curve, plan.fit_min);
      fit.update({{"pattern", pattern.name}, {"relative_error", relative->second}});
      fits.push_back(fit);
    }
    columns.push_back({{"L_over_lambda", column.L_over_lambda}, {"alpha", column.alpha}, {"events", events},
                       {"fits", fits}});
  }
  return {{"command", "sweep"}, {"kind", "continuum"}, {"model_label", model_label}, {"nev", nev},
          {"points", points}, {"columns", columns}};
}

}  // namespace zerog::coupling
