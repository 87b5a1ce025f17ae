#pragma once
// The steady inelastic Boltzmann equation between two thermal walls (the 1D family of
// docs/validation.md: periodic along x, thermal walls at y = 0 and y = L):
//   v_y df/dy = Q(f, f),
// f(y, v) on `cells` finite volumes in y and the operator's velocity grid. The walls are the
// particle engine's rule: each emits the flux-weighted Maxwellian at its temperature into
// the gas (f = n_w M_Tw(v) for v_y into the gas), n_w such that it emits on the grid exactly
// the particles that reach it. Iteration: the loss term implicit, the gain lagged,
//   v_y df^{k+1}/dy + nu(v; f^k) f^{k+1} = Q(f^k) + nu(v; f^k) f^k,
// solved cell by cell along each velocity's characteristic (the exact solution in a cell of
// constant source and frequency), the total number of disks held at its value.
#include <functional>
#include <string>
#include <vector>

#include "zerog/continuum/kinetic/boltzmann_operator.hpp"

namespace zerog::continuum::kinetic_equation {

struct SlabProblem {
  double L_over_lambda = 7.5;  ///< lambda = 1 / (2 sqrt(pi) n sigma) at the mean density
  double alpha = 0.9;
  double T_bottom = 1, T_top = 1;
  int cells = 64;
  VelocityGrid grid{33, 8.0};
  double tolerance = 1e-7;  ///< on the largest change of a cell's T (in T_bottom) an iteration
  int max_iterations = 5000;
};

struct SlabSolution {
  std::vector<double> y;  ///< cell centres in lambda
  std::vector<double> n, T, Pxx, Pyy, qy;  ///< n in the mean density, T per degree of freedom
  std::vector<std::vector<double>> f;  ///< per cell, on the velocity grid
  int iterations = 0;
  bool converged = false;
  std::vector<double> changes;  ///< the largest change of T an iteration
  /// The walls' net mass flux (into the gas) in units of the bottom wall's emitted flux.
  double wall_mass_flux = 0;
  /// Energy into the gas through both walls against the collisions' loss in the bulk,
  /// (in - loss) / loss; 0 in an exact steady state.
  double energy_balance = 0;
};

/// Solves the slab; `progress(iteration, change)` every iteration if given.
SlabSolution solve_slab(const SlabProblem& problem, const std::function<void(int, double)>& progress = {});

}  // namespace zerog::continuum::kinetic_equation
