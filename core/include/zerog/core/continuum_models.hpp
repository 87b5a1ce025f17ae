#pragma once
// The continuum models by name: one row each with what the case rules, the solver's start
// and the labels need to know of a model without its equations. The equations are the
// model's own file in continuum/src/ (navier_stokes.hpp, grad13.hpp, r13.hpp), bound to
// the row's position by continuum/src/models.hpp.
#include <array>
#include <stdexcept>
#include <string>
#include <string_view>

namespace zerog {

struct ContinuumModelInfo {
  std::string_view key;          ///< continuum.model in a case
  std::string_view label;        ///< the model's name in figures, reports and messages
  std::string_view description;  ///< what `key` means where its label does not say it (the messages)
  int unknowns_per_cell;         ///< for the memory estimate of a grid
  /// Cells a side at least between two walls (R13's wall conditions read the cells at
  /// depths 1 to 3, which must not reach the far wall).
  int least_cells_between_walls;
  /// Whether the wall conditions come from the kinetic theory alone (continuum.walls =
  /// "kinetic" is then required wherever the box has walls).
  bool needs_kinetic_walls;
  /// Whether a steady solve without --start begins from the steady Navier-Stokes flow of the
  /// same walls (the stress and heat flux of a 13-moment model to first order in Kn).
  bool starts_from_navier_stokes;
  /// Whether the hydrostatic base state (base_state.hpp: u = 0, fixed walls, no gravity) is
  /// the model's own steady state there.
  bool hydrostatic_base_state;
  /// Whether the stress and heat-flux equations carry the grid-scale damping (Grad13: its
  /// hyperbolic moments have no dissipation of their own at the grid scale).
  bool moment_damping;
  /// Whether the model has Knudsen layers of its own at walls (R13: its regularisation);
  /// `zerog compare` adds the measured layer to the others' fields (coupling/knudsen_layer.hpp).
  bool own_knudsen_layer;
};

inline constexpr std::array<ContinuumModelInfo, 3> kContinuumModels{{
    {"navier-stokes", "Navier-Stokes", "", 4, 4, false, false, true, false, false},
    {"grad13", "Grad13", "Grad's 13-moment equations", 8, 4, true, true, false, true, false},
    {"r13", "R13", "the regularised 13-moment equations", 8, 6, true, true, false, false, true},
}};

/// The row of continuum.model = key, or nullptr.
inline const ContinuumModelInfo* find_continuum_model(std::string_view key) {
  for (const auto& m : kContinuumModels)
    if (m.key == key) return &m;
  return nullptr;
}

/// The row of a key the case reader accepted (an unknown key here is a programming error).
inline const ContinuumModelInfo& continuum_model(std::string_view key) {
  if (const auto* m = find_continuum_model(key)) return *m;
  throw std::logic_error("no continuum model \"" + std::string(key) + "\"");
}

}  // namespace zerog
