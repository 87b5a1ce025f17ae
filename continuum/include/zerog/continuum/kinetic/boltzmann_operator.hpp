#pragma once
// The inelastic Boltzmann collision operator of smooth hard disks (diameter sigma = 1, mass
// 1) on a uniform velocity grid, by the Fourier-Galerkin spectral method with the
// conservative correction: the reference operator of the kinetic solver (docs/continuum.md,
// "The kinetic equation"). Its weak form is
//   int Q(f,f) phi dv = int int f(v) f(w) int_{S^1} (g.n)_+ [phi(v') - phi(v)] dn dv dw,
//   v' = v - (1 + alpha)/2 (g.n) n, g = v - w,
// with f periodised on [-L_v, L_v]^2 and |g| cut at R; with phi = exp(-i xi_k . v) the
// Fourier modes of Q are
//   Q_k = sum_{l+m=k} f_l f_m B(m, k),
//   B(m, k) = int_{|g|<R} int_{S^1} (g.n)_+ e^{-i xi_m.g} [e^{i (1+alpha)/2 (g.n)(xi_k.n)} - 1],
// whose kernel separates over the quadrature points of n and |g.n| into a matrix product (the
// separation of Mouhot & Pareschi's fast method, used here to build B once). Mass is
// conserved exactly (B(m, 0) = 0); momentum and energy spectrally, and to round-off after
// the correction, which sets the grid's energy change to the exact loss of the grid's f,
// -(1 - alpha^2)/6 sum sum f(v) f(w) |v - w|^3 dv^2 dw^2.
#include <complex>
#include <vector>

#include <Eigen/Dense>

namespace zerog::continuum::kinetic_equation {

/// A uniform periodic velocity grid of n x n points (n odd) on [-L, L)^2, L = half_width;
/// point (i, j) at v = (-L + (i + 1/2) dv, -L + (j + 1/2) dv), stored i-major (index
/// i * n + j). With n odd the points include v = 0, are symmetric under v -> -v in each
/// component, and so are the Fourier modes kept (-(n-1)/2 .. (n-1)/2): the operator commutes
/// with the reflections, as a slab's mirror symmetry needs.
struct VelocityGrid {
  int n = 33;
  double half_width = 8.0;
  double spacing() const { return 2 * half_width / n; }
  double cell_area() const { return spacing() * spacing(); }
  int size() const { return n * n; }
  double coordinate(int i) const { return (i + 0.5 - 0.5 * n) * spacing(); }
  double vx(int index) const { return coordinate(index / n); }
  double vy(int index) const { return coordinate(index % n); }
};

/// The density, velocity, temperature (per degree of freedom) and fourth cumulant a2 of a
/// distribution on the grid, by the grid's quadrature.
struct Moments {
  double density = 0, ux = 0, uy = 0, temperature = 0, a2 = 0;
};
Moments moments_of(const VelocityGrid& grid, const std::vector<double>& f);

/// The Maxwellian of density n, velocity (ux, uy) and temperature T at the grid points.
std::vector<double> maxwellian(const VelocityGrid& grid, double n, double ux, double uy, double T);

class BoltzmannOperator {
 public:
  /// Builds the kernel for restitution 0 < alpha <= 1; `angles` points on the circle of n
  /// and `radial` Gauss points of |g.n| (0 chooses them from the grid, enough to resolve the
  /// highest mode). The relative speed is cut at R = 2 S with the support S =
  /// 2 L_v / (3 + sqrt 2) that keeps the periodised operator free of aliasing.
  BoltzmannOperator(VelocityGrid grid, double alpha, int angles = 0, int radial = 0);

  const VelocityGrid& grid() const { return grid_; }
  double alpha() const { return alpha_; }
  double cutoff() const { return cutoff_; }

  /// Q(f, f) at the grid points, spectral only (no correction).
  std::vector<double> spectral(const std::vector<double>& f) const;
  /// Q(f, f) with the conservative correction: the least-squares change of the spectral Q
  /// (weighted by f's Maxwellian) that conserves mass and momentum and loses energy_rate(f)
  /// exactly.
  std::vector<double> operator()(const std::vector<double>& f) const;
  /// The exact energy change a unit volume of the grid's f has by its collisions,
  /// -(1 - alpha^2)/6 sum_v sum_w f(v) f(w) |v - w|^3 (cell area)^2.
  double energy_rate(const std::vector<double>& f) const;
  /// The collision frequency of a disk, (1/n) sum_v sum_w f(v) f(w) 2 |v - w| (cell area)^2
  /// (the 2D kernel's int (g.n)_+ dn = 2 |g|), n the grid's density.
  double collision_frequency(const std::vector<double>& f) const;
  /// The loss frequency at each grid point, nu(v) = sum_w f(w) 2 |v - w| (cell area): the
  /// loss term of Q is -nu(v) f(v).
  std::vector<double> loss_frequency(const std::vector<double>& f) const;
  /// Q(f, f) corrected and nu(v) together, f's padded transform taken once (the slab's step).
  struct Collisions {
    std::vector<double> rate, loss_frequency;
  };
  Collisions collide(const std::vector<double>& f) const;
  /// s^2 f(s v) at the grid points from the grid's Fourier series (0 < s <= 1: the points s v
  /// stay on the grid's span): the same density at the temperature T / s^2.
  std::vector<double> dilated(const std::vector<double>& f, double s) const;

 private:
  using Complex = std::complex<double>;
  /// The 2D discrete Fourier transform on the grid: f_k = (1/n^2) sum_v f(v) e^{-i xi_k.v}
  /// (modes k = -(n-1)/2 .. (n-1)/2 in each direction, stored at k + (n-1)/2) and its inverse.
  Eigen::MatrixXcd forward(const std::vector<double>& f) const;
  std::vector<double> backward(const Eigen::MatrixXcd& modes) const;

  VelocityGrid grid_;
  double alpha_ = 1, cutoff_ = 0;
  Eigen::MatrixXcd dft_;     ///< n x n: row k, column i: e^{-i xi_k v_i}
  Eigen::MatrixXcd kernel_;  ///< n^2 x n^2: B(m, k), m and k mode indices
  /// The pairs' sum of energy_rate as a correlation: the DFT on the 2n x 2n grid that holds
  /// every difference v - w without wrapping (2n x n: e^{-2 pi i k i / 2n}), and there the
  /// DFTs of |d|^3 and |d|, real as both are even.
  Eigen::MatrixXcd padded_dft_;
  Eigen::MatrixXd cubed_distance_hat_, distance_hat_;
  /// f's DFT on the padded grid, and from it sum_v sum_w f(v) f(w) K(v - w) (cell area)^2
  /// for K given by its padded DFT, and nu(v).
  Eigen::MatrixXcd padded_transform(const std::vector<double>& f) const;
  double pair_sum(const Eigen::MatrixXcd& F, const Eigen::MatrixXd& kernel_hat) const;
  std::vector<double> loss_frequency_of(const Eigen::MatrixXcd& F) const;
  /// The spectral Q of f with the conservative correction to the energy change given.
  std::vector<double> conserving(const std::vector<double>& f, std::vector<double> Q, double energy_change) const;
};

}  // namespace zerog::continuum::kinetic_equation
