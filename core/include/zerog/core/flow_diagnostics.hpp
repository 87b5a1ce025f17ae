#pragma once
// Convection diagnostics on a field grid, shared by particle and continuum fields:
// vorticity, the stream function of the mass flux, convective cells (extrema of the
// stream function that stand out of the noise) and flow centres (its saddle points
// between cells). Coordinates are cell centres in sigma.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "zerog/core/field_file.hpp"

namespace zerog {

/// omega = d_x u_y - d_y u_x: central differences inside, one-sided at the walls.
std::vector<double> vorticity(const FieldGrid& grid, const std::vector<double>& ux,
                              const std::vector<double>& uy);

/// psi with j_x = d_y psi, j_y = -d_x psi and psi = 0 on the walls (no flux through
/// them): the least-squares solution lap psi = d_y j_x - d_x j_y (5-point Laplacian,
/// conjugate gradients).
std::vector<double> stream_function(const FieldGrid& grid, const std::vector<double>& jx,
                                    const std::vector<double>& jy);

struct ConvectionCell {
  double x = 0, y = 0;  ///< sigma
  int sign = 0;         ///< +1 counter-clockwise (psi maximum), -1 clockwise (minimum)
  double psi = 0, significance = 0;  ///< |psi| / its standard error
};

struct FlowCentre {
  double x = 0, y = 0;  ///< sigma
};

/// The z-score a local extremum (or saddle) must exceed: a false detection anywhere in a
/// noise-only field has probability `false_alarm` (Bonferroni over `candidates`).
double detection_threshold(int candidates, double false_alarm = 0.01);

/// Local extrema of psi (over the 8 neighbours, psi = 0 beyond the walls) with
/// |psi| / psi_err above the threshold and separated from every stronger extremum of the
/// same sign by a significant dip; positions refined by a parabola on each axis.
std::vector<ConvectionCell> find_cells(const FieldGrid& grid, const std::vector<double>& psi,
                                       const std::vector<double>& psi_err, double false_alarm = 0.01);

/// Flow centres: the passes between cells of the same sign (the lowest point of sign*psi
/// on the highest 8-connected path joining them), where the streamlines of neighbouring
/// cells meet; kept when the pass lies significantly below both cells, positions refined
/// to the saddle of the bilinear interpolant. None with fewer than two cells of a sign.
std::vector<FlowCentre> find_flow_centres(const FieldGrid& grid, const std::vector<double>& psi,
                                          const std::vector<double>& psi_err,
                                          const std::vector<ConvectionCell>& cells,
                                          double false_alarm = 0.01);

/// A D2-symmetric roll pattern: the stream function sin(m pi x/L) sin(n pi y/L) of the
/// sine basis (psi = 0 on the walls), m cells across and n up, alternating in sense.
struct FlowPattern {
  const char* name;
  int m, n;
};

/// The patterns every summary reports: "four_cell" (m = n = 2, the large box) and
/// "eight_cell" (m = 4, n = 2, the small box).
const std::vector<FlowPattern>& flow_patterns();

/// The amplitude of a pattern in the velocity field: the least-squares coefficient A of
/// u ~ A U_p over the bins, where U_p is the pattern's velocity (curl of its stream
/// function, averaged over each bin as the bins' velocities are) scaled to a largest speed
/// of 1 in the box. A is a
/// speed (the units of u), linear in u, so a noise-only field gives zero on average; it is
/// positive when the pattern's lower-left cell turns clockwise (the particles' sense in the
/// reference cases). Bins with a non-finite velocity are left out. NaN (null in the JSON)
/// where the bins cannot resolve the pattern (a single column or row averages it out).
double pattern_amplitude(const FieldGrid& grid, const FlowPattern& pattern, const std::vector<double>& ux,
                         const std::vector<double>& uy);

struct PatternAmplitude {
  std::string name;
  double value = 0, error = 0;  ///< error: NaN when unknown
};

/// [{name, value, error}], as in summary.json.
nlohmann::json amplitudes_json(const std::vector<PatternAmplitude>& amplitudes);

/// Cells as {x, y, sign, significance} and flow centres as {x, y}, positions in units of
/// `length_sigma` (the summaries use lambda).
nlohmann::json cells_json(const std::vector<ConvectionCell>& cells, double length_sigma);
nlohmann::json flow_centres_json(const std::vector<FlowCentre>& centres, double length_sigma);

}  // namespace zerog
