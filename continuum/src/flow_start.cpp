// The starts of the steady-flow solver (flow.cpp): the hydrostatic state as flow unknowns,
// a Navier-Stokes state as 13-moment unknowns (flow_problem.hpp), and an earlier flow.h5
// interpolated onto a grid's unknowns through the model's table (flow.hpp: --start).
#include <algorithm>
#include <filesystem>

#include <fmt/format.h>

#include "models.hpp"
#include "zerog/continuum/base_state.hpp"
#include "zerog/continuum/flow.hpp"
#include "zerog/continuum/flow_problem.hpp"
#include "zerog/core/errors.hpp"

namespace zerog::continuum {

std::vector<double> grad13_from_navier_stokes(const FlowProblem& grad13, const FlowGrid& grid,
                                              const std::vector<double>& navier_stokes) {
  FlowProblem ns = grad13;
  ns.model = FlowModel::navier_stokes;
  const FlowGrid ns_grid = grid.with(navier_stokes_unknowns);
  auto read = [&](std::size_t index) { return navier_stokes[index]; };
  const NavierStokes<double, decltype(read)> eq(ns, ns_grid, read);
  const int sigma_xx = grid.field("sigma_xx"), sigma_xy = grid.field("sigma_xy"), q_x = grid.field("q_x"),
            q_y = grid.field("q_y");
  std::vector<double> q(grid.size(), 0.0);
  for (int j = 0; j < grid.ny; ++j)
    for (int i = 0; i < grid.nx; ++i) {
      for (int field = 0; field < ns_grid.fields; ++field)
        q[grid.index(grid.field(ns_grid.unknowns[field].name), i, j)] = navier_stokes[ns_grid.index(field, i, j)];
      q[grid.index(sigma_xx, i, j)] = eq.stress_xx(i, j);
      q[grid.index(sigma_xy, i, j)] = eq.stress_xy(i, j);
      q[grid.index(q_x, i, j)] = eq.heat_flux_x(i, j);
      q[grid.index(q_y, i, j)] = eq.heat_flux_y(i, j);
    }
  return q;
}

std::vector<double> flow_base_state(const FlowProblem& p, const Case& c, const FlowGrid& g) {
  check_flow_grid(p, g);
  if (p.info().starts_from_navier_stokes) {
    FlowProblem ns = p;
    ns.model = FlowModel::navier_stokes;
    return grad13_from_navier_stokes(p, g, flow_base_state(ns, c, g.with(navier_stokes_unknowns)));
  }
  const int density = g.field("n"), temperature = g.field("T");
  std::vector<double> q(g.size(), 0.0);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) q[g.index(density, i, j)] = q[g.index(temperature, i, j)] = 1.0;
  if (!p.driven()) return q;
  // The hydrostatic state: fixed walls, no gravity (the start of the steady-flow continuation).
  Case hydrostatic = c;
  hydrostatic.continuum.walls = ContinuumWalls::fixed;
  hydrostatic.continuum.model = "navier-stokes";
  hydrostatic.physics.gravity = 0.0;
  const auto base = solve_base_state(BaseStateProblem::from_case(hydrostatic), g.nx, g.ny);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double T = base.T[static_cast<std::size_t>(j) * g.nx + i];
      q[g.index(density, i, j)] = base.P / T;
      q[g.index(temperature, i, j)] = T;
    }
  return q;
}

std::vector<double> flow_start_from(const FlowGrid& g, const FieldSet& earlier, const std::string& source) {
  const FieldGrid& e = earlier.grid;
  auto field = [&](const char* name) -> const std::vector<double>& {
    const Field* f = earlier.find(name);
    if (!f || f->value.size() != e.cells() || e.nx < 2 || e.ny < 2)
      throw InputError(fmt::format("{}: no field \"{}\" on a grid of at least 2 x 2 cells (a flow.h5 of zerog flow "
                                   "is accepted)",
                                   source, name));
    return f->value;
  };
  const auto& n = field("n");
  // Every field a start reads must be there, whether this grid's unknowns use it or not (the
  // file is a flow.h5 of zerog flow).
  for (const char* name : {"u_x", "u_y", "T", "P_xx", "P_xy", "P_yy", "q_x", "q_y"}) field(name);
  double n_mean = 0;
  for (double v : n) n_mean += v / static_cast<double>(n.size());
  if (!(n_mean > 0)) throw InputError(fmt::format("{}: the density is not positive", source));
  // Cell-centred values at fractional position (x, y) of the box.
  auto at = [&](const std::vector<double>& v, double x, double y) {
    const double fx = std::clamp(x * e.nx - 0.5, 0.0, e.nx - 1.0), fy = std::clamp(y * e.ny - 0.5, 0.0, e.ny - 1.0);
    const int i = std::min(static_cast<int>(fx), e.nx - 2), j = std::min(static_cast<int>(fy), e.ny - 2);
    const double a = fx - i, b = fy - j;
    return (1 - a) * (1 - b) * v[e.index(i, j)] + a * (1 - b) * v[e.index(i + 1, j)] +
           (1 - a) * b * v[e.index(i, j + 1)] + a * b * v[e.index(i + 1, j + 1)];
  };
  std::vector<double> q(g.size(), 0.0);
  for (int f = 0; f < g.fields; ++f) {
    const StartSource& from = g.unknowns[f].start;
    const auto& value = field(from.field);
    const std::vector<double>* minus = from.minus ? &field(from.minus) : nullptr;
    // The unknown's place in cell (i, j): its centre, left face, bottom face or bottom-left corner.
    const bool on_x_face = on_x_line(g.unknowns[f].position), on_y_face = on_y_line(g.unknowns[f].position);
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const double x = on_x_face ? double(i) / g.nx : (i + 0.5) / g.nx;
        const double y = on_y_face ? double(j) / g.ny : (j + 0.5) / g.ny;
        double v = at(value, x, y);
        if (minus) v -= at(*minus, x, y);
        v *= from.factor;
        if (from.per_mean_density) v /= n_mean;
        q[g.index(f, i, j)] = v;
      }
  }
  return q;
}

std::vector<double> flow_start_from_folder(const FlowGrid& g, const std::string& dir) {
  const auto file = std::filesystem::path(dir) / "flow.h5";
  if (!std::filesystem::is_regular_file(file))
    throw InputError(fmt::format("--start {}: no flow.h5 there; accepted: the output folder of zerog flow", dir));
  return flow_start_from(g, read_field_file(file), "--start " + file.string());
}

}  // namespace zerog::continuum
