#include "zerog/continuum/stability.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <petscmat.h>
#include <slepceps.h>

#include "flow_operator.hpp"
#include "zerog/continuum/petsc_environment.hpp"
#include "zerog/core/errors.hpp"

namespace zerog::continuum {
namespace {

void check(PetscErrorCode code, const char* what) { check_petsc(code, what); }

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += a[k] * b[k];
  return s;
}

std::string sector(const FlowOperator& op, const std::vector<double>& xr, const std::vector<double>& xi) {
  const double norm = dot(xr, xr) + dot(xi, xi);
  std::string name;
  for (int axis : {0, 1}) {
    const double parity = (dot(xr, op.reflect(xr, axis)) + dot(xi, op.reflect(xi, axis))) / norm;
    if (std::abs(std::abs(parity) - 1.0) > 1e-3) return "mixed";
    name += fmt::format("{}{}-{}", axis == 0 ? "" : " ", parity > 0 ? "even" : "odd", axis == 0 ? "x" : "y");
  }
  return name;
}

// The centred fields of a mode (Mode::real), in the order of navier_stokes_unknowns.
constexpr int centred_n = field_of(navier_stokes_unknowns, "n"), centred_u_x = field_of(navier_stokes_unknowns, "u_x"),
              centred_u_y = field_of(navier_stokes_unknowns, "u_y"), centred_T = field_of(navier_stokes_unknowns, "T");

/// n', u'_x, u'_y, T' at cell centres (face velocities averaged).
std::array<std::vector<double>, navier_stokes_unknowns.size()> centred_fields(const FlowGrid& g,
                                                                              const std::vector<double>& q) {
  std::array<std::vector<double>, navier_stokes_unknowns.size()> f;
  for (auto& v : f) v.assign(static_cast<std::size_t>(g.nx) * g.ny, 0.0);
  const int n = g.field("n"), u_x = g.field("u_x"), u_y = g.field("u_y"), T = g.field("T");
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t c = static_cast<std::size_t>(j) * g.nx + i;
      f[centred_n][c] = q[g.index(n, i, j)];
      f[centred_T][c] = q[g.index(T, i, j)];
      const double right = i + 1 < g.nx ? q[g.index(u_x, i + 1, j)] : q[g.index(u_x, 0, j)];
      const double top = j + 1 < g.ny ? q[g.index(u_y, i, j + 1)] : q[g.index(u_y, i, 0)];
      f[centred_u_x][c] = 0.5 * (q[g.index(u_x, i, j)] + right);  // a wall face holds 0
      f[centred_u_y][c] = 0.5 * (q[g.index(u_y, i, j)] + top);
    }
  return f;
}

/// |sum of a field| / (sqrt(cells) ||x||): 1 for a pure uniform change of that field. For
/// the density, round-off for every mode with s != 0 (the mass rows are in flux form, so
/// s sum n' = 0); for a velocity in a fully periodic box, likewise apart from the frame modes.
double field_content(const FlowGrid& g, const std::vector<double>& q, const char* name) {
  double sum = 0;
  for (std::size_t c = static_cast<std::size_t>(g.field(name)); c < q.size(); c += static_cast<std::size_t>(g.fields))
    sum += q[c];
  const double norm = std::sqrt(dot(q, q) * static_cast<double>(g.nx) * g.ny);
  return norm > 0 ? std::abs(sum) / norm : 0.0;
}

}  // namespace

Spectrum solve_stability(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& base, int nev) {
  FlowOperator op(p, g);
  const auto start_time = std::chrono::steady_clock::now();
  // A in 1/tau, so that eigenvalues and the -stab_eps_target option are growth rates in 1/tau.
  Mat A = op.jacobian(base, p.rate_unit);
  Mat B = op.mass_matrix(base);

  EPS eps = nullptr;
  check(EPSCreate(PETSC_COMM_WORLD, &eps), "EPSCreate");
  check(EPSSetOptionsPrefix(eps, "stab_"), "EPSSetOptionsPrefix");
  check(EPSSetOperators(eps, A, B), "EPSSetOperators");
  check(EPSSetProblemType(eps, EPS_GNHEP), "EPSSetProblemType");
  check(EPSSetType(eps, EPSKRYLOVSCHUR), "EPSSetType");
  // A wide Krylov space: where the band of density modes near s = -p / eta clusters, the
  // default (2 nev) restarts for tens of seconds (48^2 small box: 24 s; with 64: 7 s).
  check(EPSSetDimensions(eps, nev, std::max(64, 2 * nev + 16), PETSC_DEFAULT), "EPSSetDimensions");
  check(EPSSetTolerances(eps, 1e-10, 500), "EPSSetTolerances");
  // A small positive target: A itself is singular (the particle-number mode at s = 0).
  const double slowest = p.k.eta * std::pow(std::numbers::pi / std::max(p.Lx, p.Ly), 2);
  check(EPSSetTarget(eps, 1e-2 * slowest * p.rate_unit), "EPSSetTarget");
  check(EPSSetWhichEigenpairs(eps, EPS_TARGET_MAGNITUDE), "EPSSetWhichEigenpairs");
  {
    ST st = nullptr;
    KSP ksp = nullptr;
    check(EPSGetST(eps, &st), "EPSGetST");
    check(STSetType(st, STSINVERT), "STSetType");
    check(STGetKSP(st, &ksp), "STGetKSP");
    use_mumps_lu(ksp);
  }
  check_petsc(EPSSetFromOptions(eps), "EPSSetFromOptions", true);
  check(EPSSolve(eps), "EPSSolve");

  Spectrum spectrum;
  spectrum.unknowns = g.size();
  PetscInt converged = 0, iterations = 0, asked = 0, subspace = 0, projected = 0;
  check(EPSGetConverged(eps, &converged), "EPSGetConverged");
  // Krylov-Schur often converges more pairs than asked for; the nev nearest the target are
  // the ones asked (SLEPc returns them nearest first).
  check(EPSGetDimensions(eps, &asked, &subspace, &projected), "EPSGetDimensions");
  converged = std::min(converged, asked);
  check(EPSGetIterationNumber(eps, &iterations), "EPSGetIterationNumber");
  spectrum.iterations = static_cast<int>(iterations);
  const bool periodic_box = p.walls[0] == WallKind::periodic && p.walls[1] == WallKind::periodic;
  Vec xr = nullptr, xi = nullptr;
  check(MatCreateVecs(A, &xr, nullptr), "MatCreateVecs");
  check(VecDuplicate(xr, &xi), "VecDuplicate");
  for (PetscInt k = 0; k < converged; ++k) {
    PetscScalar kr = 0, ki = 0;
    PetscReal error = 0;
    check(EPSGetEigenpair(eps, k, &kr, &ki, xr, xi), "EPSGetEigenpair");
    check(EPSComputeError(eps, k, EPS_ERROR_RELATIVE, &error), "EPSComputeError");
    const auto real = op.gather(xr);
    const auto imag = ki != 0.0 ? op.gather(xi) : std::vector<double>(real.size(), 0.0);
    Mode mode;
    mode.re = kr, mode.im = ki, mode.residual = error;
    mode.sector = sector(op, real, imag);
    if (std::max(field_content(g, real, "n"), field_content(g, imag, "n")) > 1e-6) mode.conserved = "particle number";
    else if (periodic_box && std::max({field_content(g, real, "u_x"), field_content(g, imag, "u_x"),
                                       field_content(g, real, "u_y"), field_content(g, imag, "u_y")}) > 1e-6)
      mode.conserved = "momentum";
    mode.real = centred_fields(g, real);
    mode.imag = centred_fields(g, imag);
    spectrum.modes.push_back(std::move(mode));
  }
  std::stable_sort(spectrum.modes.begin(), spectrum.modes.end(), [](const Mode& a, const Mode& b) { return a.re > b.re; });
  for (std::size_t k = 0; k < spectrum.modes.size(); ++k)
    if (spectrum.modes[k].conserved.empty()) {
      spectrum.leading = static_cast<int>(k);
      break;
    }
  VecDestroy(&xr), VecDestroy(&xi);
  EPSDestroy(&eps);
  MatDestroy(&A), MatDestroy(&B);
  spectrum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return spectrum;
}

}  // namespace zerog::continuum

namespace zerog::continuum {

std::vector<int> file_mode_numbers(const Spectrum& s, int count) {
  std::vector<int> numbers(s.modes.size(), -1);
  int next = 0;
  for (std::size_t k = 0; k < s.modes.size() && next < count; ++k)
    if (s.modes[k].conserved.empty() && s.modes[k].im >= 0) numbers[k] = next++;  // a conjugate adds nothing
  return numbers;
}

std::string stability_verdict(const Spectrum& s) {
  if (s.leading < 0)
    return "verdict: undecided: every computed eigenvalue changes a conserved quantity (ask for more with --nev)";
  const Mode& m = s.modes[static_cast<std::size_t>(s.leading)];
  const std::string kind = m.im != 0 ? fmt::format(", oscillating at Im s = {:.3g} 1/tau", std::abs(m.im)) : "";
  if (m.re > 0)
    return fmt::format("verdict: unstable: the leading mode ({}) grows at Re s = {:+.3g} 1/tau{}", m.sector, m.re, kind);
  return fmt::format("verdict: stable: of the {} eigenvalues nearest zero, the leading mode ({}) decays at Re s = {:+.3g} "
                     "1/tau{}",
                     s.modes.size(), m.sector, m.re, kind);
}

nlohmann::json spectrum_json(const Spectrum& s) {
  auto list = nlohmann::json::array();
  for (const auto& m : s.modes)
    list.push_back({{"re", m.re}, {"im", m.im}, {"sector", m.sector}, {"residual", m.residual},
                    {"conserved", m.conserved.empty() ? nlohmann::json(nullptr) : nlohmann::json(m.conserved)}});
  nlohmann::json out{{"eigenvalues", list}, {"leading", nullptr}};
  if (s.leading >= 0) out["leading"] = list[static_cast<std::size_t>(s.leading)];
  return out;
}

FieldSet spectrum_fields(const Spectrum& s, const Case& c, const FlowGrid& g, const std::vector<double>& base, int count) {
  FieldSet set{{g.nx, g.ny, c.derived.L_sigma, c.derived.L_sigma, c.derived.lambda_sigma}, {}, c.parameters, {}};
  std::vector<double> n(static_cast<std::size_t>(g.nx) * g.ny), T(n.size());
  const auto density = static_cast<std::size_t>(g.field("n")), temperature = static_cast<std::size_t>(g.field("T"));
  for (std::size_t cell = 0; cell < n.size(); ++cell) {
    const std::size_t first = cell * static_cast<std::size_t>(g.fields);
    n[cell] = base[first + density] * c.derived.number_density, T[cell] = base[first + temperature];
  }
  set.fields.push_back({"n", "sigma^-2", n, {}});
  set.fields.push_back({"T", "T0", T, {}});
  // The names and units of a mode's centred fields in stability.h5.
  std::array<const char*, navier_stokes_unknowns.size()> names{}, units{};
  names[centred_n] = "n", names[centred_u_x] = "ux", names[centred_u_y] = "uy", names[centred_T] = "T";
  units[centred_n] = "n_bar", units[centred_u_x] = units[centred_u_y] = "sqrt(T0/m)", units[centred_T] = "T0";
  const auto numbers = file_mode_numbers(s, count);
  for (std::size_t k = 0; k < s.modes.size(); ++k) {
    const Mode& m = s.modes[k];
    const int written = numbers[k];
    if (written < 0) continue;
    double flow = 0, heat = 0;
    for (int part = 0; part < 2; ++part) {
      const auto& f = part == 0 ? m.real : m.imag;
      for (std::size_t cell = 0; cell < n.size(); ++cell)
        flow = std::max(flow, std::hypot(f[centred_u_x][cell], f[centred_u_y][cell])),
        heat = std::max(heat, std::abs(f[centred_T][cell]));
    }
    const double scale = flow > 1e-12 * heat ? 1.0 / flow : 1.0 / heat;
    for (int part = 0; part < (m.im != 0.0 ? 2 : 1); ++part)
      for (std::size_t field = 0; field < names.size(); ++field) {
        std::vector<double> v = (part == 0 ? m.real : m.imag)[field];
        for (double& x : v) x *= scale;
        set.fields.push_back(
            {fmt::format("mode{}_{}_{}", written, names[field], part == 0 ? "re" : "im"), units[field], std::move(v), {}});
      }
    set.parameters[fmt::format("mode{}", written)] = {{"re", m.re}, {"im", m.im}, {"sector", m.sector}};
  }
  // The spectrum: sector 0..3 = (even|odd)-x + 2 (even|odd)-y, -1 mixed; conserved 0 none,
  // 1 particle number, 2 momentum.
  std::vector<double> re, im, residual, sector, conserved;
  for (const auto& m : s.modes) {
    re.push_back(m.re), im.push_back(m.im), residual.push_back(m.residual);
    const bool odd_x = m.sector.find("odd-x") != std::string::npos, odd_y = m.sector.find("odd-y") != std::string::npos;
    sector.push_back(m.sector == "mixed" ? -1.0 : odd_x + 2.0 * odd_y);
    conserved.push_back(m.conserved.empty() ? 0.0 : m.conserved == "particle number" ? 1.0 : 2.0);
  }
  set.series = {{"eigenvalue_re", re}, {"eigenvalue_im", im}, {"residual", residual}, {"sector", sector},
                {"conserved", conserved}};
  return set;
}

}  // namespace zerog::continuum
