#pragma once
// A grid of particle runs over (L/lambda, alpha, alpha_w) and replicas, from one base case:
// resumable (a point with a valid summary.json is never rerun; a killed point resumes from
// its checkpoint; a corrupt one is rerun; a point whose run fails, e.g. by inelastic
// collapse, is recorded in its failed.json, reported and not rerun), spread over MPI
// ranks, and aggregated with the particle onset criterion into sweep.json.
//
// Sweep file (TOML):
//   case = "small-alpha0.9-alphaw0.7.toml"   # base case, relative to the sweep file; it must
//                                            # give physics.L_over_lambda
//   L_over_lambda = [1.875]                  # optional (default: the case's)
//   alpha = [1.0, 0.9]
//   alpha_w = [1.0, 0.7, 0.4]
//   replicas = 1                             # seeds: the case's seed + replica
//   warmup_time = 1.5e5                      # optional: run lengths in tau for every point
//   sample_time = 7.5e5                      # (they replace the case's warmup and sample)
//   fit_above = 0.7                          # optional: the amplitude fits use alpha_w >= this
//   [[region]]                               # optional, repeatable: other lengths for the
//   alpha = [0.5, 0.75]                      # points in these ranges (the last region that
//   alpha_w = [0, 1]                         # holds a point wins)
//   sample_time = 3e6
//   [set]                                    # overrides for every point
//   "particles.grid" = [16, 16]
// The noise baseline alpha = alpha_w = 1 of each box is added when the grid lacks it.
//
// Onset criterion: a point is convective when its run finds at least one convective cell,
// i.e. a stream-function extremum above the threshold that a noise-only field exceeds
// anywhere with probability 1 % (zerog flow_diagnostics); the alpha = alpha_w = 1 baseline,
// equilibrium, never is. alpha_w^th(alpha) lies between the top of the run of convective
// alpha_w that starts at the lowest one swept and the next higher alpha_w swept; convective
// points above that are listed as isolated (false alarms are expected: 1 % a point).
//
// Amplitudes: per (L, alpha) and pattern, the replicas' amplitudes averaged (weighted by
// their errors) and both forms of zerog onset fitted along alpha_w; `amplitude_fits` gives
// the verdict, and a threshold only where the data support a bifurcation. Points whose
// kinetic energy drifts, or whose error bars rest on too few blocks, are listed in
// `not_steady` with the reason.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "zerog/core/case.hpp"

namespace zerog::coupling {

struct SweepPoint {
  double L_over_lambda = 0, alpha = 1, alpha_w = 1;
  int replica = 0;
  std::string name;               ///< folder name under points/
  std::vector<Override> lengths;  ///< run lengths in time from the sweep file, if any
};

struct SweepPlan {
  std::filesystem::path file;  ///< the sweep file itself (absolute)
  std::filesystem::path base_case;
  std::vector<Override> overrides;
  std::vector<SweepPoint> points;
  std::uint64_t base_seed = 1;
  double fit_min = 0.7;  ///< the amplitude fits use the points with alpha_w >= fit_min
  /// zerog sweep --set KEY=VALUE: after the sweep file's [set], for every point; recorded in
  /// sweep.json ("set"), so that zerog compare SWEEP_DIR builds the same cases.
  std::vector<Override> command_line;
};

SweepPlan load_sweep(const std::filesystem::path& file);

/// The plan with the --set overrides of the command line added (SweepPlan::command_line).
SweepPlan with_command_line(SweepPlan plan, const std::vector<Override>& overrides);

/// Copies the sweep file and its base case into `out` (sweep.toml, whose case names the copy
/// base_case.toml), for zerog sweep to run from (load_sweep(out / "sweep.toml")): a sweep
/// folder keeps working when the files it was made from move or change.
void keep_sweep_files(const SweepPlan& plan, const std::filesystem::path& out);

/// Whether `file` reads as a sweep file (a top-level `case` key, no [physics] table), for
/// the commands that take either kind (zerog check). A file that is not TOML is neither.
bool is_sweep_file(const std::filesystem::path& file);

/// The case of one point: the base case with the sweep's and the point's overrides.
Case point_case(const SweepPlan& plan, const SweepPoint& point);

/// Every point's case, each checked against the particle rules; throws InputError naming the
/// first point refused, its parameters and the reason.
std::vector<Case> checked_point_cases(const SweepPlan& plan, const ResourceLimits& limits = ResourceLimits::of_this_machine());

/// Makes `out` hold only points of this plan, before any runs (on one rank): a point folder
/// made for another case (its record, summary or failure against the point's resolved case)
/// is refused with InputError naming the points and what differs or, with `rerun_changed`,
/// cleared. Then each point folder gets its record (point.json).
void reconcile_sweep_points(const SweepPlan& plan, const std::filesystem::path& out, bool rerun_changed);

/// Runs the points with index % ranks == rank that are not finished; a damaged checkpoint
/// restarts its point (with a message).
void run_sweep_points(const SweepPlan& plan, const std::filesystem::path& out, int rank, int ranks, bool progress);

/// Reads every point's summary and applies the onset criterion (all points must be done).
nlohmann::json aggregate_sweep(const SweepPlan& plan, const std::filesystem::path& out);

/// The aggregate's points as columns of `sweep.h5` (one row per point).
void write_sweep_table(const std::filesystem::path& path, const nlohmann::json& aggregate);

}  // namespace zerog::coupling
