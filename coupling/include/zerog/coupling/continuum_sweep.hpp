#pragma once
// A continuum model over a sweep file's grid (zerog sweep --continuum): per column (L,
// alpha), the steady flow at each alpha_w from the highest down, each started from its
// neighbour's converged state (branch following), and the linear stability of every state.
//
// - From the neighbour to the point by natural continuation in alpha_w: the whole step,
//   halved where Newton fails. Where the step falls below 1e-3 the branch ends (a fold, or
//   a jump): recorded as `branch_end` with the last alpha_w reached, and the point (and
//   those below it, until one converges) is solved from the solver's own starts (the base
//   state; for the 13-moment models the Navier-Stokes flow and mesh sequencing, but not the
//   continuation in alpha_w from 1, which would retrace the column to the same end): the
//   column goes on on whatever steady state they find (`restart`).
// - Where the leading growth rate changes sign between neighbours, the column records a
//   `crossing`: the alpha_w where it is zero, by linear interpolation, and whether the state
//   loses or gains stability as alpha_w falls.
// - Each point folder (points/NAME) holds the flow's files (flow.h5, flow_bins.h5) and its
//   summary.json, with the spectrum (`stability`) and the start (`start`); a point whose
//   summary holds its case's parameters and spectrum is finished and not solved again
//   (resumable). A point whose summary is of another case is solved again, with a message.
// - Columns are spread over the MPI ranks, each rank solving alone (PETSc on its own rank).
#include <filesystem>

#include <nlohmann/json.hpp>

#include "zerog/coupling/sweep.hpp"

namespace zerog::coupling {

struct ContinuumSweepOptions {
  int nev = 8;          ///< eigenvalues nearest zero, per state
  bool progress = true;  ///< a line per point on stderr
};

/// The sweep's points without replicas, as continuum points: one case per (L, alpha, alpha_w).
std::vector<SweepPoint> continuum_points(const SweepPlan& plan);

/// Solves the columns with index % ranks == rank, each into out/points/NAME. Each rank's
/// PETSc must be its own (PetscEnvironment::Ranks::each_alone) when ranks > 1.
void run_continuum_columns(const SweepPlan& plan, const std::filesystem::path& out, int rank, int ranks,
                           const ContinuumSweepOptions& options);

/// The finished points (every point must be done or failed) and per column its events
/// (branch ends, restarts, crossings of the leading growth rate through zero):
/// continuum_sweep.json.
nlohmann::json aggregate_continuum_sweep(const SweepPlan& plan, const std::filesystem::path& out, int nev);

}  // namespace zerog::coupling
