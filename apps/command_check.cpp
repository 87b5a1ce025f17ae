#include <algorithm>
#include <cmath>
#include <iostream>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "commands.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/coupling/sweep.hpp"

namespace zerog::app {

namespace {

std::string bytes_text(double bytes) {
  return bytes >= 1e9 ? fmt::format("{:.3g} GB", bytes / 1e9) : fmt::format("{:.3g} MB", bytes / 1e6);
}

/// A sweep file: its grid, and every point's case against the particle rules (a refusal
/// names the point). Exit 0 when every point can run.
int check_sweep(const CaseOptions& options, const ResourceLimits& limits) {
  std::vector<Override> overrides;
  for (const auto& text : options.set) overrides.push_back(parse_override(text));
  const auto plan = coupling::with_command_line(coupling::load_sweep(options.file), overrides);
  const auto cases = coupling::checked_point_cases(plan, limits);
  std::set<double> sides, alphas, alphas_w;
  int replicas = 0;
  double memory = 0;
  for (std::size_t k = 0; k < plan.points.size(); ++k) {
    const auto& point = plan.points[k];
    sides.insert(point.L_over_lambda), alphas.insert(point.alpha), alphas_w.insert(point.alpha_w);
    replicas = std::max(replicas, point.replica + 1);
    memory = std::max(memory, estimated_memory_bytes(cases[k], CaseUse::particles));
  }
  fmt::print("{}: valid sweep file\n", options.file);
  fmt::print("  base case        {}\n", plan.base_case.string());
  fmt::print("  points           {} (L/lambda {:.4g}; alpha {:.4g}; alpha_w {:.4g}; {} replicas; baselines included)\n",
             plan.points.size(), fmt::join(sides, ", "), fmt::join(alphas, ", "), fmt::join(alphas_w, ", "), replicas);
  fmt::print("  memory           {} a point at most (simulate; physical memory {})\n", bytes_text(memory),
             bytes_text(limits.memory_bytes));
  return 0;
}

}  // namespace

Action add_check(CLI::App& app) {
  auto* command = app.add_subcommand(
      "check",
      "Validate a case file for every command (the rules simulate, basestate, stability, threshold and flow apply)\n"
      "and print the derived quantities and the estimates (memory, field snapshots) the rules use; or a sweep file\n"
      "(zerog sweep): its points, each point's case against the particle rules");
  auto options = std::make_shared<CaseOptions>();
  auto json = std::make_shared<bool>(false);
  add_case_options(*command, *options);
  command->add_flag("--json", *json, "Print JSON (keys N, L_sigma, lambda_sigma, packing_fraction, knudsen, ...)");
  return [=] {
    const auto limits = ResourceLimits::of_this_machine();
    if (coupling::is_sweep_file(options->file)) {
      if (*json) throw InputError(fmt::format("--json: {} is a sweep file; accepted: a case file", options->file));
      return check_sweep(*options, limits);
    }
    const Case c = options->load();
    const auto verdicts = check_case(c, limits);
    const auto& d = c.derived;
    const RunEstimate run = estimated_run(c);
    if (*json) {
      auto j = derived_json(c);
      j["snapshots"] = estimated_snapshots(c);
      j["sample_interval"] = sample_interval(c);
      if (std::isfinite(run.haff_time)) {
        j["haff_time"] = run.haff_time;
        j["final_temperature"] = run.final_temperature;
      }
      j["physical_memory_bytes"] = limits.memory_bytes;
      for (const auto& v : verdicts) {
        const std::string commands(commands_of(v.use));
        j["memory_bytes"][commands] = estimated_memory_bytes(c, v.use);
        if (v.out_of_scope) j["not_for_this_case"][commands] = v.refusal;
      }
      std::cout << j.dump(2) << "\n";
    } else {
      fmt::print("{}: valid\n", c.source);
      fmt::print("  N                {}\n", d.N);
      fmt::print("  L                {:.6f} sigma = {:.6f} lambda\n", d.L_sigma, d.L_over_lambda);
      fmt::print("  lambda           {:.6f} sigma (mean free path)\n", d.lambda_sigma);
      fmt::print("  packing fraction {:.6e} (n = {:.6e} sigma^-2)\n", d.packing_fraction, d.number_density);
      fmt::print("  Knudsen number   {:.6f} (lambda / L)\n", d.knudsen);
      fmt::print("  walls            x: {}, y: {}\n", to_string(c.walls.x), to_string(c.walls.y));
      fmt::print("  alpha, alpha_w   {}, {}\n", c.physics.alpha, c.physics.alpha_w);
      fmt::print("  snapshots        {:.4g} in the sample phase, every {:.4g} tau (estimate)\n", estimated_snapshots(c),
                 sample_interval(c));
      if (std::isfinite(run.haff_time))
        fmt::print("  cooling          by Haff's law, t_H = {:.4g} tau: T about {:.3g} T_wall at the run's end "
                   "(t = {:.4g} tau; estimate)\n", run.haff_time, run.final_temperature, run.end_time);
      std::string memory;
      for (const auto& v : verdicts)
        if (!v.out_of_scope)
          memory += fmt::format("{}{}: {}", memory.empty() ? "" : "; ", commands_of(v.use),
                                bytes_text(estimated_memory_bytes(c, v.use)));
      fmt::print("  memory           {} (estimates; physical memory {})\n", memory, bytes_text(limits.memory_bytes));
      for (const auto& v : verdicts)
        if (v.out_of_scope) fmt::print("  not for {}: {}\n", commands_of(v.use), v.refusal);
    }
    return 0;
  };
}

}  // namespace zerog::app
