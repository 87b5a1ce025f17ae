#include <iostream>

#include <fmt/format.h>

#include "commands.hpp"
#include "zerog/particles/run.hpp"

namespace zerog::app {

Action add_simulate(CLI::App& app) {
  auto* command = app.add_subcommand(
      "simulate",
      "Event-driven simulation of the disks (units sigma, m, T0, tau). Writes DIR/summary.json;\n"
      "a killed or interrupted run (Ctrl-C, SIGTERM) leaves DIR/checkpoint.bin and the same\n"
      "command resumes it, bit for bit");
  auto options = std::make_shared<CaseOptions>();
  struct Flags {
    std::string out = "out/simulate";
    bool overwrite = false, quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  add_case_options(*command, *options);
  command->add_option("--out", flags->out, "Output folder")->default_val("out/simulate");
  command->add_flag("--overwrite", flags->overwrite, "Start afresh over a finished run or a checkpoint");
  command->add_flag("--quiet", flags->quiet, "No progress lines");
  return [=] {
    const Case c = options->load();
    const auto summary = particles::run_simulation(c, {flags->out, flags->overwrite, !flags->quiet});
    fmt::print("N = {}, L = {:.6g} sigma: {} collisions, t = {:.6g} tau, {:.4g} collisions/s, T_final = {:.6g}\n",
               summary["N"].get<long>(), summary["L_sigma"].get<double>(), summary["collisions"].get<long>(),
               summary["sim_time"].get<double>(), summary["collisions_per_second"].get<double>(),
               summary["T_final"].get<double>());
    fmt::print("summary: {}/summary.json\n", flags->out);
    return 0;
  };
}

}  // namespace zerog::app
