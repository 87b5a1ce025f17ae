#include "zerog/core/flow_diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>

namespace zerog {
namespace {

/// Inverse of the standard normal upper tail: z with P(Z > z) = p (bisection; p >= 1e-300).
double upper_quantile(double p) {
  double low = 0, high = 40;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (low + high);
    if (0.5 * std::erfc(mid / std::sqrt(2.0)) > p) low = mid;
    else high = mid;
  }
  return 0.5 * (low + high);
}

constexpr int kRing[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};  // the 8 neighbours

}  // namespace

std::vector<double> vorticity(const FieldGrid& g, const std::vector<double>& ux, const std::vector<double>& uy) {
  std::vector<double> w(g.cells());
  auto derivative = [&](const std::vector<double>& f, int i, int j, int axis) {
    const int n = axis == 0 ? g.nx : g.ny;
    const int k = axis == 0 ? i : j;
    const double h = axis == 0 ? g.dx() : g.dy();
    if (n == 1) return 0.0;
    auto at = [&](int kk) { return axis == 0 ? f[g.index(kk, j)] : f[g.index(i, kk)]; };
    if (k == 0) return (at(1) - at(0)) / h;
    if (k == n - 1) return (at(n - 1) - at(n - 2)) / h;
    return (at(k + 1) - at(k - 1)) / (2 * h);
  };
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) w[g.index(i, j)] = derivative(uy, i, j, 0) - derivative(ux, i, j, 1);
  return w;
}

std::vector<double> stream_function(const FieldGrid& g, const std::vector<double>& jx, const std::vector<double>& jy) {
  const double hx = g.dx(), hy = g.dy();
  // lap psi = d_y j_x - d_x j_y = -(vorticity of j); solve -lap psi = omega_j.
  const std::vector<double> omega_j = vorticity(g, jx, jy);
  // 5-point Laplacian with psi = 0 on the walls (ghost = -interior), solved by CG.
  auto apply = [&](const std::vector<double>& p, std::vector<double>& out) {
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const double c = p[g.index(i, j)];
        const double w = i > 0 ? p[g.index(i - 1, j)] : -c, e = i + 1 < g.nx ? p[g.index(i + 1, j)] : -c;
        const double s = j > 0 ? p[g.index(i, j - 1)] : -c, n = j + 1 < g.ny ? p[g.index(i, j + 1)] : -c;
        out[g.index(i, j)] = -((w - 2 * c + e) / (hx * hx) + (s - 2 * c + n) / (hy * hy));  // positive definite
      }
  };
  std::vector<double> psi(g.cells(), 0.0), r(g.cells()), p, q(g.cells());
  r = omega_j;
  p = r;
  double rr = 0, norm_b = 0;
  for (double x : r) rr += x * x;
  norm_b = std::sqrt(rr);
  for (int iteration = 0; iteration < 10 * static_cast<int>(g.cells()) + 100 && std::sqrt(rr) > 1e-13 * norm_b; ++iteration) {
    apply(p, q);
    double pq = 0;
    for (std::size_t k = 0; k < p.size(); ++k) pq += p[k] * q[k];
    const double a = rr / pq;
    double rr_new = 0;
    for (std::size_t k = 0; k < p.size(); ++k) psi[k] += a * p[k], r[k] -= a * q[k], rr_new += r[k] * r[k];
    for (std::size_t k = 0; k < p.size(); ++k) p[k] = r[k] + rr_new / rr * p[k];
    rr = rr_new;
  }
  return psi;
}

double detection_threshold(int candidates, double false_alarm) {
  return upper_quantile(false_alarm / (2.0 * std::max(candidates, 1)));
}

std::vector<ConvectionCell> find_cells(const FieldGrid& g, const std::vector<double>& psi,
                                       const std::vector<double>& psi_err, double false_alarm) {
  std::vector<ConvectionCell> candidates;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double c = psi[g.index(i, j)];
      bool is_max = true, is_min = true;
      for (const auto& o : kRing) {
        const int ii = i + o[0], jj = j + o[1];
        const bool wall = ii < 0 || jj < 0 || ii >= g.nx || jj >= g.ny;
        const double v = wall ? 0.0 : psi[g.index(ii, jj)];  // walls: psi = 0
        // A tie (symmetric fields) goes to the lower cell index, so a plateau counts once.
        const bool wins_tie = wall || g.index(i, j) < g.index(ii, jj);
        is_max = is_max && (c > v || (c == v && wins_tie));
        is_min = is_min && (c < v || (c == v && wins_tie));
      }
      if (is_max || is_min) {
        const double err = psi_err[g.index(i, j)];
        // Sub-cell position: the vertex of a parabola through the three values on each axis.
        auto value = [&](int ii, int jj) {
          return (ii < 0 || jj < 0 || ii >= g.nx || jj >= g.ny) ? 0.0 : psi[g.index(ii, jj)];
        };
        auto vertex = [](double minus, double centre, double plus) {
          const double curvature = minus - 2 * centre + plus;
          return curvature != 0.0 ? std::clamp(0.5 * (minus - plus) / curvature, -0.5, 0.5) : 0.0;
        };
        const double sx = vertex(value(i - 1, j), c, value(i + 1, j)), sy = vertex(value(i, j - 1), c, value(i, j + 1));
        candidates.push_back({(i + 0.5 + sx) * g.dx(), (j + 0.5 + sy) * g.dy(), is_max ? 1 : -1, c,
                              err > 0 ? std::abs(c) / err : 0.0});
      }
    }
  const double threshold = detection_threshold(static_cast<int>(candidates.size()), false_alarm);
  // A cell must also be separate from every stronger extremum of its sign: each path to
  // one dips by more than the threshold (else it is a bump of noise on the same roll).
  auto separate = [&](const ConvectionCell& c) {
    const int i0 = std::clamp(static_cast<int>(c.x / g.dx()), 0, g.nx - 1);
    const int j0 = std::clamp(static_cast<int>(c.y / g.dy()), 0, g.ny - 1);
    const double value = c.sign * psi[g.index(i0, j0)];
    const double floor = value - threshold * std::sqrt(2.0) * psi_err[g.index(i0, j0)];
    std::vector<char> seen(g.cells(), 0);
    std::vector<std::pair<int, int>> stack{{i0, j0}};
    seen[g.index(i0, j0)] = 1;
    while (!stack.empty()) {
      const auto [i, j] = stack.back();
      stack.pop_back();
      for (const auto& o : kRing) {
        const int ii = i + o[0], jj = j + o[1];
        if (ii < 0 || jj < 0 || ii >= g.nx || jj >= g.ny || seen[g.index(ii, jj)]) continue;
        const double v = c.sign * psi[g.index(ii, jj)];
        if (v < floor) continue;
        if (v > value) return false;
        seen[g.index(ii, jj)] = 1;
        stack.push_back({ii, jj});
      }
    }
    return true;
  };
  std::vector<ConvectionCell> cells;
  for (const auto& c : candidates)
    if (c.significance > threshold && separate(c)) cells.push_back(c);
  return cells;
}

std::vector<FlowCentre> find_flow_centres(const FieldGrid& g, const std::vector<double>& psi,
                                          const std::vector<double>& psi_err,
                                          const std::vector<ConvectionCell>& cells, double false_alarm) {
  std::vector<FlowCentre> centres;
  auto bin_of = [&](double x, double y) {
    return std::make_pair(std::clamp(static_cast<int>(x / g.dx()), 0, g.nx - 1),
                          std::clamp(static_cast<int>(y / g.dy()), 0, g.ny - 1));
  };
  struct Pass {
    int i, j;
    double z;
  };
  std::vector<Pass> passes;
  int pairs = 0;
  for (int sign : {1, -1}) {
    std::vector<std::pair<int, int>> peaks;
    for (const auto& c : cells)
      if (c.sign == sign) peaks.push_back(bin_of(c.x, c.y));
    for (std::size_t a = 0; a < peaks.size(); ++a) {
      // Bottleneck (widest) paths from peak a over sign * psi, 8-connected.
      std::vector<double> best(g.cells(), -std::numeric_limits<double>::infinity());
      std::vector<std::size_t> parent(g.cells(), g.cells());
      const std::size_t start = g.index(peaks[a].first, peaks[a].second);
      best[start] = sign * psi[start];
      std::priority_queue<std::pair<double, std::size_t>> open;
      open.push({best[start], start});
      while (!open.empty()) {
        const auto [value, k] = open.top();
        open.pop();
        if (value < best[k]) continue;
        const int i = static_cast<int>(k % g.nx), j = static_cast<int>(k / g.nx);
        for (const auto& o : kRing) {
          const int ii = i + o[0], jj = j + o[1];
          if (ii < 0 || jj < 0 || ii >= g.nx || jj >= g.ny) continue;
          const std::size_t n = g.index(ii, jj);
          const double through = std::min(value, sign * psi[n]);
          if (through > best[n]) best[n] = through, parent[n] = k, open.push({through, n});
        }
      }
      for (std::size_t b = a + 1; b < peaks.size(); ++b) {
        ++pairs;
        const std::size_t end = g.index(peaks[b].first, peaks[b].second);
        std::size_t low = end;  // the lowest bin on the path: the pass
        for (std::size_t k = end; k != start && parent[k] < g.cells(); k = parent[k])
          if (sign * psi[k] < sign * psi[low]) low = k;
        const double drop = std::min(sign * psi[start], sign * psi[end]) - sign * psi[low];
        const double err = std::sqrt(2.0) * psi_err[low];
        passes.push_back({static_cast<int>(low % g.nx), static_cast<int>(low / g.nx), err > 0 ? drop / err : 0.0});
      }
    }
  }
  const double threshold = detection_threshold(pairs, false_alarm);
  for (const auto& p : passes) {
    if (p.z <= threshold) continue;
    // Refine: the saddle of the bilinear interpolant in one of the four squares of cell
    // centres around the pass bin, when one lies inside; else the bin centre.
    double x = (p.i + 0.5) * g.dx(), y = (p.j + 0.5) * g.dy();
    for (int di : {-1, 0})
      for (int dj : {-1, 0}) {
        const int i = p.i + di, j = p.j + dj;
        if (i < 0 || j < 0 || i + 1 >= g.nx || j + 1 >= g.ny) continue;
        const double f00 = psi[g.index(i, j)], f10 = psi[g.index(i + 1, j)];
        const double f01 = psi[g.index(i, j + 1)], f11 = psi[g.index(i + 1, j + 1)];
        const double d = f00 - f10 - f01 + f11;
        if (d == 0.0) continue;
        const double s = (f00 - f01) / d, t = (f00 - f10) / d;
        if (s >= 0 && s <= 1 && t >= 0 && t <= 1) x = (i + 0.5 + s) * g.dx(), y = (j + 0.5 + t) * g.dy();
      }
    const bool known = std::any_of(centres.begin(), centres.end(), [&](const FlowCentre& c) {
      return std::abs(c.x - x) < 1.5 * g.dx() && std::abs(c.y - y) < 1.5 * g.dy();
    });
    if (!known) centres.push_back({x, y});
  }
  return centres;
}

nlohmann::json cells_json(const std::vector<ConvectionCell>& cells, double length_sigma) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& c : cells)
    out.push_back(
        {{"x", c.x / length_sigma}, {"y", c.y / length_sigma}, {"sign", c.sign}, {"significance", c.significance}});
  return out;
}

nlohmann::json flow_centres_json(const std::vector<FlowCentre>& centres, double length_sigma) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& c : centres) out.push_back({{"x", c.x / length_sigma}, {"y", c.y / length_sigma}});
  return out;
}


const std::vector<FlowPattern>& flow_patterns() {
  static const std::vector<FlowPattern> patterns = {{"four_cell", 2, 2}, {"eight_cell", 4, 2}};
  return patterns;
}

double pattern_amplitude(const FieldGrid& g, const FlowPattern& p, const std::vector<double>& ux,
                         const std::vector<double>& uy) {
  // psi_p = -sin(a x) sin(b y) (minus: clockwise in the lower-left cell for A > 0),
  // U_p = (d_y psi_p, -d_x psi_p) / max |curl psi_p|, the maximum being max(a, b). A bin
  // holds the mean velocity over its area, so U_p is averaged over each bin too (exactly):
  // a field A U_p sampled into bins then gives A on any grid.
  const double a = std::numbers::pi * p.m / g.Lx_sigma, b = std::numbers::pi * p.n / g.Ly_sigma;
  const double scale = 1.0 / std::max(a, b);
  auto mean_sin = [](double k, double lo, double hi) { return (std::cos(k * lo) - std::cos(k * hi)) / (k * (hi - lo)); };
  auto mean_cos = [](double k, double lo, double hi) { return (std::sin(k * hi) - std::sin(k * lo)) / (k * (hi - lo)); };
  double projection = 0, norm = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = g.index(i, j);
      if (!std::isfinite(ux[k]) || !std::isfinite(uy[k])) continue;
      const double x0 = i * g.dx(), x1 = x0 + g.dx(), y0 = j * g.dy(), y1 = y0 + g.dy();
      const double px = -scale * b * mean_sin(a, x0, x1) * mean_cos(b, y0, y1);
      const double py = scale * a * mean_cos(a, x0, x1) * mean_sin(b, y0, y1);
      projection += ux[k] * px + uy[k] * py;
      norm += px * px + py * py;
    }
  // Bins too coarse for the pattern (one column: every bin averages it out) leave only
  // round-off of its norm, cells (a^2 + b^2) scale^2 / 4 when resolved: no amplitude then.
  const double resolved = static_cast<double>(g.cells()) * (a * a + b * b) * scale * scale / 4;
  return norm > 1e-3 * resolved ? projection / norm : std::numeric_limits<double>::quiet_NaN();
}

nlohmann::json amplitudes_json(const std::vector<PatternAmplitude>& amplitudes) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& a : amplitudes)
    out.push_back({{"name", a.name}, {"value", a.value},
                   {"error", std::isfinite(a.error) ? nlohmann::json(a.error) : nlohmann::json(nullptr)}});
  return out;
}

}  // namespace zerog
