#include "cell_cost.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace zerog::particles::cell_cost {

std::optional<CellGrid> choose_grid(const Gas& gas, int fewest, int most,
                                    const std::function<bool(int, CellStorage)>& allowed,
                                    const std::optional<CellGrid>& present) {
  // Expected work per unit time of a grid of m cells a side, at each storage's prices: every
  // velocity change scans the 3^d cells around the disk, every crossing the 3^(d-1) that
  // became neighbours. A disk crosses cell boundaries at about its speed over the side
  // when its free path is long; a short one would make it cross back and forth, which the
  // skin stops: then it needs about side + 2 skin between crossings.
  const auto n = static_cast<std::int32_t>(gas.positions.size());
  const auto& r = gas.positions;
  const auto& speed = gas.speeds;
  const auto& rate = gas.rates;
  const double full = ipow(3, kDim), layer = ipow(3, kDim - 1);
  // How many disks share each disk's cell in a candidate grid: counted in a table when the
  // grid has at most kMaxCellsPerDisk cells a disk, by sorting otherwise (lists may have
  // far more cells than disks).
  std::vector<std::pair<std::int64_t, std::int32_t>> in_cell;
  std::vector<std::int32_t> sharing(static_cast<std::size_t>(n)), count;
  std::vector<std::int64_t> cell(static_cast<std::size_t>(n));
  auto occupancy = [&](int m) {
    const double side = gas.L / m;
    for (std::int32_t i = 0; i < n; ++i) {
      std::int64_t k = 0;
      for (int a = kDim - 1; a >= 0; --a) k = k * m + std::clamp(static_cast<int>(r[i][a] / side), 0, m - 1);
      cell[i] = k;
    }
    const double cells = std::pow(static_cast<double>(m), kDim);
    if (cells <= kMaxCellsPerDisk * std::max(n, 1)) {
      count.assign(static_cast<std::size_t>(cells), 0);
      for (std::int32_t i = 0; i < n; ++i) ++count[cell[i]];
      for (std::int32_t i = 0; i < n; ++i) sharing[i] = count[cell[i]];
      return;
    }
    in_cell.resize(static_cast<std::size_t>(n));
    for (std::int32_t i = 0; i < n; ++i) in_cell[i] = {cell[i], i};
    std::sort(in_cell.begin(), in_cell.end());
    for (std::int32_t first = 0, last = 0; first < n; first = last) {
      while (last < n && in_cell[last].first == in_cell[first].first) ++last;
      for (std::int32_t k = first; k < last; ++k) sharing[in_cell[k].second] = last - first;
    }
  };
  // Expected work of a grid of m cells a side, for the occupancy last computed.
  auto work = [&](int m, auto&& price_of_disk) {
    const double side = gas.L / m, skin = kSkinFraction * std::max(side - 1.0, 0.0);
    double total = 0;
    for (std::int32_t i = 0; i < n; ++i) {
      // The disk's own cell stands for its neighbours: the others in it are distributed as
      // the disks in a neighbour cell are.
      const std::int32_t others = sharing[i] - 1;
      const double free_path = rate[i] > 0 ? speed[i] / rate[i] : kNever;
      const double crossings = speed[i] / (side + 2.0 * skin * side / (side + free_path));
      total += price_of_disk(others, rate[i], crossings);
    }
    return total;
  };
  auto in_arrays = [&](int m, const ArraysPrices& price) {
    return work(m, [&](std::int32_t others, double velocity_changes, double crossings) {
      const double scan = price.visit + (others <= kScalarScan ? price.scalar_prediction * others
                                                               : price.kernel_call + price.kernel_padding + others);
      return velocity_changes * (price.event + full * scan) + crossings * (price.event + layer * scan);
    });
  };
  auto in_lists = [&](int m) {
    return work(m, [&](std::int32_t others, double velocity_changes, double crossings) {
      const double scan = kListsTime.visit + kListsTime.prediction * others;
      return velocity_changes * (kListsTime.event + full * scan) + crossings * (kListsTime.crossing + layer * scan);
    });
  };
  // The best side of each storage (arrays by their work, lists by their time), then the
  // storage of the shorter time.
  struct Choice {
    int cells = -1;
    double work = kNever, time = kNever;
  };
  Choice arrays, lists;
  int last = -1;
  for (double m = fewest; m < most + 0.5; m *= kAdaptStep) {
    const int candidate = static_cast<int>(std::lround(m));
    if (candidate == last) continue;
    last = candidate;
    occupancy(candidate);
    if (allowed(candidate, CellStorage::arrays)) {
      const double w = in_arrays(candidate, kArraysWork);
      if (w < arrays.work) arrays = {candidate, w, in_arrays(candidate, kArraysTime)};
    }
    if (allowed(candidate, CellStorage::lists)) {
      const double t = in_lists(candidate);
      if (t < lists.time) lists = {candidate, t, t};
    }
  }
  if (arrays.cells < 0 && lists.cells < 0) return std::nullopt;
  const bool lists_faster = lists.time < arrays.time;
  const CellGrid best{lists_faster ? lists.cells : arrays.cells, lists_faster ? CellStorage::lists : CellStorage::arrays};
  if (!present) return best;
  const int cells = present->cells_per_side;
  occupancy(cells);
  const bool both_arrays = best.storage == CellStorage::arrays && present->storage == CellStorage::arrays;
  const double now_cost = both_arrays                               ? in_arrays(cells, kArraysWork)
                          : present->storage == CellStorage::arrays ? in_arrays(cells, kArraysTime)
                                                                    : in_lists(cells);
  const double best_cost = both_arrays ? arrays.work : lists_faster ? lists.time : arrays.time;
  return best_cost > (1.0 - kAdaptGain) * now_cost ? *present : best;
}

}  // namespace zerog::particles::cell_cost
