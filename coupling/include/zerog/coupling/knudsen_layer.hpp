#pragma once
// The Knudsen layer of a thermal wall, added to continuum fields on particle bins (Sone's
// slip-flow theory): within a few mean free paths of a wall the gas is not on the
// hydrodynamic profile that the jump condition continues to the wall; it departs from it by
// lambda_w (dT/dn) Theta(d / lambda_w), Theta the layer function of the gas. Theta here is that
// of elastic hard disks, measured with the particle engine (docs/data/knudsen_layer_elastic.csv,
// docs/validation.md); in a granular gas dT/dn is the one that carries the wall's heat flux,
// -q_n / kappa0(T), as in the kinetic walls' jump condition (docs/continuum.md).
#include <array>

#include <nlohmann/json.hpp>

#include "zerog/core/field_file.hpp"

namespace zerog::coupling {

struct KnudsenLayerPoint {
  double distance;  ///< from the wall, in local mean free paths lambda_w
  double defect;    ///< (T - T_bulk) / (lambda_w dT/dn), n into the gas
};

/// Elastic hard disks, linear Fourier flows at L = 15 and 30 lambda (7 runs, both walls; the
/// bulk fitted beyond 3 lambda_w): bin means, 0.25 lambda_w wide.
inline constexpr std::array<KnudsenLayerPoint, 12> kElasticDiskKnudsenLayer{{{0.126, -0.842},
                                                                             {0.377, -0.596},
                                                                             {0.628, -0.399},
                                                                             {0.879, -0.329},
                                                                             {1.130, -0.306},
                                                                             {1.381, -0.245},
                                                                             {1.626, -0.213},
                                                                             {1.870, -0.177},
                                                                             {2.117, -0.179},
                                                                             {2.368, -0.153},
                                                                             {2.619, -0.109},
                                                                             {2.855, -0.076}}};

/// The layer's depth in lambda_w: the bulk was fitted beyond it, and it is zero there.
inline constexpr double kKnudsenLayerDepth = 3.0;

/// The largest reduced gradient lambda_w |dT/dn| / T at a wall for which the layer is added.
/// The function is the linear theory's, measured at 0.003 to 0.007 (15 and 30 lambda); at
/// 0.014 (elastic, 7.5 lambda) it brings the wall bins from +0.9 and -1.3 % to within 0.2 % of
/// the particles', at the granular walls' 0.14 (alpha = 0.9, 15 lambda) it takes them from -3
/// to -13 % (docs/validation.md). The limit lies between.
inline constexpr double kLinearKnudsenLayerLimit = 0.05;

/// The mean of the layer function over [from, to] (lambda_w, 0 <= from < to): linear between
/// its points, its first value at the wall, falling linearly to zero at 3 lambda_w.
double knudsen_layer_mean(double from, double to);

/// Adds the Knudsen layer of every thermal wall to T of continuum fields on bins (n as p / T
/// at the bin's pressure), where the fields are a flow with kinetic walls (their parameters
/// say); per bin column along a wall, lambda_w, T and the heat flux into the gas from the bin
/// at the wall; none where a wall's reduced gradient exceeds kLinearKnudsenLayerLimit or the
/// layers of opposite walls overlap (a box narrower than 2 kKnudsenLayerDepth lambda_w). Returns
/// what it did: {"applied", "walls", "bins", "largest_relative_change", "largest_reduced_gradient"}
/// or {"applied": false, "why"}.
nlohmann::json add_knudsen_layer(FieldSet& continuum);

}  // namespace zerog::coupling
