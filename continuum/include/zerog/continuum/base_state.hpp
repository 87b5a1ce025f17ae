#pragma once
// The hydrostatic base state of dilute granular Navier-Stokes at zero gravity (physics
// reference section 4), in mean-free-path units X = x / lambda, T~ = T / T0 and the
// pressure P~ = p / (n_bar T0):
//   (2/3) lap psi = C P~^2 psi^(-1/3),  psi = T~^(3/2),  C = zeta* / (4 (kappa* - mu*)),
//   P~ <1/T~> = 1 (the particle number),
// with T~ = T_wall at thermal walls, d_n T~ = -W P~ at inelastic walls (outward normal,
// W = (1 - alpha_w^2) / (4 sqrt(2 pi) (kappa* - mu*))), no flux at elastic walls, and
// periodic pairs glued.
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "zerog/core/case.hpp"

namespace zerog::continuum {

struct BaseStateProblem {
  double Lx = 1, Ly = 1;  ///< box sides in lambda
  std::array<WallKind, 2> walls{WallKind::inelastic, WallKind::thermal};
  std::array<double, 4> wall_temperature{1, 1, 1, 1};  ///< left, right, bottom, top (T0)
  double source = 0;     ///< C
  double wall_loss = 0;  ///< W

  /// Verification by manufactured solutions: a fixed pressure instead of the particle
  /// number, a forcing f(X, Y) added to the equation ((2/3) lap psi - C P^2 psi^(-1/3) = f)
  /// and g(wall, s) added to the outward normal derivative of psi at a wall (s the
  /// coordinate along it). Empty in physical runs.
  std::optional<double> fixed_pressure;
  std::function<double(double, double)> forcing;
  std::function<double(int, double)> wall_forcing;

  /// Throws RuntimeFailure where kappa* - mu* <= 0 (no base state exists there).
  static BaseStateProblem from_case(const Case& c);
};

struct BaseState {
  int nx = 1, ny = 1;
  double Lx = 1, Ly = 1;
  std::vector<double> T;  ///< T~ at cell centres, row-major [ny][nx]
  double P = 1;           ///< P~
  int newton_iterations = 0, linear_iterations = 0;
  int continuation_steps = 0;
  double mass_residual = 0;  ///< P~ <1/T~> - 1
};

/// 2D finite volumes on a PETSc DMDA over PETSC_COMM_WORLD, SNES options prefix base_;
/// the pressure follows the particle number inside the residual, and Newton uses the exact
/// Jacobian: the local one plus a rank-one term, preconditioned by the local one.
/// Throws RuntimeFailure (with the last parameters reached) when no solution is found.
BaseState solve_base_state(const BaseStateProblem& problem, int nx, int ny);

/// The analytic Jacobians against finite differences, at a non-uniform psi around
/// `psi`: the larger of ||J - J_fd||_F / ||J||_F at fixed P and of the relative error of
/// the coupled Jacobian's action (P from the particle number) against a central difference.
double jacobian_error(const BaseStateProblem& problem, int nx, int ny, double psi, double P);

/// The y-only problem (alpha_w = 1 or elastic sidewalls) with SUNDIALS KINSOL on the
/// same finite-volume discretisation, the pressure an unknown beside the temperature.
BaseState solve_base_state_1d(const BaseStateProblem& problem, int ny);

}  // namespace zerog::continuum
