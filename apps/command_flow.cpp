#include <filesystem>

#include <fmt/format.h>

#include "commands.hpp"
#include "zerog/continuum/flow.hpp"
#include "zerog/continuum/petsc_environment.hpp"
#include "zerog/core/field_file.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/version.hpp"

namespace zerog::app {

Action add_flow(CLI::App& app) {
  auto* command = app.add_subcommand(
      "flow",
      "Steady state of the continuum model continuum.model = navier-stokes | grad13 | r13 (Grad's 13-moment equations\n"
      "and their regularised form need continuum.walls = kinetic) with the flow free (MAC finite volumes on\n"
      "continuum.grid, walls continuum.walls = fixed | kinetic with continuum.jump_coefficient and slip_coefficient,\n"
      "gravity physics.gravity): Newton with the exact Jacobian (PETSc SNES,\n"
      "options prefix flow_, after --), continuation in the kinetic strength of the walls and in gravity where a\n"
      "direct solve fails. Writes DIR/flow.h5 (n, u, T, P, q, j, vorticity, psi on the cells), flow_bins.h5 (the\n"
      "same on particles.grid) and summary.json (u_max, cells, flow centres, T, P_tilde, (P_yy - P_xx)/p in the bulk)");
  // What the kinetic thermal walls impose in the Navier-Stokes limit: the accommodation
  // factors and the jump and slip coefficients they give (null with fixed walls).
  auto wall_coefficients_json = [](const Case& c, const continuum::FlowProblem& p) {
    if (c.continuum.walls != ContinuumWalls::kinetic) return nlohmann::json(nullptr);
    return nlohmann::json{{"jump", c.continuum.jump_coefficient},
                          {"slip", c.continuum.slip_coefficient},
                          {"heat_accommodation", p.heat_accommodation},
                          {"shear_accommodation", p.shear_accommodation}};
  };
  auto options = std::make_shared<CaseOptions>();
  auto output = std::make_shared<OutputOptions>(OutputOptions{"out/flow"});
  auto start = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  add_case_options(*command, *options);
  add_output_options(*command, *output);
  command->add_option("--start", *start,
                      "Folder of an earlier zerog flow (any grid or model): Newton starts from its flow.h5, "
                      "interpolated onto this grid; with a 13-moment model nothing else is tried (to follow one "
                      "branch of steady states, e.g. from a coarse grid to a finer one)");
  command->add_flag("--quiet", *quiet, "No progress lines (each Newton iteration's residual, each start and "
                                      "continuation step, on stderr)");
  return [=] {
    const Case c = options->load();
    check_case_for(c, CaseUse::steady_flow);  // before PETSc starts and the folder is prepared
    continuum::PetscEnvironment petsc(solver_options());
    const int rank = prepare_output_on_rank0(*output);
    const auto problem = continuum::FlowProblem::from_case(c);
    const auto grid = problem.grid(c.continuum.grid);
    const auto first = start->empty() ? std::vector<double>{} : continuum::flow_start_from_folder(grid, *start);
    const auto solution =
        continuum::solve_flow(problem, c, grid, start->empty() ? nullptr : &first, progress_lines("flow", rank, *quiet));
    if (rank != 0) return 0;
    const std::filesystem::path out = output->out;
    auto fields = continuum::flow_fields(problem, c, grid, solution.q);
    fields.parameters["solver"] = "petsc-snes-mac";
    write_field_file(out / "flow.h5", fields);
    const FieldGrid bin_grid{c.particles.grid[0], c.particles.grid[1], c.derived.L_sigma, c.derived.L_sigma,
                             c.derived.lambda_sigma};
    const auto bins = continuum::flow_on_bins(fields, bin_grid);
    write_field_file(out / "flow_bins.h5", bins);
    const auto d = continuum::flow_diagnostics(fields), on_bins = continuum::flow_diagnostics(bins);
    double pressure = 0;
    for (std::size_t k = 0; k < fields.grid.cells(); ++k)
      pressure += 0.5 * (fields.find("P_xx")->value[k] + fields.find("P_yy")->value[k]);
    const double P_tilde = pressure / fields.grid.cells() / c.derived.number_density;
    const double lambda = c.derived.lambda_sigma;
    write_json_atomically(out / "summary.json",
                          {{"command", "flow"},
                           {"zerog_version", version()},
                           {"parameters", c.parameters},
                           {"model", c.continuum.model},
                           {"model_label", continuum_label(c)},
                           {"walls", to_string(c.continuum.walls)},
                           {"wall_coefficients", wall_coefficients_json(c, problem)},
                           {"start", start->empty() ? nlohmann::json(nullptr) : nlohmann::json(*start)},
                           {"u_max", d.u_max},
                           {"amplitudes", amplitudes_json(d.amplitudes)},
                           {"n_cells", d.cells.size()},
                           {"cells", cells_json(d.cells, lambda)},
                           {"n_flow_centers", d.flow_centres.size()},
                           {"flow_centers", flow_centres_json(d.flow_centres, lambda)},
                           {"T_min", d.T_min},
                           {"T_max", d.T_max},
                           {"T_center", d.T_center},
                           {"P_tilde", P_tilde},
                           {"normal_stress_difference_bulk", on_bins.normal_stress_difference_bulk},
                           {"bins",
                            {{"grid", c.particles.grid},
                             {"u_max", on_bins.u_max},
                             {"amplitudes", amplitudes_json(on_bins.amplitudes)},
                             {"n_cells", on_bins.cells.size()},
                             {"cells", cells_json(on_bins.cells, lambda)},
                             {"n_flow_centers", on_bins.flow_centres.size()},
                             {"flow_centers", flow_centres_json(on_bins.flow_centres, lambda)}}},
                           {"cell_resolution", continuum::kContinuumResolution},
                           {"positions_unit", "lambda"},
                           {"newton_iterations", solution.newton_iterations},
                           {"linear_iterations", solution.linear_iterations},
                           {"continuation_steps", solution.continuation_steps},
                           {"residual", solution.residual},
                           {"wall_seconds", solution.seconds},
                           {"grid", {grid.nx, grid.ny}}});
    fmt::print(
        "{}: u_max = {:.4g}, {} cells, {} flow centres, T_center = {:.6g}, T in [{:.6g}, {:.6g}], "
        "(P_yy - P_xx)/p in the bulk {:.4g} ({} Newton iterations, {} continuation steps, {:.3g} s)\n",
        continuum_label(c), d.u_max, d.cells.size(), d.flow_centres.size(), d.T_center, d.T_min, d.T_max,
        on_bins.normal_stress_difference_bulk, solution.newton_iterations, solution.continuation_steps,
        solution.seconds);
    fmt::print("outputs: {} (flow.h5, flow_bins.h5, summary.json; zerog plot {} draws them)\n", out.string(),
               out.string());
    return 0;
  };
}

}  // namespace zerog::app
