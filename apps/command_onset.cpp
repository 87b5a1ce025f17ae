#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cmath>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <mpi.h>

#include "commands.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/core/output.hpp"
#include "zerog/coupling/onset.hpp"

namespace zerog::app {
namespace {

/// Rank 0's values of `values` on every rank (same length everywhere).
void broadcast_ints(std::vector<int>& values, const MpiWorld& world) {
  if (world.ranks > 1) MPI_Bcast(values.data(), static_cast<int>(values.size()), MPI_INT, 0, MPI_COMM_WORLD);
}

/// One round of the adaptive onset on rank 0, after the curve of `plan` is combined in
/// `result`: stops when the target point's error is the target fraction of A or when the
/// budget would be overrun by another round of the last one's length (`state.outcome` says
/// which, with the remaining cost); else gives one replica a rank to the points
/// coupling::next_replicas picks and returns true. `state` (adaptive.json) records the rounds.
template <typename Flags>
bool adaptive_round(coupling::OnsetPlan& plan, const nlohmann::json& result, nlohmann::json& state, const Flags& flags,
                    int ranks, double round_seconds, double seconds_so_far) {
  std::string pattern = flags.pattern;
  std::size_t target = 0;
  for (std::size_t k = 0; k < plan.alpha_w.size(); ++k)
    if (plan.alpha_w[k] == flags.target_alpha_w) target = k;
  const auto& target_point = result["points"][target];
  if (target_point.contains("failure"))
    throw RuntimeFailure(fmt::format("the adaptive target alpha_w = {:g} failed: {}", flags.target_alpha_w,
                                     target_point["failure"].get<std::string>()));
  if (pattern.empty()) {  // the pattern strongest at the target point
    double strongest = -1;
    for (const auto& a : target_point["amplitudes"])
      if (std::abs(a["value"].get<double>()) > strongest) strongest = std::abs(a["value"].get<double>()), pattern = a["name"];
  }
  coupling::AmplitudeData curve;
  std::vector<int> replicas;
  std::vector<std::size_t> index;  // curve point -> plan point
  for (std::size_t k = 0; k < result["points"].size(); ++k) {
    const auto& p = result["points"][k];
    if (p.contains("failure")) continue;
    for (const auto& a : p["amplitudes"])
      if (a["name"] == pattern && a["error"].is_number()) {
        curve.alpha_w.push_back(p["alpha_w"]), curve.value.push_back(a["value"]), curve.error.push_back(a["error"]);
        replicas.push_back(plan.replicas_of(k)), index.push_back(k);
      }
  }
  if (curve.alpha_w.empty()) throw InputError(fmt::format("--pattern {}: no amplitude of that name", pattern));
  if (state.is_null())
    state = {{"alpha_w", plan.alpha_w}, {"replicas", plan.replicas}, {"pattern", pattern},
             {"target", {{"alpha_w", flags.target_alpha_w}, {"fraction", flags.target}}},
             {"budget_seconds", flags.adaptive}, {"rounds", nlohmann::json::array()}, {"spent_seconds", 0.0}};
  state["spent_seconds"] = state["spent_seconds"].template get<double>() + round_seconds;
  state["replicas_at"] = plan.replicas_at;
  std::size_t t = 0;
  for (std::size_t i = 0; i < index.size(); ++i)
    if (index[i] == target) t = i;
  const double A = curve.value[t], error = curve.error[t];
  // The replicas the target point needs at its present error per replica, and their cost.
  const double needed = replicas[t] * std::pow(error / (flags.target * std::abs(A)), 2);
  const double per_replica = result["points"][target]["wall_seconds"].template get<double>() / replicas[t];
  state["target_point"] = {{"A", A}, {"error", error}, {"replicas", replicas[t]}, {"replicas_needed", std::ceil(needed)},
                           {"remaining_seconds_estimate", std::max(0.0, needed - replicas[t]) * per_replica}};
  if (coupling::target_met(curve, {flags.target_alpha_w, flags.target})) {
    state["outcome"] = fmt::format("target met: A {} = {:.4g} +- {:.2g} at alpha_w = {:g} ({} replicas), after {:.0f} s",
                                   pattern, A, error, flags.target_alpha_w, replicas[t], state["spent_seconds"].template get<double>());
    return false;
  }
  const double spent = state["spent_seconds"].template get<double>();
  const double next_round = std::max(round_seconds, per_replica);
  if (spent + next_round > flags.adaptive) {
    state["outcome"] = fmt::format(
        "budget spent ({:.0f} of {:.0f} s): A {} = {:.4g} +- {:.2g} at alpha_w = {:g} with {} replicas; the target "
        "({:g} of A) needs about {:.0f} replicas there, {:.0f} s more of one core at {:.0f} s a replica",
        spent, flags.adaptive, pattern, A, error, flags.target_alpha_w, replicas[t], flags.target, std::ceil(needed),
        std::max(0.0, needed - replicas[t]) * per_replica, per_replica);
    return false;
  }
  nlohmann::json added = nlohmann::json::array();
  for (const auto i : coupling::next_replicas(curve, replicas, plan.fit_min, {flags.target_alpha_w, flags.target}, ranks)) {
    ++plan.replicas_at[index[i]];
    added.push_back(curve.alpha_w[i]);
  }
  state["replicas_at"] = plan.replicas_at;
  state["rounds"].push_back({{"seconds", round_seconds}, {"A", A}, {"error", error}, {"added_at_alpha_w", added}});
  fmt::print(stderr, "zerog onset: adaptive round {}: A {} = {:.4g} +- {:.2g} at alpha_w = {:g}; a replica more at "
             "alpha_w = {} ({:.0f} of {:.0f} s spent)\n", state["rounds"].size(), pattern, A, error,
             flags.target_alpha_w, added.dump(), spent, flags.adaptive);
  return true;
}

}  // namespace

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
    double fit_min = 0.7, adaptive = 0, target = 0.1, target_alpha_w = 0.7;
    std::string pattern;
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
  command->add_option("--adaptive", flags->adaptive,
                      "Adaptive onset with this budget of wall-clock seconds: after the curve, replicas are added in "
                      "rounds (one a rank) to the target point until its error is --target of A, and to the points "
                      "where the two fitted forms differ most; resumable (DIR/adaptive.json)")
      ->default_val(0);
  command->add_option("--target", flags->target, "Adaptive: the error asked at the target point, a fraction of A")
      ->default_val(0.1);
  command->add_option("--target-alpha-w", flags->target_alpha_w, "Adaptive: the target point (one of --alpha-w)")
      ->default_val(0.7);
  command->add_option("--pattern", flags->pattern,
                      "Adaptive: the pattern whose curve decides (default: the one strongest at the target point)");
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
    if (flags->adaptive < 0) throw InputError(fmt::format("--adaptive {}: accepted a budget in seconds > 0", flags->adaptive));
    if (flags->adaptive > 0) {
      if (!(flags->target > 0 && flags->target < 1))
        throw InputError(fmt::format("--target {}: accepted a fraction of A in (0, 1)", flags->target));
      if (std::find(plan.alpha_w.begin(), plan.alpha_w.end(), flags->target_alpha_w) == plan.alpha_w.end())
        throw InputError(fmt::format("--target-alpha-w {}: not one of --alpha-w {}", flags->target_alpha_w, flags->alpha_w));
    }
    const MpiWorld world;
    prepare_output_on_rank0({flags->out, flags->overwrite});
    const std::filesystem::path out = flags->out, state_file = out / "adaptive.json";
    nlohmann::json state;  // the adaptive onset's rounds, on rank 0
    if (flags->adaptive > 0) {
      std::vector<int> counts(plan.alpha_w.size(), plan.replicas);
      if (world.rank == 0 && std::filesystem::exists(state_file) && !flags->overwrite) {
        state = read_json(state_file);
        if (state.value("alpha_w", nlohmann::json()) == nlohmann::json(plan.alpha_w) &&
            state.value("replicas", 0) == plan.replicas)
          counts = state["replicas_at"].get<std::vector<int>>();
        else
          state = nullptr;  // another curve: the rounds start again from --replicas
      }
      broadcast_ints(counts, world);
      plan.replicas_at = counts;
    }
    const auto started = std::chrono::steady_clock::now();
    for (bool again = true; again;) {
      const auto round_start = std::chrono::steady_clock::now();
      world.run_everywhere([&] {
        if (world.rank == 0) coupling::reconcile_onset_points(plan, flags->out, flags->rerun_changed);
      });
      world.run_everywhere(
          [&] { coupling::run_onset_points(plan, flags->out, flags->overwrite, world.rank, world.ranks, !flags->quiet); });
      again = false;
      world.run_everywhere([&] {
        if (world.rank != 0) return;
        auto result = coupling::aggregate_onset(plan, flags->out);
        if (flags->adaptive > 0) {
          const double round_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - round_start).count();
          again = adaptive_round(plan, result, state, *flags, world.ranks, round_seconds,
                                 std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
          write_json_atomically(state_file, state);
          result["adaptive"] = state;
          write_json_atomically(out / "onset.json", result);
          if (again) return;
        }
        for (const auto& fit : result["fits"])
          fmt::print("{}: {}: {}\n", fit["pattern"].get<std::string>(), fit["verdict"].get<std::string>(),
                     fit["reason"].get<std::string>());
        if (flags->adaptive > 0) fmt::print("adaptive: {}\n", state["outcome"].get<std::string>());
        fmt::print("onset: {}/onset.json and onset.md\n", flags->out);
      });
      if (flags->adaptive > 0) {
        std::vector<int> message(plan.replicas_at);
        message.push_back(again ? 1 : 0);
        broadcast_ints(message, world);
        again = message.back() == 1;
        message.pop_back();
        plan.replicas_at = message;
      }
    }
    return 0;
  };
}

}  // namespace zerog::app
