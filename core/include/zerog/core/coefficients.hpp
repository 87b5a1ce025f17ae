#pragma once
// Reduced Navier-Stokes transport coefficients of a dilute gas of smooth inelastic hard
// disks (d = 2), standard first Sonine approximation (Brey, Dufty, Kim & Santos 1998;
// Brey & Cubero 2001; Garzo & Dufty 1999). Reduced units: eta = eta0 eta*,
// kappa = kappa0 kappa*, mu = (T kappa0 / n) mu*, zeta = nu0 zeta*, with
// eta0 = sqrt(m T / pi) / (2 sigma), kappa0 = 4 eta0 / m, nu0 = n T / eta0.
#include <string>

namespace zerog {

struct TransportCoefficients {
  double alpha = 1.0;
  double a2 = 0.0;        ///< fourth cumulant (Sonine coefficient) of the cooling state
  double zeta = 0.0;      ///< cooling rate zeta*
  double nu_eta = 1.0;    ///< shear-viscosity collision frequency nu_eta*
  double eta = 1.0;       ///< shear viscosity eta*
  double nu_kappa = 0.5;  ///< heat-flux collision frequency nu_kappa*
  double kappa = 1.0;     ///< thermal conductivity kappa*
  double mu = 0.0;        ///< diffusive heat conductivity mu*
  double kappa_minus_mu = 1.0;  ///< effective conductivity of the base state at uniform p
  /// The R13 closures' collision frequencies (in nu0, linearised about the Maxwellian) of
  /// m_ijk = <C_<i C_j C_k>> and R_ij = <C^2 C_<i C_j>> - 6 T sigma_ij, and nu_R_sigma: R_ij
  /// produced by sigma_ij, -nu_R_sigma* nu0 T sigma_ij, with the -6 sigma dT/dt of the cooling
  /// included (docs/continuum.md).
  double nu_m = 1.5;
  double nu_R = 1.0625;
  double nu_R_sigma = 0.5;

  /// Empty when the coefficients are physical; otherwise why they are not (a
  /// denominator or kappa* - mu* not positive).
  std::string singularity() const;
};

/// Coefficients at normal restitution 0 < alpha <= 1. Throws InputError outside.
TransportCoefficients transport_coefficients(double alpha);

/// The pair correlation of hard disks at contact, chi(phi) = (1 - 7 phi / 16) / (1 - phi)^2
/// (Henderson 1975): the dense gas's collision rate is chi times the dilute one.
inline double contact_value(double packing_fraction) {
  const double phi = packing_fraction;
  return (1.0 - 7.0 * phi / 16.0) / ((1.0 - phi) * (1.0 - phi));
}

}  // namespace zerog
