#pragma once
// Linear stability of the hydrostatic base state of dilute granular Navier-Stokes (d = 2,
// physics reference sections 3 and 5). The full time-dependent equations are discretised
// with finite volumes on a staggered (MAC) grid of the base-state cells: n and T at cell
// centres, u_x on the vertical faces, u_y on the horizontal ones (no checkerboard modes,
// u_n = 0 exactly at walls). Written as B(q) dq/dt = F(q), linearised about the base
// state q_b: s B q' = A q' with A = dF/dq (exact, by forward-mode differentiation of the
// residual's own code) and B diagonal.
//
// Units: lengths in lambda, n in n_bar, T in T0, u in sqrt(T0/m), time in
// lambda / sqrt(T0/m) inside; `rate_unit` converts the eigenvalues to 1/tau.
#include <array>
#include <string>
#include <vector>

#include "zerog/core/case.hpp"
#include "zerog/core/coefficients.hpp"
#include "zerog/core/field_file.hpp"

namespace zerog::continuum {

struct FlowProblem {
  double Lx = 1, Ly = 1;  ///< box sides in lambda
  std::array<WallKind, 2> walls{WallKind::inelastic, WallKind::thermal};
  std::array<double, 4> wall_temperature{1, 1, 1, 1};  ///< left, right, bottom, top
  double alpha_w = 1;
  TransportCoefficients k;
  /// zeta* of the homogeneous cooling state when the box has no energy source: the
  /// equations are then written in the variables scaled by the cooling temperature
  /// (u / sqrt(T_H), T / T_H, time in lambda / sqrt(T_H / m)), in which that state is steady.
  /// Zero in a driven box.
  double cooling_frame = 0;
  double rate_unit = 1;  ///< one internal rate unit in 1/tau (sigma / lambda)

  /// Throws InputError for a box with neither thermal walls nor a homogeneous state.
  static FlowProblem from_case(const Case& c);
  bool driven() const { return walls[0] == WallKind::thermal || walls[1] == WallKind::thermal; }
};

/// The unknowns of a grid, q[4 (j nx + i) + field], field: 0 n, 1 u_x on the left face of
/// cell (i, j), 2 u_y on its bottom face, 3 T. A face on a wall holds the constraint u_n = 0.
struct FlowGrid {
  int nx = 4, ny = 4;
  std::size_t size() const { return 4 * static_cast<std::size_t>(nx) * ny; }
  std::size_t index(int field, int i, int j) const { return 4 * (static_cast<std::size_t>(j) * nx + i) + field; }
};

/// F(q) on every row (B dq/dt = F).
std::vector<double> flow_residual(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q);

/// The diagonal of B at q (1 for n, n for u and T, 0 on the wall-face constraints).
std::vector<double> flow_mass(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q);

/// The base state as flow unknowns: the hydrostatic state of base_state.hpp (n = P / T,
/// u = 0) in a driven box, the uniform state otherwise.
std::vector<double> flow_base_state(const FlowProblem& p, const Case& c, const FlowGrid& g);

/// Relative Frobenius distance between the assembled dF/dq at q and central differences
/// of F, column by column (for the test; serial).
double flow_jacobian_error(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q);

struct Mode {
  double re = 0, im = 0;  ///< growth rate and angular frequency, 1/tau
  double residual = 0;    ///< ||A x - s B x|| / (|s| ||x||), SLEPc's relative error
  std::string sector;     ///< "even-x even-y", ..., or "mixed" (degenerate modes combined)
  /// Empty, or the conserved quantity the mode changes: "particle number" (the zero mode of
  /// the family of base states) or, in a fully periodic box, "momentum" (a moving frame).
  /// Such modes are reported but are not perturbations of the state at fixed N and frame.
  std::string conserved;
  /// The real and imaginary parts at cell centres, [ny][nx]: n', u'_x, u'_y, T'.
  std::array<std::vector<double>, 4> real, imag;
};

struct Spectrum {
  std::vector<Mode> modes;  ///< by decreasing Re(s)
  /// The least stable mode that keeps the conserved quantities (index into modes), -1 if none.
  int leading = -1;
  double seconds = 0;
  int iterations = 0;
  std::size_t unknowns = 0;
};

/// Shift-and-invert Krylov-Schur (SLEPc, options prefix stab_, LU by MUMPS) for the `nev` eigenvalues nearest the target (default: a small
/// positive growth rate, next to the zero mode). Collective on PETSC_COMM_WORLD.
Spectrum solve_stability(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& base, int nev = 8);

/// {"re", "im", "sector", "residual", "conserved"} per mode, and "leading".
nlohmann::json spectrum_json(const Spectrum& s);

/// The base state (n in sigma^-2, T) and the first `count` modes that keep the particle
/// number (one of each complex-conjugate pair), as fields "mode<k>_<n|ux|uy|T>_<re|im>" (each mode normalised to max |u'| = 1,
/// or max |T'| = 1 without flow), on the continuum grid of the case; the spectrum as series.
FieldSet spectrum_fields(const Spectrum& s, const Case& c, const FlowGrid& g, const std::vector<double>& base, int count);

}  // namespace zerog::continuum
