#include <algorithm>
#include <filesystem>
#include <cmath>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "commands.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/core/output.hpp"
#include "zerog/coupling/onset.hpp"

namespace zerog::app {

Action add_onset(CLI::App& app) {
  auto* command = app.add_subcommand(
      "onset",
      "The amplitude curve A(alpha_w) of one case: a replicated particle run at each alpha_w\n"
      "(DIR/alphawX/replica-r/, spread over MPI ranks: mpirun -n 2 zerog onset ...; resumable),\n"
      "the pattern amplitudes with error bars, and fits of a thresholdless form and of a bifurcation.\n"
      "Writes DIR/onset.json and DIR/onset.md; zerog plot DIR draws the curve");
  auto options = std::make_shared<CaseOptions>();
  struct Flags {
    std::string out = "out/onset", alpha_w = "1,0.98,0.95,0.9,0.85,0.8,0.7,0.6,0.5,0.4,0.3,0.2,0.1,0";
    int replicas = 2;
    double fit_min = 0.7;
    bool overwrite = false, rerun_changed = false, quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  add_case_options(*command, *options);
  command->add_option("--alpha-w", flags->alpha_w, "Comma-separated alpha_w values in [0, 1]")
      ->default_val(flags->alpha_w);
  command->add_option("--replicas", flags->replicas, "Replicas a point (1 to 1000)")->default_val(2);
  command->add_option("--fit-above", flags->fit_min, "The fits use the points with alpha_w >= this (0 to 1)")
      ->default_val(0.7);
  command->add_option("--out", flags->out, "Output folder")->default_val("out/onset");
  command->add_flag("--overwrite", flags->overwrite, "Rerun every point afresh (the folder's earlier outputs are removed)");
  command->add_flag("--rerun-changed", flags->rerun_changed,
                    "Rerun the points whose folder holds results of another case (without it they are refused)");
  command->add_flag("--quiet", flags->quiet, "No progress lines");
  return [=] {
    coupling::OnsetPlan plan;
    plan.case_file = options->file;
    for (const auto& s : options->set) plan.overrides.push_back(parse_override(s));
    std::set<double> seen;
    std::istringstream list(flags->alpha_w);
    for (std::string item; std::getline(list, item, ',');) {
      std::size_t used = 0;
      double value = std::nan("");
      try {
        value = std::stod(item, &used);
      } catch (const std::exception&) {
      }
      if (used == 0 || used != item.size() || !(value >= 0 && value <= 1) || !seen.insert(value).second)
        throw InputError(fmt::format("--alpha-w {}: '{}' is not accepted: a comma-separated list of distinct "
                                     "numbers in [0, 1]", flags->alpha_w, item));
      plan.alpha_w.push_back(value);
    }
    if (plan.alpha_w.empty())
      throw InputError(fmt::format("--alpha-w '{}': a comma-separated list of distinct numbers in [0, 1]", flags->alpha_w));
    if (flags->replicas < 1 || flags->replicas > 1000)
      throw InputError(fmt::format("--replicas {}: accepted 1 to 1000", flags->replicas));
    if (!(flags->fit_min >= 0 && flags->fit_min <= 1))
      throw InputError(fmt::format("--fit-above {}: accepted 0 to 1", flags->fit_min));
    plan.replicas = flags->replicas;
    plan.fit_min = flags->fit_min;
    for (double aw : plan.alpha_w)  // every point's case is one the particles can run
      check_case_for(coupling::onset_point_case(plan, aw), CaseUse::particles);
    const MpiWorld world;
    prepare_output_on_rank0({flags->out, flags->overwrite});
    world.run_everywhere([&] {
      if (world.rank == 0) coupling::reconcile_onset_points(plan, flags->out, flags->rerun_changed);
    });
    world.run_everywhere(
        [&] { coupling::run_onset_points(plan, flags->out, flags->overwrite, world.rank, world.ranks, !flags->quiet); });
    world.run_everywhere([&] {
      if (world.rank != 0) return;
      const auto result = coupling::aggregate_onset(plan, flags->out);
      for (const auto& fit : result["fits"])
        fmt::print("{}: {}: {}\n", fit["pattern"].get<std::string>(), fit["verdict"].get<std::string>(),
                   fit["reason"].get<std::string>());
      fmt::print("onset: {}/onset.json and onset.md\n", flags->out);
    });
    return 0;
  };
}

}  // namespace zerog::app
