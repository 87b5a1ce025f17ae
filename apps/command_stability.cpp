#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "commands.hpp"
#include "zerog/continuum/flow.hpp"
#include "zerog/continuum/petsc_environment.hpp"
#include "zerog/continuum/stability.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/version.hpp"

namespace zerog::app {

Action add_stability(CLI::App& app) {
  auto* command = app.add_subcommand(
      "stability",
      "Linear stability of the steady state of continuum.model (navier-stokes, grad13 or r13; MAC finite volumes on\n"
      "continuum.grid): the hydrostatic base state, or with kinetic walls, gravity or a 13-moment model the steady\n"
      "flow of zerog flow;\n"
      "the eigenvalues nearest zero of s B q = A q with SLEPc shift-and-invert Krylov-Schur (options prefix stab_,\n"
      "after --, e.g. -- -stab_eps_nev 24), growth rates and frequencies in 1/tau, by reflection-symmetry sector.\n"
      "Writes DIR/stability.h5 (base state and leading modes) and summary.json");
  auto options = std::make_shared<CaseOptions>();
  struct Flags {
    OutputOptions output{"out/stability"};
    int nev = 8, modes = 4;
    std::string start;
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  add_case_options(*command, *options);
  add_output_options(*command, flags->output);
  command->add_option("--nev", flags->nev, "Eigenvalues to compute (-stab_eps_nev overrides)")
      ->default_val(8)->check(CLI::Range(1, 500));
  command->add_option("--modes", flags->modes, "Leading modes written to stability.h5")
      ->default_val(4)->check(CLI::Range(0, 100));
  command->add_option("--start", flags->start,
                      "Folder of an earlier zerog flow: the steady flow is solved from its flow.h5 (zerog flow "
                      "--start), to take the stability of one branch where several steady states exist");
  command->add_flag("--quiet", flags->quiet, "No progress lines (the steady flow's solve, the eigenvalue solve) on stderr");
  return [=] {
    const Case c = options->load();
    check_case_for(c, CaseUse::flow_problem);  // before the folder is prepared: a refusal leaves none
    continuum::PetscEnvironment petsc(solver_options());
    const int rank = prepare_output_on_rank0(flags->output);
    const auto progress = progress_lines("stability", rank, flags->quiet);
    const auto problem = continuum::FlowProblem::from_case(c);
    const auto grid = problem.grid(c.continuum.grid);
    const auto first =
        flags->start.empty() ? std::vector<double>{} : continuum::flow_start_from_folder(grid, flags->start);
    const auto base = continuum::steady_state(problem, c, grid, flags->start.empty() ? nullptr : &first, progress);
    // How well the state solves F = 0 (round-off: the base state is an exact discrete steady
    // state, and the flow is solved to the Newton tolerance): in the bulk (cells 3 or more from
    // every wall) and everywhere, on the rows of the hydrodynamic fields n, u and T.
    double base_residual = 0, bulk_residual = 0;
    const auto F = continuum::flow_residual(problem, grid, base);
    for (int j = 0; j < grid.ny; ++j)
      for (int i = 0; i < grid.nx; ++i)
        for (const auto& hydrodynamic : continuum::navier_stokes_unknowns) {
          const double r = std::abs(F[grid.index(grid.field(hydrodynamic.name), i, j)]);
          base_residual = std::max(base_residual, r);
          if (std::min({i, j, grid.nx - 1 - i, grid.ny - 1 - j}) >= 3) bulk_residual = std::max(bulk_residual, r);
        }
    progress(fmt::format("{} eigenvalues nearest zero of {} unknowns (SLEPc)", flags->nev, grid.size()));
    const auto spectrum = continuum::solve_stability(problem, grid, base, flags->nev);
    const auto fields = continuum::spectrum_fields(spectrum, c, grid, base, flags->modes);
    if (rank != 0) return 0;
    write_field_file(std::filesystem::path(flags->output.out) / "stability.h5", fields);
    auto summary = continuum::spectrum_json(spectrum);
    summary.update({{"command", "stability"}, {"zerog_version", version()}, {"parameters", c.parameters},
                    {"model", c.continuum.model}, {"model_label", continuum_label(c)},
                    {"grid", {grid.nx, grid.ny}}, {"unknowns", spectrum.unknowns},
                    {"wall_seconds", spectrum.seconds}, {"iterations", spectrum.iterations},
                    {"rate_unit", "1/tau"},
                    {"steady_state", problem.hydrostatic() ? "hydrostatic base state" : "steady flow"},
                    {"start", flags->start.empty() ? nlohmann::json(nullptr) : nlohmann::json(flags->start)},
                    {"verdict", stability_verdict(spectrum)},
                    {"base_state_residual", base_residual},
                    {"base_state_residual_bulk", bulk_residual}});
    write_json_atomically(std::filesystem::path(flags->output.out) / "summary.json", summary);
    // Rows named as stability.h5 names the modes it holds (mode0 the leading one).
    fmt::print("{:<7}  {:>14}  {:>14}  {:<20} {:>9}\n", "mode", "Re s (1/tau)", "Im s (1/tau)", "sector", "residual");
    const auto numbers = continuum::file_mode_numbers(spectrum, flags->modes);
    for (std::size_t k = 0; k < spectrum.modes.size(); ++k) {
      const auto& m = spectrum.modes[k];
      const std::string name = numbers[k] >= 0 ? fmt::format("mode{}", numbers[k]) : "-";
      const std::string note =
          !m.conserved.empty()
              ? "  changes the " + m.conserved + ": not a mode of the box (its residual means nothing)"
          : static_cast<int>(k) == spectrum.leading ? "  leading"
                                                    : "";
      fmt::print("{:<7}  {:>14.6e}  {:>14.6e}  {:<20} {:>9.1e}{}\n", name, m.re, m.im, m.sector, m.residual, note);
    }
    fmt::print("{} unknowns, {} eigenvalues in {:.3g} s; modes marked - are not in stability.h5 (--modes {})\n",
               spectrum.unknowns, spectrum.modes.size(), spectrum.seconds, flags->modes);
    fmt::print("{}\n", summary["verdict"].get<std::string>());
    fmt::print("outputs: {} (stability.h5, summary.json; zerog plot {} draws them)\n", flags->output.out,
               flags->output.out);
    return 0;
  };
}

}  // namespace zerog::app
