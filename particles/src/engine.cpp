#include "zerog/particles/engine.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <istream>
#include <ostream>

#include <fmt/format.h>

#include "zerog/core/errors.hpp"

namespace zerog::particles {
namespace {

/// Default cell side: in a dilute gas about n^(-1/2), which balances crossings per free
/// path (fewer with larger cells) against predictions per crossing (more); in a dense gas
/// at most a fraction of the mean free path, since every collision re-plans against the
/// 3^d cells around both disks. Measured with bench/engine_bench: 28-36 sigma is best at
/// packing fraction 1e-3, 1.33 sigma at 0.1.
constexpr double kCellDensityFactor = 1.1, kCellFreePathFraction = 0.6;
/// Collisions of one disk less than this many mean free times apart count as rapid; a
/// thousand in a row is inelastic collapse.
constexpr double kCollapseFreeTimes = 1e-9;
constexpr std::uint32_t kCollapseCount = 1000;

/// Earliest t >= 0 with x + v t + acc t^2 / 2 = b, for a boundary b above x (x may sit
/// past b by round-off: then D = 0 and the crossing is now, if the disk moves up).
double time_to_upper(double x, double v, double acc, double b) {
  const double D = std::max(b - x, 0.0);
  if (acc == 0.0) return v > 0.0 ? D / v : kNever;
  const double disc = v * v + 2.0 * acc * D;
  if (acc < 0.0) {
    if (v <= 0.0 || disc < 0.0) return kNever;
    return 2.0 * D / (v + std::sqrt(disc));
  }
  if (v >= 0.0) return D == 0.0 ? 0.0 : 2.0 * D / (v + std::sqrt(disc));
  return (std::sqrt(disc) - v) / acc;
}

double time_to_lower(double x, double v, double acc, double b) { return time_to_upper(-x, -v, -acc, -b); }

bool conserves_momentum(const EngineSettings& s, int axis) {
  if (s.walls[axis] != WallKind::periodic) return false;
  if (axis == 1 && s.gravity != 0.0) return false;
  for (int b = 0; b < kDim; ++b)
    if (b != axis && s.walls[b] == WallKind::thermal) return false;
  return true;
}

template <typename T>
void write_raw(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}
template <typename T>
void read_raw(std::istream& in, T& value) {
  in.read(reinterpret_cast<char*>(&value), sizeof(T));
}
template <typename T>
void write_vector(std::ostream& out, const std::vector<T>& v) {
  write_raw(out, static_cast<std::uint64_t>(v.size()));
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}
template <typename T>
void read_vector(std::istream& in, std::vector<T>& v) {
  std::uint64_t n = 0;
  read_raw(in, n);
  if (!in || n != v.size()) throw RuntimeFailure("checkpoint does not match this system");
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}

constexpr char kCheckpointMagic[8] = {'Z', 'E', 'R', 'O', 'G', 'E', 'D', '2'};

}  // namespace

EngineSettings EngineSettings::from_case(const Case& c) {
  EngineSettings s;
  s.N = c.derived.N;
  s.L = c.derived.L_sigma;
  s.walls = {c.walls.x, c.walls.y};
  s.alpha = c.physics.alpha;
  s.alpha_w = c.physics.alpha_w;
  s.wall_temperature = {c.physics.T_wall, c.physics.T_wall, c.physics.T_bottom, c.physics.T_top};
  s.T_initial = c.physics.T_wall;
  s.gravity = c.physics.gravity;
  s.tc_time = c.particles.tc_time;
  s.cell_size = c.particles.cell_size;
  s.seed = c.particles.seed;
  return s;
}

Engine::Engine(const EngineSettings& settings) : settings_(settings), random_(settings.seed) {
  const auto n = static_cast<std::size_t>(settings.N);
  const double density = static_cast<double>(settings.N) / (settings.L * settings.L);
  const double free_path = 1.0 / (2.0 * std::sqrt(std::numbers::pi) * density);
  const double target = settings.cell_size > 0
                            ? settings.cell_size
                            : std::max(1.0, std::min(kCellDensityFactor / std::sqrt(density),
                                                     kCellFreePathFraction * free_path));
  cells_ = std::clamp(static_cast<int>(std::floor(settings.L / target)), 1, 32767);
  const bool periodic = std::any_of(settings.walls.begin(), settings.walls.end(),
                                    [](WallKind w) { return w == WallKind::periodic; });
  if (periodic && cells_ < 3) {
    if (settings.L < 3.0)
      throw InputError(fmt::format("a periodic box needs a side of at least 3 sigma (L = {:.6g})", settings.L));
    cells_ = 3;
  }
  cell_side_ = settings.L / cells_;
  any_periodic_ = periodic;
  collapse_interval_ = kCollapseFreeTimes / (2.0 * std::sqrt(std::numbers::pi) * density *
                                             std::sqrt(std::max(settings.T_initial, 1e-300)));
  disks_.resize(n);
  collisions_.assign(n, 0);
  partner_collisions_.assign(n, 0);
  boundary_.assign(n, 0);
  history_.resize(n);
  next_.assign(n, -1);
  previous_.assign(n, -1);
  head_.assign(static_cast<std::size_t>(cells_) * cells_, -1);
  place_disks();
  queue_.reset(static_cast<std::int32_t>(n));
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(n); ++i) {
    plan_pairs(i);
    plan_boundary(i);
    schedule(i);
  }
  queue_.rebuild(now_);
}

std::int32_t Engine::cell_index(const CellCoordinates& c) const {
  std::int32_t index = 0;
  for (int a = kDim - 1; a >= 0; --a) index = index * cells_ + c[a];
  return index;
}

Engine::CellCoordinates Engine::coordinates(std::int32_t i) const {
  CellCoordinates c{};
  for (int a = 0; a < kDim; ++a) c[a] = disks_[i].cell[a];
  return c;
}

int Engine::neighbour_rows(int axis, int centre, std::array<int, 3>& rows) const {
  int count = 0;
  for (int o = -1; o <= 1; ++o) {
    int x = centre + o;
    if (settings_.walls[axis] == WallKind::periodic) x += x < 0 ? cells_ : (x >= cells_ ? -cells_ : 0);
    else if (x < 0 || x >= cells_) continue;
    rows[count++] = x;
  }
  return count;
}

template <typename Visit>
void Engine::for_each_cell_of(const std::array<std::array<int, 3>, kDim>& rows, const std::array<int, kDim>& count,
                              Visit&& visit) const {
  if constexpr (kDim == 2) {
    for (int j = 0; j < count[1]; ++j) {
      const std::int32_t base = rows[1][j] * cells_;
      for (int i = 0; i < count[0]; ++i) visit(base + rows[0][i]);
    }
  } else {
    int total = 1;
    for (int a = 0; a < kDim; ++a) total *= count[a];
    for (int k = 0; k < total; ++k) {
      CellCoordinates n{};
      for (int a = 0, code = k; a < kDim; ++a) n[a] = rows[a][code % count[a]], code /= count[a];
      visit(cell_index(n));
    }
  }
}

template <typename Visit>
void Engine::for_each_neighbour_cell(const CellCoordinates& c, Visit&& visit) const {
  std::array<std::array<int, 3>, kDim> rows{};
  std::array<int, kDim> count{};
  for (int a = 0; a < kDim; ++a) count[a] = neighbour_rows(a, c[a], rows[a]);
  for_each_cell_of(rows, count, visit);
}

void Engine::link(std::int32_t i, const CellCoordinates& cell) {
  for (int a = 0; a < kDim; ++a) disks_[i].cell[a] = static_cast<std::int16_t>(cell[a]);
  const std::int32_t index = cell_index(cell);
  previous_[i] = -1;
  next_[i] = head_[index];
  if (head_[index] >= 0) previous_[head_[index]] = i;
  head_[index] = i;
}

void Engine::unlink(std::int32_t i) {
  if (previous_[i] >= 0) next_[previous_[i]] = next_[i];
  else head_[cell_index(coordinates(i))] = next_[i];
  if (next_[i] >= 0) previous_[next_[i]] = previous_[i];
}

void Engine::place_disks() {
  const double L = settings_.L;
  std::array<double, kDim> low{}, span{};
  for (int a = 0; a < kDim; ++a) {
    const bool walled = settings_.walls[a] != WallKind::periodic;
    low[a] = walled ? 0.5 : 0.0;
    span[a] = walled ? L - 1.0 : L;
  }
  auto cell_of = [&](const Vec& r) {
    CellCoordinates c{};
    for (int a = 0; a < kDim; ++a) c[a] = std::clamp(static_cast<int>(r[a] / cell_side_), 0, cells_ - 1);
    return c;
  };
  auto fits = [&](const Vec& r) {
    bool free = true;
    for_each_neighbour_cell(cell_of(r), [&](std::int32_t cell) {
      for (std::int32_t j = head_[cell]; j >= 0 && free; j = next_[j])
        if (norm2(separation(r, disks_[j].r)) < 1.0 + 1e-9) free = false;
    });
    return free;
  };
  // Random sequential insertion; a square lattice with shuffled sites where it jams.
  const auto n = static_cast<std::int32_t>(disks_.size());
  std::int64_t attempts = 0, budget = 200 * static_cast<std::int64_t>(n) + 1000;
  std::int32_t placed = 0;
  for (; placed < n && attempts < budget; ++attempts) {
    Vec r;
    for (int a = 0; a < kDim; ++a) r[a] = low[a] + span[a] * random_.uniform();
    if (!fits(r)) continue;
    disks_[placed].r = r;
    link(placed, cell_of(r));
    ++placed;
  }
  if (placed < n) {
    std::fill(head_.begin(), head_.end(), -1);
    const int per_side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
    const double spacing = std::min(span[0], span[1]) / per_side;
    if (spacing < 1.0 + 1e-9)
      throw InputError(fmt::format("{} disks do not fit on a square lattice in a box of side {:.6g} sigma; "
                                   "lower the packing fraction", n, L));
    std::vector<std::int32_t> sites(static_cast<std::size_t>(per_side) * per_side);
    for (std::size_t k = 0; k < sites.size(); ++k) sites[k] = static_cast<std::int32_t>(k);
    for (std::size_t k = sites.size() - 1; k > 0; --k)
      std::swap(sites[k], sites[static_cast<std::size_t>(random_.uniform() * (k + 1))]);
    for (std::int32_t i = 0; i < n; ++i) {
      Vec r;
      r[0] = low[0] + (sites[i] % per_side + 0.5) * spacing;
      r[1] = low[1] + (sites[i] / per_side + 0.5) * spacing;
      disks_[i].r = r;
      link(i, cell_of(r));
    }
  }
  // Maxwellian velocities at T_initial; zero total momentum where the walls conserve it;
  // then scaled so the kinetic temperature is exactly T_initial.
  Vec mean;
  for (auto& d : disks_) {
    for (int a = 0; a < kDim; ++a) d.v[a] = random_.normal() * std::sqrt(settings_.T_initial);
    mean += d.v;
  }
  mean *= 1.0 / n;
  double sum_v2 = 0;
  for (auto& d : disks_) {
    for (int a = 0; a < kDim; ++a)
      if (conserves_momentum(settings_, a)) d.v[a] -= mean[a];
    sum_v2 += norm2(d.v);
  }
  const double scale = sum_v2 > 0 ? std::sqrt(kDim * n * settings_.T_initial / sum_v2) : 1.0;
  for (auto& d : disks_) d.v *= scale;
}

Vec Engine::acceleration() const {
  Vec g;
  g[1] = -settings_.gravity;
  return g;
}

Vec Engine::separation(const Vec& from, const Vec& to) const {
  Vec d = to - from;
  for (int a = 0; a < kDim; ++a) {
    if (settings_.walls[a] != WallKind::periodic) continue;
    if (d[a] > 0.5 * settings_.L) d[a] -= settings_.L;
    else if (d[a] < -0.5 * settings_.L) d[a] += settings_.L;
  }
  return d;
}

void Engine::bring_to_now(std::int32_t i) {
  Disk& d = disks_[i];
  const double dt = now_ - d.t;
  if (dt != 0.0) {
    d.r += d.v * dt;
    if (settings_.gravity != 0.0) {
      d.r += acceleration() * (0.5 * dt * dt);
      d.v += acceleration() * dt;
    }
  }
  d.t = now_;
}

Vec Engine::position(std::int64_t i) const {
  const Disk& d = disks_[static_cast<std::size_t>(i)];
  const double dt = now_ - d.t;
  Vec r = d.r + d.v * dt;
  if (settings_.gravity != 0.0) r[1] -= 0.5 * settings_.gravity * dt * dt;
  return r;
}

Vec Engine::velocity(std::int64_t i) const {
  const Disk& d = disks_[static_cast<std::size_t>(i)];
  Vec v = d.v;
  if (settings_.gravity != 0.0) v[1] -= settings_.gravity * (now_ - d.t);
  return v;
}

Vec Engine::position_at(std::int64_t i, double t) const {
  const Disk& d = disks_[static_cast<std::size_t>(i)];
  const double dt = t - origin_ - d.t;
  Vec r = d.r + d.v * dt;
  if (settings_.gravity != 0.0) r[1] -= 0.5 * settings_.gravity * dt * dt;
  return r;
}

Vec Engine::velocity_at(std::int64_t i, double t) const {
  const Disk& d = disks_[static_cast<std::size_t>(i)];
  Vec v = d.v;
  if (settings_.gravity != 0.0) v[1] -= settings_.gravity * (t - origin_ - d.t);
  return v;
}

double Engine::pair_time(const Vec& ri, const Vec& vi, std::int32_t j) const {
  // The hottest function: j's record is read once and nothing is called. Both disks feel
  // the same acceleration, so their relative motion is a straight line.
  const Disk& d = disks_[j];
  const double dt = now_ - d.t;
  Vec r, v;
  for (int a = 0; a < kDim; ++a) r[a] = d.r[a] + d.v[a] * dt - ri[a], v[a] = d.v[a] - vi[a];
  if (settings_.gravity != 0.0) r[1] -= 0.5 * settings_.gravity * dt * dt, v[1] -= settings_.gravity * dt;
  if (any_periodic_) r = separation(Vec{}, r);
  const double b = dot(r, v);
  if (b >= 0.0) return kNever;  // receding (or grazing)
  const double overlap = norm2(r) - 1.0;
  if (overlap <= 0.0) return now_;  // touching or overlapping by round-off while approaching
  const double disc = b * b - norm2(v) * overlap;
  if (disc < 0.0) return kNever;
  return now_ + overlap / (-b + std::sqrt(disc));  // the stable root
}

void Engine::scan_cell(std::int32_t i, const Vec& ri, const Vec& vi, std::int32_t cell) {
  Disk& d = disks_[i];
  for (std::int32_t j = head_[cell]; j >= 0; j = next_[j]) {
    if (j == i) continue;
    const double t = pair_time(ri, vi, j);
    if (t < d.pair_time) d.pair_time = t, d.partner = j, partner_collisions_[i] = collisions_[j];
  }
}

void Engine::plan_pairs(std::int32_t i) {
  Disk& d = disks_[i];
  d.pair_time = kNever;
  d.partner = -1;
  const Vec ri = position(i), vi = velocity(i);
  for_each_neighbour_cell(coordinates(i), [&](std::int32_t cell) { scan_cell(i, ri, vi, cell); });
}

void Engine::plan_boundary(std::int32_t i) {
  // Called with disk i brought to now.
  Disk& d = disks_[i];
  double earliest = kNever;
  std::uint8_t kind = 0;
  const double acc_y = -settings_.gravity;
  for (int a = 0; a < kDim; ++a) {
    const int c = d.cell[a];
    const bool walled = settings_.walls[a] != WallKind::periodic;
    const bool wall_above = walled && c == cells_ - 1, wall_below = walled && c == 0;
    const double upper = wall_above ? settings_.L - 0.5 : (c + 1) * cell_side_;
    const double lower = wall_below ? 0.5 : c * cell_side_;
    const double v = d.v[a], x = d.r[a];
    if (a != 1 || acc_y == 0.0) {  // straight flight: only the side it moves toward
      if (v > 0.0) {
        const double t = std::max(upper - x, 0.0) / v;
        if (t < earliest) earliest = t, kind = static_cast<std::uint8_t>(a | kUpward | (wall_above ? kWall : 0));
      } else if (v < 0.0) {
        const double t = std::max(x - lower, 0.0) / -v;
        if (t < earliest) earliest = t, kind = static_cast<std::uint8_t>(a | (wall_below ? kWall : 0));
      }
      continue;
    }
    const double up = time_to_upper(x, v, acc_y, upper), down = time_to_lower(x, v, acc_y, lower);
    if (up < earliest) earliest = up, kind = static_cast<std::uint8_t>(a | kUpward | (wall_above ? kWall : 0));
    if (down < earliest) earliest = down, kind = static_cast<std::uint8_t>(a | (wall_below ? kWall : 0));
  }
  d.boundary_time = now_ + earliest;
  boundary_[i] = kind;
}

void Engine::schedule(std::int32_t i) {
  queue_.update(i, std::min(disks_[i].pair_time, disks_[i].boundary_time));
}

void Engine::step() {
  const std::int32_t i = queue_.top();
  now_ = queue_.top_time();
  if (!std::isfinite(now_))
    throw RuntimeFailure("no event left to process: every disk is at rest");
  ++tally_.events;
  const Disk& d = disks_[i];
  if (d.pair_time <= d.boundary_time) {
    const std::int32_t j = d.partner;
    if (collisions_[j] != partner_collisions_[i]) {
      ++tally_.stale_events;
      plan_pairs(i);
      schedule(i);
    } else {
      collide(i, j);
    }
  } else {
    const std::uint8_t kind = boundary_[i];
    const int axis = kind & kAxisMask, upward = (kind & kUpward) != 0;
    if (kind & kWall) hit_wall(i, 2 * axis + upward);
    else cross_cell(i, axis, upward ? 1 : -1);
  }
  if (tally_.events % kResetEvents == 0) synchronise();
}

void Engine::collide(std::int32_t i, std::int32_t j) {
  bring_to_now(i);
  bring_to_now(j);
  Disk &a = disks_[i], &b = disks_[j];
  Vec n = separation(a.r, b.r);
  const double distance = std::sqrt(norm2(n));
  n *= 1.0 / distance;
  const double vn = dot(b.v - a.v, n);  // < 0: approaching
  Bookkeeping &ha = history_[i], &hb = history_[j];
  const bool tc = settings_.tc_time > 0 &&
                  (now_ - ha.last_collision < settings_.tc_time || now_ - hb.last_collision < settings_.tc_time);
  const double e = tc ? 1.0 : settings_.alpha;
  const double kick = 0.5 * (1.0 + e) * vn;
  a.v += n * kick;
  b.v -= n * kick;
  tally_.energy_loss_collisions += 0.25 * (1.0 - e * e) * vn * vn;
  tally_.virial -= distance * kick;
  ++tally_.pair_collisions;
  ++collisions_[i];
  ++collisions_[j];
  for (Bookkeeping* h : {&ha, &hb}) {
    h->rapid_collisions = now_ - h->last_collision < collapse_interval_ ? h->rapid_collisions + 1 : 0;
    h->last_collision = now_;
    if (h->rapid_collisions > kCollapseCount)
      throw RuntimeFailure(fmt::format(
          "inelastic collapse at t = {:.6g} tau: disks {} and {} collided {} times within {:.3g} tau "
          "of each other; set particles.tc_time (the TC model) to go on",
          time(), i, j, kCollapseCount, collapse_interval_));
  }
  plan_pairs(i);
  plan_boundary(i);
  schedule(i);
  plan_pairs(j);
  plan_boundary(j);
  schedule(j);
}

void Engine::hit_wall(std::int32_t i, int wall) {
  bring_to_now(i);
  Disk& d = disks_[i];
  const int axis = wall / 2, side = wall % 2;
  d.r[axis] = side ? settings_.L - 0.5 : 0.5;
  switch (settings_.walls[axis]) {
    case WallKind::elastic:
      d.v[axis] = -d.v[axis];
      break;
    case WallKind::inelastic: {
      const double before = 0.5 * d.v[axis] * d.v[axis];
      d.v[axis] = -settings_.alpha_w * d.v[axis];
      tally_.energy_loss_sidewalls += before * (1.0 - settings_.alpha_w * settings_.alpha_w);
      break;
    }
    case WallKind::thermal: {
      // Flux-weighted Maxwellian: v_n = sqrt(T) sqrt(-2 ln(1-U)); tangential Gaussian.
      const double before = 0.5 * norm2(d.v), sqrt_T = std::sqrt(settings_.wall_temperature[wall]);
      const double vn = sqrt_T * std::sqrt(-2.0 * std::log(1.0 - random_.uniform()));
      for (int b = 0; b < kDim; ++b)
        if (b != axis) d.v[b] = sqrt_T * random_.normal();
      d.v[axis] = side ? -vn : vn;
      tally_.wall_energy_in[wall] += 0.5 * norm2(d.v) - before;
      break;
    }
    case WallKind::periodic:
      break;  // never scheduled
  }
  ++tally_.wall_collisions[wall];
  ++collisions_[i];
  plan_pairs(i);
  plan_boundary(i);
  schedule(i);
}

void Engine::cross_cell(std::int32_t i, int axis, int direction) {
  bring_to_now(i);
  Disk& d = disks_[i];
  auto c = coordinates(i);
  c[axis] += direction;
  d.r[axis] = (direction > 0 ? c[axis] : c[axis] + 1) * cell_side_;  // on the boundary it crossed
  if (c[axis] == cells_) c[axis] = 0, d.r[axis] = 0.0;  // periodic wrap
  if (c[axis] < 0) c[axis] = cells_ - 1, d.r[axis] = settings_.L;
  unlink(i);
  link(i, c);
  ++tally_.cell_crossings;
  // The layer of cells that just became neighbours: one step further along `axis`, and
  // the neighbouring rows (wrapped or clipped) along every other axis.
  int along = c[axis] + direction;
  if (settings_.walls[axis] == WallKind::periodic) along = (along + cells_) % cells_;
  else if (along < 0 || along >= cells_) along = -1;  // a wall: nothing beyond
  if (along >= 0) {
    std::array<std::array<int, 3>, kDim> rows{};
    std::array<int, kDim> count{};
    for (int a = 0; a < kDim; ++a) {
      if (a == axis) rows[a][0] = along, count[a] = 1;
      else count[a] = neighbour_rows(a, c[a], rows[a]);
    }
    const Vec ri = d.r, vi = d.v;
    for_each_cell_of(rows, count, [&](std::int32_t cell) { scan_cell(i, ri, vi, cell); });
  }
  plan_boundary(i);
  schedule(i);
}

void Engine::synchronise() {
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(disks_.size()); ++i) bring_to_now(i);
  const double shift = now_;
  origin_ += shift;
  for (auto& d : disks_) d.t = 0.0, d.pair_time -= shift, d.boundary_time -= shift;
  for (auto& h : history_) h.last_collision -= shift;
  queue_.shift(shift);
  now_ = 0.0;
}

void Engine::advance_to(double t) {
  while (next_event_time() <= t) step();
  now_ = std::max(now_, t - origin_);
  synchronise();
}

double Engine::kinetic_energy() const {
  double e = 0;
  for (std::int64_t i = 0; i < size(); ++i) e += 0.5 * norm2(velocity(i));
  return e;
}

double Engine::potential_energy() const {
  if (settings_.gravity == 0.0) return 0.0;
  double e = 0;
  for (std::int64_t i = 0; i < size(); ++i) e += settings_.gravity * position(i)[1];
  return e;
}

Vec Engine::momentum() const {
  Vec p;
  for (std::int64_t i = 0; i < size(); ++i) p += velocity(i);
  return p;
}

double Engine::max_overlap() const {
  double worst = 0.0;
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(disks_.size()); ++i) {
    const Vec ri = position(i);
    for_each_neighbour_cell(coordinates(i), [&](std::int32_t cell) {
      for (std::int32_t j = head_[cell]; j >= 0; j = next_[j])
        if (j > i) worst = std::max(worst, 1.0 - std::sqrt(norm2(separation(ri, position(j)))));
    });
  }
  return worst;
}

void Engine::save(std::ostream& out) const {
  out.write(kCheckpointMagic, sizeof(kCheckpointMagic));
  write_raw(out, settings_.N);
  write_raw(out, settings_.L);
  write_raw(out, cells_);
  write_raw(out, now_);
  write_raw(out, origin_);
  write_raw(out, random_.state);
  write_raw(out, tally_);
  write_vector(out, disks_);
  write_vector(out, collisions_);
  write_vector(out, partner_collisions_);
  write_vector(out, boundary_);
  write_vector(out, history_);
  write_vector(out, head_);
  write_vector(out, next_);
  write_vector(out, previous_);
}

void Engine::load(std::istream& in) {
  char magic[sizeof(kCheckpointMagic)];
  in.read(magic, sizeof(magic));
  std::int64_t N = 0;
  double L = 0;
  int cells = 0;
  read_raw(in, N);
  read_raw(in, L);
  read_raw(in, cells);
  if (!in || std::memcmp(magic, kCheckpointMagic, sizeof(magic)) != 0 || N != settings_.N ||
      L != settings_.L || cells != cells_)
    throw RuntimeFailure("checkpoint does not match this system");
  read_raw(in, now_);
  read_raw(in, origin_);
  read_raw(in, random_.state);
  read_raw(in, tally_);
  read_vector(in, disks_);
  read_vector(in, collisions_);
  read_vector(in, partner_collisions_);
  read_vector(in, boundary_);
  read_vector(in, history_);
  read_vector(in, head_);
  read_vector(in, next_);
  read_vector(in, previous_);
  if (!in) throw RuntimeFailure("checkpoint is truncated");
  queue_.reset(static_cast<std::int32_t>(disks_.size()));
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(disks_.size()); ++i) schedule(i);
  queue_.rebuild(now_);
}

}  // namespace zerog::particles
