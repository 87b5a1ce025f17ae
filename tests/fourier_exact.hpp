#pragma once
// The exact elastic Fourier flow with the kinetic temperature jump (for the continuum tests).
#include <array>
#include <cmath>

#include "zerog/continuum/kinetic_walls.hpp"

namespace zerog::testing {

/// The elastic Fourier flow between thermal walls at T_b and T_t with the kinetic jump, exactly:
/// psi = T^(3/2) is linear between the gas temperatures at the walls, q = -(8/3) dpsi/dy, and
/// each wall's jump condition A(T_g) (T_g - T_w) = -q_n with q_n the heat flux into the gas;
/// the pressure from the particle number, P <1/T> = 1. Newton on (T_gb, T_gt).
inline std::array<double, 3> fourier_exact(double L, double Tb, double Tt) {
  auto residual = [&](double gb, double gt) {
    const double pb = std::pow(gb, 1.5), pt = std::pow(gt, 1.5);
    const double q = -(8.0 / 3.0) * (pt - pb) / L;
    const double mean_inverse = pt != pb ? 3.0 * (std::cbrt(pt) - std::cbrt(pb)) / (pt - pb) : 1.0 / gb;
    const double P = 1.0 / mean_inverse;
    return std::array<double, 3>{continuum::kinetic::jump_conductance(gb, P) * (gb - Tb) + q,
                                 continuum::kinetic::jump_conductance(gt, P) * (gt - Tt) - q, P};
  };
  double gb = Tb, gt = Tt;
  for (int it = 0; it < 50; ++it) {
    const auto r = residual(gb, gt);
    const double e = 1e-7;
    const auto rb = residual(gb + e, gt), rt = residual(gb, gt + e);
    const double a = (rb[0] - r[0]) / e, b = (rt[0] - r[0]) / e, c = (rb[1] - r[1]) / e, d = (rt[1] - r[1]) / e;
    const double det = a * d - b * c;
    gb -= (d * r[0] - b * r[1]) / det, gt -= (-c * r[0] + a * r[1]) / det;
  }
  return {gb, gt, residual(gb, gt)[2]};
}

}  // namespace zerog::testing
