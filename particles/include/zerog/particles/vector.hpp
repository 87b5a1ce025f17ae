#pragma once
// Small fixed-dimension vectors. The engine is written against Vector<kDim> and loops over
// axes, so a 3D version changes kDim and the neighbour-cell stencil, not the algebra.
#include <array>
#include <cmath>

namespace zerog::particles {

inline constexpr int kDim = 2;

template <int D>
struct Vector {
  std::array<double, D> c{};

  double& operator[](int a) { return c[a]; }
  double operator[](int a) const { return c[a]; }
  Vector& operator+=(const Vector& o) { for (int a = 0; a < D; ++a) c[a] += o.c[a]; return *this; }
  Vector& operator-=(const Vector& o) { for (int a = 0; a < D; ++a) c[a] -= o.c[a]; return *this; }
  Vector& operator*=(double s) { for (int a = 0; a < D; ++a) c[a] *= s; return *this; }
  friend Vector operator+(Vector x, const Vector& y) { return x += y; }
  friend Vector operator-(Vector x, const Vector& y) { return x -= y; }
  friend Vector operator*(Vector x, double s) { return x *= s; }
  friend Vector operator*(double s, Vector x) { return x *= s; }
  friend double dot(const Vector& x, const Vector& y) {
    double s = 0;
    for (int a = 0; a < D; ++a) s += x.c[a] * y.c[a];
    return s;
  }
  friend double norm2(const Vector& x) { return dot(x, x); }
};

using Vec = Vector<kDim>;

}  // namespace zerog::particles
