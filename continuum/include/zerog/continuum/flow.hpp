#pragma once
// The steady state of the granular Navier-Stokes equations of flow_problem.hpp with the flow
// free: F(q) = 0 with the particle number fixed (the mass row of the first cell replaced by
// the box mean of n), by Newton (PETSc SNES, options prefix flow_) on the exact Jacobian, LU
// by MUMPS, from the hydrostatic base state; where the direct solve fails, continuation in
// the kinetic strength of the walls (fixed to kinetic), then in gravity.
#include <functional>
#include <string>
#include <vector>

#include "zerog/continuum/flow_problem.hpp"
#include "zerog/core/case.hpp"
#include "zerog/core/field_file.hpp"
#include "zerog/core/flow_diagnostics.hpp"

namespace zerog::continuum {

struct FlowSolution {
  std::vector<double> q;  ///< the unknowns (flow_problem.hpp layout), on every rank
  int newton_iterations = 0, linear_iterations = 0, continuation_steps = 0;
  double residual = 0;  ///< max |F| over the rows at the solution (the particle-number row included)
  double seconds = 0;
};

/// Told what the solver is doing, on every rank: each Newton iteration's residual and each
/// start and continuation step (one line each, without a newline).
using FlowProgress = std::function<void(const std::string&)>;

/// Which fallbacks solve_flow takes for the 13-moment models when Newton fails from the
/// Navier-Stokes flow: the flow without sidewall loss continued in it, then mesh sequencing
/// (`all`); or mesh sequencing only. A continuum sweep restarting a column below the end of
/// its branch skips the continuation: it retraces the column's own, to the same end.
enum class FlowFallbacks { all, without_sidewall_continuation };

struct FlowSolveOptions {
  FlowFallbacks fallbacks = FlowFallbacks::all;
  /// Newton from the given start gives up once its residual has fallen by less than half over
  /// kStallIterations iterations. For a continuation step from a nearby state: where it
  /// converges it does so in a few iterations; one that stalls sits at a local minimum of |F|
  /// beyond a fold, where the full 50 iterations only cost time.
  bool give_up_when_stalled = false;
};
constexpr int kStallIterations = 4;

/// Collective on PETSC_COMM_WORLD. `start`: the initial state (default: flow_base_state;
/// for the 13-moment models the Navier-Stokes flow, and with a start nothing else is tried).
/// Throws RuntimeFailure, with the last parameters reached, when no steady state is found.
FlowSolution solve_flow(const FlowProblem& p, const Case& c, const FlowGrid& g,
                        const std::vector<double>* start = nullptr, const FlowProgress& progress = {},
                        const FlowSolveOptions& options = {});

/// An earlier flow's fields (flow.h5 of zerog flow, any grid, box or model) as the unknowns
/// of grid g, for a Newton start: bilinear in the box's fractional coordinates (clamped to
/// the outermost cell centres), with n, P and q over the earlier flow's mean density. Throws
/// InputError, naming `source`, when a field is missing.
std::vector<double> flow_start_from(const FlowGrid& g, const FieldSet& earlier, const std::string& source);
/// The same from DIR/flow.h5 (`--start DIR` of zerog flow and zerog stability). Throws
/// InputError when DIR holds none.
std::vector<double> flow_start_from_folder(const FlowGrid& g, const std::string& dir);

/// The steady state the stability of a case is computed about: the hydrostatic base state
/// where it is one (fixed walls, no gravity), the steady flow otherwise (from `start` if given).
std::vector<double> steady_state(const FlowProblem& p, const Case& c, const FlowGrid& g,
                                 const std::vector<double>* start = nullptr, const FlowProgress& progress = {});

/// A flow's fields on its cells (zerog-fields-1: n, u_x, u_y, T, P_xx, P_xy, P_yy, q_x, q_y,
/// j_x, j_y, vorticity, psi; sigma units) and the same averaged onto `bins` (n, j, P and
/// q by area, T weighted by density, u = j / n, vorticity and psi from those, as for
/// particle fields).
FieldSet flow_fields(const FlowProblem& p, const Case& c, const FlowGrid& g, const std::vector<double>& q);
FieldSet flow_on_bins(const FieldSet& fields, const FieldGrid& bins);

/// The convection diagnostics of a noise-free field set (its psi): u_max, cells and flow
/// centres by the particle tests with every bin's error set to kContinuumResolution of
/// max |psi| (no cell without a flow above round-off), T range and centre value, and the
/// bulk mean of (P_yy - P_xx) / p.
struct FlowDiagnostics {
  double u_max = 0;
  std::vector<ConvectionCell> cells;
  std::vector<FlowCentre> flow_centres;
  double T_min = 0, T_max = 0, T_center = 0;
  double normal_stress_difference_bulk = 0;
  std::vector<PatternAmplitude> amplitudes;  ///< of flow_patterns() (no error: noise-free)
};
inline constexpr double kContinuumResolution = 0.01;
FlowDiagnostics flow_diagnostics(const FieldSet& fields);

}  // namespace zerog::continuum
