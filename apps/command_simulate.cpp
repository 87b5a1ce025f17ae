#include <iostream>

#include <fmt/format.h>

#include "commands.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/particles/run.hpp"

namespace zerog::app {

Action add_simulate(CLI::App& app) {
  auto* command = app.add_subcommand(
      "simulate",
      "Event-driven simulation of the disks (units sigma, m, T0, tau). Writes DIR/summary.json;\n"
      "a killed or interrupted run (Ctrl-C, SIGTERM) leaves DIR/checkpoint.bin and the same\n"
      "command resumes it, bit for bit. With --replicas K, K independent runs (seeds seed + r)\n"
      "into DIR/replica-r/, spread over MPI ranks (mpirun -n 2 zerog simulate ... --replicas K),\n"
      "and their fields combined into DIR/fields.h5 and DIR/summary.json. A single run also writes\n"
      "DIR/configuration.h5 (the disks' final positions and velocities; particles.start_from starts\n"
      "a run from one), DIR/thermo.csv (energies, collision rate and energy budget every\n"
      "particles.log_interval) and DIR/final_state.bin, from which --extend continues the run to a\n"
      "longer sample without redoing it");
  auto options = std::make_shared<CaseOptions>();
  struct Flags {
    std::string out = "out/simulate";
    bool overwrite = false, quiet = false, extend = false;
    int replicas = 1;
  };
  auto flags = std::make_shared<Flags>();
  add_case_options(*command, *options);
  command->add_option("--out", flags->out, "Output folder")->default_val("out/simulate");
  command->add_option("--replicas", flags->replicas, "Independent runs to combine (1 to 1000)")->default_val(1);
  command->add_flag("--overwrite", flags->overwrite, "Start afresh over a finished run or a checkpoint");
  command->add_flag("--quiet", flags->quiet, "No progress lines");
  command->add_flag("--extend", flags->extend,
                    "Continue the finished run in --out from its final state to a longer sample (--set "
                    "particles.sample=... or sample_time): the fields then cover the whole sample");
  return [=] {
    const Case c = options->load();
    check_case_for(c, CaseUse::particles);  // what zerog check applies too (core/src/case.cpp)
    if (flags->replicas < 1 || flags->replicas > 1000)
      throw InputError(fmt::format("--replicas {}: accepted 1 to 1000", flags->replicas));
    if (flags->extend && (flags->overwrite || flags->replicas > 1))
      throw InputError(fmt::format("--extend continues one finished run; not with {} (a replicated run takes more "
                                   "replicas by running it again with a larger --replicas)",
                                   flags->overwrite ? "--overwrite" : "--replicas " + std::to_string(flags->replicas)));
    std::error_code ec;
    if (flags->replicas == 1 && !flags->extend && !flags->overwrite && std::filesystem::exists(std::filesystem::path(flags->out) / "summary.json", ec))
      throw InputError(fmt::format("--out {}: holds a finished run (summary.json); choose another folder, pass "
                                   "--overwrite, or --extend (with a longer sample) to continue it", flags->out));
    if (flags->replicas == 1) {
      prepare_output_on_rank0({flags->out, flags->overwrite, flags->extend});
      particles::RunOptions run{flags->out, flags->overwrite, !flags->quiet};
      run.keep_final_state = true;
      run.extend = flags->extend;
      const auto summary = particles::run_simulation(c, run);
      fmt::print("N = {}, L = {:.6g} sigma: {} collisions, t = {:.6g} tau, {:.4g} collisions/s, T_final = {:.6g}\n",
                 summary["N"].get<long>(), summary["L_sigma"].get<double>(), summary["collisions"].get<long>(),
                 summary["sim_time"].get<double>(), summary["collisions_per_second"].get<double>(),
                 summary["T_final"].get<double>());
      fmt::print("summary: {}/summary.json\n", flags->out);
      return 0;
    }
    const MpiWorld world;
    prepare_output_on_rank0({flags->out, flags->overwrite});
    const particles::RunOptions run{flags->out, flags->overwrite, !flags->quiet};
    world.run_everywhere([&] { particles::run_replicas(c, flags->replicas, run, world.rank, world.ranks); });
    world.run_everywhere([&] {
      if (world.rank != 0) return;
      const auto summary = particles::combine_replicas(c, flags->replicas, run);
      fmt::print("{} replicas, N = {}: {} collisions in {:.4g} s of event loop\n", flags->replicas,
                 summary["N"].get<long>(), summary["collisions"].get<long>(), summary["wall_seconds"].get<double>());
      for (const auto& a : summary["amplitudes"])
        fmt::print("amplitude {}: {:.4g} +- {:.2g}\n", a["name"].get<std::string>(), a["value"].get<double>(),
                   a["error"].is_null() ? std::nan("") : a["error"].get<double>());
      fmt::print("summary: {}/summary.json\n", flags->out);
    });
    return 0;
  };
}

}  // namespace zerog::app
