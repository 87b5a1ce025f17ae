// Seconds per base-state solve against grid size (the large reference box, alpha = 0.9,
// alpha_w = 0.6). One rank, or `mpirun -n 2 basestate_bench`.
//   basestate_bench [N ...]   (grid sides; default 32 64 128 256) [-- PETSc options]
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <mpi.h>
#include <petscsys.h>

#include "zerog/continuum/base_state.hpp"
#include "zerog/core/case.hpp"

int main(int argc, char** argv) {
  std::vector<int> sides;
  int own = argc;
  for (int k = 1; k < argc; ++k) {
    if (std::string(argv[k]) == "--") {
      own = k;
      break;
    }
    sides.push_back(std::stoi(argv[k]));
  }
  if (sides.empty()) sides = {32, 64, 128, 256};
  int petsc_argc = argc - own;
  std::vector<char*> petsc_argv{argv[0]};
  for (int k = own + 1; k < argc; ++k) petsc_argv.push_back(argv[k]);
  petsc_argv.push_back(nullptr);
  char** args = petsc_argv.data();
  PetscInitialize(&petsc_argc, &args, nullptr, nullptr);
  int ranks = 1, rank = 0;
  MPI_Comm_size(PETSC_COMM_WORLD, &ranks);
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  const auto c = zerog::parse_case("[physics]\nL_over_lambda = 15\nalpha = 0.9\nalpha_w = 0.6\n", "bench");
  const auto problem = zerog::continuum::BaseStateProblem::from_case(c);
  if (rank == 0) std::printf("%8s %6s %10s %8s %8s %10s %14s\n", "grid", "ranks", "seconds", "newton", "linear", "continue", "P_tilde");
  for (int n : sides) {
    MPI_Barrier(PETSC_COMM_WORLD);
    const auto start = std::chrono::steady_clock::now();
    const auto s = zerog::continuum::solve_base_state(problem, n, n);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (rank == 0)
      std::printf("%5dx%-3d %6d %10.3f %8d %8d %10d %14.10f\n", n, n, ranks, seconds, s.newton_iterations,
                  s.linear_iterations, s.continuation_steps, s.P);
  }
  PetscFinalize();
  return 0;
}
