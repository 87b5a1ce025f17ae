#include "zerog/continuum/kinetic/slab.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include <fmt/format.h>

#include "zerog/core/errors.hpp"

namespace zerog::continuum::kinetic_equation {
namespace {
constexpr double kPi = std::numbers::pi;

/// The flux a wall at T emits per unit density on the grid, sum over v_y > 0 of v_y M_T dA.
double emitted_flux_per_density(const VelocityGrid& grid, double T) {
  const auto M = maxwellian(grid, 1, 0, 0, T);
  double flux = 0;
  for (int i = 0; i < grid.size(); ++i)
    if (grid.vy(i) > 0) flux += grid.vy(i) * M[i];
  return flux * grid.cell_area();
}
}  // namespace

SlabSolution solve_slab(const SlabProblem& p, const std::function<void(int, double)>& progress) {
  if (!(p.L_over_lambda > 0) || p.cells < 2 || !(p.T_bottom > 0) || !(p.T_top > 0))
    throw InputError(fmt::format("kinetic slab: L_over_lambda = {}, cells = {}, T_bottom = {}, T_top = {}: accepted "
                                 "positive lengths and temperatures and at least 2 cells",
                                 p.L_over_lambda, p.cells, p.T_bottom, p.T_top));
  const VelocityGrid& grid = p.grid;
  const BoltzmannOperator Q(grid, p.alpha);
  // Units: sigma = 1 and the mean density n0 = 1 / (2 sqrt(pi)), so that lambda = 1.
  const double n0 = 1 / (2 * std::sqrt(kPi)), L = p.L_over_lambda, dy = L / p.cells;
  const int V = grid.size(), C = p.cells;
  const double dA = grid.cell_area();
  const auto Mb = maxwellian(grid, 1, 0, 0, p.T_bottom), Mt = maxwellian(grid, 1, 0, 0, p.T_top);
  const double emitted_bottom = emitted_flux_per_density(grid, p.T_bottom);
  const double emitted_top = emitted_flux_per_density(grid, p.T_top);

  SlabSolution s;
  const double T_start = 0.5 * (p.T_bottom + p.T_top);
  s.f.assign(C, maxwellian(grid, n0, 0, 0, T_start));
  double n_top = n0;  // the top wall's emitted density, from the flux that last reached it
  double energy_in = 0;  // the walls' net energy flux into the gas in the last sweep
  std::vector<double> previous_T(C, T_start);
  std::vector<std::vector<double>> source(C), nu(C);
  for (int it = 1; it <= p.max_iterations; ++it) {
    for (int c = 0; c < C; ++c) {
      auto collisions = Q.collide(s.f[c]);
      source[c] = std::move(collisions.rate);
      nu[c] = std::move(collisions.loss_frequency);
      for (int v = 0; v < V; ++v) source[c][v] += nu[c][v] * s.f[c][v];
    }
    // One cell along a characteristic: the exact solution of |v_y| df/ds = S - nu f over the
    // cell's length, returning the outgoing value and leaving the cell average in `average`.
    const auto cross = [&](double in, double S, double frequency, double speed, double& average) {
      const double tau = frequency * dy / speed, equilibrium = S / frequency;
      const double decay = std::exp(-tau), kept = tau > 1e-8 ? -std::expm1(-tau) / tau : 1 - 0.5 * tau;
      average = equilibrium + (in - equilibrium) * kept;
      return equilibrium + (in - equilibrium) * decay;
    };
    // Downward (v_y < 0) from the top wall's emission; what reaches y = 0 sets the bottom's.
    double incident_bottom = 0, incident_top = 0;
    energy_in = 0;
    for (int v = 0; v < V; ++v) {
      const double vy = grid.vy(v), e = 0.5 * (grid.vx(v) * grid.vx(v) + vy * vy);
      if (vy < 0) {
        double value = n_top * Mt[v];
        energy_in += -vy * e * value * dA;
        for (int c = C - 1; c >= 0; --c) value = cross(value, source[c][v], nu[c][v], -vy, s.f[c][v]);
        incident_bottom += -vy * value * dA;
        energy_in -= -vy * e * value * dA;
      } else if (vy == 0) {
        for (int c = 0; c < C; ++c) s.f[c][v] = source[c][v] / nu[c][v];
      }
    }
    const double n_bottom = incident_bottom / emitted_bottom;
    for (int v = 0; v < V; ++v) {
      const double vy = grid.vy(v);
      if (vy <= 0) continue;
      const double e = 0.5 * (grid.vx(v) * grid.vx(v) + vy * vy);
      double value = n_bottom * Mb[v];
      energy_in += vy * e * value * dA;
      for (int c = 0; c < C; ++c) value = cross(value, source[c][v], nu[c][v], vy, s.f[c][v]);
      incident_top += vy * value * dA;
      energy_in -= vy * e * value * dA;
    }
    s.wall_mass_flux = (n_top * emitted_top - incident_top) / (n_bottom * emitted_bottom);
    n_top = incident_top / emitted_top;
    // The walls keep the number of disks only at the steady state: hold it meanwhile.
    double total = 0;
    for (const auto& fc : s.f)
      for (double x : fc) total += x;
    const double scale = n0 * C / (total * dA);
    for (auto& fc : s.f)
      for (double& x : fc) x *= scale;
    n_top *= scale;

    double change = 0;
    for (int c = 0; c < C; ++c) {
      const double T = moments_of(grid, s.f[c]).temperature;
      // A NaN must end the iteration, not pass for no change (std::max drops it).
      change = std::isfinite(T) ? std::max(change, std::abs(T - previous_T[c]) / p.T_bottom)
                                : std::numeric_limits<double>::quiet_NaN();
      if (!std::isfinite(change)) break;
      previous_T[c] = T;
    }
    s.changes.push_back(change);
    s.iterations = it;
    if (progress) progress(it, change);
    if (!std::isfinite(change)) break;
    if (change < p.tolerance) {
      s.converged = true;
      break;
    }
  }

  // Profiles, and the energy balance: the walls' net energy flux into the gas (the emitted
  // minus the incident |v_y| |v|^2 / 2 of the last sweep) against the collisions' loss summed
  // over the cells. The cells' balances telescope (each cell's exact solution keeps
  // |v_y| (f_out - f_in) = (S - nu f_average) dy, and the corrected Q loses energy_rate), so
  // the two agree once the iteration has converged.
  double loss = 0;
  for (int c = 0; c < C; ++c) {
    const Moments m = moments_of(grid, s.f[c]);
    double pxx = 0, pyy = 0, q = 0;
    for (int v = 0; v < V; ++v) {
      const double cx = grid.vx(v) - m.ux, cy = grid.vy(v) - m.uy;
      pxx += cx * cx * s.f[c][v], pyy += cy * cy * s.f[c][v], q += 0.5 * (cx * cx + cy * cy) * cy * s.f[c][v];
    }
    s.y.push_back((c + 0.5) * dy);
    s.n.push_back(m.density / n0);
    s.T.push_back(m.temperature);
    s.Pxx.push_back(pxx * dA), s.Pyy.push_back(pyy * dA), s.qy.push_back(q * dA);
    loss += -Q.energy_rate(s.f[c]) * dy;
  }
  s.energy_balance = (energy_in - loss) / loss;
  return s;
}

}  // namespace zerog::continuum::kinetic_equation
