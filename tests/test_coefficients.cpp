// The transport coefficients against an independent evaluation: the first-Sonine
// collision integrals of the inelastic Boltzmann operator for hard disks, computed here
// by quadrature of the weak form
//   I[psi; fa, fb] = int dv1 dv2 fa(v1) fb(v2) int dsigma Theta(g.s)(g.s) [psi(v1') - psi(v1)],
// v1' = v1 - (1+alpha)/2 (g.s) s, with no use of the closed formulas. Units m = sigma =
// T = n = 1, so nu0 = 2 sqrt(pi). What this checks: a2 (fourth-moment balance of the
// cooling state, linear in a2), zeta* (energy loss), nu_eta* and nu_kappa* (shear-stress
// and heat-flux collision frequencies with a2 inside the reference distribution), and the
// elastic normalisations eta*(1) = kappa*(1) = 1 from kappa = (d+2) n T / (2 m nu_kappa).
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "zerog/core/coefficients.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/core/gauss_legendre.hpp"

namespace {
using zerog::gauss_legendre;
using zerog::Rule;

constexpr double pi = std::numbers::pi;

Rule periodic_trapezoid(int n) {
  Rule r;
  for (int i = 0; i < n; ++i) r.x.push_back(2 * pi * i / n), r.w.push_back(2 * pi / n);
  return r;
}

struct CollisionIntegrals {
  double M2_0 = 0, M2_1 = 0, M4_0 = 0, M4_1 = 0;  // moments of J[f0, f0], order 0 and 1 in a2
  double eta_0 = 0, eta_1 = 0;                    // int D L[fM D], order 0 and 1 in a2
  double kappa_0 = 0, kappa_1 = 0;                // int S L[fM S], order 0 and 1 in a2
};

CollisionIntegrals collision_integrals(double alpha) {
  const Rule G = gauss_legendre(32, 0, 6), beta = periodic_trapezoid(16);
  const Rule g = gauss_legendre(40, 0, 12), phi = periodic_trapezoid(16);
  const Rule theta = gauss_legendre(16, -pi / 2, pi / 2);
  auto S2 = [](double v2) { const double x = v2 / 2; return x * x / 2 - 2 * x + 1; };
  auto D = [](double vx, double vy) { return vx * vy; };
  auto S = [](double vx, double vy) { return ((vx * vx + vy * vy) / 2 - 2) * vx; };
  CollisionIntegrals c;
  for (std::size_t a = 0; a < G.x.size(); ++a)
    for (std::size_t b = 0; b < beta.x.size(); ++b)
      for (std::size_t i = 0; i < g.x.size(); ++i)
        for (std::size_t j = 0; j < phi.x.size(); ++j) {
          const double Gx = G.x[a] * std::cos(beta.x[b]), Gy = G.x[a] * std::sin(beta.x[b]);
          const double gr = g.x[i], gx = gr * std::cos(phi.x[j]), gy = gr * std::sin(phi.x[j]);
          // fM(v1) fM(v2) dv1 dv2 = exp(-G^2 - g^2/4) / (4 pi^2) G dG dbeta g dg dphi
          const double w0 = G.w[a] * beta.w[b] * g.w[i] * phi.w[j] * G.x[a] * gr *
                            std::exp(-G.x[a] * G.x[a] - gr * gr / 4) / (4 * pi * pi);
          const double v1x = Gx + gx / 2, v1y = Gy + gy / 2, v2x = Gx - gx / 2, v2y = Gy - gy / 2;
          const double v1s = v1x * v1x + v1y * v1y, v2s = v2x * v2x + v2y * v2y;
          const double s21 = S2(v1s), s22 = S2(v2s);
          const double D1 = D(v1x, v1y), D2 = D(v2x, v2y), S1 = S(v1x, v1y), Sb = S(v2x, v2y);
          for (std::size_t k = 0; k < theta.x.size(); ++k) {
            const double angle = phi.x[j] + theta.x[k];
            const double sx = std::cos(angle), sy = std::sin(angle);
            const double gs = gr * std::cos(theta.x[k]);  // g . s > 0
            const double w = w0 * theta.w[k] * gs;
            const double kick = 0.5 * (1 + alpha) * gs;
            const double p1x = v1x - kick * sx, p1y = v1y - kick * sy;
            const double p1s = p1x * p1x + p1y * p1y;
            const double dv2 = p1s - v1s, dv4 = p1s * p1s - v1s * v1s;
            const double dD = D(p1x, p1y) - D1, dS = S(p1x, p1y) - S1;
            c.M2_0 += w * dv2;
            c.M2_1 += w * (s21 + s22) * dv2;
            c.M4_0 += w * dv4;
            c.M4_1 += w * (s21 + s22) * dv4;
            c.eta_0 += w * (D1 + D2) * dD;
            c.eta_1 += w * (s21 * D2 + D1 * s22) * dD;
            c.kappa_0 += w * (S1 + Sb) * dS;
            c.kappa_1 += w * (s21 * Sb + S1 * s22) * dS;
          }
        }
  return c;
}

// Quadrature error is far below this; the formulas are exact within the approximation.
constexpr double kTolerance = 1e-9;

class CoefficientsQuadrature : public ::testing::TestWithParam<double> {};

TEST_P(CoefficientsQuadrature, MatchCollisionIntegrals) {
  const double alpha = GetParam();
  const auto c = collision_integrals(alpha);
  const auto f = zerog::transport_coefficients(alpha);
  const double nu0 = 2 * std::sqrt(pi);
  // Fourth-moment balance of the cooling state, linear in a2: M4 = (d+2) v_th^2 (1+a2) M2.
  const double a2 = (c.M4_0 - 8 * c.M2_0) / (8 * (c.M2_0 + c.M2_1) - c.M4_1);
  EXPECT_NEAR(f.a2, a2, kTolerance);
  const double zeta = -(c.M2_0 + f.a2 * c.M2_1) / 2;  // n <v^2> = d T / m = 2
  EXPECT_NEAR(f.zeta, zeta / nu0, kTolerance);
  const double nu_eta = -(c.eta_0 + f.a2 * c.eta_1) / 1.0;        // int D^2 fM = 1
  EXPECT_NEAR(f.nu_eta, nu_eta / nu0, kTolerance);
  const double nu_kappa = -(c.kappa_0 + f.a2 * c.kappa_1) / 2.0;  // int S^2 fM = 2
  EXPECT_NEAR(f.nu_kappa, nu_kappa / nu0, kTolerance);
}

INSTANTIATE_TEST_SUITE_P(Alphas, CoefficientsQuadrature, ::testing::Values(1.0, 0.9, 0.6, 0.3));

TEST(Coefficients, ElasticLimitIsExact) {
  const auto c = zerog::transport_coefficients(1.0);
  EXPECT_EQ(c.a2, 0.0);
  EXPECT_EQ(c.zeta, 0.0);
  EXPECT_DOUBLE_EQ(c.eta, 1.0);
  EXPECT_DOUBLE_EQ(c.kappa, 1.0);
  EXPECT_EQ(c.mu, 0.0);
  EXPECT_TRUE(c.singularity().empty());
}

TEST(Coefficients, HaffTimesOfThePhysicsReference) {
  // t_H = 2 / zeta, zeta = nu0 zeta* at packing fraction 1e-3 (physics.md sec. 6). The
  // reference values are those of chi = 1: the contact value chi = 1.00156 at this density
  // shortens each by 0.16 %, more than their rounding.
  const double n = 4e-3 / pi;
  for (auto [alpha, t_H] : {std::pair{0.9, 4688.0}, {0.8, 2472.0}, {0.6, 1375.0}}) {
    const double zeta = 2 * std::sqrt(pi) * n * zerog::transport_coefficients(alpha).zeta;
    EXPECT_NEAR(2 / zeta, t_H, 0.5) << "alpha = " << alpha;
  }
}

TEST(Coefficients, KappaMinusMuChangesSignNearTheDocumentedAlpha) {
  // physics.md: kappa* - mu* vanishes near alpha = 0.345 in the standard approximation.
  EXPECT_GT(zerog::transport_coefficients(0.36).kappa_minus_mu, 0.0);
  EXPECT_LT(zerog::transport_coefficients(0.33).kappa_minus_mu, 0.0);
  EXPECT_FALSE(zerog::transport_coefficients(0.33).singularity().empty());
}

TEST(Coefficients, RejectsAlphaOutOfRange) {
  EXPECT_THROW(zerog::transport_coefficients(0.0), zerog::InputError);
  EXPECT_THROW(zerog::transport_coefficients(1.0000001), zerog::InputError);
  EXPECT_THROW(zerog::transport_coefficients(std::nan("")), zerog::InputError);
}

}  // namespace
