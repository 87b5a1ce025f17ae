#include "zerog/particles/engine.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <istream>
#include <ostream>
#include <type_traits>

#include <fmt/format.h>

#include "zerog/core/coefficients.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/core/field_file.hpp"
#include "binary_io.hpp"
#include "cell_cost.hpp"

namespace zerog::particles {
namespace {

using cell_cost::ipow;
using cell_cost::kMaxCellsPerDisk;
using cell_cost::kScalarScan;
using cell_cost::kSkinFraction;

/// The cell side is re-chosen every kAdaptEventsPerDisk * N events, among sides within a
/// factor kAdaptRange of the present one, and changed only if the model expects a gain of
/// more than kAdaptGain.
constexpr std::uint64_t kAdaptEventsPerDisk = 32;
/// Every kWideAdaptEvery-th choice looks at every side: the other storage's best side can
/// be far from the present one (a clustered gas runs in arrays of about 3 sigma or in lists
/// of about 1 sigma, with dearer sides between).
constexpr std::uint64_t kWideAdaptEvery = 8;
constexpr double kAdaptRange = 2.0;
/// The kernel scans whole blocks of this many slots: cells of more than kScalarScan disks
/// have room for whole blocks.
constexpr std::int32_t kCellBlock = 4;
/// What unused slots hold: the kernel's comparisons with NaN fail, so they never collide.
constexpr double kUnused = std::numeric_limits<double>::quiet_NaN();
/// The arena holds at most ~48 doubles a disk (room in every cell, and as much again
/// before a packing), addressed with 32 bits: kMaxParticleDisks (core, where the case
/// rules refuse more).
constexpr std::int64_t kMaxDisks = kMaxParticleDisks;
/// At most kMaxCellsPerDisk (cell_cost.hpp) cells per disk in arrays, this many in lists:
/// bounds the memory of the grid (arrays: 12 bytes an empty cell; lists: 4 bytes, and at
/// most kMaxListCells in all).
constexpr double kMaxListCellsPerDisk = 1024, kMaxListCells = 1 << 26;
/// Collisions of one disk less than this many mean free times apart count as rapid; a
/// thousand in a row is inelastic collapse.
constexpr double kCollapseFreeTimes = 1e-9;
constexpr std::uint32_t kCollapseCount = 1000;

/// Room for n disks: exactly n for those scanned inline, whole blocks for the kernel.
std::int32_t capacity_for(std::int32_t n) {
  return n <= kScalarScan ? n : (n + kCellBlock - 1) / kCellBlock * kCellBlock;
}
/// Capacities 1, ..., kScalarScan, then whole blocks, numbered from 0.
std::size_t capacity_class(std::int32_t capacity) {
  return static_cast<std::size_t>(capacity <= kScalarScan ? capacity - 1 : kScalarScan - 1 + capacity / kCellBlock);
}

/// Frees a vector's memory (assigning {} keeps it).
template <typename T>
void release(std::vector<T>& v) {
  std::vector<T>().swap(v);
}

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

/// Time from now to the contact of the frame's disk (its position already shifted to the
/// cell's periodic image) with a disk of position r and velocity v at local time t, or
/// +inf. Both disks feel the same acceleration, so their relative motion is a straight
/// line: the stable root of |r + w t|^2 = 1, receding pairs skipped, pairs overlapping by
/// round-off while approaching due at once; NaN (unused) slots fail b < 0. Branch-free, so
/// that loops over it vectorise.
template <bool Gravity>
[[gnu::always_inline]] inline double contact_time(const std::array<double, kDim>& r,
                                                  const std::array<double, kDim>& v, double t, const PairFrame& f) {
  const double dt = f.now - t;
  double rr = -1.0, b = 0.0, ww = 0.0;
#pragma GCC unroll 3
  for (int a = 0; a < kDim; ++a) {
    double d = r[a] + v[a] * dt - f.r[a];
    double w = v[a] - f.v[a];
    if constexpr (Gravity)
      if (a == 1) d -= 0.5 * f.gravity * dt * dt, w -= f.gravity * dt;
    rr += d * d, b += d * w, ww += w * w;
  }
  const double disc = b * b - ww * rr;
  const double root = rr / (std::sqrt(std::max(disc, 0.0)) - b);
  const double when = rr <= 0.0 ? 0.0 : root;
  return (b < 0.0) & (disc >= 0.0) ? when : kNever;
}

/// Slot k of a cell's store (capacity `stride`) for contact_time.
[[gnu::always_inline]] inline void load_slot(const double* __restrict store, std::int64_t stride, std::int64_t k,
                                             std::array<double, kDim>& r, std::array<double, kDim>& v, double& t) {
  for (int a = 0; a < kDim; ++a) r[a] = store[a * stride + k], v[a] = store[(kDim + a) * stride + k];
  t = store[2 * kDim * stride + k];
}

/// contact_time for every slot of whole blocks covering the n disks at `store` (capacity
/// `stride`) into `out`, the disk at `skip` (the frame's own, or -1) excluded; returns how
/// many come before `limit` (most scans find none, and then nobody searches `out`).
template <bool Gravity>
[[gnu::always_inline]] inline std::int32_t pair_times_body(const double* __restrict store, std::int32_t stride,
                                                          std::int32_t n, std::int32_t skip, double limit,
                                                          const PairFrame& frame, double* __restrict out) {
  // Locals and restrict pointers: the loop must see that nothing it writes is read again;
  // 64-bit counters and indices, as wide as the doubles (mixed widths halve the vectors).
  const PairFrame f = frame;
  std::int64_t sooner = 0;
  const std::int64_t self = skip, width = stride;
  const std::int64_t padded = (std::int64_t{n} + kCellBlock - 1) / kCellBlock * kCellBlock;
  for (std::int64_t k = 0; k < padded; ++k) {  // whole blocks: the NaN slots cost less than a remainder loop
    std::array<double, kDim> r, v;
    double t;
    load_slot(store, width, k, r, v, t);
    const double when = contact_time<Gravity>(r, v, t, f);
    out[k] = k != self ? when : kNever;
    sooner += out[k] < limit;
  }
  return static_cast<std::int32_t>(sooner);
}

// Compiled for AVX-512, AVX2 and the baseline, chosen at load time; -ffp-contract=off keeps
// the clones bitwise equal.
__attribute__((target_clones("avx512f", "avx2", "default")))
std::int32_t pair_times(const double* __restrict store, std::int32_t stride, std::int32_t n, std::int32_t skip,
                        double limit, const PairFrame& frame, double* __restrict out) {
  return pair_times_body<false>(store, stride, n, skip, limit, frame, out);
}
__attribute__((target_clones("avx512f", "avx2", "default")))
std::int32_t pair_times_in_gravity(const double* __restrict store, std::int32_t stride, std::int32_t n,
                                   std::int32_t skip, double limit, const PairFrame& frame, double* __restrict out) {
  return pair_times_body<true>(store, stride, n, skip, limit, frame, out);
}

using binary::read_raw;
using binary::read_vector;
using binary::write_raw;
using binary::write_vector;

/// The engine's part of a checkpoint (checkpoint.hpp), format 7 (the walls' momentum tally).
constexpr char kCheckpointMagic[8] = {'Z', 'E', 'R', 'O', 'G', 'E', 'D', '7'};
/// A loaded disk may hold at most this many times the largest temperature (initial, walls)
/// in kinetic energy, beside what falling through the box gives: a Maxwellian gas reaches
/// it with probability e^-1000, and no collision adds energy.
constexpr double kMaxEnergyInTemperatures = 1000;
/// A loaded state may place disks this far (in sigma, per sigma of box side) past their
/// cells' edges, or their planned contacts and crossings this far off; round-off is ~1e-16.
constexpr double kLoadTolerancePerSide = 1e-9;
/// A loaded state may overlap disks by at most this (in sigma): a hundred times the
/// round-off overlaps of long runs (below 1e-10, the engine's tests).
constexpr double kLoadOverlap = 1e-8;

}  // namespace

EngineSettings EngineSettings::from_case(const Case& c) {
  EngineSettings s;
  s.N = c.derived.N;
  s.L = c.derived.L_sigma;
  s.walls = {c.walls.x, c.walls.y};
  s.alpha = c.physics.alpha;
  s.alpha_w = c.physics.alpha_w;
  s.wall_temperature = {c.physics.T_wall, c.physics.T_wall, c.physics.T_bottom, c.physics.T_top};
  s.wall_velocity = {0, 0, c.physics.U_bottom, c.physics.U_top};
  s.temperature_wave = c.physics.T_wave;
  s.T_initial = c.physics.T_wall;
  s.gravity = c.physics.gravity;
  s.tc_time = c.particles.tc_time;
  s.cell_size = c.particles.cell_size;
  s.storage = c.particles.storage == "arrays"  ? CellStorage::arrays
              : c.particles.storage == "lists" ? CellStorage::lists
                                               : CellStorage::automatic;
  s.seed = c.particles.seed;
  if (!c.particles.start_from.empty()) {
    const Configuration start = read_configuration_file(c.particles.start_from, kMaxDisks);
    const std::string key = fmt::format("particles.start_from = \"{}\"", c.particles.start_from);
    if (static_cast<std::int64_t>(start.disks()) != s.N)
      throw InputError(fmt::format("{}: a configuration of {} disks; the case has N = {}", key, start.disks(), s.N));
    if (std::abs(start.L_sigma - s.L) > 1e-12 * s.L)
      throw InputError(fmt::format("{}: a configuration in a box of side {:.17g} sigma; the case's is {:.17g}", key,
                                   start.L_sigma, s.L));
    for (std::size_t i = 0; i < start.disks(); ++i) {
      s.start_positions.push_back({start.positions[2 * i], start.positions[2 * i + 1]});
      s.start_velocities.push_back({start.velocities[2 * i], start.velocities[2 * i + 1]});
    }
  }
  return s;
}

Engine::Engine(const EngineSettings& settings) : settings_(settings), random_(settings.seed) {
  const auto n = static_cast<std::size_t>(settings.N);
  any_periodic_ = std::any_of(settings.walls.begin(), settings.walls.end(),
                              [](WallKind w) { return w == WallKind::periodic; });
  if (settings.N > kMaxDisks)
    throw InputError(fmt::format("physics: N = {} disks; the particle engine takes at most {} (its cell storage "
                                 "is addressed with 32 bits)", settings.N, kMaxDisks));
  if (any_periodic_ && settings.L < 3.0)
    throw InputError(fmt::format("a periodic box needs a side of at least 3 sigma (L = {:.6g})", settings.L));
  min_cells_per_side_ = any_periodic_ ? 3 : 1;  // a periodic axis needs three distinct rows
  const int fewest = min_cells_per_side_;
  const auto most_cells = [&](double cells) {
    const double by_memory = std::pow(cells, 1.0 / kDim);
    return std::clamp(static_cast<int>(std::min(std::floor(settings.L), by_memory)), fewest, 32767);
  };
  max_cells_per_side_ = {most_cells(kMaxCellsPerDisk * std::max<double>(settings.N, 1)),
                         most_cells(std::min(kMaxListCellsPerDisk * std::max<double>(settings.N, 1), kMaxListCells))};
  const double density = static_cast<double>(settings.N) / std::pow(settings.L, kDim);
  collapse_interval_ = kCollapseFreeTimes / (2.0 * std::sqrt(std::numbers::pi) * density *
                                             std::sqrt(std::max(settings.T_initial, 1e-300)));
  disks_.resize(n);
  collisions_.assign(n, 0);
  collisions_at_adapt_.assign(n, 0);
  history_.resize(n);
  const auto cells_for_side = [&](double side) {
    return std::clamp(static_cast<int>(std::floor(settings.L / side)), fewest, 32767);
  };
  // Placing needs a grid: the given one, or cells of about one disk each.
  const int placing = settings.cell_size > 0
                          ? cells_for_side(settings.cell_size)
                          : std::min(cells_for_side(std::max(1.0, 1.0 / std::sqrt(density))), max_cells_per_side_[0]);
  set_grid({placing, CellStorage::arrays});
  place_disks();
  queue_.reset(static_cast<std::int32_t>(n));
  if (settings.cell_size <= 0) {
    adapt_interval_ = kAdaptEventsPerDisk * std::max<std::uint64_t>(n, 1);
  }
  rebin_all(settings.cell_size > 0 ? grid_for_cost(cells_, cells_, false)
                                   : grid_for_cost(fewest, most_cells_per_side(), false));
}

void Engine::set_grid(const Grid& grid) {
  storage_ = grid.storage;
  cells_ = grid.cells_per_side;
  cell_side_ = settings_.L / cells_;
  skin_ = kSkinFraction * std::max(cell_side_ - 1.0, 0.0);
  for (int a = 0; a < kDim; ++a) {
    // Walls bound the first and last rows; a periodic seam gets no skin, so that positions
    // stay in [0, L].
    const bool walled = settings_.walls[a] != WallKind::periodic;
    lower_bound_[a].resize(static_cast<std::size_t>(cells_));
    upper_bound_[a].resize(static_cast<std::size_t>(cells_));
    for (int c = 0; c < cells_; ++c) {
      lower_bound_[a][c] = c == 0 ? (walled ? 0.5 : 0.0) : c * cell_side_ - skin_;
      upper_bound_[a][c] = c == cells_ - 1 ? (walled ? settings_.L - 0.5 : settings_.L) : (c + 1) * cell_side_ + skin_;
    }
  }
  const auto count = static_cast<std::size_t>(ipow(cells_, kDim));
  free_places_.clear();
  if (storage_ == CellStorage::lists) {
    heads_.assign(count, -1);
    listed_.resize(disks_.size());
    next_.resize(disks_.size());
    previous_.resize(disks_.size());
    release(cells_store_);
    release(arena_);
    release(spare_arena_);
  } else {
    cells_store_.assign(count, Cell{});
    arena_.clear();
    spare_arena_.clear();
    release(heads_);
    release(listed_);
    release(next_);
    release(previous_);
  }
}

void Engine::grow(Cell& cell) {
  const std::int32_t capacity = capacity_for(cell.size + 1 + cell.size / 2);
  const auto room = static_cast<std::size_t>(kFields) * capacity;
  const std::size_t wanted = capacity_class(capacity);
  std::uint32_t offset;
  if (wanted < free_places_.size() && !free_places_[wanted].empty()) {  // the latest left by another cell
    offset = free_places_[wanted].back();
    free_places_[wanted].pop_back();
  } else {
    if (arena_.size() + room > arena_.capacity()) {  // cheaper than moving the arena as it is
      pack_arena();
      if (cell.size < cell.capacity) return;  // the packing gave it room
    }
    if (arena_.size() + room > std::numeric_limits<std::uint32_t>::max())
      throw RuntimeFailure(fmt::format("{} disks need more cell storage than this engine addresses", disks_.size()));
    offset = static_cast<std::uint32_t>(arena_.size());
    arena_.resize(arena_.size() + room);
  }
  std::fill_n(arena_.data() + offset, room, kUnused);
  copy_slots(cell, arena_.data() + offset, capacity);
  if (cell.capacity > 0) {
    const std::size_t left = capacity_class(cell.capacity);
    if (free_places_.size() <= left) free_places_.resize(left + 1);
    free_places_[left].push_back(cell.offset);
  }
  cell.offset = offset;
  cell.capacity = capacity;
}

void Engine::copy_slots(const Cell& cell, double* to, std::int32_t capacity) const {
  const double* from = field(cell, 0);
  for (int f = 0; f < kFields; ++f)
    for (std::int32_t k = 0; k < cell.size; ++k) to[f * capacity + k] = from[f * cell.capacity + k];
}

void Engine::pack_arena() {
  // Room for one more disk in every occupied cell, so that few cells move before the next
  // packing; into the spare buffer, whose pages are already mapped.
  const auto room_for = [](const Cell& cell) { return cell.size > 0 ? capacity_for(cell.size + 1) : 0; };
  std::size_t total = 0;
  for (const Cell& cell : cells_store_) total += static_cast<std::size_t>(kFields) * room_for(cell);
  spare_arena_.reserve(2 * total);  // the cells that move before the next packing
  spare_arena_.assign(total, kUnused);
  std::size_t at = 0;
  for (Cell& cell : cells_store_) {
    const std::int32_t capacity = room_for(cell);
    copy_slots(cell, spare_arena_.data() + at, capacity);
    cell.offset = static_cast<std::uint32_t>(at);
    cell.capacity = capacity;
    at += static_cast<std::size_t>(kFields) * capacity;
  }
  arena_.swap(spare_arena_);
  free_places_.clear();
}

std::int32_t Engine::cell_index(const CellCoordinates& c) const {
  std::int32_t index = 0;
  for (int a = kDim - 1; a >= 0; --a) index = index * cells_ + c[a];
  return index;
}

Engine::CellCoordinates Engine::coordinates(std::int32_t i) const {
  CellCoordinates c{};
  for (int a = 0; a < kDim; ++a) c[a] = disks_[i].coords[a];
  return c;
}

Engine::CellCoordinates Engine::cell_of(const Vec& r) const {
  CellCoordinates c{};
  for (int a = 0; a < kDim; ++a) c[a] = std::clamp(static_cast<int>(r[a] / cell_side_), 0, cells_ - 1);
  return c;
}

int Engine::neighbour_rows(int axis, int centre, NeighbourRows& rows, int first, int last) const {
  int count = 0;
  for (int o = first; o <= last; ++o) {
    int x = centre + o;
    double offset = 0.0;  // where the row's disks appear, seen from the centre row
    if (settings_.walls[axis] == WallKind::periodic) {
      if (x < 0) x += cells_, offset = -settings_.L;
      else if (x >= cells_) x -= cells_, offset = settings_.L;
    } else if (x < 0 || x >= cells_) {
      continue;
    }
    rows.index[axis][count] = x;
    rows.offset[axis][count++] = offset;
  }
  rows.count[axis] = count;
  return count;
}

template <typename Visit>
void Engine::for_each_cell_of(const NeighbourRows& rows, Visit&& visit) const {
  if constexpr (kDim == 2) {
    Vec offset;
    for (int j = 0; j < rows.count[1]; ++j) {
      const std::int32_t base = rows.index[1][j] * cells_;
      offset[1] = rows.offset[1][j];
      for (int i = 0; i < rows.count[0]; ++i) {
        offset[0] = rows.offset[0][i];
        visit(base + rows.index[0][i], offset);
      }
    }
  } else {
    int total = 1;
    for (int a = 0; a < kDim; ++a) total *= rows.count[a];
    for (int k = 0; k < total; ++k) {
      CellCoordinates n{};
      Vec offset;
      for (int a = 0, code = k; a < kDim; ++a) {
        n[a] = rows.index[a][code % rows.count[a]], offset[a] = rows.offset[a][code % rows.count[a]];
        code /= rows.count[a];
      }
      visit(cell_index(n), offset);
    }
  }
}

template <typename Visit>
void Engine::for_each_neighbour_cell(const CellCoordinates& c, Visit&& visit) const {
  if constexpr (kDim == 2) {
    if (away_from_edges(c)) {
      // Away from walls and seams (most cells): the block around c, nothing shifted.
      const Vec unshifted;
      for (std::int32_t row = cell_index(c) - cells_ - 1, end = row + 3 * cells_; row != end; row += cells_)
        for (std::int32_t k = row; k < row + 3; ++k) visit(k, unshifted);
      return;
    }
  }
  NeighbourRows rows;
  for (int a = 0; a < kDim; ++a) neighbour_rows(a, c[a], rows);
  for_each_cell_of(rows, visit);
}

template <typename Visit>
void Engine::for_each_disk_in(std::int32_t index, Visit&& visit) const {
  if (storage_ == CellStorage::lists) {
    for (std::int32_t k = heads_[index]; k >= 0; k = next_[k]) visit(k);
    return;
  }
  const Cell& cell = cells_store_[index];
  for (std::int32_t k = 0; k < cell.size; ++k) visit(static_cast<std::int32_t>(field(cell, kFieldId)[k]));
}

void Engine::link(std::int32_t i, const CellCoordinates& coords) {
  Disk& d = disks_[i];
  d.cell = cell_index(coords);
  for (int a = 0; a < kDim; ++a) d.coords[a] = static_cast<std::int16_t>(coords[a]);
  std::int32_t& head = heads_[d.cell];
  previous_[i] = -1;
  next_[i] = head;
  if (head >= 0) previous_[head] = i;
  head = i;
}

void Engine::insert(std::int32_t i, const CellCoordinates& coords, const Vec& r, const Vec& v, double t) {
  if (storage_ == CellStorage::lists) {
    double* s = listed_[i].state;
    for (int a = 0; a < kDim; ++a) s[kFieldR + a] = r[a], s[kFieldV + a] = v[a];
    s[kFieldT] = t;
    return link(i, coords);
  }
  Disk& d = disks_[i];
  d.cell = cell_index(coords);
  for (int a = 0; a < kDim; ++a) d.coords[a] = static_cast<std::int16_t>(coords[a]);
  Cell& cell = cells_store_[d.cell];
  if (cell.size == cell.capacity) grow(cell);
  d.slot = cell.size++;
  for (int a = 0; a < kDim; ++a) field(cell, kFieldR + a)[d.slot] = r[a], field(cell, kFieldV + a)[d.slot] = v[a];
  field(cell, kFieldT)[d.slot] = t;
  field(cell, kFieldId)[d.slot] = i;
}

void Engine::remove(std::int32_t i) {
  const Disk& d = disks_[i];
  if (storage_ == CellStorage::lists) {
    const std::int32_t before = previous_[i], after = next_[i];
    if (before >= 0) next_[before] = after;
    else heads_[d.cell] = after;
    if (after >= 0) previous_[after] = before;
    return;
  }
  Cell& cell = cells_store_[d.cell];
  const std::int32_t last = --cell.size;
  if (d.slot != last) {
    for (int f = 0; f < kFields; ++f) field(cell, f)[d.slot] = field(cell, f)[last];
    disks_[static_cast<std::int32_t>(field(cell, kFieldId)[d.slot])].slot = d.slot;
  }
  for (int a = 0; a < kDim; ++a) field(cell, kFieldR + a)[last] = kUnused;
}

void Engine::place_disks() {
  const double L = settings_.L;
  std::array<double, kDim> low{}, span{};
  for (int a = 0; a < kDim; ++a) {
    const bool walled = settings_.walls[a] != WallKind::periodic;
    low[a] = walled ? 0.5 : 0.0;
    span[a] = walled ? L - 1.0 : L;
  }
  auto fits = [&](const Vec& r, double least_distance) {
    bool free = true;
    for_each_neighbour_cell(cell_of(r), [&](std::int32_t index, const Vec&) {
      for_each_disk_in(index, [&](std::int32_t j) {
        Vec other;
        for (int a = 0; a < kDim; ++a) other[a] = state(j)[kFieldR + a];
        if (norm2(separation(r, other)) < least_distance * least_distance) free = false;
      });
    });
    return free;
  };
  if (!settings_.start_positions.empty()) {
    place_given_disks(low, span, [&](const Vec& r) { return fits(r, 1.0 - kLoadOverlap); });
    return;
  }
  // Random sequential insertion; a square lattice with shuffled sites where it jams.
  // Velocities are drawn afterwards, so the cells hold zeros until then.
  const auto n = static_cast<std::int32_t>(disks_.size());
  std::vector<Vec> position(static_cast<std::size_t>(n));
  std::int64_t attempts = 0, budget = 200 * static_cast<std::int64_t>(n) + 1000;
  std::int32_t placed = 0;
  for (; placed < n && attempts < budget; ++attempts) {
    Vec r;
    for (int a = 0; a < kDim; ++a) r[a] = low[a] + span[a] * random_.uniform();
    if (!fits(r, 1.0 + 1e-9)) continue;
    position[placed] = r;
    insert(placed, cell_of(r), r, Vec{}, 0.0);
    ++placed;
  }
  if (placed < n) {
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
      position[i][0] = low[0] + (sites[i] % per_side + 0.5) * spacing;
      position[i][1] = low[1] + (sites[i] / per_side + 0.5) * spacing;
    }
  }
  // Maxwellian velocities at T_initial; zero total momentum where the walls conserve it;
  // then scaled so the kinetic temperature is exactly T_initial.
  std::vector<Vec> velocity(static_cast<std::size_t>(n));
  Vec mean;
  for (auto& v : velocity) {
    for (int a = 0; a < kDim; ++a) v[a] = random_.normal() * std::sqrt(settings_.T_initial);
    mean += v;
  }
  mean *= 1.0 / n;
  double sum_v2 = 0;
  for (auto& v : velocity) {
    for (int a = 0; a < kDim; ++a)
      if (conserves_momentum(settings_, a)) v[a] -= mean[a];
    sum_v2 += norm2(v);
  }
  const double scale = sum_v2 > 0 ? std::sqrt(kDim * n * settings_.T_initial / sum_v2) : 1.0;
  set_grid({cells_, storage_});
  for (std::int32_t i = 0; i < n; ++i) insert(i, cell_of(position[i]), position[i], velocity[i] * scale, 0.0);
}

void Engine::place_given_disks(const std::array<double, kDim>& low, const std::array<double, kDim>& span,
                               const std::function<bool(const Vec&)>& fits) {
  const auto n = static_cast<std::int32_t>(disks_.size());
  const auto& r0 = settings_.start_positions;
  const auto& v0 = settings_.start_velocities;
  if (r0.size() != disks_.size() || v0.size() != disks_.size())
    throw InputError(fmt::format("particles.start_from: {} positions and {} velocities for {} disks", r0.size(),
                                 v0.size(), disks_.size()));
  const double tolerance = kLoadTolerancePerSide * settings_.L;
  for (std::int32_t i = 0; i < n; ++i) {
    Vec r = r0[i];
    for (int a = 0; a < kDim; ++a) {  // round-off past a wall's contact is put back on it
      if (!(r[a] >= low[a] - tolerance && r[a] <= low[a] + span[a] + tolerance) ||
          !std::isfinite(v0[i][a]) || std::abs(v0[i][a]) > 1e150)
        throw InputError(fmt::format("particles.start_from: disk {} at ({:.17g}, {:.17g}) with velocity ({:.6g}, {:.6g}) "
                                     "is not in the case's box (its centres from {} to {} sigma) or not moving finitely",
                                     i, r0[i][0], r0[i][1], v0[i][0], v0[i][1], low[a], low[a] + span[a]));
      r[a] = std::clamp(r[a], low[a], settings_.walls[a] == WallKind::periodic ? std::nextafter(low[a] + span[a], 0.0)
                                                                                 : low[a] + span[a]);
    }
    if (!fits(r))
      throw InputError(fmt::format("particles.start_from: disk {} overlaps another by more than {:g} sigma", i,
                                   kLoadOverlap));
    insert(i, cell_of(r), r, v0[i], 0.0);
  }
}

Engine::Grid Engine::grid_for_cost(int fewest, int most, bool keep_unless_gain) const {
  // Event rates are those measured since the last choice, or the uniform gas's at start.
  const auto n = static_cast<std::int32_t>(disks_.size());
  const double elapsed = time() - adapted_at_;
  const double density = static_cast<double>(n) / std::pow(settings_.L, kDim);
  const double phi = density * std::numbers::pi / 4.0;
  const double chi = contact_value(phi);
  cell_cost::Gas gas;
  gas.L = settings_.L;
  gas.positions.resize(static_cast<std::size_t>(n));
  gas.speeds.resize(static_cast<std::size_t>(n));
  gas.rates.resize(static_cast<std::size_t>(n));
  for (std::int32_t i = 0; i < n; ++i) {
    gas.positions[i] = position(i);
    const Vec v = velocity(i);
    gas.speeds[i] = 0;
    for (int a = 0; a < kDim; ++a) gas.speeds[i] += std::abs(v[a]);
    gas.rates[i] = elapsed > 0 ? static_cast<std::uint32_t>(collisions_[i] - collisions_at_adapt_[i]) / elapsed
                               : 2.0 * std::sqrt(std::numbers::pi) * density * chi * std::sqrt(settings_.T_initial);
  }
  const bool fixed = settings_.cell_size > 0;  // a side the settings fix: either storage, whatever its memory
  const auto allowed = [&](int m, CellStorage storage) {
    return (settings_.storage == CellStorage::automatic || settings_.storage == storage) &&
           (fixed || m <= max_cells_per_side_[storage == CellStorage::lists]);
  };
  const auto present = keep_unless_gain ? std::optional<Grid>(Grid{cells_, storage_}) : std::nullopt;
  return cell_cost::choose_grid(gas, fewest, most, allowed, present).value_or(Grid{cells_, storage_});
}

void Engine::adapt_grid() {
  const bool wide = tally_.events / adapt_interval_ % kWideAdaptEvery == 0;
  const int low = wide ? min_cells_per_side_
                       : std::max(min_cells_per_side_, static_cast<int>(std::floor(cells_ / kAdaptRange)));
  const int high = wide ? most_cells_per_side()
                        : std::min(most_cells_per_side(), static_cast<int>(std::ceil(cells_ * kAdaptRange)));
  const Grid chosen = grid_for_cost(low, high, true);
  collisions_at_adapt_ = collisions_;
  adapted_at_ = time();
  if (chosen.cells_per_side != cells_ || chosen.storage != storage_) rebin_all(chosen);
}

void Engine::rebin_all(const Grid& grid) {
  const auto n = static_cast<std::int32_t>(disks_.size());
  std::vector<Vec> r(static_cast<std::size_t>(n)), v(static_cast<std::size_t>(n));
  for (std::int32_t i = 0; i < n; ++i) r[i] = position(i), v[i] = velocity(i);
  set_grid(grid);
  for (std::int32_t i = 0; i < n; ++i) insert(i, cell_of(r[i]), r[i], v[i], now_);
  if (storage_ == CellStorage::arrays) pack_arena();
  for (std::int32_t i = 0; i < n; ++i) {
    plan_pairs(i);
    plan_boundary(i);
    schedule(i);
  }
  queue_.rebuild(now_);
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
  const auto s = state(i);
  const double dt = now_ - s[kFieldT];
  if (dt != 0.0) {
    for (int a = 0; a < kDim; ++a) s[kFieldR + a] += s[kFieldV + a] * dt;
    if (settings_.gravity != 0.0) {
      s[kFieldR + 1] -= 0.5 * settings_.gravity * dt * dt;
      s[kFieldV + 1] -= settings_.gravity * dt;
    }
  }
  s[kFieldT] = now_;
}

void Engine::set_velocity(std::int32_t i, const Vec& v) {
  const auto s = state(i);
  for (int a = 0; a < kDim; ++a) s[kFieldV + a] = v[a];
}

Vec Engine::position(std::int64_t i) const { return position_local(i, now_); }
Vec Engine::velocity(std::int64_t i) const { return velocity_local(i, now_); }
Vec Engine::position_at(std::int64_t i, double t) const { return position_local(i, t - origin_); }
Vec Engine::velocity_at(std::int64_t i, double t) const { return velocity_local(i, t - origin_); }

Vec Engine::position_local(std::int64_t i, double t) const {
  const auto s = state(static_cast<std::int32_t>(i));
  const double dt = t - s[kFieldT];
  Vec r;
  for (int a = 0; a < kDim; ++a) r[a] = s[kFieldR + a] + s[kFieldV + a] * dt;
  if (settings_.gravity != 0.0) r[1] -= 0.5 * settings_.gravity * dt * dt;
  return r;
}

Vec Engine::velocity_local(std::int64_t i, double t) const {
  const auto s = state(static_cast<std::int32_t>(i));
  Vec v;
  for (int a = 0; a < kDim; ++a) v[a] = s[kFieldV + a];
  if (settings_.gravity != 0.0) v[1] -= settings_.gravity * (t - s[kFieldT]);
  return v;
}

PairFrame Engine::frame_of(std::int32_t i) const {
  PairFrame frame;
  const auto s = state(i);
  const double dt = now_ - s[kFieldT];
  for (int a = 0; a < kDim; ++a) frame.r[a] = s[kFieldR + a] + s[kFieldV + a] * dt, frame.v[a] = s[kFieldV + a];
  if (settings_.gravity != 0.0) frame.r[1] -= 0.5 * settings_.gravity * dt * dt, frame.v[1] -= settings_.gravity * dt;
  frame.now = now_;
  frame.gravity = settings_.gravity;
  return frame;
}

template <bool Gravity, bool Lists>
[[gnu::always_inline]] inline void Engine::scan_cell(const PairFrame& frame, const Vec& offset, std::int32_t index,
                                                     std::int32_t skip, PairSearch& search) {
  const auto scan = [&](const PairFrame& f) {
    if constexpr (Lists) scan_list<Gravity>(index, f, skip, search);
    else scan_slots<Gravity>(cells_store_[index], f, index, skip, search);
  };
  if (std::any_of(offset.c.begin(), offset.c.end(), [](double o) { return o != 0.0; })) {
    PairFrame shifted = frame;  // the disk as the cell's disks see it, across a periodic boundary
    for (int a = 0; a < kDim; ++a) shifted.r[a] -= offset[a];
    return scan(shifted);
  }
  scan(frame);
}

template <bool Gravity>
[[gnu::always_inline]] inline void Engine::scan_list(std::int32_t index, const PairFrame& frame, std::int32_t self,
                                                     PairSearch& search) const {
  for (std::int32_t k = heads_[index]; k >= 0; k = next_[k]) {
    if (k == self) continue;
    const ListedDisk& other = listed_[k];
    std::array<double, kDim> r, v;
    for (int a = 0; a < kDim; ++a) r[a] = other.state[kFieldR + a], v[a] = other.state[kFieldV + a];
    const double when = contact_time<Gravity>(r, v, other.state[kFieldT], frame);
    if (when < search.earliest) search = {when, index, k};
  }
}

template <std::size_t Count>
void Engine::search_lists(std::int32_t i, PairSearch search, const std::array<std::int32_t, Count>& cells) {
  // One plain loop over the cells' lists, nothing shifted: what most plans and crossings
  // of a dense gas need, without the general walk's per-cell work.
  const PairFrame frame = frame_of(i);
  const auto scan = [&](auto gravity) {
    for (const std::int32_t cell : cells) scan_list<decltype(gravity)::value>(cell, frame, i, search);
  };
  if (settings_.gravity != 0.0) scan(std::true_type{});
  else scan(std::false_type{});
  take_partner(i, search);
}

template <bool Gravity>
[[gnu::always_inline]] inline void Engine::scan_slots(const Cell& cell, const PairFrame& frame, std::int32_t index,
                                                      std::int32_t skip_slot, PairSearch& search) {
  const double* store = field(cell, 0);
  if (cell.size <= kScalarScan) {  // a call into the vector kernel costs more than these few
    for (std::int32_t k = 0; k < cell.size; ++k) {
      if (k == skip_slot) continue;
      std::array<double, kDim> r, v;
      double t;
      load_slot(store, cell.capacity, k, r, v, t);
      const double when = contact_time<Gravity>(r, v, t, frame);
      if (when < search.earliest) search = {when, index, k};
    }
    return;
  }
  scan_with_kernel<Gravity>(cell, frame, index, skip_slot, search);
}

template <bool Gravity>
[[gnu::noinline]] void Engine::scan_with_kernel(const Cell& cell, const PairFrame& frame, std::int32_t index,
                                                std::int32_t skip_slot, PairSearch& search) {
  // Out of line: the inline scan of small cells, the common case in dense gases, stays a
  // leaf without the spills around this call.
  const auto capacity = static_cast<std::size_t>(cell.capacity);
  if (scratch_.size() < capacity) scratch_.resize(capacity);
  const auto kernel = Gravity ? pair_times_in_gravity : pair_times;
  if (kernel(field(cell, 0), cell.capacity, cell.size, skip_slot, search.earliest, frame, scratch_.data()) == 0) return;
  const auto best = static_cast<std::int32_t>(std::min_element(scratch_.begin(), scratch_.begin() + cell.size) -
                                              scratch_.begin());
  search = {scratch_[best], index, best};
}

void Engine::take_partner(std::int32_t i, const PairSearch& search) {
  if (search.cell < 0) return;
  Plan& d = plan(i);
  const auto j = storage_ == CellStorage::lists
                     ? search.slot
                     : static_cast<std::int32_t>(field(cells_store_[search.cell], kFieldId)[search.slot]);
  d.pair_time = now_ + search.earliest;
  d.partner = j;
  d.partner_collisions = collisions_[j];
}

template <typename ForCells>
void Engine::search_pairs(std::int32_t i, PairSearch search, ForCells&& for_cells) {
  const PairFrame frame = frame_of(i);
  const std::int32_t own = disks_[i].cell, own_slot = disks_[i].slot;
  const auto scan = [&](auto gravity, auto lists) {
    for_cells([&](std::int32_t cell, const Vec& offset) {
      if constexpr (decltype(lists)::value) {
        if (heads_[cell] >= 0) scan_cell<decltype(gravity)::value, true>(frame, offset, cell, i, search);
      } else if (cells_store_[cell].size > 0) {
        scan_cell<decltype(gravity)::value, false>(frame, offset, cell, cell == own ? own_slot : -1, search);
      }
    });
  };
  const bool lists = storage_ == CellStorage::lists;
  if (settings_.gravity != 0.0) {
    if (lists) scan(std::true_type{}, std::true_type{});
    else scan(std::true_type{}, std::false_type{});
  } else if (lists) {
    scan(std::false_type{}, std::true_type{});
  } else {
    scan(std::false_type{}, std::false_type{});
  }
  take_partner(i, search);
}

void Engine::plan_pairs(std::int32_t i) {
  Plan& p = plan(i);
  p.pair_time = kNever;
  p.partner = -1;
  const CellCoordinates c = coordinates(i);
  if (kDim == 2 && storage_ == CellStorage::lists && away_from_edges(c)) {
    const std::int32_t centre = cell_index(c), row = cells_;  // the order of the general walk
    return search_lists(i, PairSearch{},
                        std::array<std::int32_t, 9>{centre - row - 1, centre - row, centre - row + 1, centre - 1, centre,
                                                    centre + 1, centre + row - 1, centre + row, centre + row + 1});
  }
  search_pairs(i, PairSearch{}, [&](auto&& visit) { for_each_neighbour_cell(c, visit); });
}

void Engine::plan_boundary(std::int32_t i) {
  // Called with disk i brought to now.
  Disk& d = disks_[i];
  const auto s = state(i);
  double earliest = kNever;
  std::uint8_t kind = 0;
  const double acc_y = -settings_.gravity;
  for (int a = 0; a < kDim; ++a) {
    const int c = d.coords[a];
    const bool walled = settings_.walls[a] != WallKind::periodic;
    const bool wall_above = walled && c == cells_ - 1, wall_below = walled && c == 0;
    const double lower = lower_bound_[a][c], upper = upper_bound_[a][c];
    const double v = s[kFieldV + a], x = s[kFieldR + a];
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
  plan(i).boundary_time = now_ + earliest;
  d.boundary = kind;
}

void Engine::schedule(std::int32_t i) {
  const Plan& p = plan(i);
  queue_.update(i, std::min(p.pair_time, p.boundary_time));
}

void Engine::step() {
  const std::int32_t i = queue_.top();
  now_ = queue_.top_time();
  if (!std::isfinite(now_))
    throw RuntimeFailure("no event left to process: every disk is at rest");
  ++tally_.events;
  const Plan& p = plan(i);
  if (p.pair_time <= p.boundary_time) {
    const std::int32_t j = p.partner;
    if (collisions_[j] != p.partner_collisions) {
      ++tally_.stale_events;
      plan_pairs(i);
      schedule(i);
    } else {
      collide(i, j);
    }
  } else {
    const std::uint8_t kind = disks_[i].boundary;
    const int axis = kind & kAxisMask, upward = (kind & kUpward) != 0;
    if (kind & kWall) hit_wall(i, 2 * axis + upward);
    else cross_cell(i, axis, upward ? 1 : -1);
  }
  if (tally_.events % kResetEvents == 0) synchronise();
  if (adapt_interval_ != 0 && tally_.events % adapt_interval_ == 0) adapt_grid();
}

void Engine::collide(std::int32_t i, std::int32_t j) {
  bring_to_now(i);
  bring_to_now(j);
  const Vec ri = position(i), rj = position(j);
  Vec va = velocity(i), vb = velocity(j);
  Vec n = separation(ri, rj);
  const double distance = std::sqrt(norm2(n));
  n *= 1.0 / distance;
  const double vn = dot(vb - va, n);  // < 0: approaching
  Bookkeeping &ha = history_[i], &hb = history_[j];
  const bool tc = settings_.tc_time > 0 &&
                  (now_ - ha.last_collision < settings_.tc_time || now_ - hb.last_collision < settings_.tc_time);
  const double e = tc ? 1.0 : settings_.alpha;
  const double kick = 0.5 * (1.0 + e) * vn;
  va += n * kick;
  vb -= n * kick;
  set_velocity(i, va);
  set_velocity(j, vb);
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
  const int axis = wall / 2, side = wall % 2;
  state(i)[kFieldR + axis] = side ? settings_.L - 0.5 : 0.5;
  Vec v = velocity(i);
  const Vec incoming = v;
  switch (settings_.walls[axis]) {
    case WallKind::elastic:
      v[axis] = -v[axis];
      break;
    case WallKind::inelastic: {
      const double before = 0.5 * v[axis] * v[axis];
      v[axis] = -settings_.alpha_w * v[axis];
      tally_.energy_loss_sidewalls += before * (1.0 - settings_.alpha_w * settings_.alpha_w);
      break;
    }
    case WallKind::thermal: {
      // Flux-weighted Maxwellian: v_n = sqrt(T) sqrt(-2 ln(1-U)); tangential Gaussian about
      // the wall's own velocity.
      double T_w = settings_.wall_temperature[wall];
      if (axis == 1 && settings_.temperature_wave != 0.0)  // no cos on the hot path without a wave
        T_w *= 1.0 + settings_.temperature_wave * std::cos(2.0 * std::numbers::pi * state(i)[kFieldR] / settings_.L);
      const double before = 0.5 * norm2(v), sqrt_T = std::sqrt(T_w);
      const double vn = sqrt_T * std::sqrt(-2.0 * std::log(1.0 - random_.uniform()));
      for (int b = 0; b < kDim; ++b)
        if (b != axis) v[b] = settings_.wall_velocity[wall] + sqrt_T * random_.normal();
      v[axis] = side ? -vn : vn;
      tally_.wall_energy_in[wall] += 0.5 * norm2(v) - before;
      break;
    }
    case WallKind::periodic:
      break;  // never scheduled
  }
  set_velocity(i, v);
  for (int b = 0; b < kDim; ++b) tally_.wall_momentum_in[wall][b] += v[b] - incoming[b];
  ++tally_.wall_collisions[wall];
  ++collisions_[i];
  plan_pairs(i);
  plan_boundary(i);
  schedule(i);
}

void Engine::cross_cell(std::int32_t i, int axis, int direction) {
  bring_to_now(i);
  auto c = coordinates(i);
  double x = direction > 0 ? upper_bound_[axis][c[axis]] : lower_bound_[axis][c[axis]];  // on the boundary it crossed
  c[axis] += direction;
  if (c[axis] == cells_) c[axis] = 0, x = 0.0;  // periodic wrap
  if (c[axis] < 0) c[axis] = cells_ - 1, x = settings_.L;
  if (storage_ == CellStorage::lists) {  // the record stays; only its links change
    remove(i);
    state(i)[kFieldR + axis] = x;
    link(i, c);
  } else {
    Vec r = position(i);
    const Vec v = velocity(i);
    r[axis] = x;
    remove(i);
    insert(i, c, r, v, now_);
  }
  ++tally_.cell_crossings;
  // The layer of cells that just became neighbours: one step further along `axis`, and
  // the neighbouring rows (wrapped or clipped) along every other axis; the planned pair
  // event stands unless beaten.
  const PairSearch planned{plan(i).pair_time - now_};
  if (kDim == 2 && away_from_edges(c)) {
    // Most crossings: three cells in a row, nothing shifted, in the order of the general walk.
    const std::int32_t centre = cell_index(c) + (axis == 0 ? direction : direction * cells_);
    const std::int32_t step = axis == 0 ? cells_ : 1;
    if (storage_ == CellStorage::lists) {
      search_lists(i, planned, std::array<std::int32_t, 3>{centre - step, centre, centre + step});
    } else {
      search_pairs(i, planned, [&](auto&& visit) {
        const Vec unshifted;
        for (std::int32_t k = centre - step; k <= centre + step; k += step) visit(k, unshifted);
      });
    }
  } else {
    NeighbourRows rows;
    for (int a = 0; a < kDim; ++a)
      if (a != axis) neighbour_rows(a, c[a], rows);
    if (neighbour_rows(axis, c[axis], rows, direction, direction) > 0)  // none beyond a wall
      search_pairs(i, planned, [&](auto&& visit) { for_each_cell_of(rows, visit); });
  }
  plan_boundary(i);
  schedule(i);
}

void Engine::synchronise() {
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(disks_.size()); ++i) bring_to_now(i);
  const double shift = now_;
  origin_ += shift;
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(disks_.size()); ++i) state(i)[kFieldT] = 0.0;
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(disks_.size()); ++i)
    plan(i).pair_time -= shift, plan(i).boundary_time -= shift;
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
    for_each_neighbour_cell(coordinates(i), [&](std::int32_t index, const Vec&) {
      for_each_disk_in(index, [&](std::int32_t j) {
        if (j > i) worst = std::max(worst, 1.0 - std::sqrt(norm2(separation(ri, position(j)))));
      });
    });
  }
  return worst;
}

std::size_t Engine::memory_bytes() const {
  std::size_t bytes = disks_.capacity() * sizeof(Disk) + cells_store_.capacity() * sizeof(Cell) +
                      (collisions_.capacity() + collisions_at_adapt_.capacity()) * sizeof(std::uint32_t) +
                      history_.capacity() * sizeof(Bookkeeping) +
                      (arena_.capacity() + spare_arena_.capacity() + scratch_.capacity()) * sizeof(double) +
                      listed_.capacity() * sizeof(ListedDisk) +
                      (heads_.capacity() + next_.capacity() + previous_.capacity()) * sizeof(std::int32_t) +
                      queue_.memory_bytes();
  return bytes;
}

void Engine::save(std::ostream& out) const {
  out.write(kCheckpointMagic, sizeof(kCheckpointMagic));
  write_raw(out, settings_.N);
  write_raw(out, settings_.L);
  write_raw(out, cells_);
  write_raw(out, storage_);
  write_raw(out, now_);
  write_raw(out, origin_);
  write_raw(out, adapted_at_);
  write_raw(out, random_.state);
  write_raw(out, tally_);
  write_vector(out, disks_);
  std::vector<Plan> plans(disks_.size());
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(disks_.size()); ++i) plans[i] = plan(i);
  write_vector(out, plans);
  write_vector(out, collisions_);
  write_vector(out, collisions_at_adapt_);
  write_vector(out, history_);
  // Cell by cell, field by field, in the stored order (it decides ties: kept).
  std::vector<std::int32_t> ids;
  std::vector<double> values;
  for (std::int32_t index = 0; index < static_cast<std::int32_t>(ipow(cells_, kDim)); ++index) {
    ids.clear();
    for_each_disk_in(index, [&](std::int32_t j) { ids.push_back(j); });
    values.clear();
    for (int f = 0; f < kFields; ++f)
      for (const std::int32_t j : ids) values.push_back(f == kFieldId ? j : state(j)[f]);
    write_raw(out, static_cast<std::int32_t>(ids.size()));
    out.write(reinterpret_cast<const char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(double)));
  }
}

void Engine::load(std::istream& in) {
  const auto damaged = [](const std::string& what) { return DamagedCheckpoint("the particle state " + what); };
  char magic[sizeof(kCheckpointMagic)];
  in.read(magic, sizeof(magic));
  std::int64_t N = 0;
  double L = 0;
  int cells = 0;
  CellStorage storage = CellStorage::automatic;
  read_raw(in, N);
  read_raw(in, L);
  read_raw(in, cells);
  read_raw(in, storage);
  if (!in) throw damaged("ends early");
  if (std::memcmp(magic, kCheckpointMagic, sizeof(magic)) != 0) throw damaged("lacks the engine's format mark");
  if (N != settings_.N || L != settings_.L)
    throw damaged(fmt::format("is of {} disks in a box of side {} sigma, not of the case's {} in {}", N, L,
                              settings_.N, settings_.L));
  // The grid the engine could have chosen: the settings' fixed side, or within its memory
  // bounds (so that a damaged count cannot allocate more).
  const bool storage_allowed = (storage == CellStorage::arrays || storage == CellStorage::lists) &&
                               (settings_.storage == CellStorage::automatic || settings_.storage == storage);
  const bool cells_allowed = settings_.cell_size > 0 ? cells == cells_
                                                     : cells >= min_cells_per_side_ &&
                                                           cells <= max_cells_per_side_[storage == CellStorage::lists];
  if (!storage_allowed || !cells_allowed)
    throw damaged(fmt::format("has a grid this case cannot have ({} cells a side, storage {})", cells,
                              static_cast<int>(storage)));
  read_raw(in, now_);
  read_raw(in, origin_);
  read_raw(in, adapted_at_);
  read_raw(in, random_.state);
  read_raw(in, tally_);
  const auto n = static_cast<std::uint64_t>(N);
  std::vector<Plan> plans;
  if (!in || !read_vector(in, disks_, n) || !read_vector(in, plans, n) || !read_vector(in, collisions_, n) ||
      !read_vector(in, collisions_at_adapt_, n) || !read_vector(in, history_, n))
    throw damaged("ends early or has a table of another length than the disks'");
  set_grid({cells, storage});
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(n); ++i) plan(i) = plans[i];
  std::uint64_t stored = 0;
  std::vector<double> values;
  std::vector<bool> seen(n, false);
  for (std::int32_t index = 0; index < static_cast<std::int32_t>(ipow(cells_, kDim)); ++index) {
    std::int32_t size = 0;
    read_raw(in, size);
    if (!in || size < 0 || static_cast<std::uint64_t>(size) > n - stored)
      throw damaged(fmt::format("has a cell of {} disks beyond the {} disks", size, n));
    stored += static_cast<std::uint64_t>(size);
    values.resize(static_cast<std::size_t>(kFields) * size);
    in.read(reinterpret_cast<char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(double)));
    if (!in) throw damaged("ends early");
    for (std::int32_t k = 0; k < size; ++k) {  // every disk once, where its record says
      const double id = values[static_cast<std::size_t>(kFieldId) * size + k];
      if (!(id >= 0 && id < static_cast<double>(n)) || id != std::floor(id) || seen[static_cast<std::size_t>(id)])
        throw damaged(fmt::format("lists a disk {} that is not one of the {} or twice", id, n));
      const Disk& d = disks_[static_cast<std::size_t>(id)];
      const bool placed = std::all_of(d.coords.begin(), d.coords.end(), [&](std::int16_t x) { return x >= 0 && x < cells_; });
      if (!placed || cell_index(coordinates(static_cast<std::int32_t>(id))) != index || d.cell != index ||
          (storage_ == CellStorage::arrays && d.slot != k))
        throw damaged(fmt::format("has disk {} in cell {} where its record puts it elsewhere", id, index));
      seen[static_cast<std::size_t>(id)] = true;
    }
    if (storage_ == CellStorage::arrays) {
      Cell& cell = cells_store_[index];
      cell.offset = static_cast<std::uint32_t>(arena_.size());  // packed in cell order as read
      cell.size = size;
      cell.capacity = capacity_for(size);
      arena_.resize(arena_.size() + static_cast<std::size_t>(kFields) * cell.capacity, kUnused);
      for (int f = 0; f < kFields; ++f) std::copy_n(values.data() + f * size, size, field(cell, f));
      continue;
    }
    for (std::int32_t k = size - 1; k >= 0; --k) {  // each at the head: the list keeps the stored order
      const auto j = static_cast<std::int32_t>(values[static_cast<std::size_t>(kFieldId) * size + k]);
      Vec r, v;
      for (int a = 0; a < kDim; ++a) r[a] = values[(kFieldR + a) * size + k], v[a] = values[(kFieldV + a) * size + k];
      insert(j, coordinates(j), r, v, values[static_cast<std::size_t>(kFieldT) * size + k]);
    }
  }
  if (stored != n) throw damaged(fmt::format("places {} of its {} disks", stored, n));
  if (storage_ == CellStorage::arrays) pack_arena();  // with room to grow
  check_loaded_state();
  queue_.reset(static_cast<std::int32_t>(disks_.size()));
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(disks_.size()); ++i) schedule(i);
  queue_.rebuild(now_);
}

void Engine::check_loaded_state() const {
  const auto damaged = [](const std::string& what) { return DamagedCheckpoint("the particle state " + what); };
  const auto n = static_cast<std::int32_t>(disks_.size());
  if (!(now_ >= 0 && now_ < kNever && origin_ >= 0 && origin_ < kNever && adapted_at_ >= 0 && adapted_at_ <= time()))
    throw damaged(fmt::format("has impossible times (now {}, origin {}, last grid choice {})", now_, origin_, adapted_at_));
  if (random_.state == decltype(random_.state){}) throw damaged("has a random-number state of zeros");
  // Every event is one of these; every collision counts on both disks, a wall hit on one.
  std::uint64_t wall_hits = 0;
  for (int w = 0; w < 2 * kDim; ++w) {
    const WallKind kind = settings_.walls[w / 2];
    bool momentum_finite = true;
    for (double p : tally_.wall_momentum_in[w]) momentum_finite = momentum_finite && std::isfinite(p);
    if ((kind == WallKind::periodic && tally_.wall_collisions[w] != 0) || !momentum_finite ||
        !std::isfinite(tally_.wall_energy_in[w]) || (kind != WallKind::thermal && tally_.wall_energy_in[w] != 0))
      throw damaged(fmt::format("has a tally of the {} wall that its kind cannot give", kWallNames[w]));
    wall_hits += tally_.wall_collisions[w];
  }
  if (tally_.events != tally_.pair_collisions + wall_hits + tally_.cell_crossings + tally_.stale_events)
    throw damaged(fmt::format("counts {} events, not the sum of its collisions, wall hits, crossings and stale events",
                              tally_.events));
  if (!(tally_.energy_loss_collisions >= 0 && tally_.energy_loss_collisions < kNever &&
        tally_.energy_loss_sidewalls >= 0 && tally_.energy_loss_sidewalls < kNever && std::isfinite(tally_.virial)))
    throw damaged("has impossible energy tallies");
  std::uint64_t changes = 0, changes_since_choice = 0;
  for (std::int32_t i = 0; i < n; ++i) {
    changes += collisions_[i];
    changes_since_choice += static_cast<std::uint32_t>(collisions_[i] - collisions_at_adapt_[i]);
  }
  const std::uint64_t velocity_changes = 2 * tally_.pair_collisions + wall_hits;
  if (static_cast<std::uint32_t>(changes) != static_cast<std::uint32_t>(velocity_changes) ||
      changes_since_choice > velocity_changes)
    throw damaged("has per-disk collision counts that do not add up to its tally");

  double hottest = settings_.T_initial, fastest_wall = 0;
  for (double T : settings_.wall_temperature) hottest = std::max(hottest, T * (1.0 + std::abs(settings_.temperature_wave)));
  for (double U : settings_.wall_velocity) fastest_wall = std::max(fastest_wall, std::abs(U));
  const double speed_limit2 = std::pow(
      std::sqrt(2.0 * (kMaxEnergyInTemperatures * hottest + std::abs(settings_.gravity) * settings_.L)) + fastest_wall,
      2);
  const double tolerance = kLoadTolerancePerSide * std::max(settings_.L, 1.0);
  for (std::int32_t i = 0; i < n; ++i) {
    const auto s = state(i);
    const Disk& d = disks_[i];
    Vec r, v;
    for (int a = 0; a < kDim; ++a) r[a] = s[kFieldR + a], v[a] = s[kFieldV + a];
    const double t = s[kFieldT];
    if (!(t >= 0 && t <= now_)) throw damaged(fmt::format("has disk {} at a time {} after now ({})", i, t, now_));
    if (!(norm2(v) <= speed_limit2))
      throw damaged(fmt::format("has disk {} at a speed {} beyond any this case reaches ({})", i,
                                std::sqrt(norm2(v)), std::sqrt(speed_limit2)));
    for (int a = 0; a < kDim; ++a)  // inside its cell (so in the box), to round-off
      if (!(r[a] >= lower_bound_[a][d.coords[a]] - tolerance && r[a] <= upper_bound_[a][d.coords[a]] + tolerance))
        throw damaged(fmt::format("has disk {} at {} = {} outside its cell and the box", i, a == 0 ? "x" : "y", r[a]));
    const Bookkeeping& h = history_[i];
    if (!(h.last_collision <= now_) || h.rapid_collisions > kCollapseCount)
      throw damaged(fmt::format("has an impossible collision history of disk {}", i));
  }
  // The plans: due now or later; a pair event with a partner, on contact unless stale; a
  // boundary event on the edge its kind names, a wall only where there is one.
  for (std::int32_t i = 0; i < n; ++i) {
    const Plan& p = plan(i);
    if (!(p.pair_time >= now_ && p.boundary_time >= now_))
      throw damaged(fmt::format("has disk {}'s next events before now", i));
    const std::int32_t j = p.partner;
    if ((j == -1) != (p.pair_time == kNever) || j < -1 || j >= n || j == i)
      throw damaged(fmt::format("has disk {} planned to meet disk {}", i, j));
    if (j >= 0 && collisions_[j] == p.partner_collisions) {
      const double distance = std::sqrt(norm2(separation(position_local(i, p.pair_time), position_local(j, p.pair_time))));
      if (!(std::abs(distance - 1.0) <= tolerance))
        throw damaged(fmt::format("plans disks {} and {} to collide {} sigma apart", i, j, distance));
    }
    const std::uint8_t kind = disks_[i].boundary;
    const int axis = kind & kAxisMask, upward = (kind & kUpward) != 0;
    if (axis >= kDim || (kind & ~(kAxisMask | kUpward | kWall)) != 0)
      throw damaged(fmt::format("has disk {}'s next boundary event of an unknown kind", i));
    if (p.boundary_time == kNever) {
      if (settings_.gravity != 0.0 || norm2(velocity_local(i, now_)) != 0.0)
        throw damaged(fmt::format("has moving disk {} planned never to cross a cell's edge", i));
      continue;
    }
    const int c = disks_[i].coords[axis];
    const bool walled = settings_.walls[axis] != WallKind::periodic;
    const bool at_wall = walled && (upward ? c == cells_ - 1 : c == 0);
    const double edge = upward ? upper_bound_[axis][c] : lower_bound_[axis][c];
    if (at_wall != ((kind & kWall) != 0) || !(std::abs(position_local(i, p.boundary_time)[axis] - edge) <= tolerance))
      throw damaged(fmt::format("plans disk {}'s next cell or wall crossing away from its cell's edge", i));
  }
  if (const double overlap = max_overlap(); !(overlap <= kLoadOverlap))
    throw damaged(fmt::format("has overlapping disks (by {} sigma)", overlap));
}

}  // namespace zerog::particles
