#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "commands.hpp"
#include "zerog/continuum/base_state.hpp"
#include "zerog/continuum/petsc_environment.hpp"
#include "zerog/core/field_file.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/version.hpp"

namespace zerog::app {

Action add_basestate(CLI::App& app) {
  auto* command = app.add_subcommand(
      "basestate",
      "Hydrostatic base state of granular Navier-Stokes (zero gravity): T (T0), n (sigma^-2), p\n"
      "(T0 sigma^-2); summary P_tilde in n_bar T0. 2D finite volumes with PETSc SNES (options prefix base_, after --),\n"
      "or --1d: the y-only problem with SUNDIALS KINSOL. Writes DIR/basestate.h5 and summary.json");
  auto options = std::make_shared<CaseOptions>();
  struct Flags {
    OutputOptions output{"out/basestate"};
    bool one_d = false;
  };
  auto flags = std::make_shared<Flags>();
  add_case_options(*command, *options);
  add_output_options(*command, flags->output);
  command->add_flag("--1d", flags->one_d, "Solve the y-only problem (alpha_w = 1 or elastic sidewalls) with KINSOL");
  return [=] {
    const Case c = options->load();
    check_case_for(c, CaseUse::base_state);  // before the folder is prepared: a refusal leaves none
    continuum::PetscEnvironment petsc(solver_options());
    const int rank = prepare_output_on_rank0(flags->output);
    const auto problem = continuum::BaseStateProblem::from_case(c);
    const auto start = std::chrono::steady_clock::now();
    const int nx = c.continuum.grid[0], ny = c.continuum.grid[1];
    const auto state = flags->one_d ? continuum::solve_base_state_1d(problem, ny)
                                    : continuum::solve_base_state(problem, nx, ny);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (rank != 0) return 0;
    const double n_bar = c.derived.number_density, lambda = c.derived.lambda_sigma;
    const FieldGrid grid{state.nx, state.ny, c.derived.L_sigma, c.derived.L_sigma, lambda};
    std::vector<double> n(state.T.size()), p(state.T.size(), state.P * n_bar);
    for (std::size_t k = 0; k < n.size(); ++k) n[k] = state.P * n_bar / state.T[k];
    FieldSet set{grid, {{"T", "T0", state.T, {}}, {"n", "sigma^-2", n, {}}, {"p", "T0 sigma^-2", p, {}}}, c.parameters, {}};
    set.parameters["solver"] = flags->one_d ? "kinsol-1d" : "petsc-snes-2d";
    write_field_file(std::filesystem::path(flags->output.out) / "basestate.h5", set);
    const FieldGrid bins{c.particles.grid[0], c.particles.grid[1], c.derived.L_sigma, c.derived.L_sigma, lambda};
    FieldSet on_bins{bins, {}, set.parameters, {}};
    for (const auto& f : set.fields) on_bins.fields.push_back({f.name, f.unit, average_onto(grid, f.value, bins), {}});
    write_field_file(std::filesystem::path(flags->output.out) / "basestate_bins.h5", on_bins);
    const auto [T_min, T_max] = std::minmax_element(state.T.begin(), state.T.end());
    // T at the box centre: the mean of the (one, two or four) cells that touch it.
    const int i0 = (state.nx - 1) / 2, i1 = state.nx / 2, j0 = (state.ny - 1) / 2, j1 = state.ny / 2;
    const double T_center = 0.25 * (state.T[grid.index(i0, j0)] + state.T[grid.index(i1, j0)] +
                                    state.T[grid.index(i0, j1)] + state.T[grid.index(i1, j1)]);
    write_json_atomically(std::filesystem::path(flags->output.out) / "summary.json",
                          {{"command", "basestate"}, {"zerog_version", version()}, {"parameters", c.parameters},
                           {"solver", set.parameters["solver"]}, {"P_tilde", state.P}, {"T_min", *T_min},
                           {"T_max", *T_max}, {"T_center", T_center}, {"mass_residual", state.mass_residual},
                           {"newton_iterations", state.newton_iterations},
                           {"linear_iterations", state.linear_iterations},
                           {"continuation_steps", state.continuation_steps}, {"wall_seconds", seconds},
                           {"grid", {state.nx, state.ny}}});
    fmt::print("P~ = {:.10g}, T_min = {:.6g}, T_max = {:.6g}, T_center = {:.6g} ({} Newton, {} linear iterations, {:.3g} s)\n",
               state.P, *T_min, *T_max, T_center, state.newton_iterations, state.linear_iterations, seconds);
    return 0;
  };
}

}  // namespace zerog::app
