#include "zerog/continuum/base_state.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <petscdmda.h>
#include <petscsnes.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "zerog/core/coefficients.hpp"
#include "zerog/continuum/petsc_environment.hpp"
#include "zerog/core/errors.hpp"

namespace zerog::continuum {
namespace {

void check(PetscErrorCode code, const char* what) { check_petsc(code, what); }

struct Context {
  const BaseStateProblem* problem;
  double P = 1, scale = 1;  // pressure; continuation factor on the dissipation
  double hx = 1, hy = 1;
  PetscInt nx = 1, ny = 1;
  bool coupled = false;  // P from the particle number, P = 1 / <psi^(-2/3)>, at every evaluation
  // With the coupling, the Jacobian is the local one plus u w^T: u = dF/dP, w = dP/dpsi.
  DM da = nullptr;
  Mat local = nullptr;
  Vec u = nullptr, w = nullptr;
};

constexpr double kTiny = 1e-300;

/// A wall's contribution to the outward flux of psi through the boundary face of a cell
/// with value c; `inner` is the next cell inward (for the second-order wall value), h the
/// cell size normal to the wall, length the face length. Also its derivatives.
struct WallTerm {
  double flux = 0, d_cell = 0, d_inner = 0;
};

WallTerm wall_term(const Context& ctx, int wall, double c, double inner, bool has_inner, double h, double length,
                   double along) {
  const auto& p = *ctx.problem;
  WallTerm t;
  if (p.wall_forcing && p.walls[wall / 2] != WallKind::periodic) t.flux += p.wall_forcing(wall, along) * length;
  switch (p.walls[wall / 2]) {
    case WallKind::thermal: {
      const double psi_wall = std::pow(p.wall_temperature[wall], 1.5);
      t.flux += (psi_wall - c) / (0.5 * h) * length;
      t.d_cell = -length / (0.5 * h);
      break;
    }
    case WallKind::inelastic: {
      // d_n psi = (3/2) sqrt(T) d_n T = -(3/2) W P psi_wall^(1/3), psi_wall extrapolated.
      const double psi_wall = has_inner ? std::max(1.5 * c - 0.5 * inner, kTiny) : std::max(c, kTiny);
      const double k = -1.5 * ctx.scale * p.wall_loss * ctx.P * length;
      t.flux += k * std::cbrt(psi_wall);
      const double d = k / 3.0 * std::pow(psi_wall, -2.0 / 3.0);
      t.d_cell = has_inner ? 1.5 * d : d;
      t.d_inner = has_inner ? -0.5 * d : 0.0;
      break;
    }
    case WallKind::elastic:
    case WallKind::periodic:
      break;
  }
  return t;
}

PetscErrorCode residual(DMDALocalInfo* info, PetscScalar** psi, PetscScalar** F, void* user) {
  auto& ctx = *static_cast<Context*>(user);
  const auto& p = *ctx.problem;
  if (ctx.coupled) {  // every rank evaluates the residual together, so the reduction is safe
    double local = 0, total = 0;
    for (PetscInt j = info->ys; j < info->ys + info->ym; ++j)
      for (PetscInt i = info->xs; i < info->xs + info->xm; ++i) local += std::pow(std::max(psi[j][i], kTiny), -2.0 / 3.0);
    MPI_Allreduce(&local, &total, 1, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
    ctx.P = p.Lx * p.Ly / (total * ctx.hx * ctx.hy);
  }
  const bool px = p.walls[0] == WallKind::periodic, py = p.walls[1] == WallKind::periodic;
  const double a = ctx.scale * p.source * ctx.P * ctx.P * ctx.hx * ctx.hy;
  for (PetscInt j = info->ys; j < info->ys + info->ym; ++j)
    for (PetscInt i = info->xs; i < info->xs + info->xm; ++i) {
      const double c = psi[j][i], xc = (i + 0.5) * ctx.hx, yc = (j + 0.5) * ctx.hy;
      double sum = 0;
      if (i > 0 || px) sum += (psi[j][i - 1] - c) / ctx.hx * ctx.hy;
      else sum += wall_term(ctx, 0, c, ctx.nx > 1 ? psi[j][i + 1] : c, ctx.nx > 1, ctx.hx, ctx.hy, yc).flux;
      if (i < ctx.nx - 1 || px) sum += (psi[j][i + 1] - c) / ctx.hx * ctx.hy;
      else sum += wall_term(ctx, 1, c, ctx.nx > 1 ? psi[j][i - 1] : c, ctx.nx > 1, ctx.hx, ctx.hy, yc).flux;
      if (j > 0 || py) sum += (psi[j - 1][i] - c) / ctx.hy * ctx.hx;
      else sum += wall_term(ctx, 2, c, ctx.ny > 1 ? psi[j + 1][i] : c, ctx.ny > 1, ctx.hy, ctx.hx, xc).flux;
      if (j < ctx.ny - 1 || py) sum += (psi[j + 1][i] - c) / ctx.hy * ctx.hx;
      else sum += wall_term(ctx, 3, c, ctx.ny > 1 ? psi[j - 1][i] : c, ctx.ny > 1, ctx.hy, ctx.hx, xc).flux;
      F[j][i] = (2.0 / 3.0) * sum - a / std::cbrt(std::max(c, kTiny));
      if (p.forcing) F[j][i] -= ctx.hx * ctx.hy * p.forcing(xc, yc);
    }
  return 0;
}

/// The local Jacobian (P held fixed): exact for a fixed pressure, and the preconditioner
/// of the matrix-free operator when P follows the particle number.
PetscErrorCode jacobian(DMDALocalInfo* info, PetscScalar** psi, Mat op, Mat J, void* user) {
  const auto& ctx = *static_cast<Context*>(user);
  const auto& p = *ctx.problem;
  const bool px = p.walls[0] == WallKind::periodic, py = p.walls[1] == WallKind::periodic;
  const double a = ctx.scale * p.source * ctx.P * ctx.P * ctx.hx * ctx.hy;
  for (PetscInt j = info->ys; j < info->ys + info->ym; ++j)
    for (PetscInt i = info->xs; i < info->xs + info->xm; ++i) {
      const double c = psi[j][i];
      // Columns: centre, west, east, south, north.
      MatStencil row{}, col[5]{};
      row.i = i, row.j = j;
      double v[5] = {0, 0, 0, 0, 0};
      const PetscInt ci[5] = {i, i - 1, i + 1, i, i}, cj[5] = {j, j, j, j - 1, j + 1};
      bool used[5] = {true, false, false, false, false};
      auto add_face = [&](int k, double coupling) { v[0] -= coupling, v[k] += coupling, used[k] = true; };
      auto add_wall = [&](const WallTerm& t, int inner_column) {
        v[0] += t.d_cell;
        if (t.d_inner != 0.0) v[inner_column] += t.d_inner, used[inner_column] = true;
      };
      if (i > 0 || px) add_face(1, ctx.hy / ctx.hx);
      else add_wall(wall_term(ctx, 0, c, ctx.nx > 1 ? psi[j][i + 1] : c, ctx.nx > 1, ctx.hx, ctx.hy, 0), 2);
      if (i < ctx.nx - 1 || px) add_face(2, ctx.hy / ctx.hx);
      else add_wall(wall_term(ctx, 1, c, ctx.nx > 1 ? psi[j][i - 1] : c, ctx.nx > 1, ctx.hx, ctx.hy, 0), 1);
      if (j > 0 || py) add_face(3, ctx.hx / ctx.hy);
      else add_wall(wall_term(ctx, 2, c, ctx.ny > 1 ? psi[j + 1][i] : c, ctx.ny > 1, ctx.hy, ctx.hx, 0), 4);
      if (j < ctx.ny - 1 || py) add_face(4, ctx.hx / ctx.hy);
      else add_wall(wall_term(ctx, 3, c, ctx.ny > 1 ? psi[j - 1][i] : c, ctx.ny > 1, ctx.hy, ctx.hx, 0), 3);
      int n = 0;
      double values[5];
      for (int k = 0; k < 5; ++k) {
        if (!used[k]) continue;
        col[n].i = ci[k], col[n].j = cj[k];
        values[n++] = (2.0 / 3.0) * v[k];
      }
      values[0] += a / 3.0 * std::pow(std::max(c, kTiny), -4.0 / 3.0);
      PetscCall(MatSetValuesStencil(J, 1, &row, n, col, values, INSERT_VALUES));
    }
  PetscCall(MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY));
  if (ctx.coupled && ctx.u) {
    PetscScalar **u = nullptr, **w = nullptr;
    PetscCall(DMDAVecGetArray(ctx.da, ctx.u, &u));
    PetscCall(DMDAVecGetArray(ctx.da, ctx.w, &w));
    const double area = ctx.hx * ctx.hy, box = p.Lx * p.Ly;
    for (PetscInt j = info->ys; j < info->ys + info->ym; ++j)
      for (PetscInt i = info->xs; i < info->xs + info->xm; ++i) {
        const double c = std::max(psi[j][i], kTiny);
        double dF = -2.0 * ctx.scale * p.source * ctx.P * area / std::cbrt(c);
        // Inelastic walls: their flux is proportional to P.
        auto wall = [&](int index, double inner, bool has_inner, double length) {
          if (p.walls[index / 2] != WallKind::inelastic) return;
          const double psi_wall = has_inner ? std::max(1.5 * c - 0.5 * inner, kTiny) : c;
          dF += (2.0 / 3.0) * (-1.5 * ctx.scale * p.wall_loss * length) * std::cbrt(psi_wall);
        };
        if (i == 0 && !px) wall(0, ctx.nx > 1 ? psi[j][i + 1] : c, ctx.nx > 1, ctx.hy);
        if (i == ctx.nx - 1 && !px) wall(1, ctx.nx > 1 ? psi[j][i - 1] : c, ctx.nx > 1, ctx.hy);
        if (j == 0 && !py) wall(2, ctx.ny > 1 ? psi[j + 1][i] : c, ctx.ny > 1, ctx.hx);
        if (j == ctx.ny - 1 && !py) wall(3, ctx.ny > 1 ? psi[j - 1][i] : c, ctx.ny > 1, ctx.hx);
        u[j][i] = dF;
        w[j][i] = (2.0 / 3.0) * ctx.P * ctx.P * area / box * std::pow(c, -5.0 / 3.0);
      }
    PetscCall(DMDAVecRestoreArray(ctx.da, ctx.u, &u));
    PetscCall(DMDAVecRestoreArray(ctx.da, ctx.w, &w));
  }
  if (op != J) {
    PetscCall(MatAssemblyBegin(op, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(op, MAT_FINAL_ASSEMBLY));
  }
  return 0;
}

/// The exact Jacobian of the coupled problem: y = J_local x + u (w . x).
PetscErrorCode coupled_mult(Mat shell, Vec x, Vec y) {
  Context* ctx = nullptr;
  PetscCall(MatShellGetContext(shell, &ctx));
  PetscCall(MatMult(ctx->local, x, y));
  PetscScalar dot = 0;
  PetscCall(VecDot(ctx->w, x, &dot));
  PetscCall(VecAXPY(y, dot, ctx->u));
  return 0;
}

/// Sets up the exact coupled Jacobian (a shell around the assembled local one, which is
/// also the preconditioner) on `snes`.
void use_coupled_jacobian(SNES snes, DM da, Context& ctx, Mat& shell) {
  check(DMCreateMatrix(da, &ctx.local), "DMCreateMatrix");
  check(DMCreateGlobalVector(da, &ctx.u), "DMCreateGlobalVector");
  check(VecDuplicate(ctx.u, &ctx.w), "VecDuplicate");
  PetscInt m = 0, n = 0, M = 0, N = 0;
  check(MatGetLocalSize(ctx.local, &m, &n), "MatGetLocalSize");
  check(MatGetSize(ctx.local, &M, &N), "MatGetSize");
  check(MatCreateShell(PETSC_COMM_WORLD, m, n, M, N, &ctx, &shell), "MatCreateShell");
  check(MatShellSetOperation(shell, MATOP_MULT, reinterpret_cast<void (*)(void)>(coupled_mult)), "MatShellSetOperation");
  check(SNESSetJacobian(snes, shell, ctx.local, nullptr, nullptr), "SNESSetJacobian");
}

void release_coupled_jacobian(Context& ctx, Mat& shell) {
  MatDestroy(&shell);
  MatDestroy(&ctx.local);
  VecDestroy(&ctx.u);
  VecDestroy(&ctx.w);
}

/// P <psi^(-2/3)> over the box (the particle-number constraint is this = 1).
double mean_inverse_temperature(Vec psi, const Context& ctx, const BaseStateProblem& p) {
  const PetscScalar* x = nullptr;
  PetscInt n = 0;
  check(VecGetLocalSize(psi, &n), "VecGetLocalSize");
  check(VecGetArrayRead(psi, &x), "VecGetArrayRead");
  double local = 0;
  for (PetscInt k = 0; k < n; ++k) local += std::pow(std::max(x[k], kTiny), -2.0 / 3.0);
  check(VecRestoreArrayRead(psi, &x), "VecRestoreArrayRead");
  double total = 0;
  MPI_Allreduce(&local, &total, 1, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  return total * ctx.hx * ctx.hy / (p.Lx * p.Ly);
}

/// The y-only residual: one column of unit width, walls 2 and 3 only; u = (psi_0..psi_{n-1}, P).
int column_residual(N_Vector u, N_Vector f, void* user) {
  auto& ctx = *static_cast<Context*>(user);
  const double* x = N_VGetArrayPointer(u);
  double* F = N_VGetArrayPointer(f);
  const PetscInt n = ctx.ny;
  ctx.P = x[n];
  const double a = ctx.scale * ctx.problem->source * ctx.P * ctx.P * ctx.hy;
  double mean = 0;
  for (PetscInt j = 0; j < n; ++j) {
    const double c = x[j];
    double sum = 0;
    if (j > 0) sum += (x[j - 1] - c) / ctx.hy;
    else sum += wall_term(ctx, 2, c, n > 1 ? x[1] : c, n > 1, ctx.hy, 1.0, 0.5 * ctx.hx).flux;
    if (j < n - 1) sum += (x[j + 1] - c) / ctx.hy;
    else sum += wall_term(ctx, 3, c, n > 1 ? x[n - 2] : c, n > 1, ctx.hy, 1.0, 0.5 * ctx.hx).flux;
    F[j] = (2.0 / 3.0) * sum - a / std::cbrt(std::max(c, kTiny));
    mean += std::pow(std::max(c, kTiny), -2.0 / 3.0) / n;
  }
  F[n] = ctx.P * mean - 1.0;
  return 0;
}

}  // namespace

BaseStateProblem BaseStateProblem::from_case(const Case& c) {
  check_case_for(c, CaseUse::base_state);  // the rules zerog check applies too (core/src/case.cpp)
  const auto k = transport_coefficients(c.physics.alpha);
  if (k.kappa_minus_mu <= 0.0)
    throw RuntimeFailure(fmt::format("no hydrostatic base state at alpha = {}: {}", c.physics.alpha, k.singularity()));
  BaseStateProblem p;
  p.Lx = p.Ly = c.derived.L_over_lambda;
  p.walls = {c.walls.x, c.walls.y};
  p.wall_temperature = {c.physics.T_wall, c.physics.T_wall, c.physics.T_bottom, c.physics.T_top};
  p.source = k.zeta / (4.0 * k.kappa_minus_mu);
  const double aw = c.physics.alpha_w;
  p.wall_loss = (1.0 - aw * aw) / (4.0 * std::sqrt(2.0 * std::numbers::pi) * k.kappa_minus_mu);
  return p;
}

BaseState solve_base_state(const BaseStateProblem& problem, int nx, int ny) {
  Context ctx{&problem, problem.fixed_pressure.value_or(1.0), 1.0, problem.Lx / nx, problem.Ly / ny, nx, ny,
              !problem.fixed_pressure.has_value()};
  const auto boundary = [](WallKind w) { return w == WallKind::periodic ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_NONE; };
  DM da = nullptr;
  check(DMDACreate2d(PETSC_COMM_WORLD, boundary(problem.walls[0]), boundary(problem.walls[1]), DMDA_STENCIL_STAR,
                     nx, ny, PETSC_DECIDE, PETSC_DECIDE, 1, 1, nullptr, nullptr, &da), "DMDACreate2d");
  check_petsc(DMSetFromOptions(da), "DMSetFromOptions", true);
  check(DMSetUp(da), "DMSetUp");
  check(DMDASetFieldName(da, 0, "psi"), "DMDASetFieldName");
  SNES snes = nullptr;
  check(SNESCreate(PETSC_COMM_WORLD, &snes), "SNESCreate");
  check(SNESSetOptionsPrefix(snes, "base_"), "SNESSetOptionsPrefix");
  check(SNESSetDM(snes, da), "SNESSetDM");
  check(DMDASNESSetFunctionLocal(da, INSERT_VALUES, reinterpret_cast<DMDASNESFunction>(residual), &ctx), "residual");
  check(DMDASNESSetJacobianLocal(da, reinterpret_cast<DMDASNESJacobian>(jacobian), &ctx), "jacobian");
  // The pressure couples every cell (a rank-one term): Newton on the exact Jacobian, a
  // shell around the assembled local one, which preconditions it.
  ctx.da = da;
  Mat shell = nullptr;
  if (ctx.coupled) use_coupled_jacobian(snes, da, ctx, shell);
  check(SNESSetTolerances(snes, 1e-13, 1e-11, 1e-14, 100, 10000), "SNESSetTolerances");
  {
    KSP ksp = nullptr;
    PC pc = nullptr;
    check(SNESGetKSP(snes, &ksp), "SNESGetKSP");
    check(KSPGetPC(ksp, &pc), "KSPGetPC");
    check(PCSetType(pc, PCGAMG), "PCSetType");  // multigrid: cost about linear in cells
    check(KSPSetTolerances(ksp, 1e-10, 1e-14, PETSC_DEFAULT, 500), "KSPSetTolerances");
  }
  check_petsc(SNESSetFromOptions(snes), "SNESSetFromOptions", true);

  Vec psi = nullptr, last = nullptr;
  check(DMCreateGlobalVector(da, &psi), "DMCreateGlobalVector");
  check(VecDuplicate(psi, &last), "VecDuplicate");
  double T_guess = 0;
  int thermal = 0;
  for (int w = 0; w < 4; ++w)
    if (problem.walls[w / 2] == WallKind::thermal) T_guess += problem.wall_temperature[w], ++thermal;
  check(VecSet(psi, std::pow(T_guess / thermal, 1.5)), "VecSet");

  BaseState state;
  auto solve_at_scale = [&](double scale) {
    ctx.scale = scale;
    check(SNESSolve(snes, nullptr, psi), "SNESSolve");
    SNESConvergedReason reason;
    check(SNESGetConvergedReason(snes, &reason), "SNESGetConvergedReason");
    PetscInt its = 0, lits = 0;
    SNESGetIterationNumber(snes, &its);
    SNESGetLinearSolveIterations(snes, &lits);
    state.newton_iterations += static_cast<int>(its), state.linear_iterations += static_cast<int>(lits);
    return reason > 0;
  };

  if (!solve_at_scale(1.0)) {
    // Continuation in the strength of the dissipation, from the elastic problem up.
    check(VecSet(psi, std::pow(T_guess / thermal, 1.5)), "VecSet");
    if (!solve_at_scale(0.0)) throw RuntimeFailure("base state: even the elastic problem did not converge");
    double reached = 0, step = 0.25;
    check(VecCopy(psi, last), "VecCopy");
    while (reached < 1.0) {
      const double next = std::min(1.0, reached + step);
      if (solve_at_scale(next)) {
        reached = next, ++state.continuation_steps;
        check(VecCopy(psi, last), "VecCopy");
        step *= 1.5;
      } else {
        check(VecCopy(last, psi), "VecCopy");
        step *= 0.5;
        if (step < 1e-4)
          throw RuntimeFailure(fmt::format(
              "no hydrostatic base state found: continuation in the dissipation stalled at {:.4g} of its full "
              "strength (source C = {:.6g}, wall loss W = {:.6g}, L = {:.6g} lambda); this Bratu-like problem has a "
              "fold there (the stall point scales as 1 / (C L^2)) or the solver lost the branch",
              reached, problem.source, problem.wall_loss, problem.Lx));
      }
    }
  }
  state.P = ctx.coupled ? 1.0 / mean_inverse_temperature(psi, ctx, problem) : ctx.P;
  state.mass_residual = state.P * mean_inverse_temperature(psi, ctx, problem) - 1.0;

  // Gather the solution, in natural order, on every rank.
  Vec natural = nullptr, all = nullptr;
  VecScatter scatter = nullptr;
  check(DMDACreateNaturalVector(da, &natural), "DMDACreateNaturalVector");
  check(DMDAGlobalToNaturalBegin(da, psi, INSERT_VALUES, natural), "DMDAGlobalToNaturalBegin");
  check(DMDAGlobalToNaturalEnd(da, psi, INSERT_VALUES, natural), "DMDAGlobalToNaturalEnd");
  check(VecScatterCreateToAll(natural, &scatter, &all), "VecScatterCreateToAll");
  check(VecScatterBegin(scatter, natural, all, INSERT_VALUES, SCATTER_FORWARD), "VecScatterBegin");
  check(VecScatterEnd(scatter, natural, all, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
  const PetscScalar* x = nullptr;
  check(VecGetArrayRead(all, &x), "VecGetArrayRead");
  state.nx = nx, state.ny = ny, state.Lx = problem.Lx, state.Ly = problem.Ly;
  state.T.resize(static_cast<std::size_t>(nx) * ny);
  for (std::size_t k = 0; k < state.T.size(); ++k) state.T[k] = std::pow(std::max(x[k], kTiny), 2.0 / 3.0);
  check(VecRestoreArrayRead(all, &x), "VecRestoreArrayRead");
  VecScatterDestroy(&scatter);
  VecDestroy(&all);
  VecDestroy(&natural);
  VecDestroy(&last);
  VecDestroy(&psi);
  SNESDestroy(&snes);
  release_coupled_jacobian(ctx, shell);
  DMDestroy(&da);
  return state;
}

double jacobian_error(const BaseStateProblem& problem, int nx, int ny, double psi_value, double P) {
  Context ctx{&problem, P, 1.0, problem.Lx / nx, problem.Ly / ny, nx, ny, false};
  const auto boundary = [](WallKind w) { return w == WallKind::periodic ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_NONE; };
  DM da = nullptr;
  check(DMDACreate2d(PETSC_COMM_WORLD, boundary(problem.walls[0]), boundary(problem.walls[1]), DMDA_STENCIL_STAR,
                     nx, ny, PETSC_DECIDE, PETSC_DECIDE, 1, 1, nullptr, nullptr, &da), "DMDACreate2d");
  check(DMSetUp(da), "DMSetUp");
  ctx.da = da;
  SNES snes = nullptr;
  check(SNESCreate(PETSC_COMM_WORLD, &snes), "SNESCreate");
  check(SNESSetDM(snes, da), "SNESSetDM");
  check(DMDASNESSetFunctionLocal(da, INSERT_VALUES, reinterpret_cast<DMDASNESFunction>(residual), &ctx), "residual");
  check(DMDASNESSetJacobianLocal(da, reinterpret_cast<DMDASNESJacobian>(jacobian), &ctx), "jacobian");
  Vec x = nullptr, r = nullptr, v = nullptr, Jv = nullptr, shifted = nullptr, r2 = nullptr;
  check(DMCreateGlobalVector(da, &x), "DMCreateGlobalVector");
  for (Vec* y : {&r, &v, &Jv, &shifted, &r2}) check(VecDuplicate(x, y), "VecDuplicate");
  // A non-uniform state and direction, so every term of the Jacobian is exercised.
  PetscInt start = 0, end = 0;
  check(VecGetOwnershipRange(x, &start, &end), "VecGetOwnershipRange");
  for (PetscInt k = start; k < end; ++k) {
    check(VecSetValue(x, k, psi_value * (1.0 + 0.3 * std::sin(0.7 * k)), INSERT_VALUES), "VecSetValue");
    check(VecSetValue(v, k, std::cos(1.3 * k), INSERT_VALUES), "VecSetValue");
  }
  for (Vec y : {x, v}) check(VecAssemblyBegin(y), "VecAssemblyBegin"), check(VecAssemblyEnd(y), "VecAssemblyEnd");
  // Fixed pressure: the assembled Jacobian against PETSc's finite-difference one.
  Mat J = nullptr, Jfd = nullptr;
  check(DMCreateMatrix(da, &J), "DMCreateMatrix");
  check(DMCreateMatrix(da, &Jfd), "DMCreateMatrix");
  check(SNESComputeJacobian(snes, x, J, J), "SNESComputeJacobian");
  check(SNESComputeJacobianDefault(snes, x, Jfd, Jfd, nullptr), "SNESComputeJacobianDefault");
  PetscReal norm = 0, difference = 0;
  check(MatNorm(J, NORM_FROBENIUS, &norm), "MatNorm");
  check(MatAXPY(Jfd, -1.0, J, DIFFERENT_NONZERO_PATTERN), "MatAXPY");
  check(MatNorm(Jfd, NORM_FROBENIUS, &difference), "MatNorm");
  double worst = difference / norm;
  // The pressure from the particle number: the shell's action against a central
  // difference of the coupled residual along v.
  ctx.coupled = true;
  Mat shell = nullptr;
  use_coupled_jacobian(snes, da, ctx, shell);
  check(SNESComputeFunction(snes, x, r), "SNESComputeFunction");  // sets P from x
  check(SNESComputeJacobian(snes, x, shell, ctx.local), "SNESComputeJacobian");
  check(MatMult(shell, v, Jv), "MatMult");
  const double eps = 1e-6;
  check(VecWAXPY(shifted, eps, v, x), "VecWAXPY");
  check(SNESComputeFunction(snes, shifted, r2), "SNESComputeFunction");
  check(VecWAXPY(shifted, -eps, v, x), "VecWAXPY");
  check(SNESComputeFunction(snes, shifted, r), "SNESComputeFunction");
  check(VecAXPY(r2, -1.0, r), "VecAXPY");
  check(VecScale(r2, 1.0 / (2 * eps)), "VecScale");
  PetscReal action = 0;
  check(VecNorm(Jv, NORM_2, &action), "VecNorm");
  check(VecAXPY(r2, -1.0, Jv), "VecAXPY");
  check(VecNorm(r2, NORM_2, &difference), "VecNorm");
  worst = std::max(worst, difference / action);
  release_coupled_jacobian(ctx, shell);
  MatDestroy(&J), MatDestroy(&Jfd);
  for (Vec* y : {&x, &r, &v, &Jv, &shifted, &r2}) VecDestroy(y);
  SNESDestroy(&snes), DMDestroy(&da);
  return worst;
}

BaseState solve_base_state_1d(const BaseStateProblem& problem, int ny) {
  if (problem.walls[1] != WallKind::thermal || problem.walls[0] == WallKind::thermal ||
      (problem.walls[0] == WallKind::inelastic && problem.wall_loss != 0.0))
    throw InputError("the 1D base state needs thermal walls at bottom and top and sidewalls that lose no energy "
                     "(elastic, periodic, or inelastic with alpha_w = 1)");
  Context ctx{&problem, 1.0, 1.0, problem.Lx, problem.Ly / ny, 1, ny, false};
  SUNContext sun = nullptr;
  if (SUNContext_Create(nullptr, &sun) != 0) throw RuntimeFailure("SUNDIALS: cannot create a context");
  const sunindextype n = ny + 1;
  N_Vector u = N_VNew_Serial(n, sun), scale = N_VNew_Serial(n, sun), last = N_VNew_Serial(n, sun);
  SUNMatrix J = SUNDenseMatrix(n, n, sun);
  SUNLinearSolver solver = SUNLinSol_Dense(u, J, sun);
  void* kinsol = KINCreate(sun);
  auto cleanup = [&] {
    KINFree(&kinsol);
    SUNLinSolFree(solver);
    SUNMatDestroy(J);
    N_VDestroy(u), N_VDestroy(scale), N_VDestroy(last);
    SUNContext_Free(&sun);
  };
  N_VConst(1.0, scale);
  const double T_guess = 0.5 * (problem.wall_temperature[2] + problem.wall_temperature[3]);
  auto initial = [&] {
    double* x = N_VGetArrayPointer(u);
    for (int j = 0; j < ny; ++j) x[j] = std::pow(T_guess, 1.5);
    x[ny] = T_guess;  // a uniform gas at T_guess with n = n_bar
  };
  initial();
  KINInit(kinsol, column_residual, u);
  KINSetUserData(kinsol, &ctx);
  KINSetLinearSolver(kinsol, solver, J);
  KINSetFuncNormTol(kinsol, 1e-13);
  KINSetScaledStepTol(kinsol, 1e-15);
  KINSetMaxSetupCalls(kinsol, 1);  // a fresh Jacobian every step: plain Newton
  KINSetNumMaxIters(kinsol, 200);
  BaseState state;
  auto solve_at_scale = [&](double s) {
    ctx.scale = s;
    const int flag = KINSol(kinsol, u, KIN_LINESEARCH, scale, scale);
    long iterations = 0;
    KINGetNumNonlinSolvIters(kinsol, &iterations);
    state.newton_iterations += static_cast<int>(iterations);
    return flag >= 0;
  };
  if (!solve_at_scale(1.0)) {
    initial();
    if (!solve_at_scale(0.0)) {
      cleanup();
      throw RuntimeFailure("1D base state: even the elastic problem did not converge");
    }
    N_VScale(1.0, u, last);
    double reached = 0, step = 0.25;
    while (reached < 1.0) {
      const double next = std::min(1.0, reached + step);
      if (solve_at_scale(next)) {
        reached = next, ++state.continuation_steps, step *= 1.5;
        N_VScale(1.0, u, last);
      } else {
        N_VScale(1.0, last, u);
        step *= 0.5;
        if (step < 1e-4) {
          const double P = N_VGetArrayPointer(last)[ny];
          cleanup();
          throw RuntimeFailure(fmt::format("no 1D base state found: continuation stalled at {:.4g} of the full "
                                           "dissipation (P~ = {:.6g}, L = {:.6g} lambda): a fold, or the solver lost "
                                           "the branch", reached, P, problem.Ly));
        }
      }
    }
  }
  const double* x = N_VGetArrayPointer(u);
  state.nx = 1, state.ny = ny, state.Lx = problem.Lx, state.Ly = problem.Ly, state.P = x[ny];
  state.T.resize(ny);
  double mean = 0;
  for (int j = 0; j < ny; ++j) state.T[j] = std::pow(std::max(x[j], kTiny), 2.0 / 3.0), mean += 1.0 / state.T[j] / ny;
  state.mass_residual = state.P * mean - 1.0;
  cleanup();
  return state;
}

}  // namespace zerog::continuum
