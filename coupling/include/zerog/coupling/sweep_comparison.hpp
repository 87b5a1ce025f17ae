#pragma once
// A whole sweep against a continuum model: at every point the particle fields against the
// continuum state at the same (L/lambda, alpha, alpha_w) on the same bins (the hydrostatic
// base state of Navier-Stokes with fixed walls, the steady flow otherwise), and per box and
// alpha the particle onset threshold beside the continuum one (zerog threshold's search,
// or a finished `zerog threshold` folder), with a report that says where they agree.
#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include <vector>

#include <nlohmann/json.hpp>

#include "zerog/core/case.hpp"

namespace zerog::coupling {

struct SweepComparisonSettings {
  std::filesystem::path sweep;                      ///< a finished `zerog sweep` folder
  std::optional<std::filesystem::path> continuum;   ///< a finished `zerog threshold` folder
  std::optional<std::array<int, 2>> grid;           ///< continuum grid (default: the case's)
  std::vector<Override> overrides;                  ///< case keys for the continuum (continuum.model, ...)
  int steps = 10, nev = 8;
  double tolerance = 1e-3;
  bool progress = true;
};

/// Collective on PETSC_COMM_WORLD (the continuum solves); every rank returns the result.
nlohmann::json compare_sweep(const SweepComparisonSettings& settings);

/// The Markdown report of compare_sweep's result, figures referenced from plots/.
std::string sweep_report(const nlohmann::json& comparison);

}  // namespace zerog::coupling
