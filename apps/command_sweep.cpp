#include <filesystem>

#include <fmt/format.h>

#include "commands.hpp"
#include "zerog/core/output.hpp"
#include "zerog/coupling/sweep.hpp"
#ifdef ZEROG_WITH_CONTINUUM
#include "zerog/continuum/petsc_environment.hpp"
#include "zerog/coupling/continuum_sweep.hpp"
#endif

namespace zerog::app {
namespace {

struct SweepOptions {
  std::string file, out = "out/sweep";
  std::vector<std::string> set;
  bool quiet = false, rerun_changed = false, continuum = false;
  int nev = 8;
};

/// zerog sweep --continuum: every rank solves its columns alone, rank 0 aggregates.
int run_continuum_sweep(const SweepOptions& o, coupling::SweepPlan plan, const std::vector<Override>& overrides) {
#ifdef ZEROG_WITH_CONTINUUM
  if (o.nev < 1 || o.nev > 200) throw InputError(fmt::format("--nev {}: accepted 1 to 200", o.nev));
  for (const auto& point : coupling::continuum_points(plan)) {
    try {
      check_case_for(coupling::point_case(plan, point), CaseUse::steady_flow);
      check_case_for(coupling::point_case(plan, point), CaseUse::flow_problem);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: point {}: {}", plan.file.string(), point.name, e.what()));
    }
  }
  const MpiWorld world;
  const continuum::PetscEnvironment petsc(solver_options(), continuum::PetscEnvironment::Ranks::each_alone);
  prepare_output_on_rank0({o.out, false});
  world.run_everywhere([&] {
    if (world.rank == 0) coupling::keep_sweep_files(plan, o.out);
  });
  plan = coupling::with_command_line(coupling::load_sweep(std::filesystem::path(o.out) / "sweep.toml"), overrides);
  world.run_everywhere([&] {
    coupling::run_continuum_columns(plan, o.out, world.rank, world.ranks, {o.nev, !o.quiet});
  });
  if (world.rank == 0) {
    const auto aggregate = coupling::aggregate_continuum_sweep(plan, o.out, o.nev);
    write_json_atomically(std::filesystem::path(o.out) / "continuum_sweep.json", aggregate);
    int crossings = 0, ends = 0;
    for (const auto& column : aggregate["columns"])
      for (const auto& e : column["events"]) crossings += e["kind"] == "crossing", ends += e["kind"] == "branch_end";
    fmt::print("{}: {} points in {} columns, {} branch ends, {} crossings of the leading growth rate through zero; "
               "outputs: {}/continuum_sweep.json\n",
               aggregate["model_label"].get<std::string>(), aggregate["points"].size(), aggregate["columns"].size(),
               ends, crossings, o.out);
  }
  return 0;
#else
  (void)o, (void)plan, (void)overrides;
  throw InputError("--continuum: this zerog is built without the continuum solvers (ZEROG_WITH_CONTINUUM=OFF)");
#endif
}

}  // namespace

Action add_sweep(CLI::App& app) {
  auto* command = app.add_subcommand(
      "sweep",
      "A grid of particle runs over (L/lambda, alpha, alpha_w) with replicas, from one base case;\n"
      "spread over MPI ranks (mpirun -n K zerog sweep ...), resumable (the same command continues a\n"
      "killed sweep; finished points are never rerun). Writes DIR/points/*/, DIR/sweep.json, DIR/sweep.h5 and\n"
      "copies of the sweep file and its case (DIR/sweep.toml, DIR/base_case.toml), from which it runs. The sweep\n"
      "file's format: docs/commands.md. With --continuum, the case's continuum model (--set continuum.model=...,\n"
      "continuum.walls=...) over the same grid instead: per (L, alpha) the steady flow at each alpha_w from the\n"
      "highest down, each from its neighbour's state, with its linear stability; where a branch ends or the leading\n"
      "growth rate crosses zero it says so. Writes DIR/points/*/ (flow.h5, summary.json) and DIR/continuum_sweep.json");
  auto o = std::make_shared<SweepOptions>();
  command->add_option("sweep", o->file, "Sweep file (TOML); its keys: docs/commands.md")->required();
  command->add_option("--out", o->out, "Output folder")->default_val("out/sweep");
  command->add_flag("--rerun-changed", o->rerun_changed,
                    "Rerun the points whose folder holds results of another case (without it they are refused)");
  command->add_flag("--quiet", o->quiet, "No progress lines");
  command->add_option("--set", o->set,
                      "Override a case key for every point, after the sweep file's [set], e.g. --set "
                      "particles.grid=[16,16] (repeatable; recorded in sweep.json)");
  command->add_flag("--continuum", o->continuum,
                    "Solve the case's continuum model over the sweep's grid, following each column's branch "
                    "from alpha_w = 1 down, with the stability of every state (no particle runs)");
  command->add_option("--nev", o->nev, "With --continuum: eigenvalues nearest zero per state (1 to 200)")->default_val(8);
  return [=] {
    std::vector<Override> overrides;
    for (const auto& text : o->set) overrides.push_back(parse_override(text));
    auto plan = coupling::with_command_line(coupling::load_sweep(o->file), overrides);
    if (o->continuum) return run_continuum_sweep(*o, plan, overrides);
    coupling::checked_point_cases(plan);  // every point's case is one the particles can run
    const MpiWorld world;
    prepare_output_on_rank0({o->out, false});
    // The folder keeps its own copies of the sweep file and case, and runs from them.
    world.run_everywhere([&] {
      if (world.rank == 0) coupling::keep_sweep_files(plan, o->out);
    });
    plan = coupling::with_command_line(coupling::load_sweep(std::filesystem::path(o->out) / "sweep.toml"), overrides);
    world.run_everywhere([&] {
      if (world.rank == 0) coupling::reconcile_sweep_points(plan, o->out, o->rerun_changed);
    });
    world.run_everywhere([&] { coupling::run_sweep_points(plan, o->out, world.rank, world.ranks, !o->quiet); });
    if (world.rank == 0) {
      const auto aggregate = coupling::aggregate_sweep(plan, o->out);
      write_json_atomically(std::filesystem::path(o->out) / "sweep.json", aggregate);
      coupling::write_sweep_table(std::filesystem::path(o->out) / "sweep.h5", aggregate);
      fmt::print("{} points; sweep: {}/sweep.json and sweep.h5\n", aggregate["points"].size(), o->out);
    }
    return 0;
  };
}

}  // namespace zerog::app
