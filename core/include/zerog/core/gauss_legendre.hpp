#pragma once
// Gauss-Legendre quadrature: the kinetic operator's radial integrals and the tests' independent ones.
#include <cmath>
#include <numbers>
#include <vector>

namespace zerog {

/// Nodes x and weights w of a rule.
struct Rule {
  std::vector<double> x, w;
};

/// The n-point Gauss-Legendre rule on [a, b] (Newton on the Legendre recurrence).
inline Rule gauss_legendre(int n, double a, double b) {
  Rule r;
  for (int i = 0; i < n; ++i) {
    double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5)), dp = 0;
    for (int iter = 0; iter < 100; ++iter) {
      double p0 = 1, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1, p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    r.x.push_back(0.5 * (a + b) + 0.5 * (b - a) * x);
    r.w.push_back((b - a) / ((1 - x * x) * dp * dp));
  }
  return r;
}

}  // namespace zerog
