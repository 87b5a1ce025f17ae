#include "zerog/core/coefficients.hpp"

#include <fmt/format.h>

#include "zerog/core/errors.hpp"

namespace zerog {

TransportCoefficients transport_coefficients(double alpha) {
  if (!(alpha > 0.0 && alpha <= 1.0))
    throw InputError(fmt::format("alpha = {}: out of range: accepted 0 < alpha <= 1", alpha));
  TransportCoefficients c;
  const double a = alpha;
  c.alpha = a;
  c.a2 = 16.0 * (1.0 - a) * (1.0 - 2.0 * a * a) / (57.0 - 25.0 * a + 30.0 * a * a * (1.0 - a));
  c.zeta = 0.5 * (1.0 - a * a) * (1.0 + 3.0 * c.a2 / 16.0);
  c.nu_eta = (7.0 - 3.0 * a) * (1.0 + a) * (1.0 - c.a2 / 32.0) / 8.0;
  c.eta = 1.0 / (c.nu_eta - c.zeta / 2.0);
  c.nu_kappa = 0.5 * (1.0 + a) * (0.5 + 15.0 * (1.0 - a) / 8.0 + (7.0 - 3.0 * a) * c.a2 / 256.0);
  c.kappa = 0.5 * (1.0 + 2.0 * c.a2) / (c.nu_kappa - 2.0 * c.zeta);
  c.mu = (2.0 * c.zeta * c.kappa + c.a2) / (2.0 * c.nu_kappa - 3.0 * c.zeta);
  c.kappa_minus_mu = c.kappa - c.mu;
  // Derived for this code (docs/continuum.md): the linearised collision integrals of the
  // 2D Grad-type distribution of each moment; with the same nu0 they return nu_eta*,
  // nu_kappa* and zeta* above at a2 = 0.
  c.nu_m = 3.0 * (7.0 - 3.0 * a) * (1.0 + a) / 16.0;
  c.nu_R = (1.0 + a) * (95.0 - 69.0 * a + 18.0 * a * a - 10.0 * a * a * a) / 64.0;
  c.nu_R_sigma = -(1.0 + a) * (10.0 * a * a * a - 18.0 * a * a - 3.0 * a + 9.0) / 8.0;
  return c;
}

std::string TransportCoefficients::singularity() const {
  if (nu_eta - zeta / 2.0 <= 0.0) return "nu_eta* - zeta*/2 <= 0: eta* is not positive";
  if (nu_kappa - 2.0 * zeta <= 0.0) return "nu_kappa* - 2 zeta* <= 0: kappa* is not positive";
  if (2.0 * nu_kappa - 3.0 * zeta <= 0.0) return "2 nu_kappa* - 3 zeta* <= 0: mu* is singular";
  if (kappa_minus_mu <= 0.0)
    return fmt::format("kappa* - mu* = {:.6g} <= 0: the base-state heat equation is singular "
                       "(no hydrostatic state)", kappa_minus_mu);
  return {};
}

}  // namespace zerog
