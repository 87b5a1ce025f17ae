#pragma once
// The regularised 13-moment equations (R13, model "r13"): Grad's equations of grad13.hpp with
// the gradient closures of the next moments m_ijk and R_ij in the stress and heat-flux
// equations (the hooks *_regularisation), and the wall conditions that carry them: q_n and
// sigma_tn with the R_tt and m_ttt terms, and the two more conditions m_nnn and R_nt of
// kinetic_walls.hpp (namespace r13). Derivation and checks: docs/continuum.md.
#include <cmath>
#include <utility>

#include "grad13.hpp"
#include "zerog/continuum/kinetic_walls.hpp"

namespace zerog::continuum {

template <class S, class Read>
class R13 : public Grad13<S, Read, R13<S, Read>> {
  using Grad = Grad13<S, Read, R13<S, Read>>;
  friend Grad;
  using typename Grad::WallGas, typename Grad::Corner;
  using Grad::p_, Grad::g_, Grad::hx_, Grad::hy_;
  using Grad::wall_face_x, Grad::wall_face_y, Grad::kind, Grad::cell, Grad::forcing, Grad::tangent_step;
  using Grad::Sxx, Grad::Sxy, Grad::Qx, Grad::Qy, Grad::wall_gas, Grad::corner_gas, Grad::corner_faces;

 public:
  using Grad::n, Grad::T, Grad::pressure;
  R13(const FlowProblem& p, const FlowGrid& g, Read read) : Grad(p, g, read) {}

 private:
  // --- the hooks of Grad13 ----------------------------------------------------------------
  /// d_k m_xxk = d_x m_xxx - d_y m_yyy in the sigma_xx equation.
  S stress_xx_regularisation(int i, int j) const {
    return (Mx(i + 1, j) - Mx(i, j)) / hx_ - (My(i, j + 1) - My(i, j)) / hy_;
  }
  /// d_k m_xyk = -d_x m_yyy - d_y m_xxx in the sigma_xy equation.
  S stress_xy_regularisation(int i, int j) const {
    return -(My(i, j) - My(i - 1, j)) / hx_ - (Mx(i, j) - Mx(i, j - 1)) / hy_;
  }
  /// d_k R_xk / 2 in the q_x equation.
  S heat_x_regularisation(int i, int j) const {
    return 0.5 * ((Rxx(i, j) - Rxx(i - 1, j)) / hx_ + (Rxy(i, j + 1) - Rxy(i, j)) / hy_);
  }
  /// d_k R_yk / 2 in the q_y equation, R_yy = -R_xx.
  S heat_y_regularisation(int i, int j) const {
    return 0.5 * ((Rxy(i + 1, j) - Rxy(i, j)) / hx_ - (Rxx(i, j) - Rxx(i, j - 1)) / hy_);
  }
  /// The heat flux into the gas through wall face k, with R_tt.
  S wall_heat_in(int wall, int k) const {
    const WallGas gas = wall_gas(wall, k);
    const S g(forcing(wall, 0, (k + 0.5) * tangent_step(wall)));
    const S R_tt = wall_R_tt(wall, k, gas);
    switch (kind(wall)) {
      case WallKind::thermal:
        return p_.heat_accommodation * kinetic::r13::thermal_wall_heat(gas.T, gas.p, -gas.sigma_nn, R_tt,
                                                                        p_.wall_temperature[wall], p_.k.a2) +
               g;
      case WallKind::inelastic:
        return g - kinetic::r13::inelastic_wall_loss(gas.T, gas.p, gas.sigma_nn, R_tt, p_.alpha_w, p_.k.a2);
      default: return g;
    }
  }
  /// sigma_tn at corner c of a thermal wall, with the m_ttt term.
  S thermal_wall_sigma_tn(int wall, int c) const {
    return thermal_sigma_tn(wall, c, corner_gas(wall, c), wall_m_ttt(wall, c));
  }
  S thermal_sigma_tn(int wall, int c, const Corner& at, const S& m_ttt) const {
    return Grad::thermal_sigma_tn(wall, c, at) + p_.shear_accommodation * kinetic::r13::thermal_wall_shear_m(at.T, m_ttt);
  }

  // --- the next moments by their gradient closures -----------------------------------------
  // Linear in sigma and q, with their products with the gradients of n and T (docs/continuum.md):
  //   m_ijk = -(3 p T / nu_m) d_<i (sigma_jk / p)>,
  //   R_ij  = -(6 n / nu_R) d_<i (T q_j / n)> - (nu_R_sigma / nu_R) T sigma_ij,
  // nu = nu* n sqrt(T) (so that m = -(3 T^(3/2) / nu_m*) d_<i (sigma_jk / p)>, ...); in 2D
  // m_xyy = -m_xxx, m_xxy = -m_yyy, R_yy = -R_xx. The m equation itself gives sigma / n in
  // place of sigma / p, which makes the equations ill-posed about any state with a
  // normal-stress difference. The scalar Delta = <C^4> - 8 n T^2 (1 + a2) is left out: its
  // manufactured solutions do not converge at second order (docs/continuum.md).
  /// Averages at faces and corners differ from the exact values by O(h^2) terms that the
  /// second derivatives of R13 would turn into O(1) ones if the wall values had other ones:
  /// so a wall value continues the interior averages (at h, 2h, 3h from the wall,
  /// quadratically), with the same O(h^2) term.
  static S from_interior(const S& v1, const S& v2, const S& v3) { return 3.0 * v1 - 3.0 * v2 + v3; }
  /// p = n T at corner (i, j): the four cells' mean.
  S corner_pressure(int i, int j) const {
    const bool xwall = wall_face_x(i), ywall = wall_face_y(j);
    if (xwall && ywall) return pressure(i == 0 ? 0 : g_.nx - 1, j == 0 ? 0 : g_.ny - 1);
    auto at = [&](int a, int b) {
      return 0.25 * (pressure(a - 1, b - 1) + pressure(a, b - 1) + pressure(a - 1, b) + pressure(a, b));
    };
    if (ywall) {
      auto v = [&](int d) { return at(i, j == 0 ? d : g_.ny - d); };
      return from_interior(v(1), v(2), v(3));
    }
    if (xwall) {
      auto v = [&](int d) { return at(i == 0 ? d : g_.nx - d, j); };
      return from_interior(v(1), v(2), v(3));
    }
    return at(i, j);
  }
  /// T / n of a cell, and on x-face f of row j / y-face f of column i (the two cells' mean).
  S weight(int i, int j) const { return T(i, j) / n(i, j); }
  S weight_x(int f, int j) const {
    auto at = [&](int a) { return 0.5 * (weight(a - 1, j) + weight(a, j)); };
    if (!wall_face_x(f)) return at(f);
    auto v = [&](int d) { return at(f == 0 ? d : g_.nx - d); };
    return from_interior(v(1), v(2), v(3));
  }
  S weight_y(int i, int f) const {
    auto at = [&](int a) { return 0.5 * (weight(i, a - 1) + weight(i, a)); };
    if (!wall_face_y(f)) return at(f);
    auto v = [&](int d) { return at(f == 0 ? d : g_.ny - d); };
    return from_interior(v(1), v(2), v(3));
  }
  /// m_xxx on x-face f of row j; on a wall its wall condition.
  S Mx(int f, int j) const {
    using std::sqrt;
    if (wall_face_x(f)) return f == 0 ? wall_m_nnn(0, j) : -wall_m_nnn(1, j);
    const S Tf = 0.5 * (T(f - 1, j) + T(f, j));
    const S d_sxx = (Sxx(f, j) / pressure(f, j) - Sxx(f - 1, j) / pressure(f - 1, j)) / hx_;
    const S d_sxy = (Sxy(f, j + 1) / corner_pressure(f, j + 1) - Sxy(f, j) / corner_pressure(f, j)) / hy_;
    return -1.5 * Tf * sqrt(Tf) / p_.k.nu_m * (d_sxx - d_sxy);
  }
  /// m_yyy on y-face f of column i; on a wall its wall condition.
  S My(int i, int f) const {
    using std::sqrt;
    if (wall_face_y(f)) return f == 0 ? wall_m_nnn(2, i) : -wall_m_nnn(3, i);
    const S Tf = 0.5 * (T(i, f - 1) + T(i, f));
    const S d_sxx = (Sxx(i, f) / pressure(i, f) - Sxx(i, f - 1) / pressure(i, f - 1)) / hy_;
    const S d_sxy = (Sxy(i + 1, f) / corner_pressure(i + 1, f) - Sxy(i, f) / corner_pressure(i, f)) / hx_;
    return 1.5 * Tf * sqrt(Tf) / p_.k.nu_m * (d_sxx + d_sxy);
  }
  /// R_xx at the centre of cell (i, j).
  S Rxx(int i, int j) const { return Rxx_gradient_part(i, j) - p_.k.nu_R_sigma / p_.k.nu_R * T(i, j) * Sxx(i, j); }
  /// R_xx's part in the gradients of q, -(3 / (nu_R* sqrt T)) (d_x (T q_x / n) - d_y (T q_y / n)).
  S Rxx_gradient_part(int i, int j) const {
    using std::sqrt;
    const S d_x = (weight_x(i + 1, j) * Qx(i + 1, j) - weight_x(i, j) * Qx(i, j)) / hx_;
    const S d_y = (weight_y(i, j + 1) * Qy(i, j + 1) - weight_y(i, j) * Qy(i, j)) / hy_;
    return -3.0 / (p_.k.nu_R * sqrt(T(i, j))) * (d_x - d_y);
  }
  /// R_xy at corner (i, j); on a wall its wall condition, zero at the box's corners.
  S Rxy(int i, int j) const {
    using std::sqrt;
    const bool xwall = wall_face_x(i), ywall = wall_face_y(j);
    if (xwall && ywall) return S(0.0);
    if (ywall) return j == 0 ? wall_R_nt(2, i) : -wall_R_nt(3, i);
    if (xwall) return i == 0 ? wall_R_nt(0, j) : -wall_R_nt(1, j);
    const S Tc = 0.25 * (T(i - 1, j - 1) + T(i, j - 1) + T(i - 1, j) + T(i, j));
    const S d_x = (weight_y(i, j) * Qy(i, j) - weight_y(i - 1, j) * Qy(i - 1, j)) / hx_;
    const S d_y = (weight_x(i, j) * Qx(i, j) - weight_x(i, j - 1) * Qx(i, j - 1)) / hy_;
    return -3.0 / (p_.k.nu_R * sqrt(Tc)) * (d_x + d_y) -
           p_.k.nu_R_sigma / p_.k.nu_R * Tc * Sxy(i, j);
  }
  /// A quantity of the cell (or its faces) at depth d from wall position k.
  template <class At>
  S at_depth_of(int wall, int k, int d, At at) const {
    const auto [i, j] = cell(wall, k, d);
    return at(i, j);
  }
  /// m_ttt at wall corner c (t along +x or +y): m_yyy on the y-faces of an x-wall's line,
  /// m_xxx on the x-faces of a y-wall's, extrapolated linearly from the faces at 3h/2 and
  /// 5h/2 (the first face's value reads the wall's sigma_tn, which reads m_ttt).
  S wall_m_ttt(int wall, int c) const {
    auto m = [&](int d) {
      return at_depth_of(wall, c, d, [&](int i, int j) { return wall < 2 ? My(i, j) : Mx(i, j); });
    };
    return 2.5 * m(1) - 1.5 * m(2);
  }

  // --- walls ------------------------------------------------------------------------------
  /// R_tt at wall face k: its part in sigma, (nu_R_sigma / nu_R) T sigma_nn, from the wall's
  /// gas, and its gradient part continued to the wall quadratically from the cells at depth
  /// 1, 2, 3 (centres at 3h/2, 5h/2, 7h/2). The first cell's own gradient part reads the wall's
  /// heat flux, which reads R_tt; without the gradient part R13 conducts heat into a 1D
  /// layer as if R_tt vanished at the wall, which makes it hotter than Grad13
  /// (docs/continuum.md). t is +x at a y-wall (R_tt = R_xx) and +y at an x-wall (R_tt = -R_xx).
  S wall_R_tt(int wall, int k, const WallGas& gas) const {
    auto part = [&](int d) { return at_depth_of(wall, k, d, [&](int i, int j) { return Rxx_gradient_part(i, j); }); };
    const S gradient_xx = (35.0 * part(1) - 42.0 * part(2) + 15.0 * part(3)) / 8.0;
    return p_.k.nu_R_sigma / p_.k.nu_R * gas.T * gas.sigma_nn + (wall < 2 ? -gradient_xx : gradient_xx);
  }
  /// m_nnn (n into the gas) at wall face k.
  S wall_m_nnn(int wall, int k) const {
    const S g(forcing(wall, 2, (k + 0.5) * tangent_step(wall)));
    switch (kind(wall)) {
      case WallKind::thermal: {
        const WallGas gas = wall_gas(wall, k);
        return kinetic::r13::thermal_wall_m_nnn(gas.T, gas.p, -gas.sigma_nn, wall_R_tt(wall, k, gas), p_.wall_temperature[wall],
                                                p_.k.a2) + g;
      }
      case WallKind::inelastic: return 0.5 * wall_heat_in(wall, k) + g;  // exact: <C_n C_t^2> = 0
      default: return g;
    }
  }
  /// R_nt (t along +x or +y) at wall corner c.
  S wall_R_nt(int wall, int c) const {
    const double g = forcing(wall, 3, c * tangent_step(wall));
    if (kind(wall) == WallKind::elastic) return S(g);
    const Corner at = corner_gas(wall, c);
    const S m_ttt = wall_m_ttt(wall, c);
    const auto [a, b] = corner_faces(wall, c);
    const S q_n = 0.5 * (wall_heat_in(wall, a) + wall_heat_in(wall, b));
    const S m_nnn = 0.5 * (wall_m_nnn(wall, a) + wall_m_nnn(wall, b));
    if (kind(wall) == WallKind::inelastic)
      return kinetic::r13::inelastic_wall_R_nt(at.T, at.p, at.u_t, at.q_t, m_ttt, p_.alpha_w, q_n, m_nnn) + g;
    const S sigma_nt = thermal_sigma_tn(wall, c, at, m_ttt);
    return kinetic::r13::thermal_wall_R_nt(at.T, at.p, at.u_t, at.q_t, m_ttt, sigma_nt, q_n, m_nnn) + g;
  }
};

}  // namespace zerog::continuum
