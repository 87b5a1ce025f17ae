#include "zerog/particles/fields.hpp"

#include <algorithm>
#include <cmath>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>

#include <fmt/format.h>

#include "zerog/core/errors.hpp"
#include "zerog/particles/engine.hpp"
#include "binary_io.hpp"

namespace zerog::particles {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Moment order: count, vx, vy, vxvx, vxvy, vyvy, vxvxvx, vxvxvy, vxvyvy, vyvyvy, |v|^4.
// Powers of vx and vy in each: their parity under x -> L - x and y -> L - y.
constexpr int kPowerX[FieldSampler::kMoments] = {0, 1, 0, 2, 1, 0, 3, 2, 1, 0, 0};
constexpr int kPowerY[FieldSampler::kMoments] = {0, 0, 1, 0, 1, 2, 0, 1, 2, 3, 0};

/// Integrated autocorrelation time in samples, with Sokal's automatic window (M >= 5 tau);
/// 0 for a series that does not fluctuate (a conserved quantity).
double integrated_autocorrelation(const std::vector<double>& x) {
  const auto n = x.size();
  if (n < 4) return 0.5;
  double mean = 0, scale = 0;
  for (double v : x) mean += v, scale = std::max(scale, std::abs(v));
  mean /= n;
  auto covariance = [&](std::size_t lag) {
    double c = 0;
    for (std::size_t k = 0; k + lag < n; ++k) c += (x[k] - mean) * (x[k + lag] - mean);
    return c / (n - lag);
  };
  const double c0 = covariance(0);
  if (c0 <= 1e-24 * (scale * scale + 1e-300)) return 0.0;
  double tau = 0.5;
  for (std::size_t lag = 1; lag < n / 2; ++lag) {
    tau += covariance(lag) / c0;
    if (lag >= 5 * tau) break;
  }
  return std::max(tau, 0.5);
}

struct MeanError {
  double mean = 0, error = 0;
};

/// Mean and standard error of a series cut into blocks of `length` samples.
MeanError block_mean(const std::vector<double>& x, std::size_t begin, std::size_t end, std::size_t length) {
  std::vector<double> means;
  for (std::size_t k = begin; k + length <= end; k += length) {
    double s = 0;
    for (std::size_t i = k; i < k + length; ++i) s += x[i];
    means.push_back(s / length);
  }
  MeanError r;
  if (means.size() < 2) return {kNaN, kNaN};
  for (double m : means) r.mean += m;
  r.mean /= means.size();
  double v = 0;
  for (double m : means) v += (m - r.mean) * (m - r.mean);
  r.error = std::sqrt(v / (means.size() - 1) / means.size());
  return r;
}

/// Everything computed from one set of moment sums: the fields and the scalar diagnostics.
struct Estimate {
  std::vector<std::vector<double>> fields;
  double u_max = 0, mean_abs_vorticity = 0;
  std::vector<double> amplitudes;  ///< of flow_patterns(), in the raw velocity
};

const std::vector<std::pair<const char*, const char*>>& field_names() {
  static const std::vector<std::pair<const char*, const char*>> names = {
      {"n", "sigma^-2"},        {"u_x", "sqrt(T0/m)"},      {"u_y", "sqrt(T0/m)"},
      {"T", "T0"},              {"P_xx", "T0 sigma^-2"},     {"P_xy", "T0 sigma^-2"},
      {"P_yy", "T0 sigma^-2"},  {"q_x", "T0^(3/2) m^(-1/2) sigma^-2"}, {"q_y", "T0^(3/2) m^(-1/2) sigma^-2"},
      {"a2", "1"},              {"j_x", "sqrt(T0/m) sigma^-2"}, {"j_y", "sqrt(T0/m) sigma^-2"},
      {"vorticity", "1/tau"},   {"psi", "sqrt(T0/m) sigma^-1"},
      {"n_sym", "sigma^-2"},    {"u_x_sym", "sqrt(T0/m)"}, {"u_y_sym", "sqrt(T0/m)"},
      {"T_sym", "T0"},          {"vorticity_sym", "1/tau"}, {"psi_sym", "sqrt(T0/m) sigma^-1"}};
  return names;
}

/// n, u, T, P, q, a2, j, vorticity, psi from moment sums over `snapshots` snapshots.
std::vector<std::vector<double>> hydrodynamic_fields(const FieldGrid& g, const std::vector<double>& S, double snapshots) {
  const std::size_t cells = g.cells();
  std::vector<std::vector<double>> f(14, std::vector<double>(cells, kNaN));
  const double area = g.dx() * g.dy();
  for (std::size_t b = 0; b < cells; ++b) {
    const double* m = &S[b * FieldSampler::kMoments];
    const double c = m[0];
    f[0][b] = c / (snapshots * area);
    if (c <= 0) {
      f[1][b] = f[2][b] = f[10][b] = f[11][b] = 0.0;
      continue;
    }
    const double n = f[0][b], ux = m[1] / c, uy = m[2] / c;
    const double xx = m[3] / c, xy = m[4] / c, yy = m[5] / c, v2 = xx + yy, u2 = ux * ux + uy * uy;
    const double v2x = (m[6] + m[8]) / c, v2y = (m[7] + m[9]) / c, v4 = m[10] / c;
    const double T = 0.5 * (v2 - u2);
    f[1][b] = ux, f[2][b] = uy, f[3][b] = T;
    f[4][b] = n * (xx - ux * ux), f[5][b] = n * (xy - ux * uy), f[6][b] = n * (yy - uy * uy);
    f[7][b] = 0.5 * n * (v2x - ux * v2 - 2 * (ux * xx + uy * xy) + 2 * ux * u2);
    f[8][b] = 0.5 * n * (v2y - uy * v2 - 2 * (ux * xy + uy * yy) + 2 * uy * u2);
    const double V4 = v4 - 4 * (ux * v2x + uy * v2y) + 2 * u2 * v2 +
                      4 * (ux * ux * xx + 2 * ux * uy * xy + uy * uy * yy) - 3 * u2 * u2;
    f[9][b] = T > 0 ? V4 / (2 * (2 * T) * (2 * T)) - 1 : kNaN;
    f[10][b] = n * ux, f[11][b] = n * uy;
  }
  f[12] = vorticity(g, f[1], f[2]);
  f[13] = stream_function(g, f[10], f[11]);
  return f;
}

std::vector<double> symmetrised(const FieldGrid& g, const std::vector<double>& S) {
  std::vector<double> out(S.size(), 0.0);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      for (int mx = 0; mx < 2; ++mx)
        for (int my = 0; my < 2; ++my) {
          const std::size_t from = g.index(mx ? g.nx - 1 - i : i, my ? g.ny - 1 - j : j);
          for (int k = 0; k < FieldSampler::kMoments; ++k) {
            const double sign = ((mx && kPowerX[k] % 2) ? -1.0 : 1.0) * ((my && kPowerY[k] % 2) ? -1.0 : 1.0);
            out[g.index(i, j) * FieldSampler::kMoments + k] += 0.25 * sign * S[from * FieldSampler::kMoments + k];
          }
        }
  return out;
}

Estimate estimate(const FieldGrid& g, const std::vector<double>& S, double snapshots) {
  Estimate e;
  e.fields = hydrodynamic_fields(g, S, snapshots);
  auto sym = hydrodynamic_fields(g, symmetrised(g, S), snapshots);
  for (int k : {0, 1, 2, 3, 12, 13}) e.fields.push_back(sym[k]);
  double sum_abs = 0;
  for (std::size_t b = 0; b < g.cells(); ++b) {
    e.u_max = std::max(e.u_max, std::hypot(e.fields[1][b], e.fields[2][b]));
    sum_abs += std::abs(e.fields[12][b]);
  }
  e.mean_abs_vorticity = sum_abs / g.cells();
  for (const auto& pattern : flow_patterns()) e.amplitudes.push_back(pattern_amplitude(g, pattern, e.fields[1], e.fields[2]));
  return e;
}

using binary::read_raw;
using binary::read_vector;
using binary::write_raw;
using binary::write_vector;

}  // namespace

FieldSampler::FieldSampler(const FieldGrid& grid, int max_blocks)
    : grid_(grid), max_blocks_(max_blocks), current_(grid.cells() * kMoments, 0.0) {
  blocks_.reserve(static_cast<std::size_t>(max_blocks) * current_.size());
}

void FieldSampler::accumulate(const Vec& r, const Vec& v) {
  const int i = std::clamp(static_cast<int>(r[0] / grid_.dx()), 0, grid_.nx - 1);
  const int j = std::clamp(static_cast<int>(r[1] / grid_.dy()), 0, grid_.ny - 1);
  double* m = &current_[grid_.index(i, j) * kMoments];
  const double x = v[0], y = v[1], v2 = x * x + y * y;
  m[0] += 1, m[1] += x, m[2] += y, m[3] += x * x, m[4] += x * y, m[5] += y * y;
  m[6] += x * x * x, m[7] += x * x * y, m[8] += x * y * y, m[9] += y * y * y, m[10] += v2 * v2;
  const double left = r[0] < 0.5 * grid_.Lx_sigma ? 1.0 : -1.0, bottom = r[1] < 0.5 * grid_.Ly_sigma ? 1.0 : -1.0;
  observables_[0] += 0.5 * v2;
  observables_[1] += left;
  observables_[2] += bottom;
  observables_[3] += bottom * 0.5 * v2;
  observables_[4] += bottom * x;  // box-scale shear of u_x along y
  observables_[5] += left * y;    // box-scale shear of u_y along x
}

void FieldSampler::close_snapshot() {
  series_.insert(series_.end(), observables_.begin(), observables_.end());
  observables_.fill(0.0);
  ++snapshots_;
  if (++in_current_ < per_block_) return;
  blocks_.insert(blocks_.end(), current_.begin(), current_.end());
  std::fill(current_.begin(), current_.end(), 0.0);
  in_current_ = 0;
  if (++blocks_done_ < max_blocks_) return;
  const std::size_t size = current_.size();  // merge pairs: half as many blocks, twice as long
  for (int k = 0; k < blocks_done_ / 2; ++k)
    for (std::size_t s = 0; s < size; ++s) blocks_[k * size + s] = blocks_[2 * k * size + s] + blocks_[(2 * k + 1) * size + s];
  blocks_done_ /= 2;
  blocks_.resize(blocks_done_ * size);
  per_block_ *= 2;
}

void FieldSampler::add(const Engine& engine, double t) {
  for (std::int64_t i = 0; i < engine.size(); ++i) accumulate(engine.position_at(i, t), engine.velocity_at(i, t));
  close_snapshot();
}

void FieldSampler::add(const std::vector<Vec>& positions, const std::vector<Vec>& velocities) {
  for (std::size_t i = 0; i < positions.size(); ++i) accumulate(positions[i], velocities[i]);
  close_snapshot();
}

FieldResult FieldSampler::finish(double interval, const nlohmann::json& parameters,
                                 const std::function<void()>& poll) const {
  return finish({this}, interval, parameters, poll);
}

FieldResult FieldSampler::finish(const std::vector<const FieldSampler*>& runs, double interval,
                                 const nlohmann::json& parameters, const std::function<void()>& poll) {
  if (runs.empty()) throw std::logic_error("FieldSampler::finish: no runs");
  const FieldGrid& grid = runs.front()->grid_;
  const std::size_t size = runs.front()->current_.size();
  FieldResult result;
  result.error_bars_reliable = result.steady_state = true;
  std::vector<std::vector<double>> S;  // the blocks of every run
  std::vector<double> snaps;
  for (const FieldSampler* run : runs) {
    if (run->current_.size() != size) throw std::logic_error("FieldSampler::finish: runs on different grids");
    const RunBlocks blocks = run->blocks(interval);
    result.snapshots += run->snapshots_;
    result.correlation_time = std::max(result.correlation_time, blocks.correlation_time);
    result.error_bars_reliable = result.error_bars_reliable && blocks.reliable;
    result.steady_state = result.steady_state && blocks.steady;
    result.snapshots_per_block = std::max(result.snapshots_per_block, blocks.snapshots_per_block);
    S.insert(S.end(), blocks.sums.begin(), blocks.sums.end());
    snaps.insert(snaps.end(), blocks.snapshots.begin(), blocks.snapshots.end());
  }
  const int count = static_cast<int>(S.size());
  result.blocks = count;

  std::vector<double> total(size, 0.0);
  double total_snaps = 0;
  for (int k = 0; k < count; ++k) {
    for (std::size_t s = 0; s < size; ++s) total[s] += S[k][s];
    total_snaps += snaps[k];
  }
  if (poll) poll();
  const Estimate full = estimate(grid, total, total_snaps);
  // Jackknife over blocks: leave one out, spread of the estimates.
  const std::size_t nf = full.fields.size(), cells = grid.cells(), na = full.amplitudes.size();
  std::vector<std::vector<double>> sum(nf, std::vector<double>(cells, 0.0)), sum2 = sum;
  double su = 0, su2 = 0, sw = 0, sw2 = 0;
  std::vector<double> sa(na, 0.0), sa2(na, 0.0);
  std::vector<double> left(size);
  for (int k = 0; k < count; ++k) {
    if (poll) poll();
    for (std::size_t s = 0; s < size; ++s) left[s] = total[s] - S[k][s];
    const Estimate e = estimate(grid, left, total_snaps - snaps[k]);
    for (std::size_t f = 0; f < nf; ++f)
      for (std::size_t b = 0; b < cells; ++b) sum[f][b] += e.fields[f][b], sum2[f][b] += e.fields[f][b] * e.fields[f][b];
    su += e.u_max, su2 += e.u_max * e.u_max, sw += e.mean_abs_vorticity, sw2 += e.mean_abs_vorticity * e.mean_abs_vorticity;
    for (std::size_t a = 0; a < na; ++a) sa[a] += e.amplitudes[a], sa2[a] += e.amplitudes[a] * e.amplitudes[a];
  }
  auto jackknife = [&](double s, double s2) {
    const double mean = s / count;
    return std::sqrt(std::max(0.0, (count - 1.0) * (s2 / count - mean * mean)));
  };
  result.fields.grid = grid;
  result.fields.parameters = parameters;
  for (std::size_t f = 0; f < nf; ++f) {
    Field field{field_names()[f].first, field_names()[f].second, full.fields[f], std::vector<double>(cells)};
    for (std::size_t b = 0; b < cells; ++b) field.error[b] = jackknife(sum[f][b], sum2[f][b]);
    result.fields.fields.push_back(std::move(field));
  }
  result.u_max = full.u_max, result.u_max_err = jackknife(su, su2);
  result.mean_abs_vorticity = full.mean_abs_vorticity, result.mean_abs_vorticity_err = jackknife(sw, sw2);
  for (std::size_t a = 0; a < na; ++a)
    result.amplitudes.push_back({flow_patterns()[a].name, full.amplitudes[a], jackknife(sa[a], sa2[a])});
  const auto& T = full.fields[3];
  result.T_min = std::numeric_limits<double>::infinity(), result.T_max = -result.T_min;
  for (double t : T)
    if (std::isfinite(t)) result.T_min = std::min(result.T_min, t), result.T_max = std::max(result.T_max, t);
  const auto* psi = result.fields.find("psi");
  result.cells = find_cells(grid, psi->value, psi->error);
  result.flow_centres = find_flow_centres(grid, psi->value, psi->error, result.cells);
  return result;
}

FieldSampler::RunBlocks FieldSampler::blocks(double interval) const {
  RunBlocks out;
  const std::size_t size = current_.size();
  std::vector<std::vector<double>> series(kObservables);
  for (std::size_t k = 0; k < series_.size(); ++k) series[k % kObservables].push_back(series_[k]);
  double tau = 0.5;
  for (const auto& x : series) tau = std::max(tau, integrated_autocorrelation(x));
  out.correlation_time = tau * interval;
  // Blocks of at least two correlation times (4 tau samples), made of whole mini-blocks;
  // what is left over (and the unfinished mini-block) joins the last block.
  const int wanted = std::max(1, static_cast<int>(std::ceil(4 * tau / per_block_)));
  int group = wanted, count = blocks_done_ / std::max(group, 1);
  out.reliable = count >= kMinBlocks;
  if (count < kMinBlocks) group = std::max(1, blocks_done_ / kMinBlocks), count = blocks_done_ / group;
  if (count < 2) throw RuntimeFailure("too few snapshots for fields with error bars: make the sample phase longer");
  out.sums.assign(count, std::vector<double>(size, 0.0));
  out.snapshots.assign(count, 0.0);
  for (int b = 0; b < blocks_done_; ++b) {
    const int k = std::min(b / group, count - 1);
    for (std::size_t s = 0; s < size; ++s) out.sums[k][s] += blocks_[b * size + s];
    out.snapshots[k] += per_block_;
  }
  for (std::size_t s = 0; s < size; ++s) out.sums[count - 1][s] += current_[s];
  out.snapshots[count - 1] += in_current_;
  out.snapshots_per_block = group * per_block_;
  // Steady state: the kinetic energy of the two halves of the sample agrees within error
  // (trivially so when it is conserved).
  const auto& energy = series[0];
  const auto half = energy.size() / 2;
  const auto length = static_cast<std::size_t>(std::max(1.0, std::ceil(4 * tau)));
  const auto first = block_mean(energy, 0, half, length), second = block_mean(energy, half, 2 * half, length);
  const double spread = std::hypot(first.error, second.error);
  out.steady = std::isfinite(spread) && std::abs(first.mean - second.mean) <= 3 * spread + 1e-12 * std::abs(first.mean);
  return out;
}

void FieldSampler::save(std::ostream& out) const {
  write_raw(out, blocks_done_), write_raw(out, per_block_), write_raw(out, in_current_), write_raw(out, snapshots_);
  write_vector(out, current_);
  write_vector(out, blocks_);
  write_vector(out, series_);
}

void FieldSampler::load(std::istream& in, std::int64_t disks) {
  const auto damaged = [](const std::string& what) { return DamagedCheckpoint("the field sampler state " + what); };
  read_raw(in, blocks_done_), read_raw(in, per_block_), read_raw(in, in_current_), read_raw(in, snapshots_);
  if (!in) throw damaged("ends early");
  // The counts close_snapshot leaves: fewer blocks than the store holds, blocks of a power of
  // two snapshots (longer than one only once a merge has filled half the store), fewer in the
  // block being filled, and every snapshot in one of them.
  const bool whole_blocks = per_block_ >= 1 && per_block_ <= (1 << 30) && (per_block_ & (per_block_ - 1)) == 0 &&
                            (per_block_ == 1 || blocks_done_ >= max_blocks_ / 2);
  if (blocks_done_ < 0 || blocks_done_ >= max_blocks_ || !whole_blocks || in_current_ < 0 ||
      in_current_ >= per_block_ ||
      snapshots_ != std::int64_t{blocks_done_} * per_block_ + in_current_)
    throw damaged(fmt::format("has counts that do not fit together ({} blocks of {} snapshots, {} more, {} in all; "
                              "at most {} blocks)", blocks_done_, per_block_, in_current_, snapshots_, max_blocks_ - 1));
  const std::size_t size = grid_.cells() * kMoments;
  if (!read_vector(in, current_, size) || !read_vector(in, blocks_, std::uint64_t{size} * blocks_done_) ||
      !read_vector(in, series_, std::uint64_t{kObservables} * snapshots_))
    throw damaged("ends early or holds tables of other sizes than its counts and grid give");
  // Every value finite; each snapshot counted every disk once, the even moments and the
  // kinetic energy not negative, the imbalances of disk numbers within the disks.
  const auto counted = [&](const double* sums, double snapshots) {
    double total = 0;
    for (std::size_t b = 0; b < grid_.cells(); ++b) {
      const double* m = sums + b * kMoments;
      if (!(m[0] >= 0 && m[0] == std::floor(m[0]) && m[3] >= 0 && m[5] >= 0 && m[10] >= 0)) return false;
      total += m[0];
    }
    return total == snapshots * static_cast<double>(disks);
  };
  const auto finite = [](const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  };
  bool consistent = finite(current_) && finite(blocks_) && finite(series_) && counted(current_.data(), in_current_);
  for (int b = 0; consistent && b < blocks_done_; ++b) consistent = counted(&blocks_[b * size], per_block_);
  for (std::size_t k = 0; consistent && k < series_.size(); k += kObservables)
    consistent = series_[k] >= 0 && std::abs(series_[k + 1]) <= disks && std::abs(series_[k + 2]) <= disks;
  if (!consistent) throw damaged(fmt::format("holds sums that {} disks a snapshot cannot give", disks));
  observables_.fill(0.0);
}

}  // namespace zerog::particles
