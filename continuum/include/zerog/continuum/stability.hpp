#pragma once
// Linear stability of a steady state of the discrete granular Navier-Stokes equations of
// flow_problem.hpp (the hydrostatic base state, or the steady flow of flow.hpp where it is
// not at rest): s B q' = A q' with A = dF/dq (exact, by forward-mode differentiation of the
// residual's own code) and B diagonal, solved for the eigenvalues nearest zero.
#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "zerog/continuum/flow_problem.hpp"
#include "zerog/core/case.hpp"
#include "zerog/core/field_file.hpp"

namespace zerog::continuum {

struct Mode {
  double re = 0, im = 0;  ///< growth rate and angular frequency, 1/tau
  double residual = 0;    ///< ||A x - s B x|| / (|s| ||x||), SLEPc's relative error
  std::string sector;     ///< "even-x even-y", ..., or "mixed" (degenerate modes combined)
  /// Empty, or the conserved quantity the mode changes: "particle number" (the zero mode of
  /// the family of base states) or, in a fully periodic box, "momentum" (a moving frame).
  /// Such modes are reported but are not perturbations of the state at fixed N and frame.
  std::string conserved;
  /// The real and imaginary parts at cell centres, [ny][nx], of the fields of
  /// navier_stokes_unknowns in its order (n', u'_x, u'_y, T'): T' is
  /// real[field_of(navier_stokes_unknowns, "T")].
  std::array<std::vector<double>, navier_stokes_unknowns.size()> real, imag;
};

struct Spectrum {
  std::vector<Mode> modes;  ///< by decreasing Re(s)
  /// The least stable mode that keeps the conserved quantities (index into modes), -1 if none.
  int leading = -1;
  double seconds = 0;
  int iterations = 0;
  std::size_t unknowns = 0;
};

/// The number stability.h5 gives each mode (mode<k>), -1 for one it leaves out: the first
/// `count` that keep the conserved quantities, one of each conjugate pair (Im s >= 0).
std::vector<int> file_mode_numbers(const Spectrum& s, int count);

/// One line on the spectrum's leading mode: "stable" (it decays), "unstable" (it grows), or
/// "undecided" (no computed mode keeps the conserved quantities), with its rate and sector.
std::string stability_verdict(const Spectrum& s);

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
