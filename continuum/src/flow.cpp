#include "zerog/continuum/flow.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <span>

#include <fmt/format.h>
#include <petscsnes.h>

#include "flow_operator.hpp"
#include "models.hpp"
#include "zerog/continuum/petsc_environment.hpp"
#include "zerog/core/errors.hpp"

namespace zerog::continuum {
namespace {

void check(PetscErrorCode code, const char* what) { check_petsc(code, what); }

/// Newton on the steady rows of F (FlowOperator::Rows::steady: the particle number fixed).
class SteadySolver {
 public:
  SteadySolver(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q, const FlowProgress& progress)
      : op_(p, g, FlowOperator::Rows::steady), progress_(progress) {
    op_.sparsity(q);
    J_ = op_.matrix();
    check(MatCreateVecs(J_, &x_, &f_), "MatCreateVecs");
    check(SNESCreate(PETSC_COMM_WORLD, &snes_), "SNESCreate");
    check(SNESSetOptionsPrefix(snes_, "flow_"), "SNESSetOptionsPrefix");
    check(SNESSetFunction(snes_, f_, residual_callback, this), "SNESSetFunction");
    check(SNESSetJacobian(snes_, J_, J_, jacobian_callback, this), "SNESSetJacobian");
    check(SNESSetTolerances(snes_, 1e-9, 1e-12, 1e-14, 50, 1000), "SNESSetTolerances");
    if (progress_) check(SNESMonitorSet(snes_, monitor_callback, this, nullptr), "SNESMonitorSet");
    KSP ksp = nullptr;
    check(SNESGetKSP(snes_, &ksp), "SNESGetKSP");
    use_mumps_lu(ksp);
    check_petsc(SNESSetFromOptions(snes_), "SNESSetFromOptions", true);
  }
  SteadySolver(const SteadySolver&) = delete;
  SteadySolver& operator=(const SteadySolver&) = delete;
  ~SteadySolver() {
    SNESDestroy(&snes_);
    VecDestroy(&x_), VecDestroy(&f_);
    MatDestroy(&J_);
  }

  FlowProblem& problem() { return op_.problem(); }

  /// FlowSolveOptions::give_up_when_stalled for the solves that follow.
  void give_up_when_stalled(bool on) {
    if (on)
      check(SNESSetConvergenceTest(snes_, stall_test, this, nullptr), "SNESSetConvergenceTest");
    else
      check(SNESSetConvergenceTest(snes_, SNESConvergedDefault, nullptr, nullptr), "SNESSetConvergenceTest");
  }

  /// Newton from q; on success q holds the solution.
  bool solve(std::vector<double>& q, FlowSolution& counts) {
    for (PetscInt r = op_.start(); r < op_.end(); ++r)
      check(VecSetValue(x_, r, q[static_cast<std::size_t>(r)], INSERT_VALUES), "VecSetValue");
    check(VecAssemblyBegin(x_), "VecAssemblyBegin");
    check(VecAssemblyEnd(x_), "VecAssemblyEnd");
    check(SNESSolve(snes_, nullptr, x_), "SNESSolve");
    SNESConvergedReason reason;
    check(SNESGetConvergedReason(snes_, &reason), "SNESGetConvergedReason");
    PetscInt its = 0, lits = 0;
    SNESGetIterationNumber(snes_, &its);
    SNESGetLinearSolveIterations(snes_, &lits);
    counts.newton_iterations += static_cast<int>(its), counts.linear_iterations += static_cast<int>(lits);
    if (reason <= 0) return false;
    const auto x = op_.gather(x_);
    if (!op_.in_domain(x)) return false;
    q = x;
    return true;
  }

  /// max |row| at q.
  double residual_norm(const std::vector<double>& q) const {
    std::vector<double> F(static_cast<std::size_t>(op_.end() - op_.start()));
    op_.residual(q, F);
    double local = 0, global = 0;
    for (double f : F) local = std::max(local, std::abs(f));
    MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
    return global;
  }

 private:
  static PetscErrorCode residual_callback(SNES snes, Vec x, Vec f, void* context) {
    auto& self = *static_cast<SteadySolver*>(context);
    const auto q = self.op_.gather(x);
    // A step that leaves n or T non-positive is outside the equations' domain: the line
    // search shortens it.
    int bad = self.op_.in_domain(q) ? 0 : 1, any = 0;
    MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, PETSC_COMM_WORLD);
    if (any) return SNESSetFunctionDomainError(snes);
    PetscScalar* out = nullptr;
    PetscCall(VecGetArray(f, &out));
    self.op_.residual(q, std::span<double>(out, static_cast<std::size_t>(self.op_.end() - self.op_.start())));
    PetscCall(VecRestoreArray(f, &out));
    return 0;
  }

  static PetscErrorCode stall_test(SNES snes, PetscInt iteration, PetscReal xnorm, PetscReal step, PetscReal fnorm,
                                   SNESConvergedReason* reason, void* context) {
    auto& norms = static_cast<SteadySolver*>(context)->norms_;
    PetscCall(SNESConvergedDefault(snes, iteration, xnorm, step, fnorm, reason, nullptr));
    if (iteration == 0) norms.clear();
    norms.push_back(fnorm);
    if (*reason == SNES_CONVERGED_ITERATING && iteration >= kStallIterations &&
        fnorm > 0.5 * norms[static_cast<std::size_t>(iteration - kStallIterations)])
      *reason = SNES_DIVERGED_LOCAL_MIN;
    return 0;
  }

  static PetscErrorCode monitor_callback(SNES, PetscInt iteration, PetscReal norm, void* context) {
    auto& self = *static_cast<SteadySolver*>(context);
    self.progress_(fmt::format("Newton {}: residual {:.3e}", iteration, norm));
    return 0;
  }

  static PetscErrorCode jacobian_callback(SNES, Vec x, Mat J, Mat, void* context) {
    auto& self = *static_cast<SteadySolver*>(context);
    return self.op_.assemble(J, self.op_.gather(x));
  }

  FlowOperator op_;
  const FlowProgress& progress_;
  Mat J_ = nullptr;
  Vec x_ = nullptr, f_ = nullptr;
  SNES snes_ = nullptr;
  std::vector<PetscReal> norms_;  // |F| by iteration of the solve under way (stall_test)
};

/// Continuation in one parameter s from 0 (q solves the problem there) to 1: `set(s)`
/// configures the solver's problem; steps grow after a success and halve after a failure.
void continue_to_one(SteadySolver& solver, std::vector<double>& q, FlowSolution& counts,
                     const std::function<void(FlowProblem&, double)>& set, const std::string& what,
                     const FlowProgress& progress) {
  std::vector<double> last = q;
  double reached = 0, step = 0.25;
  while (reached < 1.0) {
    const double next = std::min(1.0, reached + step);
    if (progress) progress(fmt::format("continuation in {}: {:.3g} % of it", what, 100 * next));
    set(solver.problem(), next);
    if (solver.solve(q, counts)) {
      reached = next, ++counts.continuation_steps, step *= 1.5;
      last = q;
    } else {
      q = last;
      step *= 0.5;
      if (step < 1e-3)
        throw RuntimeFailure(
            fmt::format("no steady flow found: continuation in {} stalled at {:.4g} of its full "
                        "value (Newton fails beyond it: a fold of the steady states, or the solver "
                        "lost the branch)",
                        what, reached));
    }
  }
}

/// The grid with each side halved where the half is even-split and still allowed for the
/// model (check_continuum_grid); none if neither side halves.
std::optional<FlowGrid> half_grid(const FlowProblem& p, const FlowGrid& g) {
  auto allowed = [&](int nx, int ny) {
    try {
      check_continuum_grid(p.info(), p.walls, nx, ny);
      return true;
    } catch (const InputError&) {
      return false;
    }
  };
  const int nx = g.nx % 2 == 0 && allowed(g.nx / 2, g.ny) ? g.nx / 2 : g.nx;
  const int ny = g.ny % 2 == 0 && allowed(nx, g.ny / 2) ? g.ny / 2 : g.ny;
  if (nx == g.nx && ny == g.ny) return std::nullopt;
  return p.grid({nx, ny});
}

}  // namespace

FlowSolution solve_flow(const FlowProblem& p, const Case& c, const FlowGrid& g, const std::vector<double>* start,
                        const FlowProgress& progress, const FlowSolveOptions& options) {
  auto say = [&](const std::string& what) {
    if (progress) progress(what);
  };
  auto add_counts = [](FlowSolution& to, const FlowSolution& from) {  // a solve made on the way
    to.newton_iterations += from.newton_iterations, to.linear_iterations += from.linear_iterations;
    to.continuation_steps += from.continuation_steps;
  };
  check_flow_grid(p, g);
  if (p.forcing.empty()) check_flow_energy_source(c.source, p.walls);  // a manufactured solution's forcing is a source too
  const auto begin = std::chrono::steady_clock::now();
  FlowSolution solution;
  // The last continuation of either path, from no gravity to the case's.
  auto continue_in_gravity = [&](SteadySolver& solver, std::vector<double>& q) {
    if (p.gravity != 0.0)
      continue_to_one(
          solver, q, solution, [&](FlowProblem& r, double s) { r.gravity = s * p.gravity; }, "gravity", progress);
  };
  auto finish = [&](const SteadySolver& solver, std::vector<double>& q) {
    solution.residual = solver.residual_norm(q);
    solution.q = std::move(q);
    solution.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    return std::move(solution);
  };
  if (p.info().starts_from_navier_stokes && !start) {
    // From the steady Navier-Stokes flow with the same walls: its stress and heat flux are
    // the 13-moment unknowns to first order in the Knudsen number. Where Newton fails from
    // there: from the flow without sidewall loss and gravity, continued in both (unless
    // options.fallbacks skips it), then from the flow on the grid half as fine.
    auto from_navier_stokes = [&](const FlowProblem& at) {
      FlowProblem ns = at;
      ns.model = FlowModel::navier_stokes;
      say("the Navier-Stokes flow first (the 13-moment start)");
      const auto first = solve_flow(ns, c, ns.grid({g.nx, g.ny}), nullptr, progress);
      add_counts(solution, first);
      return grad13_from_navier_stokes(p, g, first.q);
    };
    std::vector<double> q = from_navier_stokes(p);
    say(fmt::format("{} from the Navier-Stokes flow", p.info().label));
    SteadySolver solver(p, g, q, progress);
    if (solver.solve(q, solution)) return finish(solver, q);
    const bool continuation = options.fallbacks == FlowFallbacks::all;
    if (continuation) {
      say(fmt::format("{} failed; from the flow without sidewall loss and gravity", p.info().label));
      FlowProblem start_problem = p;
      start_problem.alpha_w = 1, start_problem.gravity = 0;
      q = from_navier_stokes(start_problem);
      solver.problem() = start_problem;
      if (solver.solve(q, solution)) {
        const double loss = 1 - p.alpha_w * p.alpha_w;
        continue_to_one(
            solver, q, solution, [&](FlowProblem& r, double s) { r.alpha_w = std::sqrt(1 - s * loss); },
            "the sidewall loss (1 - alpha_w^2)", progress);
        continue_in_gravity(solver, q);
        return finish(solver, q);
      }
    }
    const std::string tried = continuation ? "from the Navier-Stokes flow, even without sidewall loss and gravity"
                                           : "from the Navier-Stokes flow";
    // Mesh sequencing: the state of the grid half as fine, interpolated onto this one.
    const auto coarse = half_grid(p, g);
    if (!coarse)
      throw RuntimeFailure(fmt::format("no steady {} state found: Newton fails {}", p.info().label, tried));
    say(fmt::format("that failed too; {} on {}x{} cells first (mesh sequencing)", p.info().label, coarse->nx,
                    coarse->ny));
    const auto first = solve_flow(p, c, *coarse, nullptr, progress, {options.fallbacks, false});
    add_counts(solution, first);
    q = flow_start_from(g, flow_fields(p, c, *coarse, first.q), "the flow on the coarser grid");
    say(fmt::format("{} on {}x{} cells from it", p.info().label, g.nx, g.ny));
    SteadySolver fine(p, g, q, progress);  // a new one: a failed factorisation stays with its KSP
    if (!fine.solve(q, solution))
      throw RuntimeFailure(fmt::format("no steady {} state found: Newton fails {}, and from the flow on {}x{} cells",
                                       p.info().label, tried, coarse->nx, coarse->ny));
    return finish(fine, q);
  }
  std::vector<double> q = start ? *start : flow_base_state(p, c, g);
  say(fmt::format("{} on {}x{} cells from {}", p.info().label, g.nx, g.ny, start ? "the given start" : "the base state"));
  SteadySolver solver(p, g, q, progress);
  solver.give_up_when_stalled(start && options.give_up_when_stalled);
  const bool solved = solver.solve(q, solution);
  solver.give_up_when_stalled(false);
  if (!solved) {
    if (p.info().starts_from_navier_stokes)  // the fixed-wall path below is Navier-Stokes's
      throw RuntimeFailure(fmt::format("no steady {} state found: Newton fails from the given start", p.info().label));
    // From the state q solves: fixed walls (kinetic strength 0) and no gravity.
    say("the direct solve failed; from fixed walls without gravity, then continued");
    q = start ? *start : flow_base_state(p, c, g);
    const bool kinetic = p.wall_model == ContinuumWalls::kinetic;
    solver.problem().kinetic_strength = kinetic ? 0.0 : p.kinetic_strength;
    solver.problem().gravity = 0.0;
    if (!solver.solve(q, solution))
      throw RuntimeFailure("no steady flow found: Newton fails even with fixed walls and without gravity");
    if (kinetic)
      continue_to_one(
          solver, q, solution, [&](FlowProblem& r, double s) { r.kinetic_strength = s * p.kinetic_strength; },
          "the kinetic strength of the walls", progress);
    continue_in_gravity(solver, q);
  }
  return finish(solver, q);
}

std::vector<double> steady_state(const FlowProblem& p, const Case& c, const FlowGrid& g,
                                 const std::vector<double>* start, const FlowProgress& progress) {
  if (!p.driven() || p.hydrostatic()) return flow_base_state(p, c, g);
  return solve_flow(p, c, g, start, progress).q;
}

FieldSet flow_fields(const FlowProblem& p, const Case& c, const FlowGrid& g, const std::vector<double>& q) {
  const double n_bar = c.derived.number_density;
  const FieldGrid grid{g.nx, g.ny, c.derived.L_sigma, c.derived.L_sigma, c.derived.lambda_sigma};
  auto read = [&](std::size_t index) { return q[index]; };
  const std::size_t cells = grid.cells();
  std::vector<std::vector<double>> f(11, std::vector<double>(cells));
  with_model<double>(p, g, read, [&](const auto& eq) {
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t k = grid.index(i, j);
        const double n = eq.n(i, j), p_c = eq.pressure(i, j), sxx = eq.stress_xx(i, j);
        const double sxy = 0.25 * (eq.stress_xy(i, j) + eq.stress_xy(i + 1, j) + eq.stress_xy(i, j + 1) +
                                   eq.stress_xy(i + 1, j + 1));
        f[0][k] = n * n_bar;
        f[1][k] = 0.5 * (eq.U(i, j) + eq.U(i + 1, j));
        f[2][k] = 0.5 * (eq.V(i, j) + eq.V(i, j + 1));
        f[3][k] = eq.T(i, j);
        f[4][k] = (p_c + sxx) * n_bar, f[5][k] = sxy * n_bar, f[6][k] = (p_c - sxx) * n_bar;
        f[7][k] = 0.5 * (eq.heat_flux_x(i, j) + eq.heat_flux_x(i + 1, j)) * n_bar;
        f[8][k] = 0.5 * (eq.heat_flux_y(i, j) + eq.heat_flux_y(i, j + 1)) * n_bar;
        f[9][k] = f[0][k] * f[1][k], f[10][k] = f[0][k] * f[2][k];
      }
  });
  FieldSet set{grid, {}, c.parameters, {}};
  const char* const names[11] = {"n", "u_x", "u_y", "T", "P_xx", "P_xy", "P_yy", "q_x", "q_y", "j_x", "j_y"};
  const char* const units[11] = {"sigma^-2",
                                 "sqrt(T0/m)",
                                 "sqrt(T0/m)",
                                 "T0",
                                 "T0 sigma^-2",
                                 "T0 sigma^-2",
                                 "T0 sigma^-2",
                                 "T0^(3/2) m^(-1/2) sigma^-2",
                                 "T0^(3/2) m^(-1/2) sigma^-2",
                                 "sqrt(T0/m) sigma^-2",
                                 "sqrt(T0/m) sigma^-2"};
  for (int k = 0; k < 11; ++k) set.fields.push_back({names[k], units[k], std::move(f[k]), {}});
  set.fields.push_back({"vorticity", "1/tau", vorticity(grid, set.fields[1].value, set.fields[2].value), {}});
  set.fields.push_back(
      {"psi", "sqrt(T0/m) sigma^-1", stream_function(grid, set.fields[9].value, set.fields[10].value), {}});
  return set;
}

FieldSet flow_on_bins(const FieldSet& fields, const FieldGrid& bins) {
  FieldSet out{bins, {}, fields.parameters, {}};
  auto average = [&](const std::string& name) { return average_onto(fields.grid, fields.find(name)->value, bins); };
  const auto n = average("n");
  std::vector<double> nT = fields.find("T")->value;
  for (std::size_t k = 0; k < nT.size(); ++k) nT[k] *= fields.find("n")->value[k];
  auto T = average_onto(fields.grid, nT, bins);
  const auto jx = average("j_x"), jy = average("j_y");
  std::vector<double> ux(n.size()), uy(n.size());
  for (std::size_t k = 0; k < n.size(); ++k) T[k] /= n[k], ux[k] = jx[k] / n[k], uy[k] = jy[k] / n[k];
  auto unit = [&](const std::string& name) { return fields.find(name)->unit; };
  out.fields = {
      {"n", unit("n"), n, {}}, {"u_x", unit("u_x"), ux, {}}, {"u_y", unit("u_y"), uy, {}}, {"T", unit("T"), T, {}}};
  for (const char* name : {"P_xx", "P_xy", "P_yy", "q_x", "q_y"})
    out.fields.push_back({name, unit(name), average(name), {}});
  out.fields.push_back({"j_x", unit("j_x"), jx, {}});
  out.fields.push_back({"j_y", unit("j_y"), jy, {}});
  out.fields.push_back({"vorticity", unit("vorticity"), vorticity(bins, ux, uy), {}});
  out.fields.push_back({"psi", unit("psi"), stream_function(bins, jx, jy), {}});
  return out;
}

FlowDiagnostics flow_diagnostics(const FieldSet& fields) {
  FlowDiagnostics d;
  const auto& g = fields.grid;
  const auto& ux = fields.find("u_x")->value;
  const auto& uy = fields.find("u_y")->value;
  const auto& T = fields.find("T")->value;
  for (std::size_t k = 0; k < ux.size(); ++k) d.u_max = std::max(d.u_max, std::hypot(ux[k], uy[k]));
  const auto& psi = fields.find("psi")->value;
  double psi_max = 0;
  for (double v : psi) psi_max = std::max(psi_max, std::abs(v));
  // No flow beyond round-off (u = 0 states): no cells.
  if (d.u_max > 1e-10) {
    const std::vector<double> error(psi.size(), kContinuumResolution * psi_max);
    d.cells = find_cells(g, psi, error);
    d.flow_centres = find_flow_centres(g, psi, error, d.cells);
  }
  const auto [low, high] = std::minmax_element(T.begin(), T.end());
  d.T_min = *low, d.T_max = *high;
  const int i0 = (g.nx - 1) / 2, i1 = g.nx / 2, j0 = (g.ny - 1) / 2, j1 = g.ny / 2;
  d.T_center = 0.25 * (T[g.index(i0, j0)] + T[g.index(i1, j0)] + T[g.index(i0, j1)] + T[g.index(i1, j1)]);
  const auto& Pxx = fields.find("P_xx")->value;
  const auto& Pyy = fields.find("P_yy")->value;
  double sum = 0;
  int bins = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      if (g.in_bulk(i, j)) {
        const std::size_t k = g.index(i, j);
        sum += 2 * (Pyy[k] - Pxx[k]) / (Pyy[k] + Pxx[k]), ++bins;
      }
  d.normal_stress_difference_bulk = bins ? sum / bins : std::nan("");
  for (const auto& pattern : flow_patterns())
    d.amplitudes.push_back({pattern.name, pattern_amplitude(g, pattern, ux, uy), std::nan("")});
  return d;
}

}  // namespace zerog::continuum
