#include "zerog/continuum/kinetic/boltzmann_operator.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "zerog/core/errors.hpp"
#include "zerog/core/gauss_legendre.hpp"

namespace zerog::continuum::kinetic_equation {
namespace {
constexpr double kPi = std::numbers::pi;
using Complex = std::complex<double>;
}  // namespace

Moments moments_of(const VelocityGrid& grid, const std::vector<double>& f) {
  double m0 = 0, mx = 0, my = 0;
  for (int i = 0; i < grid.size(); ++i) m0 += f[i], mx += f[i] * grid.vx(i), my += f[i] * grid.vy(i);
  Moments m;
  m.density = m0 * grid.cell_area();
  m.ux = mx / m0, m.uy = my / m0;
  double c2 = 0, c4 = 0;
  for (int i = 0; i < grid.size(); ++i) {
    const double cx = grid.vx(i) - m.ux, cy = grid.vy(i) - m.uy, s = cx * cx + cy * cy;
    c2 += f[i] * s, c4 += f[i] * s * s;
  }
  m.temperature = c2 / (2 * m0);
  // a2 = <c^4> / <c^4>_Maxwellian - 1, <c^4>_Maxwellian = 8 T^2 in two dimensions.
  m.a2 = (c4 / m0) / (8 * m.temperature * m.temperature) - 1;
  return m;
}

std::vector<double> maxwellian(const VelocityGrid& grid, double n, double ux, double uy, double T) {
  std::vector<double> f(grid.size());
  for (int i = 0; i < grid.size(); ++i) {
    const double cx = grid.vx(i) - ux, cy = grid.vy(i) - uy;
    f[i] = n / (2 * kPi * T) * std::exp(-(cx * cx + cy * cy) / (2 * T));
  }
  return f;
}

BoltzmannOperator::BoltzmannOperator(VelocityGrid grid, double alpha, int angles, int radial)
    : grid_(grid), alpha_(alpha) {
  if (!(alpha > 0 && alpha <= 1))
    throw InputError(fmt::format("physics.alpha = {}: the Boltzmann operator takes 0 < alpha <= 1", alpha));
  if (grid.n < 5 || grid.n % 2 != 1 || !(grid.half_width > 0))
    throw InputError(fmt::format("continuum.velocity_grid = [{0}, {0}] on +-{1}: accepted an odd number of points "
                                 ">= 5 (modes and points symmetric about v = 0) and a positive half width",
                                 grid.n, grid.half_width));
  const int n = grid.n, modes = n * n;
  const double L = grid.half_width;
  cutoff_ = 2 * (2 * L / (3 + std::sqrt(2.0)));
  const double R = cutoff_;
  // The highest phase a R |xi| of the radial integrand, xi up to (1 + c) pi n / (2 L) per axis.
  const double highest_phase = R * 2 * kPi * (n / 2) / L * std::sqrt(2.0);
  if (angles <= 0) angles = n;
  // Gauss-Legendre in phi resolves about a wavelength per point: 8 points beyond one per 2 pi
  // change a2 of the cooling state by less than 1e-5 against twice as many.
  if (radial <= 0) radial = std::max(16, static_cast<int>(std::ceil(highest_phase / (2 * kPi))) + 8);

  const auto xi = [&](int index) { return kPi * (index - n / 2) / L; };
  dft_.resize(n, n);
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < n; ++i) dft_(k, i) = std::polar(1.0, -xi(k) * grid.coordinate(i));

  // a = |g.n| = R sin(phi) on [0, pi/2]: the half chord sqrt(R^2 - a^2) = R cos(phi) is smooth.
  const Rule rule = gauss_legendre(radial, 0, kPi / 2);
  const double c = 0.5 * (1 + alpha);
  const int points = angles * radial;
  Eigen::MatrixXcd A(modes, points), E(points, modes);
  for (int j = 0; j < angles; ++j) {
    const double theta = 2 * kPi * j / angles, nx = std::cos(theta), ny = std::sin(theta);
    for (int q = 0; q < radial; ++q) {
      const double a = R * std::sin(rule.x[q]), half_chord = R * std::cos(rule.x[q]);
      const double weight = (2 * kPi / angles) * rule.w[q] * a * half_chord;  // a da over the chord
      const int column = j * radial + q;
      for (int m = 0; m < modes; ++m) {
        const double px = xi(m / n), py = xi(m % n);
        const double pn = px * nx + py * ny, pt = -px * ny + py * nx;
        // The chord's integral of e^{-i b p_t}: 2 sin(h p_t) / p_t.
        const double chord = std::abs(pt * half_chord) < 1e-8 ? 2 * half_chord : 2 * std::sin(half_chord * pt) / pt;
        A(m, column) = weight * chord * std::polar(1.0, -a * pn);
      }
      for (int k = 0; k < modes; ++k) {
        const double qn = xi(k / n) * nx + xi(k % n) * ny;
        E(column, k) = std::polar(1.0, c * a * qn) - 1.0;
      }
    }
  }
  kernel_ = A * E;

  const int m = 2 * n;
  padded_dft_.resize(m, n);
  for (int k = 0; k < m; ++k)
    for (int i = 0; i < n; ++i) padded_dft_(k, i) = std::polar(1.0, -2 * kPi * k * i / m);
  Eigen::MatrixXd cubed(m, m), distance(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const double dx = (i < n ? i : i - m) * grid.spacing(), dy = (j < n ? j : j - m) * grid.spacing();
      distance(i, j) = std::hypot(dx, dy);
      cubed(i, j) = std::pow(distance(i, j), 3);
    }
  Eigen::MatrixXcd full_dft(m, m);
  for (int k = 0; k < m; ++k)
    for (int i = 0; i < m; ++i) full_dft(k, i) = std::polar(1.0, -2 * kPi * k * i / m);
  cubed_distance_hat_ = (full_dft * cubed * full_dft.transpose()).real();
  distance_hat_ = (full_dft * distance * full_dft.transpose()).real();
  kernel_.col((n / 2) * n + n / 2).setZero();  // the mass mode: B(m, 0) = 0 exactly
}

namespace {
/// The grid's values as an n x n matrix, row i the points of vx index i.
Eigen::MatrixXd as_matrix(const std::vector<double>& f, int n) {
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(f.data(), n, n);
}
}  // namespace

Eigen::MatrixXcd BoltzmannOperator::forward(const std::vector<double>& f) const {
  const int n = grid_.n;
  return dft_ * as_matrix(f, n) * dft_.transpose() / static_cast<double>(n * n);
}

std::vector<double> BoltzmannOperator::backward(const Eigen::MatrixXcd& modes) const {
  const int n = grid_.n;
  const Eigen::MatrixXcd values = dft_.adjoint() * modes * dft_.conjugate();
  std::vector<double> f(grid_.size());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) f[i * n + j] = values(i, j).real();
  return f;
}

std::vector<double> BoltzmannOperator::spectral(const std::vector<double>& f) const {
  const int n = grid_.n, half = n / 2;
  const Eigen::MatrixXcd fhat = forward(f);
  Eigen::MatrixXcd qhat = Eigen::MatrixXcd::Zero(n, n);
  // Q_k = sum_m f_{k-m} f_m B(m, k) over the modes m with k - m on the grid.
  for (int k1 = 0; k1 < n; ++k1)
    for (int k2 = 0; k2 < n; ++k2) {
      const int k = k1 * n + k2;
      Complex sum = 0;
      for (int m1 = std::max(0, k1 + half - (n - 1)); m1 <= std::min(n - 1, k1 + half); ++m1) {
        const int l1 = k1 - m1 + half;
        for (int m2 = std::max(0, k2 + half - (n - 1)); m2 <= std::min(n - 1, k2 + half); ++m2)
          sum += fhat(l1, k2 - m2 + half) * fhat(m1, m2) * kernel_(m1 * n + m2, k);
      }
      qhat(k1, k2) = sum;
    }
  return backward(qhat);
}

std::vector<double> BoltzmannOperator::dilated(const std::vector<double>& f, double s) const {
  if (!(s > 0 && s <= 1)) throw InputError(fmt::format("dilation s = {}: accepted 0 < s <= 1", s));
  const int n = grid_.n;
  // f(x, y) = sum_k F_k e^{i xi_k1 x} e^{i xi_k2 y} on the tensor grid x = s v_i, y = s v_j.
  Eigen::MatrixXcd at(n, n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k)
      at(i, k) = std::polar(1.0, kPi * (k - n / 2) / grid_.half_width * s * grid_.coordinate(i));
  const Eigen::MatrixXcd values = at * forward(f) * at.transpose();
  std::vector<double> g(grid_.size());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) g[i * n + j] = s * s * values(i, j).real();
  return g;
}

Eigen::MatrixXcd BoltzmannOperator::padded_transform(const std::vector<double>& f) const {
  return padded_dft_ * as_matrix(f, grid_.n) * padded_dft_.transpose();
}

double BoltzmannOperator::pair_sum(const Eigen::MatrixXcd& F, const Eigen::MatrixXd& kernel_hat) const {
  // sum_v sum_w f(v) f(w) K(v - w) = (1 / (2n)^2) sum_k |F_k|^2 K_k (Parseval, F the padded DFT).
  const int n = grid_.n;
  const double dA = grid_.cell_area();
  return (F.cwiseAbs2().array() * kernel_hat.array()).sum() / (4.0 * n * n) * dA * dA;
}

std::vector<double> BoltzmannOperator::loss_frequency_of(const Eigen::MatrixXcd& F) const {
  // The convolution f * 2|d| on the padded grid (no wrap), read back on the grid's points.
  const int n = grid_.n;
  const Eigen::MatrixXcd h = padded_dft_.adjoint() * F.cwiseProduct(distance_hat_.cast<Complex>()) *
                             padded_dft_.conjugate() / (4.0 * n * n);
  std::vector<double> nu(grid_.size());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) nu[i * n + j] = 2 * h(i, j).real() * grid_.cell_area();
  return nu;
}

std::vector<double> BoltzmannOperator::loss_frequency(const std::vector<double>& f) const {
  return loss_frequency_of(padded_transform(f));
}

double BoltzmannOperator::energy_rate(const std::vector<double>& f) const {
  return -(1 - alpha_ * alpha_) / 6 * pair_sum(padded_transform(f), cubed_distance_hat_);
}

double BoltzmannOperator::collision_frequency(const std::vector<double>& f) const {
  return 2 * pair_sum(padded_transform(f), distance_hat_) / moments_of(grid_, f).density;
}

BoltzmannOperator::Collisions BoltzmannOperator::collide(const std::vector<double>& f) const {
  const Eigen::MatrixXcd F = padded_transform(f);
  return {conserving(f, spectral(f), -(1 - alpha_ * alpha_) / 6 * pair_sum(F, cubed_distance_hat_)),
          loss_frequency_of(F)};
}

std::vector<double> BoltzmannOperator::operator()(const std::vector<double>& f) const {
  return conserving(f, spectral(f), energy_rate(f));
}

std::vector<double> BoltzmannOperator::conserving(const std::vector<double>& f, std::vector<double> Q,
                                                  double energy_change) const {
  // The correction M(v) sum_a lambda_a psi_a(v), psi = (1, vx, vy, |v|^2 / 2), M the
  // Maxwellian of f's moments, that gives the moments (0, 0, 0, energy_change) on the grid's
  // quadrature: the least-squares change weighted by 1/M, so it stays where f lives (an
  // unweighted one puts its |v|^2 at the grid's corners, where f has nothing to carry it).
  const int size = grid_.size();
  const double dA = grid_.cell_area();
  const Moments m = moments_of(grid_, f);
  const std::vector<double> weight = maxwellian(grid_, m.density, m.ux, m.uy, m.temperature);
  const auto psi = [&](int i, int a) {
    switch (a) {
      case 0: return 1.0;
      case 1: return grid_.vx(i);
      case 2: return grid_.vy(i);
      default: return 0.5 * (grid_.vx(i) * grid_.vx(i) + grid_.vy(i) * grid_.vy(i));
    }
  };
  Eigen::Matrix4d C = Eigen::Matrix4d::Zero();
  Eigen::Vector4d residual(0, 0, 0, energy_change);
  for (int i = 0; i < size; ++i)
    for (int a = 0; a < 4; ++a) {
      residual(a) -= Q[i] * psi(i, a) * dA;
      for (int b = 0; b < 4; ++b) C(a, b) += weight[i] * psi(i, a) * psi(i, b) * dA;
    }
  const Eigen::Vector4d lambda = C.ldlt().solve(residual);
  for (int i = 0; i < size; ++i)
    for (int a = 0; a < 4; ++a) Q[i] += weight[i] * lambda(a) * psi(i, a);
  return Q;
}

}  // namespace zerog::continuum::kinetic_equation
