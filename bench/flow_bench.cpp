// Seconds per steady-flow solve (zerog flow: the base state, then Newton with the exact
// Jacobian and LU by MUMPS; for the 13-moment models the Navier-Stokes flow first) for the
// large reference box with kinetic walls, alpha = 0.9, alpha_w = 0.6, against grid size and
// model. One rank, or `mpirun -n 2 flow_bench`.
//   flow_bench [N ...]   (grid sides; default 64 128 256) [-- PETSc options]
#include <cstdio>
#include <string>

#include <mpi.h>

#include "bench_arguments.hpp"
#include "zerog/continuum/flow.hpp"
#include "zerog/continuum/petsc_environment.hpp"
#include "zerog/core/case.hpp"

int main(int argc, char** argv) {
  const auto arguments = bench_arguments(argc, argv, {64, 128, 256});
  zerog::continuum::PetscEnvironment petsc(arguments.solver_options);
  int ranks = 1, rank = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0)
    std::printf("%14s %9s %6s %9s %10s %8s %12s %12s\n", "model", "grid", "ranks", "unknowns", "solve (s)", "Newton",
                "u_max", "T_center");
  for (const char* model : {"navier-stokes", "grad13", "r13"}) {
    const auto c = zerog::parse_case(std::string("[physics]\nL_over_lambda = 15\nalpha = 0.9\nalpha_w = 0.6\n"
                                                 "[continuum]\nwalls = \"kinetic\"\nmodel = \"") +
                                         model + "\"\n",
                                     "bench");
    const auto problem = zerog::continuum::FlowProblem::from_case(c);
    for (int n : arguments.sides) {
      const auto grid = problem.grid({n, n});
      MPI_Barrier(MPI_COMM_WORLD);
      const auto s = zerog::continuum::solve_flow(problem, c, grid);
      if (rank != 0) continue;
      const auto d = zerog::continuum::flow_diagnostics(zerog::continuum::flow_fields(problem, c, grid, s.q));
      std::printf("%14s %5dx%-3d %6d %9zu %10.3f %8d %12.6e %12.8f\n", model, n, n, ranks, grid.size(), s.seconds,
                  s.newton_iterations, d.u_max, d.T_center);
    }
  }
  return 0;
}
