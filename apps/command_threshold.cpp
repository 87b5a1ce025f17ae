#include <chrono>
#include <cmath>
#include <algorithm>
#include <filesystem>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "commands.hpp"
#include "zerog/continuum/petsc_environment.hpp"
#include "zerog/continuum/threshold.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/run_identity.hpp"
#include "zerog/core/version.hpp"

namespace zerog::app {

Action add_threshold(CLI::App& app) {
  auto* command = app.add_subcommand(
      "threshold",
      "Onset of the instability of the steady state of continuum.model (navier-stokes, grad13 or r13; the base state,\n"
      "or the steady flow with kinetic walls). For each --alpha and --box: alpha_w^th, where the\n"
      "leading growth rate crosses zero (scan alpha_w from 1 down to 0 in --steps, then bisection to --tolerance),\n"
      "with the critical mode's sector and frequency; or, with --critical-size, the box size L/lambda at which the\n"
      "case's (alpha, alpha_w) turns unstable (scan --sizes upward). Grid: continuum.grid. Resumable: the same command\n"
      "reuses the finished entries of DIR/thresholds.partial.json. Writes DIR/summary.json");
  auto options = std::make_shared<CaseOptions>();
  struct Flags {
    OutputOptions output{"out/threshold"};
    bool critical_size = false;
    std::vector<double> alpha, box, sizes{1, 2, 4, 8, 16, 32, 64};
    int steps = 10, nev = 8;
    double tolerance = 1e-3;
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  add_case_options(*command, *options);
  add_output_options(*command, flags->output);
  command->add_option("--alpha", flags->alpha, "Values of alpha (default: the case's)")
      ->delimiter(',')->check(CLI::Range(0.0, 1.0));
  auto* box = command->add_option("--box", flags->box, "Box sizes L/lambda (default: the case's)")
                  ->delimiter(',')->check(CLI::PositiveNumber);
  command->add_flag("--quiet", flags->quiet, "No progress lines (each scanned value's leading growth rate) on stderr");
  command->add_option("--steps", flags->steps, "Scan steps of alpha_w over [0, 1]")->default_val(10)->check(CLI::Range(1, 1000));
  command->add_option("--tolerance", flags->tolerance, "Bracket width at which the bisection stops")
      ->default_val(1e-3)->check(CLI::Range(1e-8, 1.0));
  command->add_option("--nev", flags->nev, "Eigenvalues per solve")->default_val(8)->check(CLI::Range(1, 500));
  command->add_flag("--critical-size", flags->critical_size,
                    "Find the critical L/lambda at the case's (alpha, alpha_w) instead of alpha_w^th");
  command->add_option("--sizes", flags->sizes, "L/lambda scanned upward by --critical-size (increasing; --tolerance is "
                                              "then relative to the largest)")
      ->delimiter(',')->check(CLI::PositiveNumber);
  command->get_option("--critical-size")->excludes(box);
  return [=] {
    const Case c = options->load();
    continuum::PetscEnvironment petsc(solver_options());
    const int rank = prepare_output_on_rank0(flags->output);
    const std::filesystem::path out(flags->output.out);
    auto with = [&](std::vector<std::pair<std::string, double>> set) {
      CaseOptions o = *options;
      for (const auto& [key, value] : set) o.set.push_back(fmt::format("{}={:.17g}", key, value));
      return o.load();
    };
    const auto alphas = flags->alpha.empty() ? std::vector<double>{c.physics.alpha} : flags->alpha;
    const auto boxes = flags->box.empty() ? std::vector<double>{c.derived.L_over_lambda} : flags->box;
    for (double a : alphas)
      if (a <= 0) throw InputError(fmt::format("--alpha {}: accepted 0 < alpha <= 1", a));
    if (!std::is_sorted(flags->sizes.begin(), flags->sizes.end()) ||
        std::adjacent_find(flags->sizes.begin(), flags->sizes.end()) != flags->sizes.end())
      throw InputError(fmt::format("--sizes {}: accepted strictly increasing box sizes", fmt::join(flags->sizes, ",")));

    // Finished entries of an interrupted run with the same case and the same search are reused.
    const auto partial_path = out / "thresholds.partial.json";
    const nlohmann::json search{{"critical_size", flags->critical_size}, {"steps", flags->steps},
                                {"tolerance", flags->tolerance}, {"nev", flags->nev}, {"sizes", flags->sizes}};
    nlohmann::json partial{{"parameters", c.parameters}, {"search", search}, {"grid", c.continuum.grid},
                           {"entries", nlohmann::json::object()}};
    if (std::filesystem::exists(partial_path)) {
      const auto previous = read_json(partial_path);
      auto differences = parameter_differences(previous.value("parameters", nlohmann::json()), c.parameters);
      for (const auto& d : parameter_differences(previous.value("search", nlohmann::json()), search))
        differences.push_back("--" + d);
      if (differences.empty())
        partial["entries"] = previous["entries"];
      else if (rank == 0)
        fmt::print(stderr, "zerog threshold: {} was made for another case or search ({}{}): its entries are not reused\n",
                   partial_path.string(), differences.front(), differences.size() > 1 ? ", ..." : "");
    }
    const auto start = std::chrono::steady_clock::now();
    nlohmann::json entries = nlohmann::json::array();
    for (double L : boxes)
      for (double a : alphas) {
        const std::string key = fmt::format("L={:.12g} alpha={:.12g}", L, a);
        nlohmann::json entry;
        if (partial["entries"].contains(key)) {
          entry = partial["entries"][key];
        } else {
          const auto entry_start = std::chrono::steady_clock::now();
          const auto lines = progress_lines("threshold", rank, flags->quiet);
          const auto progress = [&](const std::string& what) { lines(key + ": " + what); };
          continuum::Onset onset;
          if (flags->critical_size) {
            onset = continuum::find_onset(
                [&](double size) { return with({{"physics.L_over_lambda", size}, {"physics.alpha", a}}); },
                "L_over_lambda", flags->sizes, flags->tolerance * flags->sizes.back(), flags->nev, progress);
          } else {
            onset = continuum::find_onset(
                [&](double aw) { return with({{"physics.L_over_lambda", L}, {"physics.alpha", a}, {"physics.alpha_w", aw}}); },
                "alpha_w", continuum::alpha_w_scan(flags->steps), flags->tolerance, flags->nev, progress);
          }
          entry = continuum::onset_json(onset);
          entry["L_over_lambda"] = flags->critical_size ? entry["value"] : nlohmann::json(L);
          entry["alpha"] = a;
          if (flags->critical_size) {
            entry["alpha_w"] = c.physics.alpha_w;
          } else {
            entry["alpha_w_th"] = entry["value"];
            entry["alpha_w_th_low"] = onset.value ? nlohmann::json(onset.high) : nlohmann::json(nullptr);
            entry["alpha_w_th_high"] = onset.value ? nlohmann::json(onset.low) : nlohmann::json(nullptr);
          }
          entry["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - entry_start).count();
          partial["entries"][key] = entry;
          if (rank == 0) write_json_atomically(partial_path, partial);
        }
        if (rank == 0) {
          const auto& v = entry["value"];
          const std::string where = flags->critical_size ? fmt::format("alpha_w = {:.6g}", c.physics.alpha_w)
                                                         : fmt::format("L/lambda = {:.6g}", L);
          fmt::print(stderr, "{}, alpha = {:.6g}: {}{}\n", where, a, entry["status"].get<std::string>(),
                     v.is_null() ? "" : fmt::format(" at {} = {:.6g} ({}, frequency {:.4g} / tau)",
                                                    entry["parameter"].get<std::string>(), v.get<double>(),
                                                    entry["sector"].get<std::string>(), entry["frequency"].get<double>()));
        }
        entries.push_back(entry);
      }
    if (rank != 0) return 0;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    write_json_atomically(out / "summary.json",
                          {{"command", "threshold"}, {"zerog_version", version()}, {"parameters", c.parameters},
                           {"model", c.continuum.model}, {"model_label", continuum_label(c)},
                           {"grid", c.continuum.grid}, {"critical_size", flags->critical_size},
                           {flags->critical_size ? "critical_sizes" : "thresholds", entries},
                           {"wall_seconds", seconds}, {"rate_unit", "1/tau"}});
    std::filesystem::remove(partial_path);
    fmt::print("{} entries in {:.1f} s: {}/summary.json\n", entries.size(), seconds, flags->output.out);
    return 0;
  };
}

}  // namespace zerog::app
