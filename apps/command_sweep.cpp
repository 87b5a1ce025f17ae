#include <filesystem>

#include <fmt/format.h>

#include "commands.hpp"
#include "zerog/core/output.hpp"
#include "zerog/coupling/sweep.hpp"

namespace zerog::app {

Action add_sweep(CLI::App& app) {
  auto* command = app.add_subcommand(
      "sweep",
      "A grid of particle runs over (L/lambda, alpha, alpha_w) with replicas, from one base case;\n"
      "spread over MPI ranks (mpirun -n K zerog sweep ...), resumable (the same command continues a\n"
      "killed sweep; finished points are never rerun). Writes DIR/points/*/, DIR/sweep.json, DIR/sweep.h5 and\n"
      "copies of the sweep file and its case (DIR/sweep.toml, DIR/base_case.toml), from which it runs. The sweep\n"
      "file's format: docs/commands.md");
  struct Options {
    std::string file, out = "out/sweep";
    std::vector<std::string> set;
    bool quiet = false, rerun_changed = false;
  };
  auto o = std::make_shared<Options>();
  command->add_option("sweep", o->file, "Sweep file (TOML); its keys: docs/commands.md")->required();
  command->add_option("--out", o->out, "Output folder")->default_val("out/sweep");
  command->add_flag("--rerun-changed", o->rerun_changed,
                    "Rerun the points whose folder holds results of another case (without it they are refused)");
  command->add_flag("--quiet", o->quiet, "No progress lines");
  command->add_option("--set", o->set,
                      "Override a case key for every point, after the sweep file's [set], e.g. --set "
                      "particles.grid=[16,16] (repeatable; recorded in sweep.json)");
  return [=] {
    std::vector<Override> overrides;
    for (const auto& text : o->set) overrides.push_back(parse_override(text));
    auto plan = coupling::with_command_line(coupling::load_sweep(o->file), overrides);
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
