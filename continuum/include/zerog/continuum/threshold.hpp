#pragma once
// The onset of instability along one parameter: the leading growth rate (largest Re(s)
// among the modes that keep the particle number) scanned from the stable end, and the
// first sign change bracketed down to a tolerance. Used for alpha_w^th(alpha) (scan alpha_w
// from 1 down to 0) and for the critical box size (scan L / lambda upward).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "zerog/core/case.hpp"

namespace zerog::continuum {

struct GrowthSample {
  double value = 0;  ///< the scanned parameter
  bool solved = false;
  std::string failure;  ///< why there is no growth rate (no base state, ...)
  double re = 0, im = 0;  ///< leading eigenvalue, 1/tau
  std::string sector;
};

struct Onset {
  std::string parameter;           ///< "alpha_w" or "L_over_lambda"
  std::optional<double> value;     ///< where the leading growth rate crosses zero; empty if it does not
  double low = 0, high = 0;        ///< the final bracket (stable end, unstable end)
  std::string sector;              ///< of the critical mode
  double frequency = 0;            ///< |Im s| of the critical mode, 1/tau
  std::string status;              ///< "threshold", "stable on the whole range", ...
  GrowthSample least_stable;       ///< the largest growth rate met on the scan
  std::vector<GrowthSample> scan;  ///< every evaluation, in order
};

/// The leading eigenvalue of the case (base state, then spectrum with `nev` eigenvalues).
GrowthSample leading_growth(const Case& c, int nev);

/// Scans all `values` in order (the first one expected stable) with `make_case(value)`, then
/// bisects the first stable-to-unstable change to |high - low| < tolerance. A point without
/// a base state ends the scan (reported in `status`).
/// `progress`, if given, is told each value's leading growth rate as it is found.
Onset find_onset(const std::function<Case(double)>& make_case, const std::string& parameter,
                 const std::vector<double>& values, double tolerance, int nev,
                 const std::function<void(const std::string&)>& progress = {});

nlohmann::json onset_json(const Onset& onset);

/// alpha_w = 1, 1 - 1/steps, ..., 0: the scan of an alpha_w threshold, from its stable end.
std::vector<double> alpha_w_scan(int steps);

}  // namespace zerog::continuum
