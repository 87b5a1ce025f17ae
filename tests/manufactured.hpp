#pragma once
// Manufactured solutions for the continuum tests: functions with their gradient and Hessian
// (jets), from which the continuous operators are evaluated exactly at any point.
#include <cmath>
#include <limits>
#include <numbers>
#include <ostream>
#include <string>

namespace zerog::testing {

inline constexpr double pi = std::numbers::pi;

/// A function's value, gradient and Hessian at a point. Derivatives of a Jet (d_x, d_y) keep
/// only value and gradient; their second derivatives are NaN, so misuse shows.
struct Jet {
  double v = 0, x = 0, y = 0, xx = 0, xy = 0, yy = 0;
};
inline Jet operator+(Jet a, Jet b) { return {a.v + b.v, a.x + b.x, a.y + b.y, a.xx + b.xx, a.xy + b.xy, a.yy + b.yy}; }
inline Jet operator-(Jet a, Jet b) { return {a.v - b.v, a.x - b.x, a.y - b.y, a.xx - b.xx, a.xy - b.xy, a.yy - b.yy}; }
inline Jet operator*(double s, Jet a) { return {s * a.v, s * a.x, s * a.y, s * a.xx, s * a.xy, s * a.yy}; }
inline Jet operator*(Jet a, Jet b) {
  return {a.v * b.v,
          a.x * b.v + a.v * b.x,
          a.y * b.v + a.v * b.y,
          a.xx * b.v + 2 * a.x * b.x + a.v * b.xx,
          a.xy * b.v + a.x * b.y + a.y * b.x + a.v * b.xy,
          a.yy * b.v + 2 * a.y * b.y + a.v * b.yy};
}
/// phi(a) by the chain rule, with phi', phi'' at a.v.
inline Jet chain(Jet a, double f, double f1, double f2) {
  return {f, f1 * a.x, f1 * a.y, f2 * a.x * a.x + f1 * a.xx, f2 * a.x * a.y + f1 * a.xy, f2 * a.y * a.y + f1 * a.yy};
}
inline Jet power(Jet a, double e) {
  return chain(a, std::pow(a.v, e), e * std::pow(a.v, e - 1), e * (e - 1) * std::pow(a.v, e - 2));
}
inline Jet operator/(Jet a, Jet b) { return a * power(b, -1.0); }
inline Jet d_x(Jet a) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {a.x, a.xx, a.xy, nan, nan, nan};
}
inline Jet d_y(Jet a) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {a.y, a.xy, a.yy, nan, nan, nan};
}
inline Jet constant(double c) { return {c, 0, 0, 0, 0, 0}; }

/// A cos(kx x + px) cos(ky y + py) (sin via the phases).
inline Jet wave(double A, double kx, double px, double ky, double py, double x, double y) {
  const double cx = std::cos(kx * x + px), sx = std::sin(kx * x + px), cy = std::cos(ky * y + py),
               sy = std::sin(ky * y + py);
  return {A * cx * cy,           -A * kx * sx * cy,     -A * ky * cx * sy, -A * kx * kx * cx * cy,
          A * kx * ky * sx * sy, -A * ky * ky * cx * cy};
}

/// The manufactured fields on [0, L]^2: u_x vanishes on the x-walls, u_y on the y-walls (the
/// MAC grid holds u_n = 0 exactly), the tangential velocities and every gradient do not.
struct Exact {
  double L = 4;
  bool periodic_x = false, periodic_y = false;
  Jet n(double x, double y) const {
    return constant(1.0) + wave(0.15, kx(), 0.4, ky(), 0.3, x, y) + wave(0.05, 2 * kx(), 1.0, 2 * ky(), 0.1, x, y);
  }
  Jet T(double x, double y) const {
    return constant(0.7) + wave(0.15, (periodic_x ? 1.0 : 0.8) * kx(), 0.5, (periodic_y ? 1.0 : 1.1) * ky(), 0.2, x, y);
  }
  Jet u(double x, double y) const {
    const Jet across = constant(0.6) + wave(1.0, 0, 0, ky(), 0.4, x, y);
    if (periodic_x) return wave(0.05, kx(), 0.2, 0, 0, x, y) * across;
    return wave(0.05, pi / L, -pi / 2, 0, 0, x, y) * across;
  }
  Jet v(double x, double y) const {
    const Jet across = constant(0.5) + wave(1.0, kx(), 0.7, 0, 0, x, y);
    if (periodic_y) return across * wave(0.04, 0, 0, ky(), 0.9, x, y);
    return across * wave(0.04, 0, 0, pi / L, -pi / 2, x, y);
  }
  double kx() const { return (periodic_x ? 2.0 : 1.0) * pi / L; }
  double ky() const { return (periodic_y ? 2.0 : 1.0) * pi / L; }
};

/// One wall set of the manufactured-solution tests: walls.x and walls.y of the case.
struct ManufacturedCase {
  std::string name, walls_x, walls_y;
};
inline void PrintTo(const ManufacturedCase& c, std::ostream* out) { *out << c.name; }
/// Thermal walls with each kind of side, and thermal sidewalls.
inline const ManufacturedCase kManufacturedWalls[] = {{"thermal_and_inelastic", "inelastic", "thermal"},
                                                      {"thermal_and_elastic", "elastic", "thermal"},
                                                      {"thermal_and_periodic", "periodic", "thermal"},
                                                      {"thermal_sidewalls", "thermal", "inelastic"}};

}  // namespace zerog::testing
